#include "posture_controller.h"

#include <diffbot_msgs/WheelVelocities.h>
#include <diffbot_msgs/param_reader.h>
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

std::string describePose(const Pose2D& pose)
{
  std::ostringstream text;
  text << "(x " << pose.x << " m, y " << pose.y << " m, yaw " << pose.yaw << " rad)";
  return text.str();
}

}  // namespace

ControllerParams readControllerParams(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
{
  diffbot_msgs::ParamReader reader(nh);
  ControllerParams params;
  reader.readDouble("K1", params.gains.k1);
  reader.readDouble("K2", params.gains.k2);
  reader.readDouble("K3", params.gains.k3);
  reader.readDouble("control_rate", params.control_rate);
  reader.readDouble("xy_tolerance", params.xy_tolerance);
  reader.readDouble("yaw_tolerance", params.yaw_tolerance);
  reader.readDouble("stopping_time", params.stopping_time);
  reader.readDouble("max_wheel_speed", params.limits.max_wheel_speed);
  reader.readDouble("max_linear_velocity", params.limits.max_linear_velocity, kNoLimit);
  reader.readDouble("max_angular_velocity", params.limits.max_angular_velocity, kNoLimit);
  reader.readDouble("odom_timeout", params.odom_timeout);
  reader.readDouble("wheel_radius", params.wheel_radius);
  reader.readDouble("wheel_separation", params.wheel_separation);
  reader.readBool("lockstep", params.lockstep, false);

  diffbot_msgs::ParamReader private_reader(private_nh);
  std::string output;
  if (private_reader.readString("output", output, outputTypeName(OutputType::kWheelCmd)) &&
      !parseOutputType(output, params.output))
  {
    private_reader.fail("parameter '" + private_reader.resolveName("output") + "' = '" + output +
                        "' is invalid: it must be 'wheel_cmd' or 'cmd_vel'");
  }
  private_reader.readBool("serve_move_base", params.serve_move_base, true);
  reader.fail(private_reader.error());
  if (reader.ok())
  {
    const std::string ns = nh.getNamespace();
    reader.fail(params.validate(ns == "/" ? ns : ns + "/"));
  }
  if (!reader.ok())
  {
    throw std::invalid_argument(reader.error());
  }
  return params;
}

PostureController::PostureController(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh,
                                     const ControllerParams& params, std::shared_ptr<tf2_ros::Buffer> tf_buffer)
  : nh_(nh)
  , private_nh_(private_nh)
  , params_(params)
  , law_(params_.gains)
  , tf_buffer_(std::move(tf_buffer))
  , goal_ids_(private_nh.getNamespace())
  , action_server_(
        withStatusListTimeout(nh_, "go_to_pose"), "go_to_pose",
        [this](GoalHandle handle) { actionGoalCallback(handle); },
        [this](GoalHandle handle) { actionCancelCallback(handle); }, false)
  , reconfigure_server_(reconfigure_mutex_, private_nh_)
  , diagnostics_(nh_, private_nh_)
{
  // Every member a callback touches is set before the first subscription: in a nodelet the
  // manager's threads may run callbacks while this constructor is still going.
  control_period_ns_ = params_.controlPeriodNs();
  // Latched in lockstep: a simulator whose connection comes up after this tick's command was sent
  // (it waits at that tick) still gets it; its stamp tells a stale one apart.
  if (params_.output == OutputType::kCmdVel)
  {
    command_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", kOutputQueueSize);
  }
  else
  {
    command_pub_ = nh_.advertise<diffbot_msgs::WheelVelocities>("wheel_cmd", kOutputQueueSize, params_.lockstep);
  }
  state_pub_ = nh_.advertise<diffbot_msgs::ControllerState>("controller_state", kOutputQueueSize);
  action_goal_pub_ = nh_.advertise<diffbot_msgs::GoToPoseActionGoal>("go_to_pose/goal", kQueueSize);

  // dynamic_reconfigure starts from the YAML values, not from the .cfg defaults.
  PostureControllerConfig config;
  config.K1 = params_.gains.k1;
  config.K2 = params_.gains.k2;
  config.K3 = params_.gains.k3;
  config.xy_tolerance = params_.xy_tolerance;
  config.yaw_tolerance = params_.yaw_tolerance;
  config.max_wheel_speed = params_.limits.max_wheel_speed;
  reconfigure_server_.updateConfig(config);
  reconfigure_server_.setCallback(
      [this](PostureControllerConfig& changed, uint32_t level) { reconfigureCallback(changed, level); });

  diagnostics_.setHardwareID(kDiagnosticsHardwareId);
  expected_command_rate_ = params_.control_rate;
  command_frequency_ = std::make_unique<diagnostic_updater::FrequencyStatus>(diagnostic_updater::FrequencyStatusParam(
      &expected_command_rate_, &expected_command_rate_, kCommandRateTolerance, kCommandRateWindow));
  diagnostics_.add(kCommandDiagnosticName, this, &PostureController::commandDiagnostics);
  diagnostics_.add(kStatusDiagnosticName, this, &PostureController::statusDiagnostics);

  // tcpNoDelay: in lockstep the simulator waits for the reply to every odometry message, and
  // Nagle's algorithm with delayed ACKs would hold small messages for tens of milliseconds.
  odom_sub_ = nh_.subscribe("odom", kQueueSize, &PostureController::odomCallback, this,
                            ros::TransportHints().tcpNoDelay());
  goal_sub_ = nh_.subscribe("goal", kQueueSize, &PostureController::topicGoalCallback, this);
  simple_goal_sub_ = nh_.subscribe(kSimpleGoalTopic, kQueueSize, &PostureController::topicGoalCallback, this);
  action_server_.start();
  if (params_.serve_move_base)
  {
    move_base_server_ = std::make_unique<MoveBaseServer>(
        withStatusListTimeout(nh_, kMoveBaseAction), kMoveBaseAction,
        [this](MoveBaseHandle handle) { moveBaseGoalCallback(handle); },
        [this](MoveBaseHandle handle) { moveBaseCancelCallback(handle); }, false);
    move_base_server_->start();
  }
  ROS_INFO("posture controller ready: K1 %g, K2 %g, K3 %g, %g Hz, tolerances %g m / %g rad, max wheel speed %g "
           "rad/s, max |v| %g m/s, max |omega| %g rad/s; commands on %s%s; goals on %s, %s, %s%s",
           params_.gains.k1, params_.gains.k2, params_.gains.k3, params_.control_rate, params_.xy_tolerance,
           params_.yaw_tolerance, params_.limits.max_wheel_speed, params_.limits.max_linear_velocity,
           params_.limits.max_angular_velocity, command_pub_.getTopic().c_str(),
           params_.lockstep ? " (lockstep: every tick)" : " (while a goal is driven)", goal_sub_.getTopic().c_str(),
           simple_goal_sub_.getTopic().c_str(), nh_.resolveName("go_to_pose").c_str(),
           params_.serve_move_base ? (" and " + nh_.resolveName(kMoveBaseAction)).c_str() : "");
}

void PostureController::odomCallback(const nav_msgs::Odometry::ConstPtr& msg)
{
  const geometry_msgs::Pose& pose = msg->pose.pose;
  const PoseCheck check = checkPlanarPose(toPoseInput(pose), "odom pose.pose");
  if (!check.valid)
  {
    ROS_WARN_THROTTLE(kWarnThrottlePeriod, "ignoring odometry: %s", check.error.c_str());
    return;
  }
  robot_ = check.pose;
  const double v = msg->twist.twist.linear.x;
  const double omega = msg->twist.twist.angular.z;
  robot_velocity_.v = std::isfinite(v) ? v : 0.0;
  robot_velocity_.omega = std::isfinite(omega) ? omega : 0.0;
  const ros::Time now = ros::Time::now();
  // Odometry ages from its arrival on this node's clock, but never from before its own stamp:
  // where /clock lags behind /odom (a /clock message held up in a TCP retransmission while the
  // odometry flows on), a lockstep tick, computed at the odometry's stamp, would otherwise find
  // odometry that has just arrived older than odom_timeout and command zero.
  last_odom_time_ = now.isZero() ? msg->header.stamp : std::max(now, msg->header.stamp);
  if (!msg->header.frame_id.empty())
  {
    odom_frame_ = stripSlash(msg->header.frame_id);
  }
  if (have_odom_ && msg->header.stamp + ros::Duration(1.0 / params_.control_rate) < odom_stamp_)
  {
    // Time jumped back (a simulator reset of its clock, a bag that loops): forget the old
    // timeline, so no tick waits for a time that is now far ahead and no stale TF is used.
    ROS_WARN("time jumped back from %.3f s to %.3f s: restarting the control ticks", odom_stamp_.toSec(),
             msg->header.stamp.toSec());
    last_tick_ = ros::Time();
    tf_buffer_->clear();
  }
  odom_stamp_ = msg->header.stamp;
  have_odom_ = true;
  if (params_.lockstep && isControlTick(odom_stamp_) && odom_stamp_ > last_tick_)
  {
    // Lockstep: the odometry stamped at a tick drives that tick, whatever the order in which it
    // and /clock arrive. The one place a callback computes: the simulator waits for this command.
    controlStep(odom_stamp_);
  }
}
void PostureController::topicGoalCallback(const ros::MessageEvent<const geometry_msgs::PoseStamped>& event)
{
  // Stored; the next tick forwards the newest (forwardTopicGoal): a burst of topic goals becomes
  // at most one action goal per control period, and nothing queues up.
  queued_topic_goal_ = event.getConstMessage();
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

void PostureController::actionGoalCallback(GoalHandle handle)
{
  Goal goal;
  goal.requested = handle.getGoal()->target_pose;
  goal.source = "go_to_pose goal '" + handle.getGoalID().id + "'";
  goal.field_prefix = "target_pose.pose";
  goal.handle = handle;
  submit(std::move(goal));
}

void PostureController::moveBaseGoalCallback(MoveBaseHandle handle)
{
  Goal goal;
  goal.requested = handle.getGoal()->target_pose;
  goal.source = std::string(kMoveBaseAction) + " goal '" + handle.getGoalID().id + "'";
  goal.field_prefix = "target_pose.pose";
  goal.move_base_handle = handle;
  submit(std::move(goal));
}

void PostureController::actionCancelCallback(GoalHandle handle)
{
  cancelGoal([&handle](const Goal& goal) { return goal.handle && *goal.handle == handle; });
}

void PostureController::moveBaseCancelCallback(MoveBaseHandle handle)
{
  cancelGoal([&handle](const Goal& goal) { return goal.move_base_handle && *goal.move_base_handle == handle; });
}

template <typename Matches>
void PostureController::cancelGoal(Matches matches)
{
  if (active_ && matches(*active_))
  {
    if (!active_->reached)
    {
      ROS_INFO("%s canceled: stopping", active_->source.c_str());
      finish(*active_, Outcome::kCanceled, "canceled by the client");
    }
    active_.reset();  // IDLE: one zero command at the next tick
    return;
  }
  if (pending_ && matches(*pending_))
  {
    ROS_INFO("%s canceled while waiting for its transform", pending_->source.c_str());
    finish(*pending_, Outcome::kCanceled, "canceled by the client");
    pending_.reset();
  }
}

void PostureController::submit(Goal goal)
{
  const PoseCheck check = checkPlanarPose(toPoseInput(goal.requested.pose), goal.field_prefix);
  if (!check.valid)
  {
    refuse(goal, check.error);
    return;
  }
  if (!check.warning.empty())
  {
    ROS_WARN("%s: %s", goal.source.c_str(), check.warning.c_str());
  }
  std::string frame = stripSlash(goal.requested.header.frame_id);
  if (frame.empty())
  {
    ROS_INFO("%s has an empty header.frame_id: taken as '%s'", goal.source.c_str(), odomFrame().c_str());
    frame = odomFrame();
  }
  goal.requested.header.frame_id = frame;
  if (frame == odomFrame())
  {
    activate(std::move(goal), check.pose);
    return;
  }
  if (pending_)
  {
    ROS_INFO("%s superseded by %s before its frame could be resolved", pending_->source.c_str(),
             goal.source.c_str());
    finish(*pending_, Outcome::kCanceled, "superseded by a newer goal before its frame could be resolved");
  }
  goal.wait_deadline = ros::WallTime::now() + ros::WallDuration(kTransformTimeout);
  pending_ = std::move(goal);
  resolvePendingGoal();
}

void PostureController::resolvePendingGoal()
{
  if (!pending_)
  {
    return;
  }
  const std::string frame = pending_->requested.header.frame_id;  // a copy: pending_ is moved from below
  std::string tf_error;
  // A zero stamp means "the latest transform"; otherwise the transform at the goal's stamp.
  const ros::Time stamp = pending_->requested.header.stamp;
  if (tf_buffer_->canTransform(odomFrame(), frame, stamp, ros::Duration(0.0), &tf_error))
  {
    geometry_msgs::PoseStamped in_odom;
    try
    {
      tf_buffer_->transform(pending_->requested, in_odom, odomFrame());
    }
    catch (const tf2::TransformException& e)
    {
      tf_error = e.what();
      in_odom.header.frame_id.clear();
    }
    if (in_odom.header.frame_id == odomFrame())
    {
      Goal goal = std::move(*pending_);
      pending_.reset();
      const PoseCheck check = checkPlanarPose(toPoseInput(in_odom.pose), goal.field_prefix + " in " + odomFrame());
      if (!check.valid)
      {
        refuse(goal, "after the transform from header.frame_id '" + frame + "' into '" + odomFrame() +
                         "': " + check.error);
        return;
      }
      activate(std::move(goal), check.pose);
      return;
    }
  }
  if (ros::WallTime::now() > pending_->wait_deadline)
  {
    Goal goal = std::move(*pending_);
    pending_.reset();
    std::ostringstream reason;
    reason << "header.frame_id '" << frame << "' cannot be transformed into '" << odomFrame() << "' within "
           << kTransformTimeout << " s: " << tf_error;
    refuse(goal, reason.str());
  }
}

void PostureController::activate(Goal goal, const Pose2D& pose_in_odom)
{
  if (active_ && !active_->reached)
  {
    ROS_INFO("%s preempted by %s", active_->source.c_str(), goal.source.c_str());
    finish(*active_, Outcome::kCanceled, "preempted by a new goal");
  }
  goal.pose = pose_in_odom;
  goal.accepted = ros::Time();  // set by the first control tick that drives it
  goal.reached = false;
  if (goal.handle)
  {
    goal.handle->setAccepted();
  }
  if (goal.move_base_handle)
  {
    goal.move_base_handle->setAccepted();
  }
  ROS_INFO("%s accepted: %s in '%s'", goal.source.c_str(), describePose(goal.pose).c_str(), odomFrame().c_str());
  active_ = std::move(goal);
}

void PostureController::refuse(Goal& goal, const std::string& reason)
{
  ROS_WARN("refused %s: %s", goal.source.c_str(), reason.c_str());
  if (goal.handle)
  {
    diffbot_msgs::GoToPoseResult result;
    result.reached = false;
    result.message = reason;
    // position_error, yaw_error and elapsed stay 0: the goal was never driven to.
    goal.handle->setAccepted();
    goal.handle->setAborted(result, reason);
  }
  if (goal.move_base_handle)
  {
    goal.move_base_handle->setAccepted();
    goal.move_base_handle->setAborted(move_base_msgs::MoveBaseResult(), reason);
  }
}

void PostureController::finish(Goal& goal, Outcome outcome, const std::string& text, const ros::Time& now)
{
  if (goal.move_base_handle)
  {
    // move_base's result is empty: the outcome is in the status and its text.
    const move_base_msgs::MoveBaseResult empty;
    switch (outcome)
    {
      case Outcome::kSucceeded:
        goal.move_base_handle->setSucceeded(empty, text);
        break;
      case Outcome::kAborted:
        goal.move_base_handle->setAborted(empty, text);
        break;
      case Outcome::kCanceled:
        goal.move_base_handle->setCanceled(empty, text);
        break;
    }
  }
  if (!goal.handle)
  {
    return;
  }
  diffbot_msgs::GoToPoseResult result;
  result.message = outcome == Outcome::kSucceeded ? "" : text;
  const uint8_t status = goal.handle->getGoalStatus().status;
  const bool started = status == actionlib_msgs::GoalStatus::ACTIVE ||
                       status == actionlib_msgs::GoalStatus::PREEMPTING;
  if (started && have_odom_)
  {
    const PostureErrors errors = postureErrors(robot_, goal.pose);
    result.reached = outcome == Outcome::kSucceeded;
    result.position_error = errors.rho;
    result.yaw_error = errors.yaw_error;
    const ros::Time end = now.isZero() ? ros::Time::now() : now;
    result.elapsed = goal.accepted.isZero() ? 0.0 : (end - goal.accepted).toSec();
  }
  switch (outcome)
  {
    case Outcome::kSucceeded:
      goal.handle->setSucceeded(result, text);
      break;
    case Outcome::kAborted:
      goal.handle->setAborted(result, text);
      break;
    case Outcome::kCanceled:
      goal.handle->setCanceled(result, text);
      break;
  }
}

void PostureController::reconfigureCallback(PostureControllerConfig& config, uint32_t /*level*/)
{
  ControllerParams candidate = params_;
  candidate.gains = { config.K1, config.K2, config.K3 };
  candidate.xy_tolerance = config.xy_tolerance;
  candidate.yaw_tolerance = config.yaw_tolerance;
  candidate.limits.max_wheel_speed = config.max_wheel_speed;
  const std::string error = candidate.validate();
  if (!error.empty())
  {
    ROS_ERROR("dynamic_reconfigure refused: %s; the previous values stay", error.c_str());
    config.K1 = params_.gains.k1;
    config.K2 = params_.gains.k2;
    config.K3 = params_.gains.k3;
    config.xy_tolerance = params_.xy_tolerance;
    config.yaw_tolerance = params_.yaw_tolerance;
    config.max_wheel_speed = params_.limits.max_wheel_speed;
    return;
  }
  const std::string gain_error = law_.setGains(candidate.gains);
  if (!gain_error.empty())  // cannot happen after validate(); kept as a guard
  {
    ROS_ERROR("dynamic_reconfigure refused: %s", gain_error.c_str());
    return;
  }
  const bool changed = candidate.gains.k1 != params_.gains.k1 || candidate.gains.k2 != params_.gains.k2 ||
                       candidate.gains.k3 != params_.gains.k3 || candidate.xy_tolerance != params_.xy_tolerance ||
                       candidate.yaw_tolerance != params_.yaw_tolerance ||
                       candidate.limits.max_wheel_speed != params_.limits.max_wheel_speed;
  params_ = candidate;
  if (changed)
  {
    ROS_INFO("reconfigured: K1 %g, K2 %g, K3 %g, tolerances %g m / %g rad, max wheel speed %g rad/s",
             params_.gains.k1, params_.gains.k2, params_.gains.k3, params_.xy_tolerance, params_.yaw_tolerance,
             params_.limits.max_wheel_speed);
  }
}

void PostureController::sendCommand(const WheelCommand& command, const ros::Time& stamp, bool driving)
{
  if (!params_.lockstep && !driving && !driving_)
  {
    return;  // quiet: the zero that ended the last drive has been sent
  }
  if (driving && !driving_)
  {
    command_frequency_->clear();  // the rate is measured from the start of each drive
  }
  driving_ = driving;
  WheelCommand finite = command;
  const bool is_finite = std::isfinite(command.wheels.right) && std::isfinite(command.wheels.left) &&
                         std::isfinite(command.body.v) && std::isfinite(command.body.omega);
  if (!is_finite)
  {
    ROS_ERROR_THROTTLE(kWarnThrottlePeriod, "non-finite command replaced by zero");
    finite = WheelCommand();
  }
  // A new message each time: a published shared message goes to in-process subscribers as is.
  if (params_.output == OutputType::kCmdVel)
  {
    auto msg = boost::make_shared<geometry_msgs::Twist>();
    msg->linear.x = finite.body.v;
    msg->angular.z = finite.body.omega;
    command_pub_.publish(msg);
  }
  else
  {
    auto msg = boost::make_shared<diffbot_msgs::WheelVelocities>();
    msg->header.stamp = stamp;
    msg->header.frame_id = "base_link";
    msg->right = finite.wheels.right;
    msg->left = finite.wheels.left;
    command_pub_.publish(msg);
  }
  command_frequency_->tick();
}

void PostureController::commandDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  command_frequency_->run(status);  // always, so its window moves on while quiet
  if (!params_.lockstep && !driving_)
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "quiet: commands only while a goal is driven");
  }
  status.add("topic", command_pub_.getTopic());
}

