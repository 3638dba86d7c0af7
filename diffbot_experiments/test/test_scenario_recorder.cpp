// Unit tests of the scenario runner's row recorder (include/diffbot_experiments/scenario_recorder.h):
// rows aligned by stamp whatever the order the messages arrive in, missing messages, the goal's
// first and last rows, the history kept between goals, and ROS's time arithmetic.

#include <gtest/gtest.h>
#include <ros/duration.h>
#include <ros/time.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "scenario_recorder.h"

namespace diffbot_experiments
{
namespace
{

/// One millisecond [ns].
constexpr int64_t kMs = 1000000;
/// Odometry and joint states period of the synthetic streams [ns].
constexpr int64_t kOdomPeriod = 10 * kMs;
/// Controller period of the synthetic streams [ns].
constexpr int64_t kControlPeriod = 20 * kMs;
/// Stamp of the goal's acceptance by the controller [ns].
constexpr int64_t kAccepted = 95 * kMs;
/// Time limit of the goals [s].
constexpr double kTimeLimit = 30.0;
/// Wheel geometry for rows without joint states [m].
constexpr double kWheelRadius = 0.05;
constexpr double kWheelSeparation = 0.3;
/// Tolerance of exact arithmetic [rad/s].
constexpr double kEps = 1e-12;

const Pose2D kTarget{ 1.0, 0.0, 0.0 };

OdomSample odomAt(int64_t stamp_ns, double x = 0.0, double v = 0.0)
{
  OdomSample odom;
  odom.stamp_ns = stamp_ns;
  odom.x = x;
  odom.v = v;
  return odom;
}

StateSample stateAt(int64_t stamp_ns, double rho, ControllerStatus status = ControllerStatus::kActive,
                    const Pose2D& goal = kTarget, int64_t accepted_ns = kAccepted)
{
  StateSample state;
  state.stamp_ns = stamp_ns;
  state.status = status;
  state.goal_accepted_ns = accepted_ns;
  state.goal = goal;
  state.rho = rho;
  state.alpha = rho / 2.0;
  state.delta = rho / 4.0;
  return state;
}

std::vector<std::string> rowsOf(const std::vector<Sample>& samples)
{
  std::vector<std::string> rows;
  for (const Sample& sample : samples)
  {
    rows.push_back(formatSampleRow(sample));
  }
  return rows;
}

std::vector<Sample> finish(RowRecorder& recorder)
{
  size_t from_joints = 0;
  return recorder.finishGoal(kWheelRadius, kWheelSeparation, from_joints);
}

TEST(RowRecorder, rowTakesTheLatestCommandAndStateAtOrBeforeItsStampWhateverTheArrivalOrder)
{
  RowRecorder recorder;
  recorder.beginGoal(kTarget, kTimeLimit);
  // Commands and states arrive out of order, odometry first; joint states miss one stamp.
  recorder.addOdom(odomAt(100 * kMs, 0.0));
  recorder.addOdom(odomAt(110 * kMs, 0.1, 0.5));
  recorder.addOdom(odomAt(120 * kMs, 0.2));
  recorder.addState(stateAt(120 * kMs, 0.9));
  recorder.addCommand(120 * kMs, { 3.0, 4.0 });
  recorder.addState(stateAt(100 * kMs, 1.0));
  recorder.addCommand(100 * kMs, { 1.0, 2.0 });
  recorder.addJoints(120 * kMs, { 5.0, 6.0 });
  recorder.addJoints(100 * kMs, { 7.0, 8.0 });
  recorder.flushRows(false);
  const std::vector<Sample> samples = finish(recorder);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[0].t, 0.0);
  EXPECT_EQ(samples[1].t, durationToSec(10 * kMs));
  EXPECT_EQ(samples[2].t, durationToSec(20 * kMs));
  // Row 110 ms: command and state of 100 ms.
  EXPECT_EQ(samples[1].wheel_ref_right, 1.0);
  EXPECT_EQ(samples[1].wheel_ref_left, 2.0);
  EXPECT_EQ(samples[1].rho, 1.0);
  EXPECT_EQ(samples[1].alpha, 0.5);
  EXPECT_EQ(samples[1].delta, 0.25);
  EXPECT_EQ(samples[2].wheel_ref_right, 3.0);
  EXPECT_EQ(samples[2].rho, 0.9);
  // Wheel speeds: joint states of the same stamp, else eq 2-3 of the odometry's v, omega.
  EXPECT_EQ(samples[0].wheel_right, 7.0);
  EXPECT_EQ(samples[2].wheel_left, 6.0);
  EXPECT_NEAR(samples[1].wheel_right, 0.5 / kWheelRadius, kEps);
  EXPECT_NEAR(samples[1].wheel_left, 0.5 / kWheelRadius, kEps);
}

TEST(RowRecorder, rowWaitsUntilEveryTopicReachesItsStampUnlessTheGoalIsClosing)
{
  RowRecorder recorder;
  recorder.beginGoal(kTarget, kTimeLimit);
  recorder.addOdom(odomAt(100 * kMs));
  recorder.addState(stateAt(100 * kMs, 1.0));
  recorder.addCommand(100 * kMs, { 1.0, 1.0 });
  recorder.addOdom(odomAt(110 * kMs));
  recorder.flushRows(false);
  EXPECT_EQ(recorder.rowCount(), 0u) << "no joint states of 100 ms yet";
  recorder.addJoints(100 * kMs, { 1.0, 1.0 });
  recorder.flushRows(false);
  EXPECT_EQ(recorder.rowCount(), 1u);
  recorder.addState(stateAt(110 * kMs, 0.8));
  recorder.addJoints(110 * kMs, { 1.0, 1.0 });
  recorder.flushRows(false);
  EXPECT_EQ(recorder.rowCount(), 1u) << "the command of 110 ms is missing";
  recorder.addCommand(110 * kMs, { 5.0, 5.0 });  // late, but the row of 110 ms is its
  recorder.flushRows(false);
  EXPECT_EQ(recorder.rowCount(), 2u);
  recorder.addOdom(odomAt(120 * kMs));
  recorder.setEnd(120 * kMs);
  recorder.flushRows(false);
  EXPECT_FALSE(recorder.rowsCompleteUpToEnd()) << "nothing of 120 ms but the odometry";
  recorder.flushRows(true);  // closing: row 120 with the command and state of 110 ms
  const std::vector<Sample> samples = finish(recorder);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[1].wheel_ref_right, 5.0);
  EXPECT_EQ(samples[1].rho, 0.8);
  EXPECT_EQ(samples[2].t, durationToSec(20 * kMs));
  EXPECT_EQ(samples[2].wheel_ref_right, 5.0);
  EXPECT_EQ(samples[2].rho, 0.8);
}

