#include "posture_controller.h"

#include <diffbot_msgs/WheelVelocities.h>
#include <geometry_msgs/Twist.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/exceptions.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <algorithm>
#include <boost/make_shared.hpp>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace diffbot_control
{
namespace
{

using diffbot_msgs::planar::checkPlanarPose;
using diffbot_msgs::planar::PoseCheck;
using diffbot_msgs::planar::PoseInput;
using diffbot_msgs::planar::QuaternionLength;
using diffbot_msgs::planar::stripSlash;

PoseInput toPoseInput(const geometry_msgs::Pose& pose)
{
  PoseInput input;
  input.px = pose.position.x;
  input.py = pose.position.y;
  input.pz = pose.position.z;
  input.qx = pose.orientation.x;
  input.qy = pose.orientation.y;
  input.qz = pose.orientation.z;
  input.qw = pose.orientation.w;
  return input;
}

/// How long actionlib keeps a finished goal in its status list [s, ROS time]. Its default of 5 s is
/// milliseconds of wall time at full lockstep speed: a client that lags a little would find its
/// goal gone from the list before its result arrives and declare it LOST.
constexpr double kStatusListTimeout = 60.0;

/// Name of the action served for clients written for move_base.
constexpr char kMoveBaseAction[] = "move_base";
/// Name of the topic rviz's "2D Nav Goal" tool publishes on (relative here; rviz uses the absolute name).
constexpr char kSimpleGoalTopic[] = "move_base_simple/goal";

/// The robot's node handle, with <action>/status_list_timeout set to kStatusListTimeout unless
/// the user has set it; called before the action server reads it.
const ros::NodeHandle& withStatusListTimeout(const ros::NodeHandle& nh, const std::string& action)
{
  const std::string key = action + "/status_list_timeout";
  if (!nh.hasParam(key))
  {
    nh.setParam(key, kStatusListTimeout);
  }
  return nh;
}

/// The goal's orientation for a message, from its yaw [rad].
geometry_msgs::Quaternion yawToMsg(double yaw)
{
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, yaw);
  return tf2::toMsg(q);
}

/// A ROS time in nanoseconds [ns].
int64_t toNs(const ros::Time& time)
{
  return static_cast<int64_t>(time.toNSec());
}

/// A time in nanoseconds as ROS time.
ros::Time fromNs(int64_t ns)
{
  ros::Time time;
  time.fromNSec(static_cast<uint64_t>(ns));
  return time;
}

/// controller_state's status constant for a ControlStatus.
uint8_t stateStatus(ControlStatus status)
{
  switch (status)
  {
    case ControlStatus::kIdle:
      return diffbot_msgs::ControllerState::IDLE;
    case ControlStatus::kActive:
      return diffbot_msgs::ControllerState::ACTIVE;
    case ControlStatus::kReached:
      return diffbot_msgs::ControllerState::REACHED;
    case ControlStatus::kOdomTimeout:
      break;
  }
  return diffbot_msgs::ControllerState::ODOM_TIMEOUT;
}

/// The status's name in the diagnostics.
const char* statusName(ControlStatus status)
{
  switch (status)
  {
    case ControlStatus::kIdle:
      return "IDLE";
    case ControlStatus::kActive:
      return "ACTIVE";
    case ControlStatus::kReached:
      return "REACHED";
    case ControlStatus::kOdomTimeout:
      break;
  }
  return "ODOM_TIMEOUT";
}

void logLines(const std::vector<LogLine>& lines)
{
  for (const LogLine& line : lines)
  {
    if (line.level == LogLevel::kWarn)
    {
      ROS_WARN("%s", line.text.c_str());
    }
    else
    {
      ROS_INFO("%s", line.text.c_str());
    }
  }
}

/// The run-time tunable values (gains, tolerances, max_wheel_speed) into dynamic_reconfigure's config.
void copyTunables(const ControllerParams& params, PostureControllerConfig& config)
{
  config.K1 = params.gains.k1;
  config.K2 = params.gains.k2;
  config.K3 = params.gains.k3;
  config.xy_tolerance = params.xy_tolerance;
  config.yaw_tolerance = params.yaw_tolerance;
  config.max_wheel_speed = params.limits.max_wheel_speed;
}

std::string describePose(const Pose2D& pose)
{
  std::ostringstream text;
  text << "(x " << pose.x << " m, y " << pose.y << " m, yaw " << pose.yaw << " rad)";
  return text.str();
}

}  // namespace

