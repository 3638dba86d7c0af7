// posture_controller_node in lockstep while /clock lags behind /odom: the test publishes the
// odometry stamped at every 10 ms and holds /clock back by more than odom_timeout, as happens
// when a /clock message waits for a TCP retransmission on a lossy link while the odometry flows
// on (tools/two_host_test.sh, case b). The odometry has just arrived: the controller must keep
// commanding from it, not report ODOM_TIMEOUT.

#include <diffbot_msgs/ControllerState.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cstdint>
#include <map>
#include <utility>

#include "diffbot_testing/fake_world.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"

namespace
{

using diffbot_msgs::ControllerState;
using diffbot_testing::CommandInput;
using diffbot_testing::FakeWorld;
using diffbot_testing::FakeWorldOptions;
using diffbot_testing::timeFromNs;
using diffbot_testing::waitFor;

constexpr int64_t kStepNs = 10000000;    // odometry period, 100 Hz [ns]
constexpr int kSteps = 100;              // 1 s of odometry in each phase [-]
constexpr int64_t kLagNs = 600000000;    // /clock behind the odometry, > odom_timeout 0.5 s [ns]
constexpr double kWallPerStep = 0.004;   // wall time per odometry message [s]
constexpr double kStartupTimeout = 20.0; // wall deadline for connections and the first states [s]
constexpr double kSettle = 0.5;          // wall time for the last states to come back [s]
constexpr double kPollPeriod = 0.01;     // wall pause between two evaluations of a condition [s]

FakeWorldOptions worldOptions()
{
  FakeWorldOptions options;
  options.input = CommandInput::kNone;
  return options;
}

class LockstepClockLag : public ::testing::Test
{
protected:
  LockstepClockLag()
  {
    state_sub_ = nh_.subscribe("controller_state", 1000, &LockstepClockLag::stateCallback, this,
                               ros::TransportHints().tcpNoDelay());
  }

  /// The odometry of the robot at rest stamped `ns`, then a spin and the wall pause of one step.
  void publishOdom(int64_t ns)
  {
    world_.publishOdom(timeFromNs(ns));
    ros::spinOnce();
    ros::WallDuration(kWallPerStep).sleep();
  }

  void stateCallback(const ControllerState::ConstPtr& msg)
  {
    status_[static_cast<int64_t>(msg->header.stamp.toNSec())] = msg->status;
  }

  /// How many states stamped in [from, to] have the status, and how many states there are.
  std::pair<int, int> count(int64_t from, int64_t to, uint8_t status) const
  {
    int with = 0;
    int all = 0;
    for (auto it = status_.lower_bound(from); it != status_.end() && it->first <= to; ++it)
    {
      ++all;
      with += it->second == status ? 1 : 0;
    }
    return { with, all };
  }

  ros::NodeHandle nh_;
  FakeWorld world_{ nh_, worldOptions() };  ///< /clock and the odometry of a robot at rest
  ros::Subscriber state_sub_;
  std::map<int64_t, uint8_t> status_;  // controller_state by stamp [ns]
};

TEST_F(LockstepClockLag, OdometryAheadOfTheClockIsNotStale)
{
  int64_t t = 100 * 1000000000LL;  // [ns, sim]
  ASSERT_TRUE(waitFor(
      [&] {
        world_.publishClock(t);
        return world_.clockPublisher().getNumSubscribers() > 0 && world_.odomPublisher().getNumSubscribers() > 0 &&
               state_sub_.getNumPublishers() > 0;
      },
      kStartupTimeout, kPollPeriod))
      << "the controller did not connect";

  // In step: /clock and the odometry together, 1 s. Lockstep ticks come from the odometry.
  const int64_t first = t + kStepNs;
  for (int i = 0; i < kSteps; ++i)
  {
    t += kStepNs;
    world_.publishClock(t);
    publishOdom(t);
  }
  ASSERT_TRUE(waitFor([&] { return count(first, t, ControllerState::IDLE).first > kSteps / 4; }, kStartupTimeout,
                      kPollPeriod))
      << "no IDLE states in step with the clock";

  // /clock stops, then follows kLagNs behind the odometry, for another second.
  const int64_t held = t;
  for (int i = 0; i < kSteps; ++i)
  {
    t += kStepNs;
    publishOdom(t);
    if (t - held > kLagNs)
    {
      world_.publishClock(t - kLagNs);
    }
  }
  waitFor([] { return false; }, kSettle, kPollPeriod);
  const auto timeouts = count(held + kStepNs, t, ControllerState::ODOM_TIMEOUT);
  const auto idle = count(held + kStepNs, t, ControllerState::IDLE);
  EXPECT_EQ(timeouts.first, 0) << "of " << timeouts.second << " states while /clock lagged";
  EXPECT_GE(idle.first, kSteps / 2 - 1) << "of " << idle.second << " states: a lockstep tick per 20 ms";
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("test_lockstep_clock_lag")