TEST(RowRecorder, missingCommandGivesZeroReferencesAndAStateOfNoGoalGivesNaN)
{
  RowRecorder recorder;
  recorder.beginGoal(kTarget, kTimeLimit);
  recorder.addOdom(odomAt(100 * kMs));
  recorder.addOdom(odomAt(110 * kMs));
  recorder.addState(stateAt(100 * kMs, 1.0));
  // The controller loses its odometry at 110 ms: that state carries no errors of the goal.
  recorder.addState(stateAt(110 * kMs, 0.0, ControllerStatus::kOdomTimeout));
  recorder.setEnd(110 * kMs);
  recorder.flushRows(true);
  const std::vector<Sample> samples = finish(recorder);
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[0].wheel_ref_right, 0.0) << "no wheel command at or before 100 ms";
  EXPECT_EQ(samples[0].rho, 1.0);
  EXPECT_TRUE(std::isnan(samples[1].rho));
  EXPECT_TRUE(std::isnan(samples[1].alpha));
  EXPECT_TRUE(std::isnan(samples[1].delta));
}

TEST(RowRecorder, rowsStartAtTheGoalsFirstTickAndEndAtItsReachedTick)
{
  RowRecorder recorder;
  // Before the goal: the previous goal, with the same target, accepted at kAccepted.
  recorder.addState(stateAt(60 * kMs, 0.0, ControllerStatus::kReached));
  recorder.beginGoal(kTarget, kTimeLimit);
  constexpr int64_t kAcceptedNow = 150 * kMs;
  for (int64_t t = 60 * kMs; t <= 260 * kMs; t += kOdomPeriod)
  {
    recorder.addOdom(odomAt(t));
    recorder.addCommand(t, { 1.0, 1.0 });
    recorder.addJoints(t, { 1.0, 1.0 });
    if (t < 160 * kMs)
    {
      recorder.addState(stateAt(t, 0.0, ControllerStatus::kReached));  // still the previous goal
    }
    else
    {
      const ControllerStatus status = t >= 220 * kMs ? ControllerStatus::kReached : ControllerStatus::kActive;
      recorder.addState(stateAt(t, 1.0, status, kTarget, kAcceptedNow));
    }
    recorder.flushRows(false);
  }
  ASSERT_TRUE(recorder.start().has_value());
  EXPECT_EQ(*recorder.start(), 160 * kMs) << "the previous goal's states are not this goal's ticks";
  ASSERT_TRUE(recorder.reached().has_value());
  EXPECT_EQ(*recorder.reached(), 220 * kMs);
  const std::vector<Sample> samples = finish(recorder);
  ASSERT_EQ(samples.size(), 7u) << "160, 170, ..., 220 ms";
  EXPECT_EQ(samples.front().t, 0.0);
  EXPECT_EQ(samples.back().t, durationToSec(60 * kMs));
}