void PostureController::publishState(const diffbot_msgs::ControllerState& state)
{
  have_state_ = true;
  last_status_ = state.status;
  last_message_ = state.message;
  state_pub_.publish(boost::make_shared<diffbot_msgs::ControllerState>(state));
}

void PostureController::statusDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  if (!have_odom_)
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "no odometry on " + odom_sub_.getTopic());
  }
  else if (have_state_ && last_status_ == diffbot_msgs::ControllerState::ODOM_TIMEOUT)
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, last_message_);
  }
  else
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, have_state_ ? last_message_ : "starting");
  }
  if (have_odom_)
  {
    status.add("odometry age [s]", (ros::Time::now() - last_odom_time_).toSec());
  }
  status.add("odom_timeout [s]", params_.odom_timeout);
  std::string name = "none yet";
  if (have_state_)
  {
    switch (last_status_)
    {
      case diffbot_msgs::ControllerState::IDLE:
        name = "IDLE";
        break;
      case diffbot_msgs::ControllerState::ACTIVE:
        name = "ACTIVE";
        break;
      case diffbot_msgs::ControllerState::REACHED:
        name = "REACHED";
        break;
      case diffbot_msgs::ControllerState::ODOM_TIMEOUT:
        name = "ODOM_TIMEOUT";
        break;
      default:
        name = std::to_string(last_status_);
        break;
    }
  }
  status.add("status", name);
  status.add("goal", active_ ? describePose(active_->pose) : std::string("none"));
}

