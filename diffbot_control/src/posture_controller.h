#pragma once

#include <actionlib/goal_id_generator.h>
#include <boost/thread/recursive_mutex.hpp>
#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <diffbot_msgs/diagnostics_listeners.h>
#include <diffbot_msgs/latched_publisher.h>
#include <diffbot_msgs/subscriber_count.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "diffbot_control/PostureControllerConfig.h"
#include "action_goal.h"
#include "goal_ends.h"
#include "ticked_action_server.h"
#include "diffbot_control/controller_core.h"
#include "diffbot_control/controller_params.h"

namespace diffbot_control
{

/// How long a goal in another frame may wait for tf2 to bring it into odom before it is refused
/// [s, wall clock]. The goal is checked at every control tick meanwhile (never blocking).
constexpr double kTransformTimeout = 1.0;
/// How long after its start the controller looks once whether a /clock (on sim time) and its
/// odometry have come, and warns, naming the likely cause, when not [s, wall clock].
constexpr double kStartupCheckDelay = 5.0;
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
 * \brief ROS interface of the posture controller: maps actionlib, tf2, dynamic_reconfigure and
 *        diagnostics onto ControllerCore, which decides every tick.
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

  /// \brief The transport the controller asks for on `odom` (a process's first subscriber's wins).
  static ros::TransportHints odomTransport() { return ros::TransportHints().tcpNoDelay(); }

  /**
   * \brief One control tick from the clock (the owner's timer, shared by the controllers of a
   *        process): computes and publishes, except in lockstep while the odometry stamped at the
   *        ticks drives them.
   * \param now the tick, a multiple of 1 / control_rate [ROS time]
   */
  void timerTick(const ros::Time& now);

  /**
   * \brief The first tick after `clock_ns` at which this controller needs timerTick(): the next
   *        tick outside lockstep, or while a topic goal waits to be forwarded; in lockstep else the
   *        first tick at which the odometry could be stale (ControllerCore::nextLockstepCheckNs).
   * \param clock_ns the clock [ns, ROS time]
   * \return a tick [ns, ROS time]
   */
  int64_t nextTimerTickNs(int64_t clock_ns) const;

  /**
   * \brief Sets what a topic goal calls so that the owner's timer brings timerTick() forward to the
   *        next tick (in lockstep it may be armed far ahead). \param request the owner's re-arm
   */
  void setTickRequest(std::function<void()> request) { tick_request_ = std::move(request); }

  /**
   * \brief Lockstep in a group: each tick's wheel_cmd is held instead of published, and `held`
   *        is called; the owner then publishes the commands of all its controllers together
   *        (flushCommand()). A lockstep simulator waits for every robot's command of a tick, so
   *        one burst wakes it once instead of once per robot. \param held the owner's count
   */
  void holdCommands(std::function<void()> held) { command_held_ = std::move(held); }

  /**
   * \brief Sets what brings the TF buffer up to date before it is read: the owner's listener takes
   *        the transforms on a queue of their own (ControllerGroup). \param intake the owner's call
   */
  void setTransformIntake(std::function<void()> intake) { transform_intake_ = std::move(intake); }

  /// \brief The process's ROS time comes from the odometry's stamps, not /clock (the owner's
  ///        ~clock_from_odom): at the start a time of 0 means no odometry yet, not no /clock.
  void takeClockFromOdometry() { clock_from_odom_ = true; }

  /// \brief Publishes the command held since the last call, if any. \return true if one was held
  bool flushCommand();

private:
  /// A goal in another frame, waiting for tf2 to bring it into odom.
  struct PendingGoal
  {
    ActionGoal goal;
    geometry_msgs::PoseStamped requested;  ///< as received, with its frame normalised
    ros::WallTime deadline;                ///< end of the wait for tf2 [wall clock]
  };
  /// The goal the core drives or holds.
  struct ActiveGoal
  {
    GoalId id;
    ActionGoal goal;
  };

