#include "scenario_runner.h"


#include <diffbot_msgs/SetPose.h>
#include <diffbot_sim/diagnostic_names.h>
#include <diffbot_msgs/param_reader.h>
#include <ros/callback_queue.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <visualization_msgs/Marker.h>

#include <filesystem>
#include <iomanip>
#include <sstream>
#include <optional>
#include <system_error>

namespace diffbot_experiments
{
namespace
{

/// Wall-clock deadline for the simulator, its services and the action server to appear [s].
constexpr double kStartupTimeout = 60.0;
/// Longest wait for callbacks in one poll [s, wall].
constexpr double kPollPeriod = 0.001;
/// Subscriber queue of the sampled topics [messages]. Every message is a CSV row or part of one,
/// so none may be dropped: at full lockstep speed (100 Hz odometry at 50x is 5 messages per wall
/// ms) a runner starved of CPU on a busy machine can fall seconds behind, and a queue of 1000 once
/// lost the last half second of wheel commands of a goal.
constexpr uint32_t kQueueSize = 50000;
/// The caption is renewed this often [s, sim time].
constexpr double kCaptionPeriod = 0.1;
/// The caption stands this far beside the goal (+y of odom: clear of the robot on it) and above
/// the ground (over the robot model) [m], with letters this high [m].
constexpr double kCaptionOffset = 0.1;
constexpr double kCaptionElevation = 0.3;
constexpr double kCaptionHeight = 0.015;
/// Subscriber queue of /diagnostics (only the latest state matters) [messages].
constexpr uint32_t kDiagnosticsQueue = 10;

ControllerStatus statusOf(uint8_t status)
{
  using diffbot_msgs::ControllerState;
  switch (status)
  {
    case ControllerState::IDLE:
      return ControllerStatus::kIdle;
    case ControllerState::ACTIVE:
      return ControllerStatus::kActive;
    case ControllerState::REACHED:
      return ControllerStatus::kReached;
    case ControllerState::ODOM_TIMEOUT:
      return ControllerStatus::kOdomTimeout;
    default:
      return ControllerStatus::kUnknown;
  }
}

ros::console::Level rosLevel(LogLevel level)
{
  switch (level)
  {
    case LogLevel::kDebug:
      return ros::console::levels::Debug;
    case LogLevel::kInfo:
      return ros::console::levels::Info;
    case LogLevel::kWarn:
      return ros::console::levels::Warn;
    case LogLevel::kError:
      break;
  }
  return ros::console::levels::Error;
}

int64_t stampNs(const ros::Time& stamp)
{
  return static_cast<int64_t>(stamp.toNSec());
}

}  // namespace

ScenarioRunner::ScenarioRunner(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
  : nh_(nh), private_nh_(private_nh)
{
}

bool ScenarioRunner::readParameters()
{
  diffbot_msgs::ParamReader priv(private_nh_);
  priv.readString("scenario", scenario_path_, "");
  priv.readString("results_dir", results_dir_, "results");
  if (priv.ok() && scenario_path_.empty())
  {
    priv.fail("parameter '" + private_nh_.resolveName("scenario") +
              "' is missing: set it to a scenario YAML file (e.g. diffbot_experiments/config/four_points.yaml)");
  }
  if (priv.ok() && results_dir_.empty())
  {
    priv.fail("parameter '" + private_nh_.resolveName("results_dir") + "' is empty");
  }
  if (!priv.ok())
  {
    ROS_FATAL_STREAM("scenario_runner: " << priv.error());
    return false;
  }

  diffbot_msgs::ParamReader shared(nh_);
  shared.readDouble("wheel_radius", wheel_radius_);
  shared.readDouble("wheel_separation", wheel_separation_);
  shared.readDouble("realtime_factor", realtime_factor_, 1.0);
  shared.readBool("lockstep", lockstep_, false);
  if (shared.ok() && (wheel_radius_ <= 0.0 || wheel_separation_ <= 0.0 || realtime_factor_ < 0.0))
  {
    shared.fail("parameters '" + nh_.resolveName("wheel_radius") + "', '" + nh_.resolveName("wheel_separation") +
                "' must be positive and '" + nh_.resolveName("realtime_factor") + "' not negative");
  }
  if (!shared.ok())
  {
    ROS_FATAL_STREAM("scenario_runner: " << shared.error());
    return false;
  }

  return true;
}

bool ScenarioRunner::loadScenario()
{
  const std::string error = loadScenarioFile(scenario_path_, scenario_);
  if (!error.empty())
  {
    ROS_FATAL_STREAM("scenario_runner: " << error);
    return false;
  }
  return true;
}

bool ScenarioRunner::prepareResultsDir()
{
  std::error_code ec;
  std::filesystem::create_directories(results_dir_, ec);
  if (ec)
  {
    ROS_FATAL_STREAM("scenario_runner: cannot create results_dir '" << results_dir_ << "': " << ec.message());
    return false;
  }
  results_dir_ = std::filesystem::absolute(results_dir_, ec).lexically_normal().string();
  // A stale summary from an earlier run must not pass for this run's result.
  std::filesystem::remove(std::filesystem::path(results_dir_) / kSummaryFileName, ec);
  if (ec)
  {
    ROS_FATAL_STREAM("scenario_runner: cannot remove the old summary in '" << results_dir_ << "': " << ec.message());
    return false;
  }
  return true;
}

bool ScenarioRunner::spinUntil(const std::function<bool()>& condition, double wall_timeout)
{
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(wall_timeout);
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  while (ros::ok())
  {
    queue->callAvailable(ros::WallDuration(kPollPeriod));
    if (condition())
    {
      return true;
    }
    if (ros::WallTime::now() > deadline)
    {
      return false;
    }
  }
  return false;
}

bool ScenarioRunner::waitForInterfaces()
{
  const auto fail = [](const std::string& what) {
    ROS_FATAL_STREAM("scenario_runner: " << what << " within " << kStartupTimeout << " s (wall)");
    return false;
  };
  if (!spinUntil([this] { return recorder_.latestOdom() != nullptr && !ros::Time::now().isZero(); }, kStartupTimeout))
  {
    return ros::ok() && fail("no odometry on " + odom_sub_.getTopic() + " and /clock: is diffbot_sim_node running in " +
                             "this namespace (and use_sim_time set)?");
  }
  if (!set_pose_client_.waitForExistence(ros::Duration(kStartupTimeout)))
  {
    return ros::ok() && fail("no service " + set_pose_client_.getService() + " (diffbot_sim_node)");
  }
  if (!spinUntil([this] { return action_->isServerConnected(); }, kStartupTimeout))
  {
    return ros::ok() && fail("no action server " + nh_.resolveName("go_to_pose") + " (posture_controller_node)");
  }
  if (!spinUntil([this] { return recorder_.latestState() != nullptr; }, kStartupTimeout))
  {
    return ros::ok() && fail("no controller state on " + state_sub_.getTopic() + " (posture_controller_node)");
  }
  // Lockstep: the first goal goes to a settled system. Until the simulator's connection to the
  // controller's wheel_cmd is up it runs on without waiting for the commands, and a goal whose
  // first ticks fell in that window would start late, at rest, and end differently.
  if (lockstep_ && !spinUntil([this] { return in_step_; }, kStartupTimeout))
  {
    return ros::ok() && fail("the simulator does not report " + nh_.resolveName("wheel_cmd") +
                             " in lockstep (its \"lockstep\" diagnostic" +
                             (lockstep_status_.empty() ? " never came" : ": " + lockstep_status_) + ")");
  }
  return true;
}

void ScenarioRunner::diagnosticsCallback(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
{
  const auto report = diffbot_sim::findLockstepReport(*msg, nh_.resolveName("wheel_cmd"));
  if (report)
  {
    in_step_ = report->level == diagnostic_msgs::DiagnosticStatus::OK;
    lockstep_status_ = report->message;
  }
}

SequencerClock ScenarioRunner::clock() const
{
  SequencerClock clock;
  clock.now_ns = stampNs(ros::Time::now());
  clock.wall = ros::WallTime::now().toSec();
  clock.ros_ok = ros::ok();
  return clock;
}

GoalSummary ScenarioRunner::runGoal(const ScenarioGoal& goal)
{
  SequencerConfig config;
  config.start = scenario_.start;
  config.realtime_factor = realtime_factor_;
  config.wheel_radius = wheel_radius_;
  config.wheel_separation = wheel_separation_;
  config.set_pose_service = set_pose_client_.getService();
  GoalSequencer sequencer(goal, config, recorder_);
  goal_sent_ = false;
  execute(sequencer, goal, sequencer.begin(clock()));
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  while (!sequencer.done())
  {
    queue->callAvailable(ros::WallDuration(kPollPeriod));
    std::optional<GoalOutcome> outcome;
    const actionlib::SimpleClientGoalState state =
        goal_sent_ ? action_->getState() : actionlib::SimpleClientGoalState(actionlib::SimpleClientGoalState::PENDING);
    if (state.isDone())
    {
      const diffbot_msgs::GoToPoseResultConstPtr result = action_->getResult();
      outcome = GoalOutcome{ state == actionlib::SimpleClientGoalState::SUCCEEDED, result != nullptr,
                             result && result->reached, result ? result->elapsed : 0.0, state.toString(),
                             result ? result->message : "" };
    }
    execute(sequencer, goal, sequencer.tick(clock(), outcome));
    publishCaption(goal);
  }
  return sequencer.summary();
}

void ScenarioRunner::publishCaption(const ScenarioGoal& goal)
{
  const ros::Time now = ros::Time::now();
  const int64_t now_ns = stampNs(now);
  if (caption_ns_ >= 0 && now_ns >= caption_ns_ && durationToSec(now_ns - caption_ns_) < kCaptionPeriod)
  {
    return;
  }
  caption_ns_ = now_ns;
  visualization_msgs::Marker caption;
  caption.header.stamp = now;
  caption.header.frame_id = "odom";
  caption.ns = "scenario_caption";
  caption.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
  caption.action = visualization_msgs::Marker::ADD;
  caption.pose.position.x = goal.pose.x;
  caption.pose.position.y = goal.pose.y + kCaptionOffset;
  caption.pose.position.z = kCaptionElevation;
  caption.pose.orientation.w = 1.0;
  caption.scale.z = kCaptionHeight;
  caption.color.r = caption.color.g = caption.color.b = caption.color.a = 1.0f;
  std::ostringstream text;
  text << std::fixed << std::setprecision(2) << scenario_.name << ": goal " << goal.name << ", t = " << now.toSec()
       << " s (sim)";
  caption.text = text.str();
  caption_pub_.publish(caption);
}

void ScenarioRunner::execute(GoalSequencer& sequencer, const ScenarioGoal& goal,
                             const std::vector<SequencerAction>& actions)
{
  for (const SequencerAction& action : actions)
  {
    switch (action.kind)
    {
      case SequencerAction::Kind::kCallSetPose:
      {
        diffbot_msgs::SetPose srv;
        srv.request.x = action.pose.x;
        srv.request.y = action.pose.y;
        srv.request.yaw = action.pose.yaw;
        const bool called = set_pose_client_.call(srv);
        execute(sequencer, goal,
                sequencer.onResetCall({ called, called && srv.response.success, srv.response.message }, clock()));
        break;
      }
      case SequencerAction::Kind::kSendGoal:
      {
        diffbot_msgs::GoToPoseGoal action_goal;
        action_goal.target_pose.header.frame_id = "odom";
        action_goal.target_pose.header.stamp.fromNSec(static_cast<uint64_t>(action.stamp_ns));
        action_goal.target_pose.pose.position.x = action.pose.x;
        action_goal.target_pose.pose.position.y = action.pose.y;
        tf2::Quaternion orientation;
        orientation.setRPY(0.0, 0.0, action.pose.yaw);
        action_goal.target_pose.pose.orientation = tf2::toMsg(orientation);
        action_->sendGoal(action_goal);
        goal_sent_ = true;
        break;
      }
      case SequencerAction::Kind::kCancelGoal:
        action_->cancelGoal();
        break;
      case SequencerAction::Kind::kWriteCsv:
      {
        const std::string error = writeGoalCsv(results_dir_, goal.name, sequencer.samples());
        if (!error.empty())
        {
          ROS_ERROR_STREAM("scenario_runner: " << error);
        }
        break;
      }
      case SequencerAction::Kind::kLog:
        ROS_LOG_STREAM(rosLevel(action.level), ROSCONSOLE_DEFAULT_NAME, "scenario_runner: " << action.text);
        break;
    }
  }
}

int ScenarioRunner::run()
{
  // The stale summary goes first, so that no failure leaves an old result in place.
  const bool parameters_ok = readParameters();
  const bool results_dir_ok = !results_dir_.empty() && prepareResultsDir();
  if (!parameters_ok || !results_dir_ok || !loadScenario())
  {
    return kExitSetupError;
  }
  odom_sub_ = nh_.subscribe("odom", kQueueSize, &ScenarioRunner::odomCallback, this);
  wheel_cmd_sub_ = nh_.subscribe("wheel_cmd", kQueueSize, &ScenarioRunner::wheelCmdCallback, this);
  state_sub_ = nh_.subscribe("controller_state", kQueueSize, &ScenarioRunner::controllerStateCallback, this);
  joint_sub_ = nh_.subscribe("joint_states", kQueueSize, &ScenarioRunner::jointStatesCallback, this);
  if (lockstep_)
  {
    diagnostics_sub_ = nh_.subscribe("/diagnostics", kDiagnosticsQueue, &ScenarioRunner::diagnosticsCallback, this);
  }
  set_pose_client_ = nh_.serviceClient<diffbot_msgs::SetPose>("set_pose");
  caption_pub_ = nh_.advertise<visualization_msgs::Marker>("scenario_caption", kDiagnosticsQueue, true);
  action_ = std::make_unique<actionlib::SimpleActionClient<diffbot_msgs::GoToPoseAction>>(nh_, "go_to_pose", false);
  ROS_INFO_STREAM("scenario_runner: scenario " << scenario_.name << " (" << scenario_path_ << "), "
                                               << scenario_.goals.size() << " goals, results in " << results_dir_);
  if (!waitForInterfaces())
  {
    return ros::ok() ? kExitSetupError : kExitInterrupted;
  }

  std::vector<GoalSummary> summaries;
  for (const ScenarioGoal& goal : scenario_.goals)
  {
    if (!ros::ok())
    {
      break;
    }
    summaries.push_back(runGoal(goal));
  }
  const bool interrupted = !ros::ok() || summaries.size() < scenario_.goals.size();

  const std::string error = writeSummaryCsv(results_dir_, summaries);
  if (!error.empty())
  {
    ROS_FATAL_STREAM("scenario_runner: " << error);
    return kExitSetupError;
  }
  size_t reached = 0;
  for (const GoalSummary& summary : summaries)
  {
    reached += summary.reached ? 1 : 0;
  }
  const std::string line = "scenario " + scenario_.name + ": " + std::to_string(reached) + " of " +
                           std::to_string(scenario_.goals.size()) + " goals reached; wrote " + results_dir_ + "/" +
                           kSummaryFileName;
  if (interrupted)
  {
    ROS_WARN_STREAM("scenario_runner: interrupted; " << line);
    return kExitInterrupted;
  }
  if (reached == scenario_.goals.size())
  {
    ROS_INFO_STREAM("scenario_runner: " << line);
    return kExitAllReached;
  }
  ROS_ERROR_STREAM("scenario_runner: " << line);
  return kExitGoalMissed;
}

void ScenarioRunner::odomCallback(const nav_msgs::Odometry::ConstPtr& msg)
{
  const auto& pose = msg->pose.pose;
  recorder_.addOdom({ stampNs(msg->header.stamp), pose.position.x, pose.position.y, tf2::getYaw(pose.orientation),
                      msg->twist.twist.linear.x, msg->twist.twist.angular.z });
}

void ScenarioRunner::wheelCmdCallback(const diffbot_msgs::WheelVelocities::ConstPtr& msg)
{
  recorder_.addCommand(stampNs(msg->header.stamp), MeasuredWheels{ msg->right, msg->left });
}

void ScenarioRunner::controllerStateCallback(const diffbot_msgs::ControllerState::ConstPtr& msg)
{
  const auto& goal = msg->goal.pose;
  recorder_.addState({ stampNs(msg->header.stamp), statusOf(msg->status), msg->message, stampNs(msg->goal.header.stamp),
                       Pose2D{ goal.position.x, goal.position.y, tf2::getYaw(goal.orientation) }, msg->rho, msg->alpha,
                       msg->delta, msg->yaw_error });
}

void ScenarioRunner::jointStatesCallback(const sensor_msgs::JointState::ConstPtr& msg)
{
  MeasuredWheels wheels;
  bool have_right = false;
  bool have_left = false;
  for (size_t i = 0; i < msg->name.size() && i < msg->velocity.size(); ++i)
  {
    if (msg->name[i] == "right_wheel_joint")
    {
      wheels.right = msg->velocity[i];
      have_right = true;
    }
    else if (msg->name[i] == "left_wheel_joint")
    {
      wheels.left = msg->velocity[i];
      have_left = true;
    }
  }
  if (have_right && have_left)
  {
    recorder_.addJoints(stampNs(msg->header.stamp), wheels);
  }
}

}  // namespace diffbot_experiments
