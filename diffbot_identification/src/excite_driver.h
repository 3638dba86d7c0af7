#pragma once

#include <diagnostic_msgs/DiagnosticArray.h>
#include <diffbot_msgs/planar.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <sensor_msgs/JointState.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "diffbot_identification/excitation.h"

namespace diffbot_identification
{

/// \brief Exit codes of excite_driver.
enum ExciteExit : int
{
  kExciteDone = 0,         ///< the whole profile was driven
  kExciteStopped = 1,      ///< stopped early: odometry left the box or went stale
  kExciteConfigError = 2,  ///< a parameter or the robot file was invalid
  kExciteInterrupted = 3,  ///< SIGINT before the end
};

/// \brief Suffix of the bag while it is written; it is renamed to its name when closed.
constexpr const char* kActiveBagSuffix = ".active";

/**
 * \brief ROS adapter of ExcitationProfile: drives the robot of the namespace through the
 *        excitation and exits when it is done.
 *
 * It records the run itself into the bag ~bag (rosbag C++ API): its commands, and the odom and
 * joint_states it receives, under their resolved topic names, each at its header stamp (cmd_vel at
 * the node's clock). The bag is written as <bag>.active and renamed to <bag> when closed, at the
 * exit; so a bag without the suffix is complete. (rosbag record, a process of its own, drops
 * messages from its 100-message subscription queues when the lockstep outruns it.)
 *
 * ~lockstep true (with diffbot_sim in lockstep): answers each control tick with the profile's
 * wheel_cmd stamped with that tick once the tick's odom and joint_states have both arrived, as
 * fast as the simulator runs; since the simulator waits for the answer, nothing is lost. Until the
 * start it answers every tick at once with zero. It starts once the simulator's "lockstep"
 * diagnostic reports its wheel_cmd in step at a tick D (from then on the simulator waits at every
 * tick for this node), joint_states is connected and ~wait_for_subscribers nodes take its
 * commands: the bag begins at the first tick it then answers (not before D), and the profile's
 * t = 0 is the tick after it. (A pause in the odometry is no sign that the simulator waits: under load
 * the odometry can lag the simulator by a backlog.)
 *
 * ~lockstep false (a real robot, or a simulator in real time): a timer at ~control_rate on the
 * node's clock publishes the profile at the time since the start on ~output (wheel_cmd stamped,
 * or cmd_vel by eq 4). It commands zero and exits at the end, on SIGINT, and when odometry is
 * older than ~odom_timeout or leaves the box of half-size ~box around the start pose.
 *
 * After its last command it waits ~drain_time (wall) before it exits, so that what it and the
 * robot published reaches a recorder (in lockstep the simulator waits meanwhile).
 */
class ExciteDriver
{
public:
  /**
   * \param nh the robot's namespace (odom, wheel_cmd, cmd_vel)
   * \param private_nh ~config, ~bag, ~lockstep, ~output, ~box, ~control_rate, ~speed_fraction,
   *        ~odom_timeout, ~wait_for_subscribers, ~drain_time
   * \throws std::invalid_argument with one line naming the key and value
   */
  ExciteDriver(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);

  /// \brief Spins until the profile is done or the node stops. \return an ExciteExit code
  int run();

  /// \brief Asks the driver to stop (safe from a signal handler).
  static void requestStop() { stop_requested_ = true; }

private:
  void odomCallback(const nav_msgs::Odometry::ConstPtr& msg);
  void jointCallback(const sensor_msgs::JointState::ConstPtr& msg);
  /// Lockstep: stores the tick at which the simulator first reports this node's wheel_cmd in step,
  /// then unsubscribes.
  void diagnosticsCallback(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg);
  /// Lockstep: answers the latest tick; before the start at once with zero, after it once its
  /// odometry and joint states are both in (or, with force, without its joint states).
  void answerTick(bool force);
  /// Lockstep: what the start at `tick` still waits for ("" when nothing).
  std::string startBlocker(const ros::Time& tick) const;
  /// Lockstep: the bag begins at `tick`, the profile one period later.
  void startAt(const ros::Time& tick);
  /// Writes a message into the bag while recording, if it is stamped at or after record_from_.
  template <class M>
  void record(const std::string& topic, const ros::Time& stamp, const M& msg);
  /// Closes the bag and drops its .active suffix.
  void closeBag();
  /// Lockstep: logs what the start waits for, forces a tick whose joint states do not come;
  /// both modes: SIGINT, the drain.
  void watchTimer(const ros::WallTimerEvent& event);
  /// Paced: one control period.
  void pacedTick(const ros::TimerEvent& event);
  /// Commands the profile at a time since the start, stamped; finishes at the end.
  void command(double t, const ros::Time& stamp);
  void publish(const WheelSpeeds& wheels, const ros::Time& stamp);
  /// True when the pose is inside the box around the start pose (always without a box).
  bool insideBox(const diffbot_msgs::planar::Pose2D& pose) const;
  bool isControlTick(const ros::Time& stamp) const;
  /// Commands zero, logs, and exits with the code after the drain time.
  void finish(int code, const std::string& why);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  std::unique_ptr<ExcitationProfile> profile_;
  bool lockstep_ = true;
  bool cmd_vel_ = false;
  double control_rate_ = 50.0;    ///< [Hz]
  double odom_timeout_ = 0.5;     ///< [s, node clock]
  int wait_for_subscribers_ = 1;  ///< nodes that must take the commands before the start [-]
  double drain_time_ = 0.5;       ///< [s, wall]
  int64_t period_ns_ = 20000000;  ///< control period [ns]

  ros::Publisher command_pub_;
  ros::Subscriber odom_sub_;
  ros::Subscriber joint_sub_;
  ros::Subscriber diagnostics_sub_;
  std::string bag_path_;
  rosbag::Bag bag_;
  bool recording_ = false;
  ros::Time record_from_;  ///< lockstep: the bag's first tick (the one before the profile's t = 0)
  nav_msgs::Odometry::ConstPtr last_odom_;          ///< latest odometry (recorded at the start)
  sensor_msgs::JointState::ConstPtr last_joints_;   ///< latest joint states (recorded at the start)
  ros::WallTimer watch_timer_;
  ros::Timer paced_timer_;

  bool have_odom_ = false;
  diffbot_msgs::planar::Pose2D pose_;  ///< latest odometry pose
  ros::Time odom_stamp_;               ///< its stamp
  ros::Time odom_arrival_;             ///< its arrival on the node's clock (never before its stamp)
  ros::WallTime odom_wall_;            ///< its arrival in wall time
  int64_t in_step_tick_ns_ = -1;       ///< lockstep: tick the simulator reported it in step at [ns]; -1 before
  bool started_ = false;
  ros::Time start_;                    ///< stamp of the profile's t = 0
  diffbot_msgs::planar::Pose2D centre_;  ///< pose at the start: the box's centre and axes
  ros::Time last_tick_;                ///< lockstep: the last tick answered
  bool finishing_ = false;
  ros::WallTime finish_at_;            ///< when the drain ends
  int exit_code_ = kExciteDone;
  std::string waiting_for_;            ///< what the start waits for, for the log

  static std::atomic<bool> stop_requested_;
};

}  // namespace diffbot_identification
