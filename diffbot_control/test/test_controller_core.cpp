// The controller core without ROS: goal lifecycle, status of each tick, quiet when idle, stale
// odometry, the lockstep tick grid and jumps of time, on a kinematic robot integrated here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "diffbot_control/controller_core.h"

namespace diffbot_control
{
namespace
{

constexpr int64_t kNsPerSecond = 1000000000;
constexpr char kOdomTopic[] = "/odom";
/// The paper's point A [m]: reached reversing first (seed, III.A).
constexpr double kPointAX = -0.1;
constexpr double kPointAY = 0.1;
/// Enough ticks for any of the paper's points at 50 Hz (they take under 6 s) [-].
constexpr int kMaxTicks = 1000;
/// A time well after the start of the clock, so that nothing is at zero [ns].
constexpr int64_t kStartNs = 10 * kNsPerSecond;

ControllerParams defaultParams(bool lockstep = false)
{
  ControllerParams params;  // the shipped values (test_defaults checks them against the YAML)
  params.lockstep = lockstep;
  return params;
}

/// A robot that moves exactly as commanded (unicycle, one control period per tick), sending its
/// odometry to the core at every tick.
class KinematicRobot
{
public:
  explicit KinematicRobot(ControllerCore& core) : core_(core), period_ns_(core.grid().period_ns) {}

  /// Sends the odometry of the pose at `now_ns`.
  OdometryUpdate sendOdometry(int64_t now_ns)
  {
    OdometrySample sample;
    sample.stamp_ns = now_ns;
    sample.received_ns = now_ns;
    sample.pose = pose_;
    sample.velocity = velocity_;
    return core_.addOdometry(sample);
  }

  /// Moves on with the command of a tick (zero when none was sent: the base holds the last one, and
  /// every command after a drive is a zero).
  void apply(const TickResult& result)
  {
    if (result.send_command)
    {
      velocity_ = result.command.body;
    }
    const double dt = static_cast<double>(period_ns_) * 1e-9;
    pose_.x += velocity_.v * std::cos(pose_.yaw) * dt;
    pose_.y += velocity_.v * std::sin(pose_.yaw) * dt;
    pose_.yaw += velocity_.omega * dt;
  }

  /// Odometry, tick, motion: one control period.
  TickResult step(int64_t now_ns)
  {
    sendOdometry(now_ns);
    const TickResult result = core_.tick(now_ns);
    apply(result);
    return result;
  }

  Pose2D pose_;
  BodyVelocity velocity_;

private:
  ControllerCore& core_;
  int64_t period_ns_;
};

class ControllerCoreTest : public ::testing::Test
{
protected:
  ControllerCore core_{ defaultParams(), kOdomTopic };
  KinematicRobot robot_{ core_ };
  int64_t period_ = core_.grid().period_ns;

