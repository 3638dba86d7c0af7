#pragma once

#include <actionlib/goal_id_generator.h>
#include <actionlib/server/action_server.h>
#include <boost/thread/recursive_mutex.hpp>
#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/PoseStamped.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <memory>
#include <optional>
#include <string>

#include "diffbot_control/PostureControllerConfig.h"
#include "diffbot_control/controller_params.h"
#include "diffbot_control/posture_law.h"

namespace diffbot_control
{

/// How long a goal in another frame may wait for tf2 to bring it into odom before it is refused
/// [s, wall clock]. The goal is checked at every control tick meanwhile (never blocking).
constexpr double kTransformTimeout = 1.0;
/// Frame of the goals until the first odometry message names its frame.
constexpr char kDefaultOdomFrame[] = "odom";
/// Period of repeated warnings about odometry that cannot be used [s, wall clock].
constexpr double kWarnThrottlePeriod = 5.0;
/// Queue length of the subscriptions [messages].
constexpr uint32_t kQueueSize = 10;
/// Queue length of the publications, per subscriber link [messages]. In lockstep at full speed a
/// recorder in another process (scenario runner, rosbag) may fall behind for a while; a short queue
/// would drop the states it records.
constexpr uint32_t kOutputQueueSize = 2000;
/// A stamp within this of k / control_rate is on the tick grid (stamps are whole ns) [ns].
constexpr int64_t kTickToleranceNs = 1000;
/// Hardware id of the controller's diagnostics on /diagnostics.
constexpr char kDiagnosticsHardwareId[] = "posture_controller";
/// Name of the diagnostic task reporting the controller's status and the odometry age.
constexpr char kStatusDiagnosticName[] = "controller status";
/// Name of the diagnostic task reporting the publication rate of the commands (wheel_cmd or cmd_vel).
constexpr char kCommandDiagnosticName[] = "command rate";
/// Accepted relative deviation of the command rate from control_rate (diagnostics) [-].
constexpr double kCommandRateTolerance = 0.1;
/// Number of diagnostic periods the command rate is averaged over [-].
constexpr int kCommandRateWindow = 5;

/**
 * \brief Reads the controller's keys (K1, K2, K3, control_rate, xy_tolerance, yaw_tolerance,
 *        stopping_time, max_wheel_speed, odom_timeout; optional max_linear_velocity,
 *        max_angular_velocity, lockstep), the wheel geometry (wheel_radius, wheel_separation) from
 *        the robot's namespace, and ~output and ~serve_move_base from the private namespace.
 * \param nh node handle on the robot's namespace (where the YAML files are loaded)
 * \param private_nh the node's private handle
 * \return the validated parameters
 * \throws std::invalid_argument with one line naming the first missing, mistyped or invalid key
 *         and its value
 */
ControllerParams readControllerParams(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);

/**
 * \brief ROS interface of the posture controller.
 *
 * Subscribes `odom` (nav_msgs/Odometry), serves the action `go_to_pose` (diffbot_msgs/GoToPose) and
 * `move_base` (move_base_msgs/MoveBase, unless ~serve_move_base is false), and takes goals on the
 * topics `goal` and `move_base_simple/goal` (geometry_msgs/PoseStamped), which it forwards as
 * go_to_pose goals (as move_base does with its simple goal), so every goal has one lifecycle: an id
 * in go_to_pose/status, cancellable on go_to_pose/cancel, its end in go_to_pose/result. A new valid
 * goal preempts the current one; an invalid goal is refused (aborted) and the current one runs on.
 * Goals in another frame are brought into odom through tf2 (once, when they are accepted).
 *
 * At every control tick (timerTick) it publishes `controller_state` (diffbot_msgs/ControllerState)
 * and, by ~output, commands on `wheel_cmd` (diffbot_msgs/WheelVelocities) or `cmd_vel`
 * (geometry_msgs/Twist). Outside lockstep it commands only while a goal is driven, then one zero
 * command when it ends or the odometry is lost (as move_base does), so teleop can drive the robot
 * while it is idle; in lockstep it commands every tick. Gains, tolerances and max_wheel_speed are
 * reconfigurable at run time on the private namespace.
 *
 * Diagnostics (diagnostic_updater, hardware id "posture_controller", on /diagnostics every
 * ~diagnostic_period of ROS time): the command rate against control_rate while commands are due
 * (OK and quiet otherwise), and the "controller status": OK in IDLE, ACTIVE and REACHED with the
 * odometry age, ERROR while the odometry is stale (ODOM_TIMEOUT) or has never arrived.
 */
class PostureController
{
public:
  using GoToPoseServer = actionlib::ActionServer<diffbot_msgs::GoToPoseAction>;
  using GoalHandle = GoToPoseServer::GoalHandle;
  using MoveBaseServer = actionlib::ActionServer<move_base_msgs::MoveBaseAction>;
  using MoveBaseHandle = MoveBaseServer::GoalHandle;