void PostureController::timerTick(const ros::Time& now)
{
  forwardTopicGoal(now);
  if (!params_.lockstep)
  {
    controlStep(now);
    return;
  }
  // Lockstep ticks are driven by the odometry stamped at them (odomCallback). The clock only
  // reports odometry that is missing or overdue, and neither commands nor takes the tick: the
  // simulator waits for this tick's command, and the odometry stamped at the tick is still in
  // flight (or the simulator has stopped). A zero command stamped with the tick would stand in for
  // the real one, and a tick taken here would make the controller skip that odometry when it comes,
  // and the simulator wait for its command for ever.
  if (!have_odom_)
  {
    reportMissingOdometry(now, "no odometry yet on " + odom_sub_.getTopic() +
                                   ": lockstep, the first odometry stamped at a tick drives the first tick");
  }
  else if (last_tick_ < now && (now - odom_stamp_).toSec() > params_.odom_timeout)
  {
    std::ostringstream text;
    text << "odometry on " << odom_sub_.getTopic() << " is " << (now - odom_stamp_).toSec()
         << " s behind the clock (odom_timeout " << params_.odom_timeout
         << " s): lockstep, waiting for it without commanding";
    reportMissingOdometry(now, text.str());
  }
}

void PostureController::reportMissingOdometry(const ros::Time& now, const std::string& text)
{
  if (!odom_stale_ && have_odom_)
  {
    ROS_WARN("%s", text.c_str());
    odom_stale_ = true;
  }
  diffbot_msgs::ControllerState state;
  state.header.stamp = now;
  state.header.frame_id = odomFrame();
  state.status = diffbot_msgs::ControllerState::ODOM_TIMEOUT;
  state.message = text;
  publishState(state);
  diagnostics_.update();
}

