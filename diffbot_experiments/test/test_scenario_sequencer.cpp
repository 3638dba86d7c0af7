// Unit tests of the scenario runner's goal sequencing (include/diffbot_experiments/scenario_sequencer.h):
// the order of the actions, the reset and its retries, the time limit, the other ways a goal ends,
// and the rows it leaves; a scripted world stands in for the simulator and the controller.

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scenario_sequencer.h"

namespace diffbot_experiments
{
namespace
{

using Kind = SequencerAction::Kind;

/// One millisecond [ns].
constexpr int64_t kMs = 1000000;
/// The world's odometry and controller period [ns].
constexpr int64_t kPeriod = 10 * kMs;
/// Sim time when a test starts [ns].
constexpr int64_t kSimStart = 1000 * kMs;
/// Wall time when a test starts [s].
constexpr double kWallStart = 5000.0;
/// Wall time of one poll [s].
constexpr double kPoll = 0.001;
/// Time limit of the goal [s, sim time].
constexpr double kTimeLimit = 0.5;
/// Elapsed time the controller's result reports [s], unlike any tick difference here.
constexpr double kResultElapsed = 99.0;

const Pose2D kGoalPose{ -0.1, 0.1, 0.0 };

/**
 * \brief A sequencer, its recorder and a scripted world: the test moves the clocks, publishes
 * messages, and the node's part (doing the actions; a set_pose call answers from a script) is done
 * here. Every action is kept.
 */
class Sequencing : public ::testing::Test
{
protected:
  void SetUp() override
  {
    config_.start = Pose2D{ 0.0, 0.0, 0.0 };
    config_.realtime_factor = 1.0;
    config_.wheel_radius = 0.05;
    config_.wheel_separation = 0.3;
    goal_.name = "A";
    goal_.pose = kGoalPose;
    goal_.time_limit = kTimeLimit;
    clock_.now_ns = kSimStart;
    clock_.wall = kWallStart;
    // The previous goal ended at its target: the controller's last state is REACHED there.
    publishState(ControllerStatus::kReached, 0.0, kSimStart - kPeriod);
    sequencer_ = std::make_unique<GoalSequencer>(goal_, config_, recorder_);
  }

  void perform(const std::vector<SequencerAction>& actions)
  {
    for (const SequencerAction& action : actions)
    {
      actions_.push_back(action);
      if (action.kind == Kind::kCallSetPose)
      {
        ResetCallOutcome outcome{ true, true, "" };
        if (!reset_answers_.empty())
        {
          outcome = reset_answers_.front();
          reset_answers_.pop_front();
        }
        perform(sequencer_->onResetCall(outcome, clock_));
      }
      if (action.kind == Kind::kSendGoal)
      {
        accepted_ns_ = clock_.now_ns;
      }
    }
  }

  void begin() { perform(sequencer_->begin(clock_)); }

  /// One poll of the node.
  void poll(const std::optional<GoalOutcome>& outcome = std::nullopt, double wall_step = kPoll)
  {
    clock_.wall += wall_step;
    perform(sequencer_->tick(clock_, outcome));
  }

  /// Polls while the wall clock runs for the given time [s], or until done.
  void pollFor(double wall_seconds, const std::optional<GoalOutcome>& outcome = std::nullopt)
  {
    const double until = clock_.wall + wall_seconds;
    while (clock_.wall < until && !sequencer_->done())
    {
      poll(outcome);
    }
  }

  void publishOdom(double x, double v, int64_t stamp_ns)
  {
    OdomSample odom;
    odom.stamp_ns = stamp_ns;
    odom.x = x;
    odom.v = v;
    recorder_.addOdom(odom);
  }

  /// A controller state about the goal last sent (accepted then), or IDLE.
  void publishState(ControllerStatus status, double rho, int64_t stamp_ns)
  {
    StateSample state;
    state.stamp_ns = stamp_ns;
    state.status = status;
    state.message = "status " + std::to_string(static_cast<int>(status));
    if (status == ControllerStatus::kActive || status == ControllerStatus::kReached)
    {
      state.goal = kGoalPose;
      state.goal_accepted_ns = accepted_ns_;
    }
    state.rho = rho;
    recorder_.addState(state);
  }