PostureController::PostureController(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh,
                                     const ControllerParams& params, std::shared_ptr<tf2_ros::Buffer> tf_buffer)
  : nh_(nh)
  , private_nh_(private_nh)
  , core_(params, nh_.resolveName("odom"))
  , tf_buffer_(std::move(tf_buffer))
  , goal_ids_(private_nh.getNamespace())
  , action_server_(
        withStatusListTimeout(nh_, "go_to_pose"), "go_to_pose",
        [this](GoToPoseServer::GoalHandle handle) { submit(ActionGoal(handle)); },
        [this](GoToPoseServer::GoalHandle handle) { cancelGoal(handle); })
  , ends_(nh_)
  , reconfigure_server_(reconfigure_mutex_, private_nh_)
  , diagnostics_(nh_, private_nh_)
  , diagnostics_listeners_(nh_)
{
  // Every member a callback touches is set before the first subscription: in a nodelet the
  // manager's threads may run callbacks while this constructor is still going.
  // Latched in lockstep: a simulator whose connection comes up after this tick's command was sent
  // (it waits at that tick) still gets it; its stamp tells a stale one apart.
  if (params.output == OutputType::kCmdVel)
  {
    command_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", kOutputQueueSize);
  }
  else
  {
    // By our own latch (diffbot_msgs/latched_publisher.h): roscpp's would serialise every command
    // even for a simulator in the same process.
    wheel_cmd_pub_.advertise(nh_, "wheel_cmd", kOutputQueueSize, params.lockstep);
    command_pub_ = wheel_cmd_pub_.publisher();
  }
  // Built and published only while someone listens (diffbot_msgs/subscriber_count.h): every tick.
  state_pub_ = nh_.advertise<diffbot_msgs::ControllerState>("controller_state", kOutputQueueSize,
                                                            state_listeners_.onConnect(), state_listeners_.onDisconnect());
  action_goal_pub_ = nh_.advertise<diffbot_msgs::GoToPoseActionGoal>("go_to_pose/goal", kQueueSize);
  current_goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("current_goal", 1, true);

  // dynamic_reconfigure starts from the YAML values, not from the .cfg defaults.
  PostureControllerConfig config;
  copyTunables(params, config);
  reconfigure_server_.updateConfig(config);
  reconfigure_server_.setCallback(
      [this](PostureControllerConfig& changed, uint32_t level) { reconfigureCallback(changed, level); });

  diagnostics_.setHardwareID(kDiagnosticsHardwareId);
  expected_command_rate_ = params.control_rate;
  command_frequency_ = std::make_unique<diagnostic_updater::FrequencyStatus>(diagnostic_updater::FrequencyStatusParam(
      &expected_command_rate_, &expected_command_rate_, kCommandRateTolerance, kCommandRateWindow));
  diagnostics_.add(kCommandDiagnosticName, this, &PostureController::commandDiagnostics);
  diagnostics_.add(kStatusDiagnosticName, this, &PostureController::statusDiagnostics);

  // tcpNoDelay: in lockstep the simulator waits for the reply to every odometry message, and
  // Nagle's algorithm with delayed ACKs would hold small messages for tens of milliseconds.
  odom_sub_ = nh_.subscribe("odom", kQueueSize, &PostureController::odomCallback, this, odomTransport());
  goal_sub_ = nh_.subscribe("goal", kQueueSize, &PostureController::topicGoalCallback, this);
  simple_goal_sub_ = nh_.subscribe(kSimpleGoalTopic, kQueueSize, &PostureController::topicGoalCallback, this);
  action_server_.start();
  startup_check_ = nh_.createWallTimer(
      ros::WallDuration(kStartupCheckDelay), [this](const ros::WallTimerEvent&) { checkStartup(); }, true);
  if (params.serve_move_base)
  {
    move_base_server_ = std::make_unique<TickedActionServer<move_base_msgs::MoveBaseAction>>(
        withStatusListTimeout(nh_, kMoveBaseAction), kMoveBaseAction,
        [this](MoveBaseServer::GoalHandle handle) { submit(ActionGoal(handle)); },
        [this](MoveBaseServer::GoalHandle handle) { cancelGoal(handle); });
    move_base_server_->start();
  }
  ROS_INFO("posture controller ready: K1 %g, K2 %g, K3 %g, %g Hz, tolerances %g m / %g rad, max wheel speed %g "
           "rad/s, max |v| %g m/s, max |omega| %g rad/s; commands on %s%s; goals on %s, %s, %s%s",
           params.gains.k1, params.gains.k2, params.gains.k3, params.control_rate, params.xy_tolerance,
           params.yaw_tolerance, params.limits.max_wheel_speed, params.limits.max_linear_velocity,
           params.limits.max_angular_velocity, command_pub_.getTopic().c_str(),
           params.lockstep ? " (lockstep: every tick)" : " (while a goal is driven)", goal_sub_.getTopic().c_str(),
           simple_goal_sub_.getTopic().c_str(), nh_.resolveName("go_to_pose").c_str(),
           params.serve_move_base ? (" and " + nh_.resolveName(kMoveBaseAction)).c_str() : "");
}

