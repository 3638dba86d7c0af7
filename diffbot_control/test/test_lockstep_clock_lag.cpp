// posture_controller_node in lockstep while /clock lags behind /odom: the test publishes the
// odometry stamped at every 10 ms and holds /clock back by more than odom_timeout, as happens
// when a /clock message waits for a TCP retransmission on a lossy link while the odometry flows
// on (tools/two_host_test.sh, case b). The odometry has just arrived: the controller must keep
// commanding from it, not report ODOM_TIMEOUT.

#include <diffbot_msgs/ControllerState.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <cmath>
#include <functional>
#include <map>
#include <vector>

namespace
{

using diffbot_msgs::ControllerState;

constexpr int64_t kStepNs = 10000000;    // odometry period, 100 Hz [ns]
constexpr int kSteps = 100;              // 1 s of odometry in each phase [-]
constexpr int64_t kLagNs = 600000000;    // /clock behind the odometry, > odom_timeout 0.5 s [ns]
constexpr double kWallPerStep = 0.004;   // wall time per odometry message [s]
constexpr double kStartupTimeout = 20.0; // wall deadline for connections and the first states [s]
constexpr double kSettle = 0.5;          // wall time for the last states to come back [s]

class LockstepClockLag : public ::testing::Test
{
protected:
  LockstepClockLag()
  {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
    state_sub_ = nh_.subscribe("controller_state", 1000, &LockstepClockLag::stateCallback, this,
                               ros::TransportHints().tcpNoDelay());
  }

  bool waitWall(const std::function<bool()>& condition, double timeout)
  {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && ros::WallTime::now() < deadline)
    {
      ros::spinOnce();
      if (condition())
      {
        return true;
      }
      ros::WallDuration(0.01).sleep();
    }
    return false;
  }

  void publishClock(int64_t ns)
  {
    rosgraph_msgs::Clock clock;
    clock.clock.fromNSec(ns);
    clock_pub_.publish(clock);
  }

  void publishOdom(int64_t ns)
  {
    nav_msgs::Odometry odom;
    odom.header.stamp.fromNSec(ns);
    odom.header.frame_id = "odom";
    odom.child_frame_id = "base_link";
    odom.pose.pose.orientation.w = 1.0;
    odom_pub_.publish(odom);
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
  ros::Publisher clock_pub_;
  ros::Publisher odom_pub_;
  ros::Subscriber state_sub_;
  std::map<int64_t, uint8_t> status_;  // controller_state by stamp [ns]
};

TEST_F(LockstepClockLag, OdometryAheadOfTheClockIsNotStale)
{
  int64_t t = 100 * 1000000000LL;  // [ns, sim]
  ASSERT_TRUE(waitWall(
      [&] {
        publishClock(t);
        return clock_pub_.getNumSubscribers() > 0 && odom_pub_.getNumSubscribers() > 0 &&
               state_sub_.getNumPublishers() > 0;
      },
      kStartupTimeout))
      << "the controller did not connect";

  // In step: /clock and the odometry together, 1 s. Lockstep ticks come from the odometry.
  const int64_t first = t + kStepNs;
  for (int i = 0; i < kSteps; ++i)
  {
    t += kStepNs;
    publishClock(t);
    publishOdom(t);
  }
  ASSERT_TRUE(waitWall([&] { return count(first, t, ControllerState::IDLE).first > kSteps / 4; }, kStartupTimeout))
      << "no IDLE states in step with the clock";

  // /clock stops, then follows kLagNs behind the odometry, for another second.
  const int64_t held = t;
  for (int i = 0; i < kSteps; ++i)
  {
    t += kStepNs;
    publishOdom(t);
    if (t - held > kLagNs)
    {
      publishClock(t - kLagNs);
    }
  }
  waitWall([] { return false; }, kSettle);
  const auto timeouts = count(held + kStepNs, t, ControllerState::ODOM_TIMEOUT);
  const auto idle = count(held + kStepNs, t, ControllerState::IDLE);
  EXPECT_EQ(timeouts.first, 0) << "of " << timeouts.second << " states while /clock lagged";
  EXPECT_GE(idle.first, kSteps / 2 - 1) << "of " << idle.second << " states: a lockstep tick per 20 ms";
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_lockstep_clock_lag");
  return RUN_ALL_TESTS();
}