  /**
   * \brief Advertises and subscribes; the owner calls timerTick(). The parameters are read by the owner
   *        (readControllerParams) and the TF buffer is filled by the owner's listener, shared by the
   *        controllers of one process (a fleet has one /tf subscription, not one per robot).
   * \param nh node handle on the robot's namespace (topics, action)
   * \param private_nh the controller's private handle (dynamic_reconfigure, diagnostics)
   * \param params validated parameters (readControllerParams)
   * \param tf_buffer buffer filled by the owner's tf2_ros::TransformListener
   */
  PostureController(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh, const ControllerParams& params,
                    std::shared_ptr<tf2_ros::Buffer> tf_buffer);

  /**
   * \brief One control tick from the clock (the owner's timer, shared by the controllers of a
   *        process): computes and publishes, except in lockstep while the odometry stamped at the
   *        ticks drives them.
   * \param now the tick, a multiple of 1 / control_rate [ROS time]
   */
  void timerTick(const ros::Time& now);

private:
  /// A goal from the topic or the action, from arrival to its end.
  struct Goal
  {
    geometry_msgs::PoseStamped requested;  ///< as received
    std::optional<GoalHandle> handle;      ///< set for go_to_pose goals (every topic goal is one)
    std::optional<MoveBaseHandle> move_base_handle;  ///< set for move_base goals
    std::string source;                    ///< for messages: "go_to_pose goal '<id>'" or "move_base goal '<id>'"
    std::string field_prefix;              ///< name of the pose field in refusals
    ros::WallTime wait_deadline;           ///< end of the wait for tf2 [wall clock]
    Pose2D pose;                           ///< the goal in odom, once accepted [m, m, rad]
    ros::Time accepted;                    ///< first control tick that drove it (zero before) [ROS time]
    bool reached = false;                  ///< reached and reported; the robot is held
  };

  enum class Outcome
  {
    kSucceeded,
    kAborted,
    kCanceled
  };