void PostureController::checkStartup()
{
  if (ros::Time::isSimTime() && ros::Time::now().isZero() && !clock_from_odom_)
  {
    // Once per process: a fleet's controllers share the clock.
    ROS_WARN_ONCE("/use_sim_time is true but no /clock has come in %.0f s (wall clock): this controller's time "
                  "stands still and it will never tick. Is a simulator or 'rosbag play --clock' running? A "
                  "launch of ours on this master (they set /use_sim_time) may have left it true: for a real "
                  "robot set it false (rosparam set /use_sim_time false, or controller.launch "
                  "use_sim_time:=false) and restart the controller",
                  kStartupCheckDelay);
    return;
  }
  if (!core_.haveOdometry())
  {
    ROS_WARN("no odometry on %s in %.0f s (wall clock) since the start: is the base running and publishing it "
             "there? No goal is taken until it comes",
             odom_sub_.getTopic().c_str(), kStartupCheckDelay);
  }
}

void PostureController::odomCallback(const nav_msgs::Odometry::ConstPtr& msg)
{
  const PoseCheck check = checkPlanarPose(toPoseInput(msg->pose.pose), "odom pose.pose");
  if (!check.valid)
  {
    ROS_WARN_THROTTLE(kWarnThrottlePeriod, "ignoring odometry: %s", check.error.c_str());
    return;
  }
  if (!msg->header.frame_id.empty())
  {
    odom_frame_ = stripSlash(msg->header.frame_id);
  }
  OdometrySample sample;
  sample.stamp_ns = toNs(msg->header.stamp);
  sample.received_ns = toNs(ros::Time::now());
  sample.pose = check.pose;
  sample.velocity = { msg->twist.twist.linear.x, msg->twist.twist.angular.z };
  const OdometryUpdate update = core_.addOdometry(sample);
  logLines(update.log);
  if (update.time_jumped_back)
  {
    takeTransforms();     // those queued so far are of the old timeline too
    tf_buffer_->clear();  // transforms of the old timeline would be used at the new one's stamps
    if (tick_request_)
    {
      tick_request_();  // the timer's next tick was worked out on the old timeline
    }
  }
  if (update.tick_due)
  {
    // Lockstep: the one place a callback computes, as the simulator waits for this command.
    controlStep(msg->header.stamp);
  }
}

void PostureController::topicGoalCallback(const ros::MessageEvent<const geometry_msgs::PoseStamped>& event)
{
  // Stored; the next tick forwards the newest (forwardTopicGoal): a burst of topic goals becomes
  // at most one action goal per control period, and nothing queues up.
  queued_topic_goal_ = event.getConstMessage();
  if (tick_request_)
  {
    tick_request_();
  }
}

void PostureController::forwardTopicGoal(const ros::Time& now)
{
  if (!queued_topic_goal_)
  {
    return;
  }
  // As move_base does with move_base_simple/goal: the pose becomes a goal of the action, so it has
  // an id in go_to_pose/status, can be cancelled on go_to_pose/cancel and ends in go_to_pose/result.
  auto action_goal = boost::make_shared<diffbot_msgs::GoToPoseActionGoal>();
  action_goal->header.stamp = now;
  action_goal->goal_id = goal_ids_.generateID();
  action_goal->goal.target_pose = *queued_topic_goal_;
  queued_topic_goal_.reset();
  ROS_INFO("topic goal forwarded as go_to_pose goal '%s'", action_goal->goal_id.id.c_str());
  action_goal_pub_.publish(action_goal);
}