  /// Every topic at one stamp: odometry at x, a command, joint states and a state.
  void publishTick(int64_t stamp_ns, double x, ControllerStatus status, double rho)
  {
    publishOdom(x, 0.0, stamp_ns);
    recorder_.addCommand(stamp_ns, { 1.0, 2.0 });
    recorder_.addJoints(stamp_ns, { 3.0, 4.0 });
    publishState(status, rho, stamp_ns);
  }

  /// Reset done by the world: the odometry at the start at rest, then the controller idle on it.
  void worldResets()
  {
    clock_.now_ns += kPeriod;
    publishOdom(0.0, 0.0, clock_.now_ns);
    poll();
    publishState(ControllerStatus::kIdle, 0.0, clock_.now_ns + 1);
    poll();
  }

  /// Advances sim time by one period and publishes every topic of the goal being run.
  void worldStep(ControllerStatus status = ControllerStatus::kActive)
  {
    clock_.now_ns += kPeriod;
    publishTick(clock_.now_ns, 0.001 * static_cast<double>(++steps_), status, 1.0);
    poll();
  }

  std::vector<Kind> kinds() const
  {
    std::vector<Kind> result;
    for (const SequencerAction& action : actions_)
    {
      if (action.kind != Kind::kLog)
      {
        result.push_back(action.kind);
      }
    }
    return result;
  }

  size_t count(Kind kind) const
  {
    size_t n = 0;
    for (const SequencerAction& action : actions_)
    {
      n += action.kind == kind ? 1 : 0;
    }
    return n;
  }

  /// True when a log line of this level contains the text.
  bool logged(LogLevel level, const std::string& text) const
  {
    for (const SequencerAction& action : actions_)
    {
      if (action.kind == Kind::kLog && action.level == level && action.text.find(text) != std::string::npos)
      {
        return true;
      }
    }
    return false;
  }

  /// Runs the reset and returns the goal's send stamp [ns].
  int64_t resetAndSend()
  {
    begin();
    worldResets();
    EXPECT_EQ(count(Kind::kSendGoal), 1u) << "the goal is sent once the controller shows the start";
    return accepted_ns_;
  }

  static GoalOutcome outcome(bool succeeded, bool reached, const std::string& state, const std::string& message = "")
  {
    return GoalOutcome{ succeeded, true, reached, kResultElapsed, state, message };
  }