  void odomCallback(const nav_msgs::Odometry::ConstPtr& msg);
  /// A goal on the `goal` or `move_base_simple/goal` topic: kept for forwardTopicGoal().
  void topicGoalCallback(const ros::MessageEvent<const geometry_msgs::PoseStamped>& event);
  /// Publishes the newest topic goal, if any, as a go_to_pose goal (with a new id) to this node's
  /// own action server. \param now the control tick [ROS time]
  void forwardTopicGoal(const ros::Time& now);
  void actionGoalCallback(GoalHandle handle);
  void actionCancelCallback(GoalHandle handle);
  void moveBaseGoalCallback(MoveBaseHandle handle);
  void moveBaseCancelCallback(MoveBaseHandle handle);
  /// Cancels the active or pending goal when `matches` says it is the one.
  template <typename Matches>
  void cancelGoal(Matches matches);
  void reconfigureCallback(PostureControllerConfig& config, uint32_t level);
  /// One control period at the given tick: the outputs (publishControl), then the diagnostics.
  void controlStep(const ros::Time& now);
  /// True when a stamp lies on the control tick grid k / control_rate (within kTickToleranceNs).
  bool isControlTick(const ros::Time& stamp) const;
  /// Errors, law, wheel_cmd, controller_state and action feedback of one control tick.
  void publishControl(const ros::Time& now);
  /// Lockstep, odometry missing or overdue on the clock: ODOM_TIMEOUT state with `text`, no
  /// command, the tick not taken (a warning when odometry that came before is overdue).
  void reportMissingOdometry(const ros::Time& now, const std::string& text);
  /// Publishes controller_state and keeps its status and message for the diagnostics.
  void publishState(const diffbot_msgs::ControllerState& state);
  /// Diagnostic task: the controller status (ERROR on ODOM_TIMEOUT) and the odometry age.
  void statusDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status);
  /// Diagnostic task: the command rate while commands are due (driving, or every tick in lockstep).
  void commandDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status);

  /// Validates a goal's fields and either refuses it, accepts it, or holds it for tf2.
  void submit(Goal goal);
  /// Tries (without waiting) to bring the goal held for tf2 into odom; refuses it after kTransformTimeout.
  void resolvePendingGoal();
  /// Makes a goal in odom the active one, preempting the previous.
  void activate(Goal goal, const Pose2D& pose_in_odom);
  /// Logs one warning and, for action goals, aborts it with the reason. The active goal is untouched.
  void refuse(Goal& goal, const std::string& reason);
  /// Sends the action result of a goal (no-op for topic goals).
  /// \param now the control tick for results sent from it; zero: the current time
  void finish(Goal& goal, Outcome outcome, const std::string& text, const ros::Time& now = ros::Time());
  /// Publishes a command on wheel_cmd or cmd_vel (non-finite values become zero). Outside lockstep a
  /// command that does not drive (zero) is sent only once after the last driving one.
  /// \param command the limited wheel speeds and body velocity
  /// \param stamp the control tick [ROS time]
  /// \param driving true while a goal is driven to
  void sendCommand(const WheelCommand& command, const ros::Time& stamp, bool driving);
  /// The frame goals are expressed in by the controller (odometry's frame).
  const std::string& odomFrame() const { return odom_frame_; }

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  ControllerParams params_;
  PostureLaw law_;

  std::shared_ptr<tf2_ros::Buffer> tf_buffer_;

  ros::Publisher command_pub_;      ///< wheel_cmd or cmd_vel (~output)
  ros::Publisher state_pub_;
  ros::Publisher action_goal_pub_;  ///< go_to_pose/goal: the topic goals, forwarded
  ros::Subscriber odom_sub_;
  ros::Subscriber goal_sub_;
  ros::Subscriber simple_goal_sub_;  ///< move_base_simple/goal (rviz's 2D Nav Goal)
  actionlib::GoalIDGenerator goal_ids_;
  GoToPoseServer action_server_;
  std::unique_ptr<MoveBaseServer> move_base_server_;  ///< null when ~serve_move_base is false

  boost::recursive_mutex reconfigure_mutex_;
  dynamic_reconfigure::Server<PostureControllerConfig> reconfigure_server_;

  diagnostic_updater::Updater diagnostics_;
  double expected_command_rate_ = 0.0;  ///< control_rate, referenced by command_frequency_ [Hz]
  std::unique_ptr<diagnostic_updater::FrequencyStatus> command_frequency_;
  bool driving_ = false;  ///< the last command sent drove to a goal (outside lockstep: a zero is due when it ends)
  bool have_state_ = false;          ///< a controller_state has been published
  uint8_t last_status_ = 0;          ///< status of the latest controller_state
  std::string last_message_;         ///< message of the latest controller_state

  int64_t control_period_ns_ = 0;  ///< 1 / control_rate [ns]

  // Latest odometry.
  bool have_odom_ = false;
  Pose2D robot_;
  BodyVelocity robot_velocity_;  ///< measured v [m/s], omega [rad/s] (odom twist, base_link)
  ros::Time last_odom_time_;
  ros::Time odom_stamp_;                  ///< header stamp of the latest odometry [sim time]
  ros::Time last_tick_;                   ///< the last tick computed [sim time]
  std::string odom_frame_ = kDefaultOdomFrame;
  bool odom_stale_ = false;

  geometry_msgs::PoseStamped::ConstPtr queued_topic_goal_;  ///< newest topic goal, until the next tick
  std::optional<Goal> active_;   ///< the goal being driven to or held
  std::optional<Goal> pending_;  ///< a valid goal waiting for tf2
};

}  // namespace diffbot_control