  void odomCallback(const nav_msgs::Odometry::ConstPtr& msg);
  /// A goal on the `goal` or `move_base_simple/goal` topic: kept for forwardTopicGoal().
  void topicGoalCallback(const ros::MessageEvent<const geometry_msgs::PoseStamped>& event);
  /// Publishes the newest topic goal, if any, as a go_to_pose goal (with a new id) to this node's
  /// own action server. \param now the control tick [ROS time]
  void forwardTopicGoal(const ros::Time& now);
  /// Cancels the active or pending goal of `handle` (either action's).
  template <typename Handle>
  void cancelGoal(const Handle& handle);
  void reconfigureCallback(PostureControllerConfig& config, uint32_t level);
  /// One control period at the given tick: a goal waiting for tf2, the core's tick, the diagnostics.
  void controlStep(const ros::Time& now);
  /// What every tick does besides the core's: the actions' status topics, the diagnostics. \param now [ROS time]
  void periodicOutputs(const ros::Time& now);
  /// Logs, ends goals, publishes the command, controller_state and feedback of one tick's result.
  void publishResult(const TickResult& result);
  /// controller_state of a tick (called while it has listeners).
  void publishState(const TickResult& result, const ros::Time& stamp);
  /// Diagnostic task: the controller status (ERROR on ODOM_TIMEOUT) and the odometry age.
  void statusDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status);
  /// Diagnostic task: the command rate while commands are due (driving, or every tick in lockstep).
  void commandDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status);

  /// The one look kStartupCheckDelay after the start: warns when no /clock or no odometry has come.
  void checkStartup();
  /// Checks a goal's pose and either refuses it, activates it, or holds it for tf2.
  void submit(ActionGoal goal);
  /// Tries (without waiting) to bring the goal held for tf2 into odom; refuses it after kTransformTimeout.
  void resolvePendingGoal();
  /// Brings the TF buffer up to date (setTransformIntake), before it is read or cleared.
  void takeTransforms();
  /// Hands a goal in odom to the core, ending the one it preempts.
  void activate(ActionGoal goal, const Pose2D& pose_in_odom);
  /// Publishes a command on wheel_cmd or cmd_vel. \param stamp the control tick [ROS time]
  void sendCommand(const WheelCommand& command, const ros::Time& stamp);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  ControllerCore core_;
  std::shared_ptr<tf2_ros::Buffer> tf_buffer_;

  ros::Publisher command_pub_;      ///< wheel_cmd or cmd_vel (~output)
  diffbot_msgs::LatchedPublisher<diffbot_msgs::WheelVelocities> wheel_cmd_pub_;  ///< command_pub_ for wheel_cmd
  ros::Publisher state_pub_;
  diffbot_msgs::SubscriberCount state_listeners_;  ///< controller_state is built only while this is nonzero
  ros::Publisher action_goal_pub_;  ///< go_to_pose/goal: the topic goals, forwarded
  ros::Publisher current_goal_pub_; ///< current_goal (latched): the goal accepted last, in odom, as move_base's
  ros::Subscriber odom_sub_;
  ros::Subscriber goal_sub_;
  ros::Subscriber simple_goal_sub_;  ///< move_base_simple/goal (rviz's 2D Nav Goal)
  actionlib::GoalIDGenerator goal_ids_;
  TickedActionServer<diffbot_msgs::GoToPoseAction> action_server_;
  /// null when ~serve_move_base is false
  std::unique_ptr<TickedActionServer<move_base_msgs::MoveBaseAction>> move_base_server_;
  GoalEnds ends_;  ///< after the servers: the goals still waiting end before the servers go

  boost::recursive_mutex reconfigure_mutex_;
  dynamic_reconfigure::Server<PostureControllerConfig> reconfigure_server_;

  ros::WallTimer startup_check_;  ///< one shot, kStartupCheckDelay after the start
  diagnostic_updater::Updater diagnostics_;
  diffbot_msgs::DiagnosticsListeners diagnostics_listeners_;  ///< diagnostics_ updated only while listened to
  double expected_command_rate_ = 0.0;  ///< control_rate, referenced by command_frequency_ [Hz]
  std::unique_ptr<diagnostic_updater::FrequencyStatus> command_frequency_;

  std::string odom_frame_ = kDefaultOdomFrame;  ///< frame of the goals: the odometry's
  geometry_msgs::PoseStamped::ConstPtr queued_topic_goal_;  ///< newest topic goal, until the next tick
  std::function<void()> tick_request_;  ///< the owner's timer re-arm for the next tick (setTickRequest)
  std::function<void()> command_held_;  ///< set: wheel_cmd is held for the owner (holdCommands)
  std::function<void()> transform_intake_;  ///< the owner's TF intake (setTransformIntake)
  bool clock_from_odom_ = false;  ///< the time is the odometry's (takeClockFromOdometry)
  diffbot_msgs::WheelVelocities::Ptr held_command_;  ///< the tick's command until flushCommand()
  GoalId next_goal_id_ = 1;
  std::optional<ActiveGoal> active_;   ///< the goal the core drives or holds
  std::optional<PendingGoal> pending_;  ///< a valid goal waiting for tf2
};

}  // namespace diffbot_control