template <typename Handle>
void PostureController::cancelGoal(const Handle& handle)
{
  if (active_ && active_->goal.is(handle))
  {
    const std::optional<GoalEnd> end = core_.cancel(active_->id, toNs(ros::Time::now()));
    if (end)
    {
      ROS_INFO("%s canceled: stopping", active_->goal.source().c_str());
      ends_.end(active_->goal, *end);
    }
    active_.reset();
    return;
  }
  if (pending_ && pending_->goal.is(handle))
  {
    ROS_INFO("%s canceled while waiting for its transform", pending_->goal.source().c_str());
    ends_.end(pending_->goal, { 0, GoalOutcome::kCanceled, "canceled by the client" });
    pending_.reset();
  }
}

void PostureController::submit(ActionGoal goal)
{
  const std::string field = "target_pose.pose";
  geometry_msgs::PoseStamped requested = goal.targetPose();
  // As move_base: any finite, non-zero, untilted quaternion is normalised (with a warning).
  const PoseCheck check = checkPlanarPose(toPoseInput(requested.pose), field, QuaternionLength::kAnyNonZero);
  if (!check.valid)
  {
    ROS_WARN("refused %s: %s", goal.source().c_str(), check.error.c_str());
    ends_.refuse(goal, check.error);
    return;
  }
  if (!check.warning.empty())
  {
    ROS_WARN("%s: %s", goal.source().c_str(), check.warning.c_str());
  }
  std::string frame = stripSlash(requested.header.frame_id);
  if (frame.empty())
  {
    ROS_INFO("%s has an empty header.frame_id: taken as '%s'", goal.source().c_str(), odom_frame_.c_str());
    frame = odom_frame_;
  }
  if (frame == odom_frame_)
  {
    activate(std::move(goal), check.pose);
    return;
  }
  if (pending_)
  {
    ROS_INFO("%s superseded by %s before its frame could be resolved", pending_->goal.source().c_str(),
             goal.source().c_str());
    ends_.end(pending_->goal, { 0, GoalOutcome::kCanceled, "superseded by a newer goal before its frame could be resolved" });
  }
  requested.header.frame_id = frame;
  pending_ = PendingGoal{ std::move(goal), requested, ros::WallTime::now() + ros::WallDuration(kTransformTimeout) };
  resolvePendingGoal();
}

void PostureController::takeTransforms()
{
  if (transform_intake_)
  {
    transform_intake_();
  }
}

void PostureController::resolvePendingGoal()
{
  if (!pending_)
  {
    return;
  }
  const std::string frame = pending_->requested.header.frame_id;  // a copy: pending_ is reset below
  takeTransforms();
  std::string tf_error;
  // A zero stamp means "the latest transform"; otherwise the transform at the goal's stamp. Asked
  // without a timeout (tf2::BufferCore's check): this tick's answer, retried at the next tick.
  if (tf_buffer_->canTransform(odom_frame_, frame, pending_->requested.header.stamp, &tf_error))
  {
    geometry_msgs::PoseStamped in_odom;
    try
    {
      tf_buffer_->transform(pending_->requested, in_odom, odom_frame_);
    }
    catch (const tf2::TransformException& e)
    {
      tf_error = e.what();
      in_odom.header.frame_id.clear();
    }
    if (in_odom.header.frame_id == odom_frame_)
    {
      ActionGoal goal = std::move(pending_->goal);
      pending_.reset();
      const PoseCheck check =
          checkPlanarPose(toPoseInput(in_odom.pose), "target_pose.pose in " + odom_frame_, QuaternionLength::kAnyNonZero);
      if (!check.valid)
      {
        const std::string reason = "after the transform from header.frame_id '" + frame + "' into '" + odom_frame_ +
                                   "': " + check.error;
        ROS_WARN("refused %s: %s", goal.source().c_str(), reason.c_str());
        ends_.refuse(goal, reason);
        return;
      }
      activate(std::move(goal), check.pose);
      return;
    }
  }
  if (ros::WallTime::now() > pending_->deadline)
  {
    const ros::Time pending_stamp = pending_->requested.header.stamp;
    ActionGoal goal = std::move(pending_->goal);
    pending_.reset();
    std::ostringstream reason;
    reason << "header.frame_id '" << frame << "' cannot be transformed into '" << odom_frame_ << "': waited "
           << kTransformTimeout << " s (wall clock) for the transform "
           << (pending_stamp.isZero() ? std::string("at the latest time")
                                      : "at the goal's stamp " + std::to_string(pending_stamp.toSec()) + " s")
           << "; tf2: " << (tf_error.empty() ? std::string("no answer") : tf_error);
    ROS_WARN("refused %s: %s", goal.source().c_str(), reason.str().c_str());
    ends_.refuse(goal, reason.str());
  }
}

