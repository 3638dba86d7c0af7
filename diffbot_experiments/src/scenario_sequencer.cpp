// ROS-free goal sequencing of the scenario runner (include/diffbot_experiments/scenario_sequencer.h).

#include "scenario_sequencer.h"

#include <diffbot_msgs/planar.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace diffbot_experiments
{
namespace
{

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

bool atStartAtRest(const OdomSample& odom, const Pose2D& start)
{
  return std::hypot(odom.x - start.x, odom.y - start.y) <= kStartPositionTolerance &&
         std::abs(diffbot_msgs::planar::wrapAngle(odom.yaw - start.yaw)) <= kStartYawTolerance &&
         std::abs(odom.v) <= kRestVelocityTolerance && std::abs(odom.omega) <= kRestVelocityTolerance;
}

bool controllerSeesStart(const StateSample& state, const Pose2D& start)
{
  if (state.status == ControllerStatus::kOdomTimeout)
  {
    return false;
  }
  if (state.status != ControllerStatus::kActive && state.status != ControllerStatus::kReached)
  {
    return true;  // IDLE carries no pose: its stamp after the reset odometry is all there is
  }
  // With a goal, rho and yaw_error tell where the controller believes the robot is.
  using diffbot_msgs::planar::wrapAngle;
  return std::abs(state.rho - std::hypot(state.goal.x - start.x, state.goal.y - start.y)) <= kControllerStartTolerance &&
         std::abs(wrapAngle(state.yaw_error - wrapAngle(state.goal.yaw - start.yaw))) <= kControllerStartTolerance;
}

GoalSequencer::GoalSequencer(const ScenarioGoal& goal, const SequencerConfig& config, RowRecorder& recorder)
  : goal_(goal), config_(config), recorder_(recorder)
{
}

SequencerAction GoalSequencer::log(LogLevel level, const std::string& text)
{
  SequencerAction action;
  action.kind = SequencerAction::Kind::kLog;
  action.level = level;
  action.text = text;
  return action;
}

std::vector<SequencerAction> GoalSequencer::warning(const SequencerClock& clock, const std::string& text) const
{
  if (!clock.ros_ok)
  {
    return {};  // a wait cut short by the shutdown is no news
  }
  return { log(LogLevel::kWarn, "goal " + goal_.name + ": " + text) };
}

void GoalSequencer::enter(Phase phase, const SequencerClock& clock, double timeout)
{
  phase_ = phase;
  deadline_ = clock.wall + timeout;
}

std::vector<SequencerAction> GoalSequencer::begin(const SequencerClock& clock)
{
  // A call can fail transiently (connection set-up): retried until this deadline.
  call_deadline_ = clock.wall + kResetTimeout;
  phase_ = Phase::kCallReset;
  SequencerAction call;
  call.kind = SequencerAction::Kind::kCallSetPose;
  call.pose = config_.start;
  return { call };
}

std::vector<SequencerAction> GoalSequencer::onResetCall(const ResetCallOutcome& outcome, const SequencerClock& clock)
{
  if (phase_ != Phase::kCallReset)
  {
    return {};
  }
  if (!outcome.called)
  {
    if (!clock.ros_ok || clock.wall > call_deadline_)
    {
      return failReset("calls of " + config_.set_pose_service + " failed for " + formatNumber(kResetTimeout) + " s");
    }
    enter(Phase::kRetryWait, clock, kServiceRetryPeriod);
    return { log(LogLevel::kWarn, "call of " + config_.set_pose_service + " failed; retrying in " +
                                      formatNumber(kServiceRetryPeriod) + " s") };
  }
  if (!outcome.success)
  {
    return failReset(config_.set_pose_service + " refused: " + outcome.message);
  }
  odom_count_at_call_ = recorder_.odomCount();
  enter(Phase::kWaitStartOdom, clock, kResetTimeout);
  return {};
}

std::vector<SequencerAction> GoalSequencer::failReset(const std::string& error)
{
  phase_ = Phase::kDone;
  why_not_ = "reset failed: " + error;
  summary_ = summarize(goal_, {}, false, kNaN);
  return { log(LogLevel::kError, "goal " + goal_.name + ": reset failed: " + error), log(LogLevel::kInfo, describe(summary_)) };
}

std::vector<SequencerAction> GoalSequencer::tick(const SequencerClock& clock, const std::optional<GoalOutcome>& outcome)
{
  // Each wait ends when its condition holds, at its deadline, or at once when ROS shuts down.
  const bool expired = !clock.ros_ok || clock.wall > deadline_;
  switch (phase_)
  {
    case Phase::kCallReset:
    case Phase::kDone:
      return {};

    case Phase::kRetryWait:
      if (expired)
      {
        phase_ = Phase::kCallReset;
        SequencerAction call;
        call.kind = SequencerAction::Kind::kCallSetPose;
        call.pose = config_.start;
        return { call };
      }
      return {};

    case Phase::kWaitStartOdom:
    {
      const OdomSample* odom = recorder_.latestOdom();
      if (clock.ros_ok && recorder_.odomCount() > odom_count_at_call_ && atStartAtRest(*odom, config_.start))
      {
        at_start_ns_ = odom->stamp_ns;
        enter(Phase::kWaitControllerStart, clock, kResetTimeout);
        return {};
      }
      if (expired)
      {
        return failReset("odometry did not show the start pose at rest within " + formatNumber(kResetTimeout) +
                         " s after set_pose");
      }
      return {};
    }

    case Phase::kWaitControllerStart:
    {
      // The controller must have run a cycle on the new odometry before it gets the goal, or its
      // first commands would drive from the previous goal's end pose.
      const StateSample* state = recorder_.latestState();
      if (clock.ros_ok && state != nullptr && state->stamp_ns > at_start_ns_ && controllerSeesStart(*state, config_.start))
      {
        // Only stamps define the rows: the start is the stamp of the controller's first tick on
        // the goal (found in the controller states), whatever the time the goal got there.
        sent_ns_ = clock.now_ns;
        recorder_.beginGoal(goal_.pose, goal_.time_limit);
        const double guard_rate = config_.realtime_factor > 0.0 ? config_.realtime_factor : 1.0;
        wall_guard_ = kWallGuardFactor * goal_.time_limit / guard_rate + kWallGuardMargin;
        last_clock_ns_ = clock.now_ns;
        last_clock_change_ = clock.wall;
        enter(Phase::kRunning, clock, wall_guard_);
        SequencerAction send;
        send.kind = SequencerAction::Kind::kSendGoal;
        send.pose = goal_.pose;
        send.stamp_ns = sent_ns_;
        return { send };
      }
      if (expired)
      {
        return failReset("the controller did not report a cycle on the start pose within " + formatNumber(kResetTimeout) +
                         " s after set_pose" + (state ? " (last status: " + state->message + ")" : ""));
      }
      return {};
    }

    case Phase::kRunning:
    {
      if (!clock.ros_ok)
      {
        why_not_ = "ROS shut down";
        return judge(clock, std::nullopt);
      }
      recorder_.flushRows(false);
      if (outcome)
      {
        return judge(clock, outcome);
      }
      if (clock.now_ns != last_clock_ns_)
      {
        last_clock_ns_ = clock.now_ns;
        last_clock_change_ = clock.wall;
      }
      else if (clock.wall - last_clock_change_ > kClockStallTimeout)
      {
        why_not_ = "the simulated clock stopped for " + formatNumber(kClockStallTimeout) + " s (wall)";
        return judge(clock, std::nullopt);
      }
      // The limit is judged on the data, not on the clock: at full lockstep speed the runner may
      // read its messages a little after the simulator stamped them, and a clock that has run on
      // must not end a goal whose rows are still arriving. It counts from the goal's first tick,
      // so not before that tick's controller_state is in: the odometry may arrive first (other
      // topic, other connection), and a limit counted from the sending would end the goal and its
      // rows at a stamp that depends on that timing. Without any tick, the wall guard ends it.
      const OdomSample* odom = recorder_.latestOdom();
      const int64_t data_now_ns = odom ? std::min(clock.now_ns, odom->stamp_ns) : clock.now_ns;
      if (recorder_.start() && durationToSec(data_now_ns - *recorder_.start()) > goal_.time_limit)
      {
        why_not_ = "time limit of " + formatNumber(goal_.time_limit) + " s (sim) exceeded";
        timed_out_ = true;
        return judge(clock, std::nullopt);
      }
      if (expired)
      {
        why_not_ = "wall-clock guard of " + formatNumber(wall_guard_) + " s exceeded";
        return judge(clock, std::nullopt);
      }
      return {};
    }

    case Phase::kWaitReachedTick:
      // The REACHED tick's controller state may arrive after the result: it closes the rows.
      recorder_.updateGoalTicks();
      if (clock.ros_ok && recorder_.reached())
      {
        closeRows(clock);
        return {};
      }
      if (expired)
      {
        closeRows(clock);
        return warning(clock, "no controller_state reporting it reached within " + formatNumber(kFlushTimeout) +
                                  " s; time_to_reach from the action result");
      }
      return {};

    case Phase::kWaitCancel:
      if (clock.ros_ok && outcome)
      {
        closeRows(clock);
        return {};
      }
      if (expired)
      {
        closeRows(clock);
        return warning(clock, "the controller did not confirm the cancel within " + formatNumber(kCancelTimeout) + " s");
      }
      return {};

    case Phase::kWaitRows:
      recorder_.flushRows(false);
      if (clock.ros_ok && recorder_.rowsCompleteUpToEnd())
      {
        return finish();
      }
      if (expired)
      {
        std::vector<SequencerAction> actions =
            warning(clock, "the messages completing the rows up to " + formatStamp(*recorder_.end()) +
                               " s did not arrive within " + formatNumber(kFlushTimeout) + " s; the last rows use what arrived");
        const std::vector<SequencerAction> rest = finish();
        actions.insert(actions.end(), rest.begin(), rest.end());
        return actions;
      }
      return {};
  }
  return {};
}

std::vector<SequencerAction> GoalSequencer::judge(const SequencerClock& clock, const std::optional<GoalOutcome>& outcome)
{
  if (!outcome)
  {
    enter(Phase::kWaitCancel, clock, kCancelTimeout);
    SequencerAction cancel;
    cancel.kind = SequencerAction::Kind::kCancelGoal;
    return { cancel };
  }
  reached_ = outcome->succeeded && outcome->has_result && outcome->reached;
  if (reached_)
  {
    time_to_reach_ = outcome->elapsed;
    enter(Phase::kWaitReachedTick, clock, kFlushTimeout);
    return {};
  }
  why_not_ = "controller ended the goal as " + outcome->state_text + (outcome->has_result ? ": " + outcome->message : "");
  closeRows(clock);
  return {};
}

void GoalSequencer::closeRows(const SequencerClock& clock)
{
  const std::optional<int64_t>& start = recorder_.start();
  const std::optional<int64_t>& reached = recorder_.reached();
  if (reached_ && start && reached)
  {
    time_to_reach_ = durationToSec(*reached - *start);
  }
  // The last row: the REACHED tick, the time limit, or (any other failure) the latest odometry.
  if (reached_ && reached)
  {
    recorder_.setEnd(*reached);
  }
  else if (timed_out_ && start)
  {
    recorder_.setEnd(*start + secToDurationNs(goal_.time_limit));
  }
  else
  {
    const OdomSample* odom = recorder_.latestOdom();
    recorder_.setEnd(odom ? odom->stamp_ns : clock.now_ns);
  }
  enter(Phase::kWaitRows, clock, kFlushTimeout);
}

std::vector<SequencerAction> GoalSequencer::finish()
{
  recorder_.flushRows(true);
  size_t from_joints = 0;
  samples_ = recorder_.finishGoal(config_.wheel_radius, config_.wheel_separation, from_joints);
  summary_ = summarize(goal_, samples_, reached_, reached_ ? time_to_reach_ : kNaN);
  phase_ = Phase::kDone;
  std::vector<SequencerAction> actions;
  actions.push_back(log(LogLevel::kDebug, "goal " + goal_.name + ": " + std::to_string(from_joints) + " of " +
                                              std::to_string(samples_.size()) + " wheel speeds from joint_states"));
  SequencerAction write;
  write.kind = SequencerAction::Kind::kWriteCsv;
  actions.push_back(write);
  if (reached_)
  {
    actions.push_back(log(LogLevel::kInfo, describe(summary_)));
  }
  else
  {
    actions.push_back(log(LogLevel::kWarn, describe(summary_) + " (" + why_not_ + ")"));
  }
  return actions;
}

}  // namespace diffbot_experiments
