#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/publisher.h>
#include <diffbot_msgs/SetPose.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <diffbot_msgs/subscriber_count.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <diffbot_msgs/latched_publisher.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_srvs/Empty.h>

#include <memory>
#include <string>
#include <vector>

#include "diffbot_sim/simulator.h"

namespace diffbot_sim
{

/// \brief Frame names and log/diagnostic label of one simulated robot.
struct RobotNames
{
  std::string odom_frame = "odom";      ///< frame of odom and the TF parent
  std::string base_frame = "base_link"; ///< child frame of odom and TF
  std::string label;                    ///< prefix of log lines and diagnostic names ("" for a lone robot)
};

/// Covariance of what the simulation knows exactly (x, y, yaw; v, omega) [m^2, rad^2, (m/s)^2, (rad/s)^2].
constexpr double kExactCovariance = 1e-9;
/// Covariance of what a planar robot does not measure (z, roll, pitch and their rates), as
/// robot_localization users expect of a diff-drive base [m^2, rad^2, (m/s)^2, (rad/s)^2].
constexpr double kUnmeasuredCovariance = 1e6;

/// \brief What a robot publishes besides its frames, and where it starts (the node's private keys).
struct RobotOutputs
{
  std::string left_joint = "left_wheel_joint";    ///< joint_states name of the left wheel (~left_wheel_joint)
  std::string right_joint = "right_wheel_joint";  ///< joint_states name of the right wheel (~right_wheel_joint)
  /// Diagonal of odom's pose covariance, x y z roll pitch yaw (~pose_covariance_diagonal) [m^2, rad^2].
  std::vector<double> pose_covariance_diagonal{ kExactCovariance,      kExactCovariance,      kUnmeasuredCovariance,
                                                kUnmeasuredCovariance, kUnmeasuredCovariance, kExactCovariance };
  /// Diagonal of odom's twist covariance, same order (~twist_covariance_diagonal) [(m/s)^2, (rad/s)^2].
  std::vector<double> twist_covariance_diagonal{ pose_covariance_diagonal };
  double initial_x = 0.0;    ///< start pose, also the pose of `reset` (~initial_x) [m]
  double initial_y = 0.0;    ///< (~initial_y) [m]
  double initial_yaw = 0.0;  ///< (~initial_yaw) [rad]
};

/**
 * \brief The ROS interface of one robot inside a simulator node: its Simulator, the subscriptions
 *        wheel_cmd, cmd_vel and initialpose (rviz's 2D Pose Estimate, a teleport as set_pose), the
 *        services reset and set_pose, and the publications odom and joint_states, all relative to
 *        the robot's node handle (its namespace).
 *
 * The owning SimNode drives it: advancePeriod(), then publishOdometry() and publishJointStates()
 * with the shared stamp. Messages are
 * published as shared pointers, so subscribers in the same process (nodelets) get them without a copy.
 */
class SimRobot
{
public:
  /**
   * \param nh node handle in the robot's namespace; its callback queue serves the callbacks
   * \param params physical parameters (validated)
   * \param settings timing settings (validated)
   * \param names frames and label
   * \param outputs joint names, covariances, start pose (validated)
   * \param diagnostics the node's updater; the robot adds its odom rate and command tasks
   */
  SimRobot(ros::NodeHandle nh, const ModelParams& params, const SimSettings& settings, RobotNames names,
           RobotOutputs outputs, diagnostic_updater::Updater& diagnostics);

  /// \brief One publication period of physics and watchdog; logs watchdog transitions.
  void advancePeriod();

  /**
   * \brief Publishes odom stamped `stamp` and fills the robot's TF odom->base_link.
   * \param stamp the simulated time of the current state [ROS time]
   * \param[out] tf the transform to broadcast (the node sends every robot's in one message); null
   *             when the node publishes no TF (~publish_tf false)
   */
  void publishOdometry(const ros::Time& stamp, geometry_msgs::TransformStamped* tf);