void PostureController::activate(ActionGoal goal, const Pose2D& pose_in_odom)
{
  const int64_t now_ns = toNs(ros::Time::now());
  if (const std::optional<std::string> refusal = core_.goalRefusal(now_ns))
  {
    ROS_WARN("refused %s: %s", goal.source().c_str(), refusal->c_str());
    ends_.refuse(goal, *refusal);
    return;
  }
  const GoalId id = next_goal_id_++;
  const std::optional<GoalEnd> preempted = core_.setGoal(id, pose_in_odom, now_ns);
  if (preempted && active_)
  {
    ROS_INFO("%s preempted by %s", active_->goal.source().c_str(), goal.source().c_str());
    ends_.end(active_->goal, *preempted);
  }
  goal.accept();
  ROS_INFO("%s accepted: %s in '%s'", goal.source().c_str(), describePose(pose_in_odom).c_str(), odom_frame_.c_str());
  active_ = ActiveGoal{ id, std::move(goal) };
  // What rviz draws as the goal, whichever way it came (move_base's ~current_goal).
  geometry_msgs::PoseStamped current;
  current.header.stamp = fromNs(now_ns);
  current.header.frame_id = odom_frame_;
  current.pose.position.x = pose_in_odom.x;
  current.pose.position.y = pose_in_odom.y;
  current.pose.orientation = yawToMsg(pose_in_odom.yaw);
  current_goal_pub_.publish(current);
}

void PostureController::reconfigureCallback(PostureControllerConfig& config, uint32_t /*level*/)
{
  const ControllerParams before = core_.params();
  const std::string error = core_.setTuning({ config.K1, config.K2, config.K3 }, config.xy_tolerance,
                                            config.yaw_tolerance, config.max_wheel_speed);
  const ControllerParams& now = core_.params();
  if (!error.empty())
  {
    ROS_ERROR("dynamic_reconfigure refused: %s; the previous values stay", error.c_str());
    copyTunables(now, config);
    return;
  }
  const bool changed = now.gains.k1 != before.gains.k1 || now.gains.k2 != before.gains.k2 ||
                       now.gains.k3 != before.gains.k3 || now.xy_tolerance != before.xy_tolerance ||
                       now.yaw_tolerance != before.yaw_tolerance ||
                       now.limits.max_wheel_speed != before.limits.max_wheel_speed;
  if (changed)
  {
    ROS_INFO("reconfigured: K1 %g, K2 %g, K3 %g, tolerances %g m / %g rad, max wheel speed %g rad/s", now.gains.k1,
             now.gains.k2, now.gains.k3, now.xy_tolerance, now.yaw_tolerance, now.limits.max_wheel_speed);
  }
}

void PostureController::sendCommand(const WheelCommand& command, const ros::Time& stamp)
{
  // A new message each time: a published shared message goes to in-process subscribers as is.
  if (core_.params().output == OutputType::kCmdVel)
  {
    auto msg = boost::make_shared<geometry_msgs::Twist>();
    msg->linear.x = command.body.v;
    msg->angular.z = command.body.omega;
    command_pub_.publish(msg);
  }
  else
  {
    auto msg = boost::make_shared<diffbot_msgs::WheelVelocities>();
    msg->header.stamp = stamp;
    msg->header.frame_id = "base_link";
    msg->right = command.wheels.right;
    msg->left = command.wheels.left;
    if (command_held_)
    {
      if (held_command_)
      {
        wheel_cmd_pub_.publish(held_command_);  // a second tick before the owner's flush: in order
      }
      held_command_ = msg;  // the owner sends it with the group's (flushCommand)
      command_held_();
    }
    else
    {
      wheel_cmd_pub_.publish(msg);
    }
  }
  command_frequency_->tick();
}

void PostureController::timerTick(const ros::Time& now)
{
  forwardTopicGoal(now);
  if (!core_.params().lockstep)
  {
    controlStep(now);
    return;
  }
  // Lockstep ticks are driven by the odometry stamped at them (odomCallback); the clock only
  // reports odometry that is missing or overdue.
  if (const std::optional<TickResult> report = core_.lockstepClockTick(toNs(now)))
  {
    publishResult(*report);
    periodicOutputs(now);
  }
}

bool PostureController::flushCommand()
{
  if (!held_command_)
  {
    return false;
  }
  wheel_cmd_pub_.publish(held_command_);
  held_command_.reset();
  return true;
}