TEST(RowRecorder, rowsEndAtTheTimeLimitWithoutAReachedTick)
{
  RowRecorder recorder;
  constexpr double kShortLimit = 0.05;  // [s]
  recorder.beginGoal(kTarget, kShortLimit);
  for (int64_t t = 100 * kMs; t <= 200 * kMs; t += kOdomPeriod)
  {
    recorder.addOdom(odomAt(t));
    recorder.addCommand(t, { 1.0, 1.0 });
    recorder.addJoints(t, { 1.0, 1.0 });
    recorder.addState(stateAt(t, 1.0));
  }
  recorder.flushRows(false);
  const std::vector<Sample> samples = finish(recorder);
  ASSERT_EQ(samples.size(), 6u) << "100, 110, ..., 150 ms";
  EXPECT_EQ(samples.back().t, durationToSec(50 * kMs));
}

/// Every message of a goal of 1 s: odometry and joint states at 100 Hz, controller at 50 Hz.
struct Stream
{
  std::vector<OdomSample> odom;
  std::vector<std::pair<int64_t, MeasuredWheels>> commands;
  std::vector<StateSample> states;
  std::vector<std::pair<int64_t, MeasuredWheels>> joints;
};

Stream makeStream()
{
  Stream stream;
  for (int64_t t = 100 * kMs; t <= 1100 * kMs; t += kOdomPeriod)
  {
    const double s = static_cast<double>(t) * 1e-9;
    stream.odom.push_back(odomAt(t, std::sin(s), std::cos(s) / 3.0));
    stream.joints.push_back({ t, { 2.0 * s, -s / 7.0 } });
    if ((t - 100 * kMs) % kControlPeriod == 0)
    {
      stream.commands.push_back({ t, { s / 3.0, -s } });
      stream.states.push_back(stateAt(t, 1.0 / (1.0 + s), t >= 1000 * kMs ? ControllerStatus::kReached : ControllerStatus::kActive));
    }
  }
  return stream;
}

/// Rows of a stream fed in order, a flush after each message of each topic in turn.
std::vector<std::string> rowsInOrder(const Stream& stream)
{
  RowRecorder recorder;
  recorder.beginGoal(kTarget, kTimeLimit);
  size_t c = 0;
  for (size_t i = 0; i < stream.odom.size(); ++i)
  {
    recorder.addOdom(stream.odom[i]);
    recorder.flushRows(false);
    recorder.addJoints(stream.joints[i].first, stream.joints[i].second);
    recorder.flushRows(false);
    if (c < stream.commands.size() && stream.commands[c].first == stream.odom[i].stamp_ns)
    {
      recorder.addState(stream.states[c]);
      recorder.flushRows(false);
      recorder.addCommand(stream.commands[c].first, stream.commands[c].second);
      recorder.flushRows(false);
      ++c;
    }
  }
  recorder.setEnd(*recorder.reached());
  recorder.flushRows(true);
  return rowsOf(finish(recorder));
}

/// Rows of a stream with the commands, states and joint states shuffled and given before the odometry.
std::vector<std::string> rowsShuffled(Stream stream, unsigned seed)
{
  std::mt19937 random(seed);
  std::shuffle(stream.commands.begin(), stream.commands.end(), random);
  std::shuffle(stream.states.begin(), stream.states.end(), random);
  std::shuffle(stream.joints.begin(), stream.joints.end(), random);
  RowRecorder recorder;
  recorder.beginGoal(kTarget, kTimeLimit);
  for (const auto& joints : stream.joints)
  {
    recorder.addJoints(joints.first, joints.second);
  }
  for (const StateSample& state : stream.states)
  {
    recorder.addState(state);
  }
  for (const auto& command : stream.commands)
  {
    recorder.addCommand(command.first, command.second);
  }
  for (const OdomSample& odom : stream.odom)
  {
    recorder.addOdom(odom);
  }
  recorder.flushRows(false);
  recorder.setEnd(*recorder.reached());
  recorder.flushRows(true);
  return rowsOf(finish(recorder));
}

TEST(RowRecorder, equalMessagesGiveByteIdenticalRowsWhateverTheArrivalOrder)
{
  const Stream stream = makeStream();
  const std::vector<std::string> reference = rowsInOrder(stream);
  ASSERT_EQ(reference.size(), 91u) << "100 ms to the REACHED tick at 1000 ms";
  for (const unsigned seed : { 1u, 2u, 3u })
  {
    EXPECT_EQ(rowsShuffled(stream, seed), reference) << "seed " << seed;
  }
}

