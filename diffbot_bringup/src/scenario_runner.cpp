#include "scenario_runner.h"

#include <diffbot_msgs/SetPose.h>
#include <diffbot_sim/diagnostic_names.h>
#include <diffbot_msgs/param_reader.h>
#include <ros/callback_queue.h>
#include <tf2/utils.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <filesystem>
#include <limits>
#include <system_error>

namespace diffbot_bringup
{
namespace
{

/// Wall-clock deadline for the simulator, its services and the action server to appear [s].
constexpr double kStartupTimeout = 60.0;
/// Wall-clock deadline for the odometry to show the start pose after set_pose [s].
constexpr double kResetTimeout = 10.0;
/// Wait between two attempts of a failed set_pose call [s, wall].
constexpr double kServiceRetryPeriod = 0.1;
/// Wall-clock deadline for the controller to confirm a cancelled goal [s].
constexpr double kCancelTimeout = 5.0;
/// The wall-clock guard of a goal is kWallGuardFactor * time_limit / realtime_factor plus this [s].
constexpr double kWallGuardMargin = 10.0;
/// Safety factor of the wall-clock guard over the goal's time limit at the realtime factor [-].
constexpr double kWallGuardFactor = 2.0;
/// A goal is abandoned when the simulated clock has not moved for this long [s, wall].
constexpr double kClockStallTimeout = 5.0;
/// Longest wait for callbacks in one poll of spinUntil() [s, wall].
constexpr double kPollPeriod = 0.001;
/// Odometry matches the start pose when the position is this close [m] ...
constexpr double kStartPositionTolerance = 1e-4;
/// ... the yaw this close [rad] ...
constexpr double kStartYawTolerance = 1e-3;
/// ... and the body velocities below this [m/s] and [rad/s].
constexpr double kRestVelocityTolerance = 1e-3;
/// The controller's rho [m] and yaw_error [rad] must match the start pose to this after a reset.
constexpr double kControllerStartTolerance = 1e-3;
/// A controller_state belongs to the goal being run when its goal position is this close [m].
constexpr double kGoalMatchTolerance = 1e-6;
/// Wall-clock deadline for the messages that complete the last rows of a goal (wheel_cmd,
/// controller_state and joint_states stamped at or after the last row) [s].
constexpr double kFlushTimeout = 5.0;
/// Messages of each topic kept between goals: the goal's first tick can be stamped at or before the
/// runner's clock when it sends the goal, so that tick's odometry and joint_states may already be
/// in (100 Hz odometry: 1 s) [messages].
constexpr size_t kPreGoalHistory = 100;

/// Drops the oldest entries of a map by stamp beyond kPreGoalHistory.
template <typename Map>
void trimHistory(Map& by_stamp)
{
  while (by_stamp.size() > kPreGoalHistory)
  {
    by_stamp.erase(by_stamp.begin());
  }
}
/// Subscriber queue of the sampled topics [messages]. Every message is a CSV row or part of one,
/// so none may be dropped: at full lockstep speed (100 Hz odometry at 50x is 5 messages per wall
/// ms) a runner starved of CPU on a busy machine can fall seconds behind, and a queue of 1000 once
/// lost the last half second of wheel commands of a goal.
constexpr uint32_t kQueueSize = 50000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using diffbot_sim::kLockstepDiagnosticKey;
/// Subscriber queue of /diagnostics (only the latest state matters) [messages].
constexpr uint32_t kDiagnosticsQueue = 10;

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
              "' is missing: set it to a scenario YAML file (e.g. diffbot_bringup/config/four_points.yaml)");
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
  if (!spinUntil([this] { return latest_.odom != nullptr && !ros::Time::now().isZero(); }, kStartupTimeout))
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
  if (!spinUntil([this] { return latest_.state != nullptr; }, kStartupTimeout))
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
  const std::string topic = nh_.resolveName("wheel_cmd");
  for (const auto& status : msg->status)
  {
    for (const auto& value : status.values)
    {
      if (value.key == kLockstepDiagnosticKey && value.value == topic)
      {
        in_step_ = status.level == diagnostic_msgs::DiagnosticStatus::OK;
        lockstep_status_ = status.message;
      }
    }
  }
}