int64_t PostureController::nextTimerTickNs(int64_t clock_ns) const
{
  if (!core_.params().lockstep || queued_topic_goal_)
  {
    return core_.grid().next(clock_ns);
  }
  return core_.nextLockstepCheckNs(clock_ns);
}

void PostureController::controlStep(const ros::Time& now)
{
  resolvePendingGoal();
  publishResult(core_.tick(toNs(now)));
  periodicOutputs(now);
}

void PostureController::periodicOutputs(const ros::Time& now)
{
  action_server_.publishStatusAt(now);
  if (move_base_server_)
  {
    move_base_server_->publishStatusAt(now);
  }
  if (diagnostics_listeners_.any())
  {
    diagnostics_.update();  // publishes at its own period (~diagnostic_period of ROS time)
  }
}

void PostureController::publishResult(const TickResult& result)
{
  logLines(result.log);
  const ros::Time stamp = fromNs(result.stamp_ns);
  for (const GoalEnd& end : result.ended)
  {
    if (!active_ || active_->id != end.id)
    {
      continue;
    }
    if (end.outcome == GoalOutcome::kSucceeded)
    {
      ROS_INFO("%s reached after %.3f s: position error %.4f m, yaw error %.4f rad", active_->goal.source().c_str(),
               end.elapsed, end.position_error, end.yaw_error);
    }
    else
    {
      ROS_WARN("%s aborted: %s", active_->goal.source().c_str(), end.text.c_str());
    }
    ends_.end(active_->goal, end);
    if (end.outcome != GoalOutcome::kSucceeded)
    {
      active_.reset();  // the core has no goal after an abort
    }
  }
  if (result.send_command)
  {
    if (result.drive_started)
    {
      command_frequency_->clear();  // the rate is measured from the start of each drive
    }
    if (result.command_replaced)
    {
      ROS_ERROR_THROTTLE(kWarnThrottlePeriod, "non-finite command replaced by zero");
    }
    sendCommand(result.command, stamp);
  }

  if (state_listeners_.any())
  {
    publishState(result, stamp);
  }

  if (result.feedback_due && active_ && active_->id == result.goal_id)
  {
    active_->goal.feedback(result.errors, result.robot, stamp, odom_frame_);
  }
}

void PostureController::publishState(const TickResult& result, const ros::Time& stamp)
{
  auto state = boost::make_shared<diffbot_msgs::ControllerState>();
  state->header.stamp = stamp;
  state->header.frame_id = odom_frame_;
  state->status = stateStatus(result.status);
  state->message = result.message;
  if (result.has_goal)
  {
    state->goal.header.stamp = fromNs(result.goal_start_ns);
    state->goal.header.frame_id = odom_frame_;
    state->goal.pose.position.x = result.goal.x;
    state->goal.pose.position.y = result.goal.y;
    state->goal.pose.orientation = yawToMsg(result.goal.yaw);
  }
  if (result.has_errors)
  {
    state->rho = result.errors.rho;
    state->alpha = result.errors.alpha;
    state->delta = result.errors.delta;
    state->yaw_error = result.errors.yaw_error;
  }
  if (result.status == ControlStatus::kActive)
  {
    state->v = result.command.body.v;
    state->omega = result.command.body.omega;
    state->wheel_right = result.command.wheels.right;
    state->wheel_left = result.command.wheels.left;
  }
  state_pub_.publish(state);
}

void PostureController::commandDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  command_frequency_->run(status);  // always, so its window moves on while quiet
  if (!core_.commandsDue())
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "quiet: commands only while a goal is driven");
  }
  status.add("topic", command_pub_.getTopic());
}

void PostureController::statusDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  const std::optional<TickStatus>& last = core_.lastStatus();
  if (!core_.haveOdometry())
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "no odometry on " + odom_sub_.getTopic());
  }
  else if (last && last->status == ControlStatus::kOdomTimeout)
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, last->message);
  }
  else
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, last ? last->message : "starting");
  }
  if (core_.haveOdometry())
  {
    status.add("odometry age [s]", (ros::Time::now() - fromNs(core_.odometryReceivedNs())).toSec());
  }
  status.add("odom_timeout [s]", core_.params().odom_timeout);
  status.add("status", last ? statusName(last->status) : "none yet");
  const std::optional<Pose2D> goal = core_.activeGoal();
  status.add("goal", goal ? describePose(*goal) : std::string("none"));
}

}  // namespace diffbot_control
