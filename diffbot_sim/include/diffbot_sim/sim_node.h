#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/publisher.h>
#include <diffbot_msgs/SetPose.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <geometry_msgs/Twist.h>
#include <ros/ros.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/transform_broadcaster.h>

#include <memory>
#include <string>

#include "diffbot_sim/simulator.h"

namespace diffbot_sim
{

/**
 * \brief ROS interface of the simulator: reads the YAML parameters, takes wheel_cmd and cmd_vel,
 *        serves reset and set_pose, and publishes odom, TF odom->base_link, joint_states and /clock
 *        once per odom period, paced at realtime_factor against the wall clock.
 *
 * The node is the clock: it stamps everything with its own simulated time and publishes /clock.
 * In lockstep it stops at every control period until a wheel_cmd stamped with that period's time
 * has arrived (or lockstep_timeout passes), so a closed-loop run is the same at any speed.
 * With ~publish_clock false it is a follower: it does not publish /clock but steps whenever the
 * /clock of another simulator (the leader) has advanced by a period, so several robots in
 * several processes share one time.
 */
class SimNode
{
public:
  /**
   * \param nh node handle in the robot's namespace (topics and the shared YAML keys)
   * \param private_nh private node handle (~odom_frame, ~base_frame, ~publish_clock)
   */
  SimNode(ros::NodeHandle nh, ros::NodeHandle private_nh);

  /// \brief True when the parameters were valid and the node is ready to run.
  bool configured() const { return simulator_ != nullptr; }

  /// \brief The configuration error, one line naming the key and value (empty when configured).
  const std::string& error() const { return error_; }

  /// \brief Runs the simulation loop until shutdown. \return process exit code
  int run();

private:
  void wheelCommandCallback(const ros::MessageEvent<const diffbot_msgs::WheelVelocities>& event);
  void twistCommandCallback(const ros::MessageEvent<const geometry_msgs::Twist>& event);
  void reportCommandResult(CommandResult result, const char* topic, double first, double second,
                           const std::string& publisher);
  bool resetService(std_srvs::Empty::Request& request, std_srvs::Empty::Response& response);
  bool setPoseService(diffbot_msgs::SetPose::Request& request, diffbot_msgs::SetPose::Response& response);
  void publish();
  void logWatchdogTransitions();
  void waitForLockstepCommand(ros::CallbackQueue& queue);
  /// One period: physics, watchdog log, publication, diagnostics.
  void simulatePeriod();
  /// Follower mode (~publish_clock false): advances whenever another node's /clock has moved on.
  int runFollower(ros::CallbackQueue& queue);
  /// Simulated time as a ROS stamp: the follower's offset plus the simulator's own time.
  ros::Time simStamp() const { return ros::Time(time_offset_ + simulator_->time()); }
  void commandDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status);

  ros::NodeHandle nh_;
  std::unique_ptr<Simulator> simulator_;
  std::string error_;
  std::string odom_frame_;
  std::string base_frame_;

  ros::Subscriber wheel_cmd_sub_;
  ros::Subscriber cmd_vel_sub_;
  ros::ServiceServer reset_srv_;
  ros::ServiceServer set_pose_srv_;
  ros::Publisher odom_pub_;
  ros::Publisher joint_state_pub_;
  ros::Publisher clock_pub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  bool watchdog_was_active_ = true;
  bool publish_clock_ = true;  // false: follow another simulator's /clock (several robots)
  double time_offset_ = 0.0;   // sim time of the follower's start on the leader's clock [s]
  ros::Time last_command_stamp_;  // header stamp of the last accepted wheel_cmd [sim time]

  diagnostic_updater::Updater diagnostics_;
  double expected_odom_rate_ = 0.0;  // [Hz], referenced by odom_frequency_
  std::unique_ptr<diagnostic_updater::HeaderlessTopicDiagnostic> odom_frequency_;
};

}  // namespace diffbot_sim