  SequencerConfig config_;
  ScenarioGoal goal_;
  RowRecorder recorder_;
  std::unique_ptr<GoalSequencer> sequencer_;
  SequencerClock clock_;
  std::deque<ResetCallOutcome> reset_answers_;
  std::vector<SequencerAction> actions_;
  int64_t accepted_ns_ = kSimStart - 100 * kPeriod;  ///< the previous goal's acceptance
  int steps_ = 0;
};

TEST_F(Sequencing, reachedGoalGoesResetSendWriteInThisOrderWithTheTickTimes)
{
  begin();
  ASSERT_EQ(kinds(), std::vector<Kind>{ Kind::kCallSetPose });
  EXPECT_EQ(actions_[0].pose.x, 0.0);
  worldResets();
  ASSERT_EQ(kinds(), (std::vector<Kind>{ Kind::kCallSetPose, Kind::kSendGoal }));
  const SequencerAction& send = actions_.back();
  EXPECT_EQ(send.pose.x, kGoalPose.x);
  EXPECT_EQ(send.pose.y, kGoalPose.y);
  EXPECT_EQ(send.stamp_ns, clock_.now_ns);
  for (int i = 0; i < 20; ++i)
  {
    worldStep();
  }
  worldStep(ControllerStatus::kReached);
  const int64_t reached_ns = clock_.now_ns;
  // The REACHED tick's row is complete: the result, the tick and the rows take a poll each.
  pollFor(3 * kPoll, outcome(true, true, "SUCCEEDED"));
  ASSERT_TRUE(sequencer_->done());
  EXPECT_EQ(kinds(), (std::vector<Kind>{ Kind::kCallSetPose, Kind::kSendGoal, Kind::kWriteCsv }));
  EXPECT_EQ(actions_.back().kind, Kind::kLog);
  EXPECT_EQ(actions_.back().level, LogLevel::kInfo);
  const GoalSummary& summary = sequencer_->summary();
  EXPECT_TRUE(summary.reached);
  ASSERT_TRUE(recorder_.start().has_value());
  EXPECT_EQ(summary.time_to_reach, durationToSec(reached_ns - *recorder_.start())) << "tick difference, not elapsed";
  ASSERT_EQ(sequencer_->samples().size(), 21u);
  EXPECT_EQ(sequencer_->samples().back().t, durationToSec(20 * kPeriod));
  EXPECT_EQ(sequencer_->samples().back().wheel_right, 3.0);
  EXPECT_TRUE(sequencer_->whyNot().empty());
}

TEST_F(Sequencing, failedSetPoseCallsAreRetriedEveryPeriod)
{
  reset_answers_ = { { false, false, "" }, { false, false, "" }, { false, false, "" } };
  begin();
  pollFor(1.0);
  EXPECT_EQ(count(Kind::kCallSetPose), 4u) << "three failures, then the call that went through";
  EXPECT_TRUE(logged(LogLevel::kWarn, "call of set_pose failed; retrying in 0.1 s"));
  worldResets();
  EXPECT_EQ(count(Kind::kSendGoal), 1u);
}

TEST_F(Sequencing, resetGivesUpAfterItsDeadlineWithoutACsv)
{
  for (int i = 0; i < 200; ++i)
  {
    reset_answers_.push_back({ false, false, "" });
  }
  begin();
  pollFor(kResetTimeout - 0.5);
  EXPECT_FALSE(sequencer_->done()) << "still retrying before the deadline";
  pollFor(1.0);
  ASSERT_TRUE(sequencer_->done());
  EXPECT_TRUE(logged(LogLevel::kError, "goal A: reset failed: calls of set_pose failed for 10 s"));
  EXPECT_EQ(count(Kind::kWriteCsv), 0u);
  EXPECT_EQ(count(Kind::kSendGoal), 0u);
  EXPECT_FALSE(sequencer_->summary().reached);
  EXPECT_TRUE(std::isnan(sequencer_->summary().time_to_reach));
  EXPECT_TRUE(std::isnan(sequencer_->summary().position_error)) << "no rows";
}

TEST_F(Sequencing, refusedResetEndsTheGoalAtOnce)
{
  reset_answers_ = { { true, false, "pose out of range" } };
  begin();
  ASSERT_TRUE(sequencer_->done());
  EXPECT_TRUE(logged(LogLevel::kError, "set_pose refused: pose out of range"));
  EXPECT_EQ(kinds(), std::vector<Kind>{ Kind::kCallSetPose });
}

TEST_F(Sequencing, goalWaitsForOdometryAtRestAfterTheCallAndTheControllerOnIt)
{
  publishOdom(0.0, 0.0, clock_.now_ns);  // at the start, but before the call
  begin();
  pollFor(0.1);
  clock_.now_ns += kPeriod;
  publishOdom(0.0, 0.05, clock_.now_ns);  // at the start, still moving
  pollFor(0.1);
  clock_.now_ns += kPeriod;
  publishOdom(0.0, 0.0, clock_.now_ns);  // at rest
  poll();
  // The controller still on the previous goal's end (rho 0 there, not the start's distance).
  publishState(ControllerStatus::kReached, 0.0, clock_.now_ns + 1);
  pollFor(0.1);
  EXPECT_EQ(count(Kind::kSendGoal), 0u);
  // A state older than the start odometry does not count either.
  publishState(ControllerStatus::kIdle, 0.0, clock_.now_ns - 1);
  pollFor(0.1);
  EXPECT_EQ(count(Kind::kSendGoal), 0u);
  publishState(ControllerStatus::kActive, std::hypot(kGoalPose.x, kGoalPose.y), clock_.now_ns + 2);
  poll();
  EXPECT_EQ(count(Kind::kSendGoal), 1u);
}

TEST_F(Sequencing, odometryNeverAtTheStartFailsTheReset)
{
  begin();
  clock_.now_ns += kPeriod;
  publishOdom(0.5, 0.0, clock_.now_ns);
  pollFor(kResetTimeout + 0.1);
  ASSERT_TRUE(sequencer_->done());
  EXPECT_TRUE(logged(LogLevel::kError, "odometry did not show the start pose at rest within 10 s"));
  EXPECT_EQ(count(Kind::kSendGoal), 0u);
}

TEST_F(Sequencing, timeLimitCancelsTheGoalAndTheRowsEndAtTheLimit)
{
  resetAndSend();
  const int steps = static_cast<int>(kTimeLimit * 1e9 / static_cast<double>(kPeriod));
  for (int i = 0; i <= steps; ++i)
  {
    worldStep();
  }
  EXPECT_EQ(count(Kind::kCancelGoal), 0u) << "data at the limit, not past it";
  worldStep();
  ASSERT_EQ(count(Kind::kCancelGoal), 1u);
  EXPECT_FALSE(sequencer_->done()) << "the cancel is confirmed first";
  worldStep();
  pollFor(2 * kPoll, outcome(false, false, "PREEMPTED"));
  ASSERT_TRUE(sequencer_->done());
  EXPECT_EQ(kinds(), (std::vector<Kind>{ Kind::kCallSetPose, Kind::kSendGoal, Kind::kCancelGoal, Kind::kWriteCsv }));
  EXPECT_TRUE(logged(LogLevel::kWarn, "(time limit of 0.5 s (sim) exceeded)"));
  EXPECT_FALSE(sequencer_->summary().reached);
  EXPECT_TRUE(std::isnan(sequencer_->summary().time_to_reach));
  ASSERT_FALSE(sequencer_->samples().empty());
  EXPECT_EQ(sequencer_->samples().back().t, durationToSec(secToDurationNs(kTimeLimit)));
}

TEST_F(Sequencing, timeLimitCountsFromTheFirstTickEvenWhenItsStateArrivesLate)
{
  // The odometry of the whole limit arrives before the controller_state of the goal's first tick
  // (another topic): the limit waits for that tick, and the rows end at its stamp + time_limit.
  resetAndSend();
  const int64_t first_tick_ns = clock_.now_ns + kPeriod;
  const int steps = static_cast<int>(kTimeLimit * 1e9 / static_cast<double>(kPeriod));
  for (int i = 0; i <= steps + 2; ++i)
  {
    clock_.now_ns += kPeriod;
    publishOdom(0.001 * (i + 1), 0.0, clock_.now_ns);
    recorder_.addCommand(clock_.now_ns, { 1.0, 2.0 });
    recorder_.addJoints(clock_.now_ns, { 3.0, 4.0 });
    poll();
  }
  EXPECT_EQ(count(Kind::kCancelGoal), 0u) << "no limit before the first tick is known";
  publishState(ControllerStatus::kActive, 1.0, first_tick_ns);
  poll();
  ASSERT_EQ(count(Kind::kCancelGoal), 1u);
  publishState(ControllerStatus::kActive, 1.0, clock_.now_ns);  // the states up to the last odometry
  pollFor(2 * kPoll, outcome(false, false, "PREEMPTED"));
  ASSERT_TRUE(sequencer_->done());
  EXPECT_TRUE(logged(LogLevel::kWarn, "(time limit of 0.5 s (sim) exceeded)"));
  ASSERT_FALSE(sequencer_->samples().empty());
  EXPECT_EQ(sequencer_->samples().back().t, durationToSec(secToDurationNs(kTimeLimit)));
}

TEST_F(Sequencing, timeLimitIsJudgedOnTheDataNotOnTheClockAndTheWallGuardEndsIt)
{
  resetAndSend();
  worldStep();
  // The clock runs on far past the limit, the odometry stops: rows may still be arriving.
  const double wall_guard = kWallGuardFactor * kTimeLimit / config_.realtime_factor + kWallGuardMargin;
  while (clock_.wall < kWallStart + wall_guard - 1.0)
  {
    clock_.now_ns += kPeriod;
    poll();
  }
  EXPECT_EQ(count(Kind::kCancelGoal), 0u);
  while (clock_.wall < kWallStart + wall_guard + 1.0 && count(Kind::kCancelGoal) == 0)
  {
    clock_.now_ns += kPeriod;
    poll();
  }
  ASSERT_EQ(count(Kind::kCancelGoal), 1u);
  poll(outcome(false, false, "PREEMPTED"));
  pollFor(kFlushTimeout + 0.1);
  ASSERT_TRUE(sequencer_->done());
  EXPECT_TRUE(logged(LogLevel::kWarn, "(wall-clock guard of 11 s exceeded)"));
}

TEST_F(Sequencing, stoppedClockCancelsTheGoal)
{
  resetAndSend();
  worldStep();
  pollFor(kClockStallTimeout - 0.1);
  EXPECT_EQ(count(Kind::kCancelGoal), 0u);
  pollFor(0.2);
  ASSERT_EQ(count(Kind::kCancelGoal), 1u);
  pollFor(2 * kPoll, outcome(false, false, "PREEMPTED"));
  ASSERT_TRUE(sequencer_->done()) << "rows up to the latest odometry are complete";
  EXPECT_TRUE(logged(LogLevel::kWarn, "(the simulated clock stopped for 5 s (wall))"));
  EXPECT_EQ(sequencer_->samples().size(), 1u);
}

TEST_F(Sequencing, goalTheControllerAbortsIsNotCancelledAndNotReached)
{
  resetAndSend();
  worldStep();
  worldStep();
  pollFor(2 * kPoll, outcome(false, false, "ABORTED", "odometry lost"));
  ASSERT_TRUE(sequencer_->done());
  EXPECT_EQ(kinds(), (std::vector<Kind>{ Kind::kCallSetPose, Kind::kSendGoal, Kind::kWriteCsv }));
  EXPECT_TRUE(logged(LogLevel::kWarn, "NOT REACHED"));
  EXPECT_TRUE(logged(LogLevel::kWarn, "(controller ended the goal as ABORTED: odometry lost)"));
  EXPECT_FALSE(sequencer_->summary().reached);
  EXPECT_TRUE(std::isnan(sequencer_->summary().time_to_reach));
  EXPECT_EQ(sequencer_->samples().size(), 2u);
}

TEST_F(Sequencing, succeededButNotReachedIsNotReached)
{
  resetAndSend();
  worldStep();
  pollFor(2 * kPoll, outcome(true, false, "SUCCEEDED"));
  ASSERT_TRUE(sequencer_->done());
  EXPECT_FALSE(sequencer_->summary().reached);
}

TEST_F(Sequencing, reachedWithoutItsTickIsWarnedAndTimedByTheResult)
{
  resetAndSend();
  worldStep();
  worldStep();
  poll(outcome(true, true, "SUCCEEDED"));
  EXPECT_FALSE(sequencer_->done()) << "waiting for the REACHED tick";
  pollFor(kFlushTimeout + 0.1, outcome(true, true, "SUCCEEDED"));
  ASSERT_TRUE(sequencer_->done());
  EXPECT_TRUE(logged(LogLevel::kWarn, "no controller_state reporting it reached within 5 s"));
  EXPECT_TRUE(sequencer_->summary().reached);
  EXPECT_EQ(sequencer_->summary().time_to_reach, kResultElapsed);
}

TEST_F(Sequencing, reachedTickAfterTheResultClosesTheRowsOnceTheirMessagesCame)
{
  resetAndSend();
  worldStep();
  poll(outcome(true, true, "SUCCEEDED"));
  // The REACHED state comes after the result, the odometry of its stamp later still.
  clock_.now_ns += kPeriod;
  publishState(ControllerStatus::kReached, 0.0, clock_.now_ns);
  recorder_.addCommand(clock_.now_ns, { 0.0, 0.0 });
  recorder_.addJoints(clock_.now_ns, { 0.0, 0.0 });
  pollFor(0.5);
  EXPECT_FALSE(sequencer_->done()) << "the REACHED tick's odometry has not arrived";
  publishOdom(0.002, 0.0, clock_.now_ns);
  poll();
  ASSERT_TRUE(sequencer_->done());
  EXPECT_FALSE(logged(LogLevel::kWarn, "did not arrive"));
  ASSERT_EQ(sequencer_->samples().size(), 2u);
  EXPECT_EQ(sequencer_->samples().back().x, 0.002);
  EXPECT_EQ(sequencer_->summary().time_to_reach, durationToSec(kPeriod));
}

TEST_F(Sequencing, unconfirmedCancelIsWarnedAndTheRowsStillWritten)
{
  resetAndSend();
  worldStep();
  clock_.now_ns += kPeriod;
  publishOdom(0.01, 0.0, clock_.now_ns);  // the last odometry, without its other messages
  pollFor(kClockStallTimeout + 0.1);
  ASSERT_EQ(count(Kind::kCancelGoal), 1u);
  pollFor(kCancelTimeout + 0.1);
  EXPECT_TRUE(logged(LogLevel::kWarn, "did not confirm the cancel within 5 s"));
  EXPECT_FALSE(sequencer_->done());
  pollFor(kFlushTimeout + 0.1);
  ASSERT_TRUE(sequencer_->done());
  EXPECT_TRUE(logged(LogLevel::kWarn, "the messages completing the rows up to 1.030000000 s did not arrive within 5 s"));
  ASSERT_EQ(sequencer_->samples().size(), 2u);
  EXPECT_EQ(sequencer_->samples().back().x, 0.01);
  EXPECT_EQ(sequencer_->samples().back().wheel_ref_right, 1.0) << "the command before it";
}

TEST_F(Sequencing, shutdownEndsTheGoalAtOnceWithItsRows)
{
  resetAndSend();
  worldStep();
  clock_.ros_ok = false;
  for (int i = 0; i < 3 && !sequencer_->done(); ++i)
  {
    poll();
  }
  ASSERT_TRUE(sequencer_->done());
  EXPECT_EQ(kinds(), (std::vector<Kind>{ Kind::kCallSetPose, Kind::kSendGoal, Kind::kCancelGoal, Kind::kWriteCsv }));
  EXPECT_TRUE(logged(LogLevel::kWarn, "(ROS shut down)"));
  EXPECT_FALSE(logged(LogLevel::kWarn, "did not confirm"));
  EXPECT_EQ(sequencer_->samples().size(), 1u);
}

TEST(StartPose, odometryAtTheStartAtRest)
{
  const Pose2D start{ 1.0, 2.0, 0.5 };
  OdomSample odom;
  odom.x = 1.0;
  odom.y = 2.0;
  odom.yaw = 0.5 + 2.0 * M_PI;
  EXPECT_TRUE(atStartAtRest(odom, start)) << "yaw compared wrapped";
  odom.x += 2.0 * kStartPositionTolerance;
  EXPECT_FALSE(atStartAtRest(odom, start));
  odom.x = 1.0;
  odom.omega = 2.0 * kRestVelocityTolerance;
  EXPECT_FALSE(atStartAtRest(odom, start));
  odom.omega = 0.0;
  odom.yaw = 0.5 + 2.0 * kStartYawTolerance;
  EXPECT_FALSE(atStartAtRest(odom, start));
}

TEST(StartPose, controllerOnTheStart)
{
  const Pose2D start{ 0.0, 0.0, 0.0 };
  StateSample state;
  state.status = ControllerStatus::kIdle;
  EXPECT_TRUE(controllerSeesStart(state, start)) << "IDLE carries no pose";
  state.status = ControllerStatus::kOdomTimeout;
  EXPECT_FALSE(controllerSeesStart(state, start));
  state.status = ControllerStatus::kActive;
  state.goal = Pose2D{ 0.3, 0.4, 1.0 };
  state.rho = 0.5;
  state.yaw_error = 1.0;
  EXPECT_TRUE(controllerSeesStart(state, start));
  state.rho = 0.5 + 2.0 * kControllerStartTolerance;
  EXPECT_FALSE(controllerSeesStart(state, start));
  state.rho = 0.5;
  state.yaw_error = 1.0 + 2.0 * kControllerStartTolerance;
  EXPECT_FALSE(controllerSeesStart(state, start));
}

}  // namespace
}  // namespace diffbot_experiments

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
