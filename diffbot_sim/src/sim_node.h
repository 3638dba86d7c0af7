#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <diffbot_msgs/callback_wait.h>
#include <diffbot_msgs/diagnostics_listeners.h>
#include <diffbot_msgs/own_clock.h>
#include <diffbot_msgs/lockstep_host.h>

#include "sim_robot.h"

namespace diffbot_sim
{

/**
 * \brief ROS interface of the simulator: reads the YAML parameters, simulates one robot or a fleet,
 *        and publishes /clock, each robot's odom and joint_states and all robots' TF in one message
 *        once per odom period, paced at realtime_factor against the wall clock.
 *
 * One robot (~robots 0, the default) lives in the node handle's namespace with the frames
 * ~odom_frame and ~base_frame. A fleet (~robots N >= 1) has robot i in the namespace
 * `<ns>/<~robot_prefix><i>` with the frames `<prefix><i>/odom` and `<prefix><i>/base_link`; every
 * robot has its own topics and services, all share the physical and timing keys of the node's
 * namespace and one simulated clock.
 *
 * The node is the clock: it stamps everything with its own simulated time and publishes /clock.
 * In lockstep it stops at every control period until every commanded robot's wheel_cmd stamped
 * with that period's time has arrived, however late, so a closed-loop run is the same at any speed
 * and under any delay or loss; a wait longer than lockstep_timeout is reported (one warning and a
 * diagnostics ERROR per robot), not ended. A robot whose wheel_cmd has no connected publisher is
 * not waited for (its watchdog keeps it at rest). With ~publish_clock false it is a follower: it does not publish /clock but
 * steps whenever the /clock of another simulator (the leader) has advanced by a period.
 *
 * The callbacks run on the node's own callback queue, served by run(), so the same class works in
 * a process (main calls run) and as a nodelet (a thread of its own calls run).
 */
class SimNode
{
public:
  /**
   * \param nh node handle in the robot's (or fleet's) namespace: topics and the shared YAML keys
   * \param private_nh private node handle (~odom_frame, ~base_frame, ~publish_clock, ~publish_tf,
   *        ~robots, ~robot_prefix, ~left_wheel_joint, ~right_wheel_joint, ~pose_covariance_diagonal,
   *        ~twist_covariance_diagonal, ~initial_x, ~initial_y, ~initial_yaw)
   * \param in_manager true in a nodelet manager: in lockstep at full speed the thread that runs
   *        run() serves the queues of the manager's controller nodelets in lockstep while it waits
   *        for their commands (diffbot_msgs/lockstep_host.h), and looks for the tick's commands
   *        for a while before sleeping (diffbot_msgs/callback_wait.h); false in a process of its
   *        own, where roscpp's threads carry the commands and a looking thread would only take
   *        their core
   * \param keeps_clock true where the process's roscpp is on simulated time without its /clock
   *        subscription (diffbot_sim_node, diffbot_msgs/own_clock.h): this node sets the process's ros::Time at
   *        each /clock it publishes (as a follower: receives); false: roscpp's subscription does
   */
  SimNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh, bool in_manager = false,
          bool keeps_clock = false);

  /// \brief True when the parameters were valid and the node is ready to run.
  bool configured() const { return !robots_.empty(); }

  /// \brief The configuration error, one line naming the key and value (empty when configured).
  const std::string& error() const { return error_; }

  /// \brief Runs the simulation loop until shutdown or stop(). \return process exit code
  int run();

  /// \brief Makes run() return soon; safe from any thread.
  void stop() { stop_ = true; }

private:
  bool running() const { return ros::ok() && !stop_; }
  void publish();
  void waitForLockstepCommands();
  /// One period: physics and watchdog of every robot, publication, diagnostics.
  void simulatePeriod();

  /// Lockstep in a nodelet manager: serve the guests (the controller nodelets) from here on, or stop.
  void host(bool on);
  /// \brief The realtime_factor to pace the next period at [-] (0: as fast as possible): the
  ///        parameter's, but at most 1 in lockstep while no robot had a commander at the last
  ///        control tick (updateCommanded).
  double pacing() const;
  /// \brief Lockstep: whether any robot has a commander, from the commands of `tick` where they
  ///        came and else from roscpp. Once a control period: roscpp counts a subscription's
  ///        publishers after a linear search of all the process's subscriptions (about 1,000 in a
  ///        manager with a fleet of 100), and pacing() is asked at every odometry period.
  void updateCommanded(const ros::Time& tick);
  /// \brief Lockstep: whether roscpp counts a wheel_cmd publisher for any robot (a linear search each).
  bool anyCommander() const;
  /// Follower mode (~publish_clock false): advances whenever another node's /clock has moved on.
  int runFollower();
  /// Simulated time as a ROS stamp: the follower's offset plus the simulators' own time.
  ros::Time simStamp() const;
  const SimSettings& settings() const { return robots_.front()->simulator().settings(); }

  ros::CallbackQueue queue_;  ///< serves every subscription and service of the node
  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  std::string error_;
  std::vector<std::unique_ptr<SimRobot>> robots_;

  ros::Publisher clock_pub_;
  ros::Publisher tf_pub_;
  std::unique_ptr<diffbot_msgs::ClockFollower> clock_follower_;  ///< follower keeping the clock: the leader's /clock
  bool keeps_clock_ = false;   ///< sets the process's ros::Time itself (diffbot_msgs/own_clock.h)
  bool commanded_ = false;     ///< lockstep: some robot had a commander at the last control tick
  bool publish_clock_ = true;  ///< false: follow another simulator's /clock (several processes)
  bool publish_tf_ = true;     ///< false: no odom -> base TF (an EKF publishes it)
  double time_offset_ = 0.0;   ///< sim time of the follower's start on the leader's clock [s]
  std::atomic<bool> stop_{ false };
  diffbot_msgs::CallbackWait command_wait_;  ///< lockstep at full speed: looks (if asked), then sleeps
  diffbot_msgs::LockstepHost* host_ = nullptr;  ///< in a nodelet manager in lockstep: the process's host
  bool hosting_ = false;                        ///< host_ is open for this node: its waits serve the guests

  diagnostic_updater::Updater diagnostics_;
  diffbot_msgs::DiagnosticsListeners diagnostics_listeners_;  ///< diagnostics_ updated only while listened to
};

}  // namespace diffbot_sim