  int64_t tickNs(int k) const { return kStartNs + k * period_; }
};

TEST(TickGrid, FloorNextAndTheTolerance)
{
  const TickGrid grid{ 20000000 };  // 50 Hz
  EXPECT_EQ(grid.floor(1019999999), 1000000000);
  EXPECT_EQ(grid.next(1000000000), 1020000000);
  EXPECT_EQ(grid.next(1019999999), 1020000000);
  EXPECT_TRUE(grid.contains(1020000000));
  EXPECT_TRUE(grid.contains(1020000000 + kTickToleranceNs));
  EXPECT_TRUE(grid.contains(1020000000 - kTickToleranceNs));
  EXPECT_FALSE(grid.contains(1020000000 + kTickToleranceNs + 1));
  EXPECT_FALSE(grid.contains(1010000000));
}

TEST(NsToSeconds, WholeSecondsPlusNanosecondsAsRosDurationDoes)
{
  EXPECT_EQ(nsToSeconds(1500000000), 1.5);
  EXPECT_EQ(nsToSeconds(0), 0.0);
  // ros::Duration(-1 ns) is sec -1, nsec 999999999.
  EXPECT_EQ(nsToSeconds(-1), -1.0 + 1e-9 * 999999999.0);
  EXPECT_EQ(nsToSeconds(3 * kNsPerSecond + 7), 3.0 + 1e-9 * 7.0);
}

TEST_F(ControllerCoreTest, NothingIsCommandedBeforeTheFirstOdometryNorWhileIdle)
{
  const TickResult before = core_.tick(tickNs(0));
  EXPECT_EQ(before.status, ControlStatus::kOdomTimeout);
  EXPECT_EQ(before.message, "waiting for the first odometry on /odom");
  EXPECT_FALSE(before.send_command);
  EXPECT_FALSE(core_.haveOdometry());
  for (int k = 1; k < 5; ++k)
  {
    const TickResult idle = robot_.step(tickNs(k));
    EXPECT_EQ(idle.status, ControlStatus::kIdle);
    EXPECT_EQ(idle.message, "no goal");
    EXPECT_FALSE(idle.send_command) << "tick " << k;
    EXPECT_FALSE(idle.has_goal);
  }
  EXPECT_FALSE(core_.commandsDue());
}

TEST_F(ControllerCoreTest, PaperPointAIsReachedReversingFirstThenOneZeroThenQuiet)
{
  robot_.step(tickNs(0));
  EXPECT_FALSE(core_.setGoal(7, { kPointAX, kPointAY, 0.0 }, tickNs(0) + period_ / 2));
  ASSERT_TRUE(core_.isActive(7));

  const TickResult first = robot_.step(tickNs(1));
  EXPECT_EQ(first.status, ControlStatus::kActive);
  EXPECT_TRUE(first.send_command);
  EXPECT_TRUE(first.drive_started);
  EXPECT_TRUE(first.feedback_due);
  EXPECT_LT(first.command.body.v, 0.0) << "the paper: for A the robot reverses first";
  EXPECT_EQ(first.goal_start_ns, tickNs(1)) << "time counts from the first tick that drives the goal";
  EXPECT_TRUE(core_.commandsDue());

  int reached_at = -1;
  for (int k = 2; k < kMaxTicks && reached_at < 0; ++k)
  {
    const TickResult result = robot_.step(tickNs(k));
    if (result.status == ControlStatus::kActive)
    {
      EXPECT_TRUE(result.send_command);
      EXPECT_FALSE(result.drive_started);
      EXPECT_TRUE(result.ended.empty());
      continue;
    }
    ASSERT_EQ(result.status, ControlStatus::kReached) << "tick " << k;
    reached_at = k;
    ASSERT_EQ(result.ended.size(), 1u);
    const GoalEnd& end = result.ended.front();
    EXPECT_EQ(end.id, 7u);
    EXPECT_EQ(end.outcome, GoalOutcome::kSucceeded);
    EXPECT_TRUE(end.measured);
    EXPECT_LT(end.position_error, core_.params().xy_tolerance);
    EXPECT_LT(std::abs(end.yaw_error), core_.params().yaw_tolerance);
    EXPECT_EQ(end.elapsed, nsToSeconds(tickNs(k) - tickNs(1)));
    EXPECT_TRUE(result.send_command) << "one zero ends the drive";
    EXPECT_EQ(result.command.body.v, 0.0);
    EXPECT_EQ(result.command.wheels.right, 0.0);
    EXPECT_FALSE(result.feedback_due);
  }
  ASSERT_GT(reached_at, 0) << "A not reached in " << kMaxTicks << " ticks";
  for (int k = reached_at + 1; k < reached_at + 10; ++k)
  {
    const TickResult held = robot_.step(tickNs(k));
    EXPECT_EQ(held.status, ControlStatus::kReached);
    EXPECT_EQ(held.message, "goal reached: holding");
    EXPECT_FALSE(held.send_command) << "quiet after the one zero";
    EXPECT_TRUE(held.ended.empty()) << "reached is reported once";
    EXPECT_TRUE(held.has_goal);
  }
  EXPECT_FALSE(core_.commandsDue());
}

TEST_F(ControllerCoreTest, NewGoalPreemptsTheDrivenOneButNotAReachedOne)
{
  robot_.step(tickNs(0));
  core_.setGoal(1, { 0.1, 0.1, 0.0 }, tickNs(0));
  robot_.step(tickNs(1));
  robot_.step(tickNs(2));
  const std::optional<GoalEnd> preempted = core_.setGoal(2, { 0.1, -0.1, 0.0 }, tickNs(2) + period_ / 2);
  ASSERT_TRUE(preempted);
  EXPECT_EQ(preempted->id, 1u);
  EXPECT_EQ(preempted->outcome, GoalOutcome::kCanceled);
  EXPECT_EQ(preempted->text, "preempted by a new goal");
  EXPECT_TRUE(preempted->measured);
  EXPECT_GT(preempted->position_error, 0.0);
  EXPECT_EQ(preempted->elapsed, nsToSeconds(tickNs(2) + period_ / 2 - tickNs(1)));
  EXPECT_TRUE(core_.isActive(2));
  EXPECT_FALSE(core_.isActive(1));
  const TickResult next = robot_.step(tickNs(3));
  EXPECT_EQ(next.goal_id, 2u);
  EXPECT_EQ(next.goal_start_ns, tickNs(3));

  int k = 4;
  while (robot_.step(tickNs(k)).status != ControlStatus::kReached && k < kMaxTicks)
  {
    ++k;
  }
  ASSERT_LT(k, kMaxTicks);
  EXPECT_FALSE(core_.setGoal(3, { 0.0, 0.0, 0.0 }, tickNs(k))) << "a reached goal ended already";
}

TEST_F(ControllerCoreTest, CancelEndsTheDrivenGoalWithOneZeroThenQuiet)
{
  robot_.step(tickNs(0));
  core_.setGoal(4, { 0.1, 0.1, 0.0 }, tickNs(0));
  robot_.step(tickNs(1));
  EXPECT_FALSE(core_.cancel(5, tickNs(1))) << "not the active goal";
  const std::optional<GoalEnd> end = core_.cancel(4, tickNs(1) + period_ / 4);
  ASSERT_TRUE(end);
  EXPECT_EQ(end->outcome, GoalOutcome::kCanceled);
  EXPECT_EQ(end->text, "canceled by the client");
  EXPECT_EQ(end->elapsed, nsToSeconds(period_ / 4));
  EXPECT_FALSE(core_.activeGoal());

  const TickResult stop = robot_.step(tickNs(2));
  EXPECT_EQ(stop.status, ControlStatus::kIdle);
  EXPECT_TRUE(stop.send_command);
  EXPECT_EQ(stop.command.body.v, 0.0);
  EXPECT_EQ(stop.command.body.omega, 0.0);
  EXPECT_FALSE(robot_.step(tickNs(3)).send_command);
  EXPECT_FALSE(core_.cancel(4, tickNs(3))) << "canceled once";
}

TEST_F(ControllerCoreTest, StaleOdometryAbortsTheGoalWithOneWarningAndOdometryThatReturnsDoesNotResumeIt)
{
  robot_.step(tickNs(0));
  core_.setGoal(1, { -0.1, -0.1, 0.0 }, tickNs(0));
  robot_.step(tickNs(1));
  // The odometry stops; the ticks go on.
  const int timeout_ticks = static_cast<int>(std::ceil(core_.params().odom_timeout * 1e9 / period_));
  int stale_at = -1;
  int warnings = 0;
  int commands = 0;
  std::vector<GoalEnd> ended;
  std::string last_message;
  for (int k = 2; k < 2 + 3 * timeout_ticks; ++k)
  {
    const TickResult result = core_.tick(tickNs(k));
    last_message = result.message;
    ended.insert(ended.end(), result.ended.begin(), result.ended.end());
    if (result.status != ControlStatus::kOdomTimeout)
    {
      EXPECT_EQ(result.status, ControlStatus::kActive);
      continue;
    }
    if (stale_at < 0)
    {
      stale_at = k;
      EXPECT_NE(result.message.find("s old (odom_timeout 0.5 s): commanding zero until it returns"), std::string::npos)
          << result.message;
      EXPECT_EQ(result.command.body.v, 0.0);
      EXPECT_FALSE(result.has_goal) << "the goal ends at this tick";
    }
    warnings += static_cast<int>(result.log.size());
    commands += result.send_command ? 1 : 0;
  }
  EXPECT_EQ(stale_at, 1 + timeout_ticks + 1) << "stale once older than odom_timeout";
  EXPECT_EQ(warnings, 0) << "the goal's end is the one warning, logged by the owner";
  EXPECT_EQ(commands, 1) << "one zero, then quiet";
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_EQ(ended.front().id, 1u);
  EXPECT_EQ(ended.front().outcome, GoalOutcome::kAborted);
  EXPECT_NE(ended.front().text.find("odometry on /odom is "), std::string::npos) << ended.front().text;
  EXPECT_NE(ended.front().text.find("the goal is not resumed when odometry returns"), std::string::npos)
      << ended.front().text;
  EXPECT_TRUE(ended.front().measured);
  EXPECT_FALSE(core_.activeGoal());
  ASSERT_TRUE(core_.lastStatus());
  EXPECT_EQ(core_.lastStatus()->status, ControlStatus::kOdomTimeout);
  EXPECT_EQ(core_.lastStatus()->message, last_message) << "the latest tick's message";

  const int back = 2 + 3 * timeout_ticks;
  const TickResult returned = robot_.step(tickNs(back));
  EXPECT_EQ(returned.status, ControlStatus::kIdle) << "the aborted goal is not resumed";
  EXPECT_FALSE(returned.send_command);
  ASSERT_EQ(returned.log.size(), 1u);
  EXPECT_EQ(returned.log.front().level, LogLevel::kInfo);
  EXPECT_EQ(returned.log.front().text, "odometry on /odom is back");
  for (int k = back + 1; k < back + timeout_ticks; ++k)
  {
    EXPECT_FALSE(robot_.step(tickNs(k)).send_command) << "tick " << k;
  }
}

TEST_F(ControllerCoreTest, StaleOdometryWithoutAGoalWarnsOnce)
{
  robot_.step(tickNs(0));
  const int timeout_ticks = static_cast<int>(std::ceil(core_.params().odom_timeout * 1e9 / period_));
  int warnings = 0;
  for (int k = 1; k < 1 + 3 * timeout_ticks; ++k)
  {
    const TickResult result = core_.tick(tickNs(k));
    warnings += static_cast<int>(result.log.size());
    EXPECT_TRUE(result.ended.empty());
  }
  EXPECT_EQ(warnings, 1);
}

TEST_F(ControllerCoreTest, AGoalIsRefusedWithoutOdometryOrWithStaleOdometry)
{
  const std::optional<std::string> none = core_.goalRefusal(tickNs(0));
  ASSERT_TRUE(none);
  EXPECT_EQ(*none, "no odometry on /odom yet: a goal is not kept for a robot that is not there (is the base running?)");
  robot_.sendOdometry(tickNs(0));
  EXPECT_FALSE(core_.goalRefusal(tickNs(0)));
  const int64_t timeout_ns = static_cast<int64_t>(core_.params().odom_timeout * 1e9);
  EXPECT_FALSE(core_.goalRefusal(tickNs(0) + timeout_ns)) << "at odom_timeout it is still fresh";
  const std::optional<std::string> stale = core_.goalRefusal(tickNs(0) + timeout_ns + period_);
  ASSERT_TRUE(stale);
  EXPECT_NE(stale->find("odometry on /odom is 0.52 s old (odom_timeout 0.5 s)"), std::string::npos) << *stale;
}

TEST_F(ControllerCoreTest, AGoalSetBeforeAnyOdometryEndsAtTheNextTickAndNothingMovesLater)
{
  core_.setGoal(3, { 0.1, 0.1, 0.0 }, tickNs(0));
  const TickResult first = core_.tick(tickNs(1));
  EXPECT_EQ(first.status, ControlStatus::kOdomTimeout);
  EXPECT_FALSE(first.send_command);
  ASSERT_EQ(first.ended.size(), 1u);
  EXPECT_EQ(first.ended.front().outcome, GoalOutcome::kAborted);
  EXPECT_EQ(first.ended.front().text, "no odometry on /odom yet");
  EXPECT_FALSE(first.ended.front().measured);
  for (int k = 2; k < 50; ++k)
  {
    const TickResult later = robot_.step(tickNs(k));
    EXPECT_EQ(later.status, ControlStatus::kIdle);
    EXPECT_FALSE(later.send_command);
  }
  EXPECT_EQ(robot_.pose_.x, 0.0);
  EXPECT_EQ(robot_.pose_.y, 0.0);
}

TEST_F(ControllerCoreTest, AGoalOfARobotThatDoesNotMoveIsAbortedAfterPatienceWithTheReason)
{
  robot_.step(tickNs(0));
  core_.setGoal(5, { 0.3, 0.1, 0.0 }, tickNs(0));
  const int patience_ticks = static_cast<int>(std::llround(core_.params().patience * 1e9 / period_));
  std::optional<GoalEnd> end;
  int k = 1;
  int ended_at = -1;
  for (; k < 3 * patience_ticks && !end; ++k)
  {
    robot_.sendOdometry(tickNs(k));  // the base ignores its commands: the pose stays
    const TickResult result = core_.tick(tickNs(k));
    if (!result.ended.empty())
    {
      end = result.ended.front();
      ended_at = k;
      EXPECT_EQ(result.status, ControlStatus::kIdle);
      EXPECT_TRUE(result.send_command) << "one zero";
      EXPECT_EQ(result.command.body.v, 0.0);
      EXPECT_EQ(result.command.body.omega, 0.0);
      EXPECT_FALSE(result.has_goal);
    }
    else
    {
      EXPECT_EQ(result.status, ControlStatus::kActive) << "tick " << k;
    }
  }
  ASSERT_TRUE(end);
  EXPECT_EQ(ended_at, 1 + patience_ticks + 1) << "the first tick more than patience after the first driven one";
  EXPECT_EQ(end->outcome, GoalOutcome::kAborted);
  EXPECT_NE(end->text.find("no progress for 5.02 s (patience 5 s)"), std::string::npos) << end->text;
  EXPECT_NE(end->text.find("base not taking commands"), std::string::npos) << end->text;
  EXPECT_FALSE(core_.activeGoal());
  robot_.sendOdometry(tickNs(k));
  EXPECT_FALSE(core_.tick(tickNs(k)).send_command) << "quiet after the zero";
}

/// The shipped parameters with turn_in_place on.
ControllerParams turnInPlaceParams()
{
  ControllerParams params = defaultParams();
  params.turn_in_place = true;
  return params;
}

TEST(ControllerCoreTurnInPlace, OnTheGoalPositionItHoldsThePositionAndTurnsToTheHeading)
{
  ControllerCore core(turnInPlaceParams(), kOdomTopic);
  KinematicRobot robot(core);
  robot.pose_ = { 0.0, 0.0, 0.75 * M_PI };  // the law's slowest start: on the goal, turned 135 deg
  robot.step(kStartNs);
  core.setGoal(1, { 0.0, 0.0, 0.0 }, kStartNs);
  const int64_t period = core.grid().period_ns;
  std::optional<GoalEnd> end;
  int k = 1;
  for (; k < kMaxTicks && !end; ++k)
  {
    const TickResult result = robot.step(kStartNs + k * period);
    if (!result.ended.empty())
    {
      end = result.ended.front();
      break;
    }
    ASSERT_EQ(result.status, ControlStatus::kActive);
    EXPECT_EQ(result.message, "turning in place to the goal heading");
    EXPECT_EQ(result.command.body.v, 0.0) << "tick " << k;
    EXPECT_LE(std::abs(result.command.wheels.right), core.params().limits.max_wheel_speed * (1.0 + 1e-12));
    EXPECT_NEAR(result.command.wheels.right, -result.command.wheels.left, 1e-12) << "a turn on the spot";
  }
  ASSERT_TRUE(end);
  EXPECT_EQ(end->outcome, GoalOutcome::kSucceeded);
  EXPECT_EQ(robot.pose_.x, 0.0);
  EXPECT_EQ(robot.pose_.y, 0.0);
  EXPECT_LT(std::abs(end->yaw_error), core.params().yaw_tolerance);
  // 2.36 rad at the wheel-speed limit (6 rad/s: 2.48 rad/s on the spot), then the P turn's tail.
  EXPECT_LT(end->elapsed, 2.0);
}

TEST(ControllerCoreTurnInPlace, FromAfarTheLawDrivesUntilRhoIsInsideTheTolerance)
{
  ControllerCore with(turnInPlaceParams(), kOdomTopic);
  ControllerCore without(defaultParams(), kOdomTopic);
  KinematicRobot a(with);
  KinematicRobot b(without);
  a.step(kStartNs);
  b.step(kStartNs);
  const Pose2D goal{ kPointAX, kPointAY, 0.0 };
  with.setGoal(1, goal, kStartNs);
  without.setGoal(1, goal, kStartNs);
  const int64_t period = with.grid().period_ns;
  int turning_from = -1;
  for (int k = 1; k < kMaxTicks; ++k)
  {
    const TickResult ra = a.step(kStartNs + k * period);
    const TickResult rb = b.step(kStartNs + k * period);
    if (!ra.ended.empty())
    {
      EXPECT_EQ(ra.ended.front().outcome, GoalOutcome::kSucceeded);
      break;
    }
    if (ra.message == "turning in place to the goal heading")
    {
      if (turning_from < 0)
      {
        turning_from = k;
        EXPECT_LT(ra.errors.rho, kTurnInPlaceLatchFraction * with.params().xy_tolerance);
      }
      EXPECT_EQ(ra.command.body.v, 0.0);
      continue;
    }
    ASSERT_LT(turning_from, 0) << "latched: the law does not come back at tick " << k;
    EXPECT_EQ(ra.command.body.v, rb.command.body.v) << "tick " << k << ": the paper's law until the latch";
    EXPECT_EQ(ra.command.body.omega, rb.command.body.omega) << "tick " << k;
  }
  EXPECT_GT(turning_from, 0) << "never latched";
}

TEST_F(ControllerCoreTest, PatienceCountsOnTheNewTimelineAfterTimeJumpsBack)
{
  // A blocked robot driven on a timeline 100 s ahead for half its patience, then a simulator reset:
  // the clock goes back by 100 s, and the patience is counted again from the new timeline's first tick.
  const int64_t ahead_ns = 100 * kNsPerSecond;
  const int patience_ticks = static_cast<int>(std::llround(core_.params().patience * 1e9 / period_));
  robot_.sendOdometry(ahead_ns + tickNs(0));
  core_.setGoal(8, { 0.3, 0.1, 0.0 }, ahead_ns + tickNs(0));
  for (int k = 1; k < patience_ticks / 2; ++k)
  {
    robot_.sendOdometry(ahead_ns + tickNs(k));
    ASSERT_TRUE(core_.tick(ahead_ns + tickNs(k)).ended.empty());
  }
  ASSERT_TRUE(robot_.sendOdometry(tickNs(0)).time_jumped_back);
  int aborted_at = -1;
  for (int k = 0; k < 2 * patience_ticks && aborted_at < 0; ++k)
  {
    robot_.sendOdometry(tickNs(k));
    if (!core_.tick(tickNs(k)).ended.empty())
    {
      aborted_at = k;
    }
  }
  EXPECT_EQ(aborted_at, patience_ticks + 1) << "the patience starts again at the first tick after the jump";
}

TEST_F(ControllerCoreTest, OdometryAgesFromItsStampWhenTheClockLagsBehindIt)
{
  OdometrySample sample;
  sample.stamp_ns = tickNs(100);
  sample.received_ns = tickNs(0);  // the clock is 2 s behind the odometry's stamp
  core_.addOdometry(sample);
  EXPECT_EQ(core_.odometryReceivedNs(), tickNs(100));
  EXPECT_EQ(core_.tick(tickNs(100)).status, ControlStatus::kIdle);
  sample.received_ns = 0;  // a clock that has not started
  core_.addOdometry(sample);
  EXPECT_EQ(core_.odometryReceivedNs(), tickNs(100));
}

TEST_F(ControllerCoreTest, NonFiniteVelocitiesOfTheOdometryAreTakenAsZero)
{
  OdometrySample sample;
  sample.stamp_ns = tickNs(0);
  sample.received_ns = tickNs(0);
  sample.velocity = { std::nan(""), INFINITY };
  core_.addOdometry(sample);
  // Already at the goal: with the velocities taken as 0 the goal is reached at once.
  core_.setGoal(1, { 0.0, 0.0, 0.0 }, tickNs(0));
  const TickResult result = core_.tick(tickNs(1));
  EXPECT_EQ(result.status, ControlStatus::kReached);
}

TEST_F(ControllerCoreTest, TuningIsValidatedAndTheOldValuesStayOnError)
{
  const ControllerParams before = core_.params();
  const std::string error = core_.setTuning({ -1.0, 6.0, 2.0 }, 0.005, 0.02, 6.0);
  EXPECT_NE(error.find("K1"), std::string::npos) << error;
  EXPECT_NE(error.find("-1"), std::string::npos) << error;
  EXPECT_EQ(core_.params().gains.k1, before.gains.k1);

  robot_.step(tickNs(0));
  core_.setGoal(1, { 0.1, 0.1, 0.0 }, tickNs(0));
  const double v_before = core_.tick(tickNs(1)).command.body.v;
  EXPECT_EQ(core_.setTuning({ 2.0 * before.gains.k1, before.gains.k2, before.gains.k3 }, 0.01, 0.03, 5.0), "");
  EXPECT_EQ(core_.params().xy_tolerance, 0.01);
  EXPECT_EQ(core_.params().yaw_tolerance, 0.03);
  EXPECT_EQ(core_.params().limits.max_wheel_speed, 5.0);
  const TickResult after = core_.tick(tickNs(2));
  EXPECT_NE(after.command.body.v, v_before) << "the law runs with the new K1";
}

TEST_F(ControllerCoreTest, NonFiniteCommandIsReplacedByZero)
{
  // v = K1 rho is finite (1e307 m/s), but v / r overflows to inf and the limit's scale 0 times inf
  // is NaN: the wheel speeds are not finite.
  ASSERT_EQ(core_.setTuning({ 1e304, 6.0, 2.0 }, 0.005, 0.02, 6.0), "");
  robot_.step(tickNs(0));
  core_.setGoal(1, { 1000.0, 0.0, 0.0 }, tickNs(0));
  const TickResult result = core_.tick(tickNs(1));
  EXPECT_TRUE(result.command_replaced);
  EXPECT_TRUE(result.send_command);
  EXPECT_EQ(result.command.body.v, 0.0);
  EXPECT_EQ(result.command.wheels.left, 0.0);
}

class LockstepCoreTest : public ::testing::Test
{
protected:
  ControllerCore lockstep_{ defaultParams(true), kOdomTopic };
  KinematicRobot robot_{ lockstep_ };
  int64_t period_ = lockstep_.grid().period_ns;

