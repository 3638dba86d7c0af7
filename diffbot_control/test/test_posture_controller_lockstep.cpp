// posture_controller_node in lockstep (param lockstep: true) against a fake lockstep simulator:
// this test publishes /clock and odometry of a robot at rest on the odometry grid, and at every
// control tick waits for the wheel_cmd stamped with that tick before moving the clock on, as
// diffbot_sim_node does with lockstep: true. Then the clock and the odometry jump back: the
// controller must forget the old timeline (last_tick_) so that the odometry on the new one drives
// the ticks again; without that it stays silent, because every new tick is "older" than the last.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include <cstdint>
#include <vector>

#include "diffbot_testing/fake_world.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"
#include "diffbot_testing/watch.h"

namespace
{

using diffbot_testing::FakeWorld;
using diffbot_testing::FakeWorldOptions;
using diffbot_testing::kNsPerSecond;
using diffbot_testing::LogWatch;
using diffbot_testing::timeFromNs;
using diffbot_testing::waitFor;

constexpr int64_t kOdomPeriodNs = 10000000;     ///< odometry and /clock step, odom_rate 100 Hz [ns, sim]
constexpr int64_t kControlPeriodNs = 20000000;  ///< control_rate 50 Hz of the .test file [ns, sim]
constexpr int64_t kStartNs = 200 * kNsPerSecond;  ///< first timeline [ns, sim]
constexpr int64_t kJumpToNs = 100 * kNsPerSecond; ///< where the clock jumps back to: 100 s back [ns, sim]
constexpr int kStepsPerPhase = 50;              ///< odometry steps before and after the jump: 0.5 s [-]
constexpr int kResumePeriods = 2;               ///< control must resume within this many control periods [-]
constexpr double kConnectTimeout = 20.0;        ///< wall deadline for the controller to connect [s]
constexpr double kTickWait = 1.0;               ///< wall deadline for the wheel_cmd of one tick [s]
constexpr double kLogWait = 5.0;                ///< wall deadline for a /rosout line to arrive [s]
constexpr double kPollPeriod = 0.0005;          ///< wall period of the polling loops [s]
constexpr char kControllerName[] = "/lockbot/posture_controller";
constexpr char kJumpWarning[] = "time jumped back";

FakeWorldOptions lockstepWorld()
{
  FakeWorldOptions options;
  options.start_ns = kStartNs;
  options.step_ns = kOdomPeriodNs;
  return options;
}

class LockstepJumpBack : public ::testing::Test
{
protected:
  void SetUp() override
  {
    world_.setHeld(true);  // a robot at rest, whatever the controller commands
    ASSERT_TRUE(waitFor(
        [&] {
          return world_.clockPublisher().getNumSubscribers() > 0 && world_.odomPublisher().getNumSubscribers() > 0 &&
                 world_.commandSubscriber().getNumPublishers() > 0 && log_.publishers() > 0;
        },
        kConnectTimeout, kPollPeriod))
        << "posture_controller_node did not connect";
  }

  /// One lockstep step (FakeWorld::lockstepStep). \return false when the tick's command did not come in time
  bool step() { return world_.lockstepStep(kControlPeriodNs, kTickWait, kPollPeriod); }

  /// Runs n steps; \return the number of control ticks whose command did not come.
  int runSteps(int n) { return world_.lockstepSteps(n, kControlPeriodNs, kTickWait, kPollPeriod); }

  size_t jumpWarnings() const { return log_.countAt(rosgraph_msgs::Log::WARN, { kJumpWarning }); }

  ros::NodeHandle nh_;
  FakeWorld world_{ nh_, lockstepWorld() };  ///< the fake lockstep simulator's clock and odometry
  LogWatch log_{ nh_, kControllerName };
};

TEST_F(LockstepJumpBack, OdometryDrivenTicksResumeOnTheNewTimeline)
{
  // The first timeline: every control tick gets its command, driven by the odometry.
  EXPECT_EQ(runSteps(kStepsPerPhase), 0) << "lockstep ticks missed before the jump";
  const int64_t before_jump_ns = world_.timeNs();
  ASSERT_TRUE(world_.commandedAt(before_jump_ns - before_jump_ns % kControlPeriodNs))
      << "no command at the last tick before the jump";
  EXPECT_EQ(jumpWarnings(), 0u);

  // Jump back by 100 s: the next step publishes /clock and odometry at kJumpToNs.
  world_.setTimeNs(kJumpToNs - kOdomPeriodNs);
  const size_t first_after_jump = world_.commandStamps().size();
  const int64_t resume_deadline_ns = kJumpToNs + kResumePeriods * kControlPeriodNs;
  int missed = 0;
  while (world_.timeNs() < resume_deadline_ns && ros::ok())
  {
    missed += step() ? 0 : 1;
  }
  bool resumed = false;
  std::vector<ros::Time> stamps = world_.commandStamps();
  for (size_t i = first_after_jump; i < stamps.size(); ++i)
  {
    const int64_t ns = static_cast<int64_t>(stamps[i].toNSec());
    resumed = resumed || (ns >= kJumpToNs && ns <= resume_deadline_ns);
  }
  ASSERT_TRUE(resumed) << "no wheel_cmd stamped within " << kResumePeriods
                       << " control periods after the clock jumped back to " << timeFromNs(kJumpToNs) << " ("
                       << missed << " ticks missed)";
  EXPECT_EQ(missed, 0) << "ticks missed in the first control periods after the jump";

  // Lockstep goes on on the new timeline, one command per tick, none from the old timeline.
  EXPECT_EQ(runSteps(kStepsPerPhase), 0) << "lockstep ticks missed after the jump";
  int64_t previous_ns = 0;
  stamps = world_.commandStamps();
  for (size_t i = first_after_jump; i < stamps.size(); ++i)
  {
    const int64_t ns = static_cast<int64_t>(stamps[i].toNSec());
    EXPECT_LT(ns, before_jump_ns) << "a command of the old timeline after the jump";
    EXPECT_GE(ns, kJumpToNs) << "a command stamped before the new timeline began";
    EXPECT_EQ(ns % kControlPeriodNs, 0) << "a command off the control grid: " << stamps[i];
    if (previous_ns != 0)
    {
      EXPECT_EQ(ns - previous_ns, kControlPeriodNs) << "commands not one control period apart at "
                                                     << stamps[i];
    }
    previous_ns = ns;
  }
  EXPECT_TRUE(waitFor([&] { return jumpWarnings() >= 1; }, kLogWait, kPollPeriod)) << "no warning about the jump";
  EXPECT_EQ(jumpWarnings(), 1u);
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("test_posture_controller_lockstep")