bool ScenarioRunner::atStartAtRest(const nav_msgs::Odometry& odom) const
{
  const Pose2D& start = scenario_.start;
  const double yaw = tf2::getYaw(odom.pose.pose.orientation);
  return std::hypot(odom.pose.pose.position.x - start.x, odom.pose.pose.position.y - start.y) <=
             kStartPositionTolerance &&
         std::abs(diffbot_msgs::planar::wrapAngle(yaw - start.yaw)) <= kStartYawTolerance &&
         std::abs(odom.twist.twist.linear.x) <= kRestVelocityTolerance &&
         std::abs(odom.twist.twist.angular.z) <= kRestVelocityTolerance;
}

bool ScenarioRunner::resetToStart(std::string& error)
{
  diffbot_msgs::SetPose srv;
  srv.request.x = scenario_.start.x;
  srv.request.y = scenario_.start.y;
  srv.request.yaw = scenario_.start.yaw;
  // A call can fail transiently (connection set-up): retry until the reset deadline.
  const ros::WallTime call_deadline = ros::WallTime::now() + ros::WallDuration(kResetTimeout);
  while (!set_pose_client_.call(srv))
  {
    if (!ros::ok() || ros::WallTime::now() > call_deadline)
    {
      error = "calls of " + set_pose_client_.getService() + " failed for " + formatNumber(kResetTimeout) + " s";
      return false;
    }
    ROS_WARN_STREAM("scenario_runner: call of " << set_pose_client_.getService() << " failed; retrying in "
                                                << kServiceRetryPeriod << " s");
    spinUntil([] { return false; }, kServiceRetryPeriod);
  }
  if (!srv.response.success)
  {
    error = set_pose_client_.getService() + " refused: " + srv.response.message;
    return false;
  }
  const size_t count_at_call = latest_.odom_count;
  ros::Time at_start;
  const bool odom_ok = spinUntil(
      [&] {
        if (latest_.odom_count > count_at_call && atStartAtRest(*latest_.odom))
        {
          at_start = latest_.odom->header.stamp;
          return true;
        }
        return false;
      },
      kResetTimeout);
  if (!odom_ok)
  {
    error = "odometry did not show the start pose at rest within " + formatNumber(kResetTimeout) + " s after set_pose";
    return false;
  }
  // The controller must have run a cycle on the new odometry before it gets the goal, or its first
  // commands would drive from the previous goal's end pose.
  const bool controller_ok = spinUntil(
      [&] { return latest_.state != nullptr && latest_.state->header.stamp > at_start && controllerSeesStart(*latest_.state); },
      kResetTimeout);
  if (!controller_ok)
  {
    error = "the controller did not report a cycle on the start pose within " + formatNumber(kResetTimeout) +
            " s after set_pose" + (latest_.state ? " (last status: " + latest_.state->message + ")" : "");
    return false;
  }
  return true;
}

bool ScenarioRunner::controllerSeesStart(const diffbot_msgs::ControllerState& state) const
{
  using diffbot_msgs::ControllerState;
  if (state.status == ControllerState::ODOM_TIMEOUT)
  {
    return false;
  }
  if (state.status != ControllerState::ACTIVE && state.status != ControllerState::REACHED)
  {
    return true;  // IDLE carries no pose: its stamp after the reset odometry is all there is
  }
  // With a goal, rho and yaw_error tell where the controller believes the robot is.
  const Pose2D& start = scenario_.start;
  const auto& goal = state.goal.pose;
  const double goal_yaw = tf2::getYaw(goal.orientation);
  return std::abs(state.rho - std::hypot(goal.position.x - start.x, goal.position.y - start.y)) <=
             kControllerStartTolerance &&
         std::abs(diffbot_msgs::planar::wrapAngle(state.yaw_error - diffbot_msgs::planar::wrapAngle(goal_yaw - start.yaw))) <=
             kControllerStartTolerance;
}