  int64_t tickNs(int k) const { return kStartNs + k * period_; }
};

TEST_F(LockstepCoreTest, OdometryOnTheGridDrivesEachTickOnceAndIdleTicksCommand)
{
  EXPECT_TRUE(robot_.sendOdometry(tickNs(0)).tick_due);
  const TickResult idle = lockstep_.tick(tickNs(0));
  EXPECT_EQ(idle.status, ControlStatus::kIdle);
  EXPECT_TRUE(idle.send_command) << "lockstep: a command at every tick";
  EXPECT_TRUE(lockstep_.commandsDue());
  EXPECT_FALSE(robot_.sendOdometry(tickNs(0)).tick_due) << "the same tick twice";
  EXPECT_FALSE(robot_.sendOdometry(tickNs(0) + period_ / 2).tick_due) << "between ticks";
  EXPECT_TRUE(robot_.sendOdometry(tickNs(1) + kTickToleranceNs).tick_due) << "within the tolerance";
  EXPECT_FALSE(robot_.sendOdometry(tickNs(1) + 2 * kTickToleranceNs).tick_due);
}

TEST_F(LockstepCoreTest, ClockCheckIsArmedNoLaterThanTheFirstTickThatReports)
{
  // The controllers' timer sleeps until nextLockstepCheckNs(): it must never pass a tick at which
  // lockstepClockTick() would report, and need not wake at every tick while the odometry is in time.
  EXPECT_EQ(lockstep_.nextLockstepCheckNs(tickNs(0)), tickNs(1)) << "before any odometry: every tick";
  ASSERT_TRUE(robot_.sendOdometry(tickNs(1)).tick_due);
  lockstep_.tick(tickNs(1));
  int first_report = -1;
  for (int k = 2; k < 1000 && first_report < 0; ++k)
  {
    ControllerCore probe = lockstep_;  // a report changes the core: each tick on a copy
    if (probe.lockstepClockTick(tickNs(k)))
    {
      first_report = k;
    }
  }
  ASSERT_GT(first_report, 3);
  const int64_t armed = lockstep_.nextLockstepCheckNs(tickNs(1));
  EXPECT_LE(armed, tickNs(first_report)) << "armed past the first report";
  EXPECT_GE(armed, tickNs(first_report - 1)) << "armed for ticks that cannot report";
  EXPECT_EQ(lockstep_.nextLockstepCheckNs(armed), tickNs(first_report)) << "an early check is followed by the real one";
  EXPECT_EQ(lockstep_.nextLockstepCheckNs(tickNs(first_report)), tickNs(first_report + 1))
      << "stale odometry: every tick";
  ASSERT_TRUE(robot_.sendOdometry(tickNs(2)).tick_due);
  EXPECT_GT(lockstep_.nextLockstepCheckNs(tickNs(2)), armed) << "newer odometry moves the check on";
}

TEST_F(LockstepCoreTest, ClockReportsMissingOrLateOdometryWithoutTakingTheTick)
{
  const std::optional<TickResult> none_yet = lockstep_.lockstepClockTick(tickNs(0));
  ASSERT_TRUE(none_yet);
  EXPECT_EQ(none_yet->status, ControlStatus::kOdomTimeout);
  EXPECT_FALSE(none_yet->send_command);
  EXPECT_TRUE(none_yet->log.empty()) << "no warning before any odometry came";
  EXPECT_NE(none_yet->message.find("no odometry yet on /odom"), std::string::npos);

  ASSERT_TRUE(robot_.sendOdometry(tickNs(1)).tick_due);
  lockstep_.tick(tickNs(1));
  EXPECT_FALSE(lockstep_.lockstepClockTick(tickNs(2))) << "odometry a tick behind the clock is in time";

  const int late = 1 + static_cast<int>(std::ceil(lockstep_.params().odom_timeout * 1e9 / period_)) + 1;
  const std::optional<TickResult> report = lockstep_.lockstepClockTick(tickNs(late));
  ASSERT_TRUE(report);
  EXPECT_EQ(report->status, ControlStatus::kOdomTimeout);
  EXPECT_FALSE(report->send_command);
  EXPECT_FALSE(report->has_goal);
  ASSERT_EQ(report->log.size(), 1u);
  EXPECT_EQ(report->log.front().level, LogLevel::kWarn);
  EXPECT_NE(report->message.find("behind the clock"), std::string::npos) << report->message;
  ASSERT_TRUE(lockstep_.lockstepClockTick(tickNs(late + 1)));
  EXPECT_TRUE(lockstep_.lockstepClockTick(tickNs(late + 1))->log.empty()) << "warned once";

  // The odometry of the next tick still drives it: the clock took no tick.
  EXPECT_TRUE(robot_.sendOdometry(tickNs(2)).tick_due);
  EXPECT_EQ(lockstep_.tick(tickNs(2)).status, ControlStatus::kIdle);
}

TEST_F(LockstepCoreTest, ClockReportingLateOdometryAbortsTheGoalBeingDriven)
{
  ASSERT_TRUE(robot_.sendOdometry(tickNs(0)).tick_due);
  lockstep_.tick(tickNs(0));
  lockstep_.setGoal(2, { 0.1, 0.1, 0.0 }, tickNs(0));
  ASSERT_TRUE(robot_.sendOdometry(tickNs(1)).tick_due);
  ASSERT_EQ(lockstep_.tick(tickNs(1)).status, ControlStatus::kActive);
  const int late = 1 + static_cast<int>(std::ceil(lockstep_.params().odom_timeout * 1e9 / period_)) + 1;
  const std::optional<TickResult> report = lockstep_.lockstepClockTick(tickNs(late));
  ASSERT_TRUE(report);
  EXPECT_FALSE(report->send_command);
  EXPECT_TRUE(report->log.empty()) << "the goal's end is the one warning";
  ASSERT_EQ(report->ended.size(), 1u);
  EXPECT_EQ(report->ended.front().outcome, GoalOutcome::kAborted);
  EXPECT_NE(report->ended.front().text.find("behind the clock"), std::string::npos) << report->ended.front().text;
  EXPECT_FALSE(lockstep_.activeGoal());
  ASSERT_TRUE(lockstep_.lockstepClockTick(tickNs(late + 1)));
  EXPECT_TRUE(lockstep_.lockstepClockTick(tickNs(late + 1))->log.empty()) << "no warning after the goal's end";
  EXPECT_TRUE(robot_.sendOdometry(tickNs(2)).tick_due);
  EXPECT_EQ(lockstep_.tick(tickNs(2)).status, ControlStatus::kIdle) << "not resumed";
}

TEST_F(LockstepCoreTest, TimeJumpingBackRestartsTheTicksOnTheNewTimeline)
{
  const int64_t far = 100 * kNsPerSecond;
  ASSERT_TRUE(robot_.sendOdometry(far).tick_due);
  lockstep_.tick(far);
  const OdometryUpdate small_step_back = robot_.sendOdometry(far - period_);
  EXPECT_FALSE(small_step_back.time_jumped_back) << "one period back is not a jump";
  const OdometryUpdate jump = robot_.sendOdometry(kNsPerSecond);
  EXPECT_TRUE(jump.time_jumped_back);
  ASSERT_EQ(jump.log.size(), 1u);
  EXPECT_EQ(jump.log.front().text, "time jumped back from 99.980 s to 1.000 s: restarting the control ticks");
  EXPECT_TRUE(jump.tick_due) << "the first tick of the new timeline";
}

TEST(ControllerCoreClock, OutsideLockstepTheClockTicksAndLockstepClockTickIsNothing)
{
  ControllerCore core(defaultParams(false), kOdomTopic);
  EXPECT_FALSE(core.lockstepClockTick(kStartNs));
  OdometrySample sample;
  sample.stamp_ns = kStartNs;
  EXPECT_FALSE(core.addOdometry(sample).tick_due) << "outside lockstep the timer drives the ticks";
}

}  // namespace
}  // namespace diffbot_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