bool PostureController::isControlTick(const ros::Time& stamp) const
{
  const int64_t ns = static_cast<int64_t>(stamp.toNSec());
  const int64_t nearest = (ns + control_period_ns_ / 2) / control_period_ns_ * control_period_ns_;
  return std::abs(ns - nearest) <= kTickToleranceNs;
}

void PostureController::controlStep(const ros::Time& now)
{
  last_tick_ = now;
  publishControl(now);
  diagnostics_.update();  // publishes at its own period (~diagnostic_period of ROS time)
}

void PostureController::publishControl(const ros::Time& now)
{
  resolvePendingGoal();

  diffbot_msgs::ControllerState state;
  state.header.stamp = now;
  state.header.frame_id = odomFrame();
  if (active_ && active_->accepted.isZero())
  {
    // Time is counted from the first tick that drives the goal, not from its arrival between ticks,
    // so elapsed times are whole control periods and repeatable.
    active_->accepted = now;
  }
  if (active_)
  {
    state.goal.header.stamp = active_->accepted;
    state.goal.header.frame_id = odomFrame();
    state.goal.pose.position.x = active_->pose.x;
    state.goal.pose.position.y = active_->pose.y;
    state.goal.pose.orientation = yawToMsg(active_->pose.yaw);
  }

  if (!have_odom_)
  {
    // Nothing is commanded before the first odometry.
    state.status = diffbot_msgs::ControllerState::ODOM_TIMEOUT;
    state.message = "waiting for the first odometry on " + odom_sub_.getTopic();
    publishState(state);
    return;
  }

  const double odom_age = (now - last_odom_time_).toSec();
  if (odom_age > params_.odom_timeout)
  {
    std::ostringstream text;
    text << "odometry on " << odom_sub_.getTopic() << " is " << odom_age << " s old (odom_timeout "
         << params_.odom_timeout << " s): commanding zero until it returns";
    if (!odom_stale_)
    {
      ROS_WARN("%s", text.str().c_str());
      odom_stale_ = true;
    }
    state.status = diffbot_msgs::ControllerState::ODOM_TIMEOUT;
    state.message = text.str();
    sendCommand({}, now, false);  // one zero, then quiet until the odometry returns
    publishState(state);
    return;
  }
  if (odom_stale_)
  {
    ROS_INFO("odometry on %s is back: control resumes", odom_sub_.getTopic().c_str());
    odom_stale_ = false;
  }

  if (!active_)
  {
    state.status = diffbot_msgs::ControllerState::IDLE;
    state.message = "no goal";
    sendCommand({}, now, false);
    publishState(state);
    return;
  }

  const PostureErrors errors = postureErrors(robot_, active_->pose);
  state.rho = errors.rho;
  state.alpha = errors.alpha;
  state.delta = errors.delta;
  state.yaw_error = errors.yaw_error;

  if (!active_->reached && goalReached(robot_, robot_velocity_, active_->pose, params_.xy_tolerance,
                                       params_.yaw_tolerance, params_.stopping_time))
  {
    active_->reached = true;
    const double elapsed = (now - active_->accepted).toSec();
    ROS_INFO("%s reached after %.3f s: position error %.4f m, yaw error %.4f rad", active_->source.c_str(), elapsed,
             errors.rho, errors.yaw_error);
    finish(*active_, Outcome::kSucceeded, "reached", now);
  }

  if (active_->reached)
  {
    state.status = diffbot_msgs::ControllerState::REACHED;
    state.message = "goal reached: holding";
    sendCommand({}, now, false);
    publishState(state);
    return;
  }

  const WheelCommand command =
      limitVelocity(law_.command(errors), params_.wheel_radius, params_.wheel_separation, params_.limits);
  state.status = diffbot_msgs::ControllerState::ACTIVE;
  state.message = "driving to the goal";
  state.v = command.body.v;
  state.omega = command.body.omega;
  state.wheel_right = command.wheels.right;
  state.wheel_left = command.wheels.left;
  sendCommand(command, now, true);
  publishState(state);

  if (active_->handle)
  {
    diffbot_msgs::GoToPoseFeedback feedback;
    feedback.rho = errors.rho;
    feedback.alpha = errors.alpha;
    feedback.delta = errors.delta;
    active_->handle->publishFeedback(feedback);
  }
  if (active_->move_base_handle)
  {
    move_base_msgs::MoveBaseFeedback feedback;
    feedback.base_position.header.stamp = now;
    feedback.base_position.header.frame_id = odomFrame();
    feedback.base_position.pose.position.x = robot_.x;
    feedback.base_position.pose.position.y = robot_.y;
    feedback.base_position.pose.orientation = yawToMsg(robot_.yaw);
    active_->move_base_handle->publishFeedback(feedback);
  }
}

}  // namespace diffbot_control