  /// \brief Publishes joint_states stamped `stamp` (nothing while nobody subscribes). \param stamp [ROS time]
  void publishJointStates(const ros::Time& stamp);

  /**
   * \brief Lockstep: true when the robot need not be waited for at `tick`: a wheel_cmd stamped at
   *        or after it has arrived, or nobody publishes wheel_cmd.
   */
  bool commandedFor(const ros::Time& tick) const;

  /// \brief Lockstep: true when a wheel_cmd stamped at or after `tick` has arrived.
  bool hasCommandFor(const ros::Time& tick) const { return last_command_stamp_ >= tick; }

  /// \brief Lockstep: true while a node publishes wheel_cmd to this robot (the simulator waits for it).
  bool hasCommander() const;

  /**
   * \brief Lockstep: the simulator now waits at `tick`. From here on a wheel_cmd stamped before it
   *        is stale (computed from older odometry, say by a controller working off a backlog) and
   *        is ignored, so the period after the tick is driven by the command stamped at it alone.
   */
  void beginLockstepWait(const ros::Time& tick) { lockstep_tick_ = tick; }

  /**
   * \brief Lockstep: the wait for this robot's command has lasted beyond lockstep_timeout since
   *        `since` (zero: it no longer does). The robot's "lockstep" diagnostic is an ERROR meanwhile.
   */
  void setLockstepStall(const ros::WallTime& since) { lockstep_stall_since_ = since; }

  /// \brief The robot's simulator (time, model state).
  const Simulator& simulator() const { return simulator_; }

  /// \brief Fully resolved name of the wheel_cmd topic, for messages.
  std::string wheelCommandTopic() const { return wheel_cmd_sub_.getTopic(); }

private:
  void wheelCommandCallback(const ros::MessageEvent<const diffbot_msgs::WheelVelocities>& event);
  void twistCommandCallback(const ros::MessageEvent<const geometry_msgs::Twist>& event);
  void reportCommandResult(CommandResult result, const char* topic, double first, double second,
                           const std::string& publisher);
  bool resetService(std_srvs::Empty::Request& request, std_srvs::Empty::Response& response);
  bool setPoseService(diffbot_msgs::SetPose::Request& request, diffbot_msgs::SetPose::Response& response);
  void initialPoseCallback(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  /// Teleports to (x, y, yaw) at rest; "" on success, else why not.
  std::string teleport(double x, double y, double yaw);
  void commandDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status);
  void lockstepDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status);

  ros::NodeHandle nh_;
  Simulator simulator_;
  RobotNames names_;
  RobotOutputs outputs_;
  std::string log_prefix_;  ///< "diffbot_sim: " or "diffbot_sim <label>: "

  ros::Subscriber wheel_cmd_sub_;
  ros::Subscriber cmd_vel_sub_;
  ros::Subscriber initial_pose_sub_;
  ros::ServiceServer reset_srv_;
  ros::ServiceServer set_pose_srv_;
  diffbot_msgs::LatchedPublisher<nav_msgs::Odometry> odom_pub_;  ///< latched in lockstep
  ros::Publisher joint_state_pub_;
  diffbot_msgs::SubscriberCount joint_listeners_;  ///< joint_states is built only while this is nonzero

  bool watchdog_was_active_ = true;
  ros::Time last_command_stamp_;  ///< header stamp of the last accepted wheel_cmd [sim time]
  ros::Time lockstep_tick_;       ///< tick of the current lockstep wait; zero outside lockstep [sim time]
  ros::WallTime lockstep_stall_since_;  ///< start of a lockstep wait beyond lockstep_timeout, else zero [wall]

  double expected_odom_rate_ = 0.0;  ///< [Hz], referenced by odom_frequency_
  std::unique_ptr<diagnostic_updater::HeaderlessTopicDiagnostic> odom_frequency_;
};

}  // namespace diffbot_sim
