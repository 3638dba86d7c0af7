// Output rates of diffbot.launch measured on the header stamps (sim time): odom and joint_states
// at odom_rate, wheel_cmd at control_rate, on average over a sim-time window and interval by
// interval. This is the interval check that hztest's check_intervals cannot do under sim time:
// hztest takes the ROS time at arrival, which moves in /clock steps of 1 / odom_rate and arrives on
// its own connection, so it sees intervals of 0 and of two periods between messages that the
// simulator stamped exactly one period apart.

#include <diffbot_msgs/WheelVelocities.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <algorithm>
#include <mutex>
#include <string>
#include <vector>

#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"

namespace
{
constexpr double kWindow = 5.0;              ///< measurement window [s, sim]
constexpr double kWallTimeout = 60.0;        ///< deadline of the window [s, wall]
constexpr double kRateTolerance = 0.02;      ///< relative error of the average rate [-]
constexpr double kMinIntervalPeriods = 0.5;  ///< smallest accepted interval [periods]
constexpr double kMaxIntervalPeriods = 1.5;  ///< largest accepted interval (no period skipped) [periods]

/// Header stamps of one topic.
template <typename Msg>
class Stamps
{
public:
  Stamps(ros::NodeHandle& nh, const std::string& topic)
  {
    sub_ = nh.subscribe<Msg>(topic, 1000, [this](const typename Msg::ConstPtr& msg) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++received_;
      if (recording_)
      {
        stamps_.push_back(msg->header.stamp.toSec());
      }
    });
  }
  /// True once a message came through the connection. A latched topic (odom in lockstep) hands a
  /// subscriber that connects while it publishes the same message twice (roscpp enqueues the
  /// latched copy after the live one), both first: recording starts after the first message.
  bool connected()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_ > 0;
  }
  void record(bool on)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    recording_ = on;
  }
  std::vector<double> stamps()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return stamps_;
  }

private:
  ros::Subscriber sub_;
  std::mutex mutex_;
  bool recording_ = false;
  std::size_t received_ = 0;
  std::vector<double> stamps_;
};

void checkRate(const std::string& topic, const std::vector<double>& stamps, double rate)
{
  SCOPED_TRACE(topic);
  ASSERT_GE(stamps.size(), 2u);
  const double period = 1.0 / rate;
  const double measured = (stamps.size() - 1) / (stamps.back() - stamps.front());
  EXPECT_NEAR(measured, rate, kRateTolerance * rate);
  double min_interval = stamps[1] - stamps[0];
  double max_interval = min_interval;
  for (size_t i = 1; i < stamps.size(); ++i)
  {
    const double interval = stamps[i] - stamps[i - 1];
    min_interval = std::min(min_interval, interval);
    max_interval = std::max(max_interval, interval);
  }
  EXPECT_GE(min_interval, kMinIntervalPeriods * period);
  EXPECT_LE(max_interval, kMaxIntervalPeriods * period);
}

TEST(Rates, HeaderStampsAtTheConfiguredRates)
{
  ros::NodeHandle nh;
  double odom_rate = 0.0;
  double control_rate = 0.0;
  ASSERT_TRUE(nh.getParam("odom_rate", odom_rate));
  ASSERT_TRUE(nh.getParam("control_rate", control_rate));
  Stamps<nav_msgs::Odometry> odom(nh, "odom");
  Stamps<sensor_msgs::JointState> joints(nh, "joint_states");
  Stamps<diffbot_msgs::WheelVelocities> wheels(nh, "wheel_cmd");
  diffbot_testing::Latest<diffbot_msgs::WheelVelocities> first(nh, "wheel_cmd");
  ASSERT_TRUE(first.waitForCount(1, diffbot_testing::kStartupTimeout)) << "no wheel_cmd: controller not running";
  ASSERT_TRUE(diffbot_testing::waitFor([&] { return odom.connected() && joints.connected() && wheels.connected(); },
                                       diffbot_testing::kStartupTimeout))
      << "odom, joint_states or wheel_cmd never came through a connection";
  odom.record(true);
  joints.record(true);
  wheels.record(true);
  ASSERT_TRUE(diffbot_testing::waitForSimTime(kWindow, kWallTimeout));
  odom.record(false);
  joints.record(false);
  wheels.record(false);
  checkRate("odom", odom.stamps(), odom_rate);
  checkRate("joint_states", joints.stamps(), odom_rate);
  checkRate("wheel_cmd", wheels.stamps(), control_rate);
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("reliability_rates_test")