TEST(RowRecorder, betweenGoalsTheLatestHistoryIsKeptForTheNextGoalsFirstTick)
{
  constexpr size_t kMessages = 150;
  const auto recorderWithHistory = [&] {
    RowRecorder recorder;
    for (size_t i = 0; i < kMessages; ++i)
    {
      const int64_t t = static_cast<int64_t>(i) * kOdomPeriod;
      recorder.addOdom(odomAt(t));
      recorder.addCommand(t, { 1.0, 1.0 });
      recorder.addJoints(t, { 1.0, 1.0 });
    }
    recorder.beginGoal(kTarget, kTimeLimit);
    return recorder;
  };
  // The goal's first tick stamped before the goal began: its odometry was kept.
  RowRecorder kept = recorderWithHistory();
  kept.addState(stateAt(120 * kOdomPeriod, 1.0));
  kept.addState(stateAt(kMessages * kOdomPeriod, 1.0));
  kept.setEnd((kMessages - 1) * kOdomPeriod);
  kept.flushRows(true);
  const std::vector<Sample> kept_rows = finish(kept);
  ASSERT_EQ(kept_rows.size(), 30u);
  EXPECT_EQ(kept_rows.front().t, 0.0);
  // A first tick older than the history: its odometry is gone, the rows start with the oldest kept.
  RowRecorder dropped = recorderWithHistory();
  dropped.addState(stateAt(10 * kOdomPeriod, 1.0));
  dropped.setEnd((kMessages - 1) * kOdomPeriod);
  dropped.flushRows(true);
  const std::vector<Sample> dropped_rows = finish(dropped);
  ASSERT_EQ(dropped_rows.size(), RowRecorder::kRecorderHistory);
  EXPECT_EQ(dropped_rows.front().t, durationToSec(40 * kOdomPeriod));
}

TEST(RowRecorder, rowsCompleteOnceOdometryAndEveryTopicReachTheEnd)
{
  RowRecorder recorder;
  recorder.beginGoal(kTarget, kTimeLimit);
  recorder.addState(stateAt(100 * kMs, 1.0));
  recorder.addCommand(100 * kMs, { 1.0, 1.0 });
  recorder.addJoints(100 * kMs, { 1.0, 1.0 });
  recorder.flushRows(false);
  EXPECT_FALSE(recorder.rowsCompleteUpToEnd()) << "no end set";
  recorder.setEnd(100 * kMs);
  EXPECT_FALSE(recorder.rowsCompleteUpToEnd()) << "no odometry yet";
  recorder.addOdom(odomAt(100 * kMs));
  EXPECT_FALSE(recorder.rowsCompleteUpToEnd()) << "odometry of the end not yet a row";
  recorder.flushRows(false);
  EXPECT_TRUE(recorder.rowsCompleteUpToEnd());
}

TEST(RowRecorder, latestMessagesAreKept)
{
  RowRecorder recorder;
  EXPECT_EQ(recorder.latestOdom(), nullptr);
  EXPECT_EQ(recorder.latestState(), nullptr);
  recorder.addOdom(odomAt(10 * kMs, 0.5));
  recorder.addOdom(odomAt(20 * kMs, 0.7));
  recorder.addState(stateAt(20 * kMs, 2.0));
  ASSERT_NE(recorder.latestOdom(), nullptr);
  EXPECT_EQ(recorder.latestOdom()->x, 0.7);
  EXPECT_EQ(recorder.odomCount(), 2u);
  ASSERT_NE(recorder.latestState(), nullptr);
  EXPECT_EQ(recorder.latestState()->rho, 2.0);
}

TEST(TimeArithmetic, sameBitsAsRosDuration)
{
  for (const int64_t ns : { int64_t{ 0 }, int64_t{ 1 }, int64_t{ 999999999 }, int64_t{ 1000000000 }, int64_t{ 3400000001 },
                            int64_t{ 5590000000 }, int64_t{ 123456789012 }, int64_t{ -1 }, int64_t{ -1500000000 } })
  {
    ros::Duration duration;
    duration.fromNSec(ns);
    EXPECT_EQ(durationToSec(ns), duration.toSec()) << ns << " ns";
  }
  for (const double s : { 30.0, 12.5, 0.1, 0.3, 2.675, 1e-9, 3.0000000005, 29.9999999996, 0.0 })
  {
    EXPECT_EQ(secToDurationNs(s), ros::Duration(s).toNSec()) << s << " s";
  }
}

TEST(TimeArithmetic, stampPrintsAsRosTime)
{
  EXPECT_EQ(formatStamp(12000000345), "12.000000345");
  ros::Time stamp;
  stamp.fromNSec(5590000000);
  std::ostringstream text;
  text << stamp;
  EXPECT_EQ(formatStamp(5590000000), text.str());
}

}  // namespace
}  // namespace diffbot_experiments

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