GoalSummary ScenarioRunner::runGoal(const ScenarioGoal& goal)
{
  std::string error;
  if (!resetToStart(error))
  {
    ROS_ERROR_STREAM("scenario_runner: goal " << goal.name << ": reset failed: " << error);
    const GoalSummary summary = summarize(goal, {}, false, kNaN);
    ROS_INFO_STREAM("scenario_runner: " << describe(summary));
    return summary;
  }

  diffbot_msgs::GoToPoseGoal action_goal;
  action_goal.target_pose.header.frame_id = "odom";
  action_goal.target_pose.header.stamp = ros::Time::now();
  action_goal.target_pose.pose.position.x = goal.pose.x;
  action_goal.target_pose.pose.position.y = goal.pose.y;
  action_goal.target_pose.pose.orientation.z = std::sin(goal.pose.yaw / 2.0);
  action_goal.target_pose.pose.orientation.w = std::cos(goal.pose.yaw / 2.0);

  // Only stamps define the rows: the start is the stamp of the controller's first tick on the goal
  // (found in the controller states), whatever the wall time at which the goal got there.
  Recording next;  // keeps the messages received before the goal was sent
  next.odom = std::move(recording_.odom);
  next.commands = std::move(recording_.commands);
  next.states = std::move(recording_.states);
  next.joints = std::move(recording_.joints);
  recording_ = std::move(next);
  recording_.target = goal.pose;
  recording_.time_limit = goal.time_limit;
  recording_.sent = action_goal.target_pose.header.stamp;
  recording_.previous_accepted = latest_.accepted;
  recording_.active = true;
  action_->sendGoal(action_goal);

  const double guard_rate = realtime_factor_ > 0.0 ? realtime_factor_ : 1.0;
  const double wall_guard = kWallGuardFactor * goal.time_limit / guard_rate + kWallGuardMargin;
  ros::Time last_clock = ros::Time::now();
  ros::WallTime last_clock_change = ros::WallTime::now();
  std::string why_not;
  bool timed_out = false;
  const bool done = spinUntil(
      [&] {
        flushRows(false);
        if (action_->getState().isDone())
        {
          return true;
        }
        const ros::Time now = ros::Time::now();
        if (now != last_clock)
        {
          last_clock = now;
          last_clock_change = ros::WallTime::now();
        }
        else if ((ros::WallTime::now() - last_clock_change).toSec() > kClockStallTimeout)
        {
          why_not = "the simulated clock stopped for " + formatNumber(kClockStallTimeout) + " s (wall)";
          return true;
        }
        // The limit is judged on the data, not on the clock: at full lockstep speed the runner may
        // read its messages a little after the simulator stamped them, and a clock that has run on
        // must not end a goal whose rows are still arriving.
        const ros::Time data_now = latest_.odom ? std::min(now, latest_.odom->header.stamp) : now;
        const ros::Time origin = recording_.start.isZero() ? recording_.sent : recording_.start;
        if ((data_now - origin).toSec() > goal.time_limit)
        {
          why_not = "time limit of " + formatNumber(goal.time_limit) + " s (sim) exceeded";
          timed_out = true;
          return true;
        }
        return false;
      },
      wall_guard);
  if (!done && why_not.empty())
  {
    why_not = ros::ok() ? "wall-clock guard of " + formatNumber(wall_guard) + " s exceeded" : "ROS shut down";
  }

  bool reached = false;
  double time_to_reach = kNaN;
  if (why_not.empty())
  {
    const actionlib::SimpleClientGoalState state = action_->getState();
    const diffbot_msgs::GoToPoseResultConstPtr result = action_->getResult();
    reached = state == actionlib::SimpleClientGoalState::SUCCEEDED && result && result->reached;
    if (reached)
    {
      // The REACHED tick's controller_state may arrive after the result: it closes the rows.
      if (!spinUntil(
              [this] {
                updateGoalTicks();
                return !recording_.reached.isZero();
              },
              kFlushTimeout) &&
          ros::ok())
      {
        ROS_WARN_STREAM("scenario_runner: goal " << goal.name << ": no controller_state reporting it reached within "
                                                 << kFlushTimeout << " s; time_to_reach from the action result");
      }
      time_to_reach = recording_.reached.isZero() || recording_.start.isZero() ?
                          result->elapsed :
                          (recording_.reached - recording_.start).toSec();
    }
    else
    {
      why_not = "controller ended the goal as " + state.toString() + (result ? ": " + result->message : "");
    }
  }
  else
  {
    action_->cancelGoal();
    if (!spinUntil([this] { return action_->getState().isDone(); }, kCancelTimeout) && ros::ok())
    {
      ROS_WARN_STREAM("scenario_runner: goal " << goal.name << ": the controller did not confirm the cancel within "
                                               << kCancelTimeout << " s");
    }
  }

  // The last row: the REACHED tick, the time limit, or (any other failure) the latest odometry.
  if (reached && !recording_.reached.isZero())
  {
    recording_.end = recording_.reached;
  }
  else if (timed_out && !recording_.start.isZero())
  {
    recording_.end = recording_.start + ros::Duration(goal.time_limit);
  }
  else
  {
    recording_.end = latest_.odom ? latest_.odom->header.stamp : ros::Time::now();
  }
  if (!spinUntil(
          [this] {
            flushRows(false);
            return rowsCompleteUpToEnd();
          },
          kFlushTimeout) &&
      ros::ok())
  {
    ROS_WARN_STREAM("scenario_runner: goal " << goal.name << ": the messages completing the rows up to "
                                             << recording_.end << " s did not arrive within " << kFlushTimeout
                                             << " s; the last rows use what arrived");
  }
  flushRows(true);
  recording_.active = false;

  const size_t from_joints = fillWheelSpeeds(recording_.samples, recording_.stamps_ns, recording_.joints,
                                             wheel_radius_, wheel_separation_);
  ROS_DEBUG_STREAM("scenario_runner: goal " << goal.name << ": " << from_joints << " of "
                                            << recording_.samples.size() << " wheel speeds from joint_states");
  const GoalSummary summary = summarize(goal, recording_.samples, reached, time_to_reach);
  const std::string write_error = writeGoalCsv(results_dir_, goal.name, recording_.samples);
  if (!write_error.empty())
  {
    ROS_ERROR_STREAM("scenario_runner: " << write_error);
  }
  if (reached)
  {
    ROS_INFO_STREAM("scenario_runner: " << describe(summary));
  }
  else
  {
    ROS_WARN_STREAM("scenario_runner: " << describe(summary) << " (" << why_not << ")");
  }
  return summary;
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

bool ScenarioRunner::stateOfGoal(const diffbot_msgs::ControllerState& state) const
{
  // The acceptance stamp tells this goal from an earlier one with the same target.
  return (state.status == diffbot_msgs::ControllerState::ACTIVE ||
          state.status == diffbot_msgs::ControllerState::REACHED) &&
         state.goal.header.stamp > recording_.previous_accepted &&
         std::hypot(state.goal.pose.position.x - recording_.target.x, state.goal.pose.position.y - recording_.target.y) <=
             kGoalMatchTolerance;
}

void ScenarioRunner::updateGoalTicks()
{
  // States arrive in stamp order; the earliest of this goal is its first tick. Only states not
  // older than the last flushed row are kept, and the start is found before any row is flushed.
  for (const auto& entry : recording_.states)
  {
    const diffbot_msgs::ControllerState& state = *entry.second;
    if (!stateOfGoal(state))
    {
      continue;
    }
    if (recording_.start.isZero())
    {
      recording_.start = state.header.stamp;
    }
    if (recording_.reached.isZero() && state.status == diffbot_msgs::ControllerState::REACHED)
    {
      recording_.reached = state.header.stamp;
      return;
    }
  }
}

bool ScenarioRunner::rowsCompleteUpToEnd() const
{
  const int64_t end_ns = static_cast<int64_t>(recording_.end.toNSec());
  const auto reaches_end = [end_ns](const auto& by_stamp) {
    return !by_stamp.empty() && by_stamp.rbegin()->first >= end_ns;
  };
  const bool odom_done = latest_.odom != nullptr && latest_.odom->header.stamp >= recording_.end &&
                         (recording_.odom.empty() || recording_.odom.front()->header.stamp > recording_.end);
  return odom_done && (recording_.start.isZero() ||
                       (reaches_end(recording_.commands) && reaches_end(recording_.states) &&
                        reaches_end(recording_.joints)));
}

void ScenarioRunner::flushRows(bool closing)
{
  updateGoalTicks();
  if (recording_.start.isZero())
  {
    return;  // rows before the goal's first tick are not written; their odometry waits
  }
  // Value with the largest stamp <= t of a map by stamp, or nullptr.
  const auto at_or_before = [](const auto& by_stamp, int64_t t_ns) -> const auto* {
    auto it = by_stamp.upper_bound(t_ns);
    return it == by_stamp.begin() ? nullptr : &std::prev(it)->second;
  };
  const auto reaches = [](const auto& by_stamp, int64_t t_ns) {
    return !by_stamp.empty() && by_stamp.rbegin()->first >= t_ns;
  };
  // Erases the entries older than the latest one with stamp <= t.
  const auto prune = [](auto& by_stamp, int64_t t_ns) {
    auto it = by_stamp.upper_bound(t_ns);
    if (it != by_stamp.begin())
    {
      by_stamp.erase(by_stamp.begin(), std::prev(it));
    }
  };
  const int64_t start_ns = static_cast<int64_t>(recording_.start.toNSec());
  // No row after the REACHED tick or the time limit, even before the goal is closed.
  int64_t end_ns = start_ns + static_cast<int64_t>(ros::Duration(recording_.time_limit).toNSec());
  if (!recording_.reached.isZero())
  {
    end_ns = std::min(end_ns, static_cast<int64_t>(recording_.reached.toNSec()));
  }
  if (!recording_.end.isZero())
  {
    end_ns = std::min(end_ns, static_cast<int64_t>(recording_.end.toNSec()));
  }
  while (!recording_.odom.empty())
  {
    const nav_msgs::Odometry& odom = *recording_.odom.front();
    const int64_t t_ns = static_cast<int64_t>(odom.header.stamp.toNSec());
    if (t_ns < start_ns || t_ns > end_ns)
    {
      recording_.odom.pop_front();  // before the first tick, or after the last row
      continue;
    }
    const bool ready = reaches(recording_.commands, t_ns) && reaches(recording_.states, t_ns) &&
                       reaches(recording_.joints, t_ns);
    if (!ready && !closing)
    {
      return;
    }
    Sample sample;
    sample.t = (odom.header.stamp - recording_.start).toSec();
    sample.x = odom.pose.pose.position.x;
    sample.y = odom.pose.pose.position.y;
    sample.phi = diffbot_msgs::planar::wrapAngle(tf2::getYaw(odom.pose.pose.orientation));  // (-pi, pi]
    sample.v = odom.twist.twist.linear.x;
    sample.omega = odom.twist.twist.angular.z;
    if (const MeasuredWheels* command = at_or_before(recording_.commands, t_ns))
    {
      sample.wheel_ref_right = command->right;
      sample.wheel_ref_left = command->left;
    }
    const diffbot_msgs::ControllerState::ConstPtr* state = at_or_before(recording_.states, t_ns);
    const bool state_of_goal = state != nullptr && stateOfGoal(**state);
    sample.rho = state_of_goal ? (*state)->rho : kNaN;
    sample.alpha = state_of_goal ? (*state)->alpha : kNaN;
    sample.delta = state_of_goal ? (*state)->delta : kNaN;
    recording_.samples.push_back(sample);
    recording_.stamps_ns.push_back(t_ns);
    recording_.odom.pop_front();
    // Later rows have larger stamps: only the latest command and state <= t can still be needed.
    prune(recording_.commands, t_ns);
    prune(recording_.states, t_ns);
  }
}

void ScenarioRunner::odomCallback(const nav_msgs::Odometry::ConstPtr& msg)
{
  latest_.odom = msg;
  ++latest_.odom_count;
  recording_.odom.push_back(msg);
  while (!recording_.active && recording_.odom.size() > kPreGoalHistory)
  {
    recording_.odom.pop_front();
  }
}

void ScenarioRunner::wheelCmdCallback(const diffbot_msgs::WheelVelocities::ConstPtr& msg)
{
  recording_.commands[static_cast<int64_t>(msg->header.stamp.toNSec())] = MeasuredWheels{msg->right, msg->left};
  if (!recording_.active)
  {
    trimHistory(recording_.commands);
  }
}

void ScenarioRunner::controllerStateCallback(const diffbot_msgs::ControllerState::ConstPtr& msg)
{
  latest_.state = msg;
  latest_.accepted = std::max(latest_.accepted, msg->goal.header.stamp);
  recording_.states[static_cast<int64_t>(msg->header.stamp.toNSec())] = msg;
  if (!recording_.active)
  {
    trimHistory(recording_.states);
  }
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
    recording_.joints[static_cast<int64_t>(msg->header.stamp.toNSec())] = wheels;
    if (!recording_.active)
    {
      trimHistory(recording_.joints);
    }
  }
}

}  // namespace diffbot_bringup
