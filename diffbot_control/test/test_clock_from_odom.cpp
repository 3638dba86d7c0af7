// posture_controller_node in lockstep with ~clock_from_odom true (clock_from_odom.test): this test
// is a fake lockstep simulator that publishes the odometry of a robot at rest on the odometry
// grid, no /clock at all, and at every control tick waits for the wheel_cmd stamped with it. The
// node must not subscribe /clock, must answer every tick, must stamp what it stamps with
// ros::Time::now() (the goal it accepts, current_goal) with the odometry's time, and must follow
// the odometry's time back when it jumps back.

#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "diffbot_testing/fake_world.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/master.h"
#include "diffbot_testing/wait.h"

namespace
{

using diffbot_testing::FakeWorld;
using diffbot_testing::FakeWorldOptions;
using diffbot_testing::kNsPerSecond;
using diffbot_testing::subscribersOf;
using diffbot_testing::timeFromNs;
using diffbot_testing::waitFor;

constexpr int64_t kOdomPeriodNs = 10000000;       ///< odometry step, odom_rate 100 Hz [ns, sim]
constexpr int64_t kControlPeriodNs = 20000000;    ///< control_rate 50 Hz of the .test file [ns, sim]
constexpr int64_t kStartNs = 200 * kNsPerSecond;  ///< first timeline [ns, sim]
constexpr int64_t kJumpToNs = 100 * kNsPerSecond; ///< where the odometry's time jumps back to [ns, sim]
constexpr int kStepsPerPhase = 50;                ///< odometry steps of one phase: 0.5 s [-]
constexpr int kGoalSteps = 100;                   ///< steps within which a topic goal is accepted: 1 s [-]
constexpr double kConnectTimeout = 20.0;          ///< wall deadline for the controller to connect [s]
constexpr double kTickWait = 1.0;                 ///< wall deadline for the wheel_cmd of one tick [s]
constexpr double kPollPeriod = 0.0005;            ///< wall period of the polling loops [s]
constexpr double kGoalAheadX = 1.0;               ///< the topic goal: this far ahead of the robot [m]
constexpr char kControllerName[] = "/odomclock/posture_controller";

/// The world's odometry on the grid of kOdomPeriodNs (FakeWorldOptions' step), and no /clock.
FakeWorldOptions odometryOnlyWorld()
{
  FakeWorldOptions options;
  options.publish_clock = false;  // the odometry is the only time the controller gets
  options.start_ns = kStartNs;
  return options;
}

class ClockFromOdom : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_EQ(odometryOnlyWorld().step_ns, kOdomPeriodNs);
    world_.setHeld(true);  // a robot at rest, whatever the controller commands
    current_goal_sub_ = nh_.subscribe<geometry_msgs::PoseStamped>(
        "current_goal", 10, [this](const geometry_msgs::PoseStamped::ConstPtr& msg) { current_goals_.push_back(*msg); });
    goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("goal", 10);
    ASSERT_TRUE(waitFor(
        [&] {
          return world_.odomPublisher().getNumSubscribers() > 0 && world_.commandSubscriber().getNumPublishers() > 0 &&
                 current_goal_sub_.getNumPublishers() > 0 && goal_pub_.getNumSubscribers() > 0;
        },
        kConnectTimeout, kPollPeriod))
        << "posture_controller_node did not connect";
  }

  /// One lockstep step (FakeWorld::lockstepStep). \return false when the tick's command did not come in time
  bool step() { return world_.lockstepStep(kControlPeriodNs, kTickWait, kPollPeriod); }

  /// Runs n steps; \return the number of control ticks whose command did not come.
  int runSteps(int n) { return world_.lockstepSteps(n, kControlPeriodNs, kTickWait, kPollPeriod); }

  /// Sends a topic goal and steps until the controller announces it on current_goal.
  /// \return its stamp (the controller's ros::Time::now() when it accepted it), none when it did not
  std::optional<ros::Time> acceptedGoalStamp()
  {
    geometry_msgs::PoseStamped goal;
    goal.header.frame_id = "odom";
    goal.pose.position.x = kGoalAheadX;
    goal.pose.orientation.w = 1.0;
    const size_t before = current_goals_.size();
    goal_pub_.publish(goal);
    for (int i = 0; i < kGoalSteps && ros::ok() && current_goals_.size() == before; ++i)
    {
      step();
    }
    if (current_goals_.size() == before)
    {
      return std::nullopt;
    }
    return current_goals_.back().header.stamp;
  }

  ros::NodeHandle nh_;
  FakeWorld world_{ nh_, odometryOnlyWorld() };  ///< the fake lockstep simulator's odometry
  ros::Subscriber current_goal_sub_;
  ros::Publisher goal_pub_;
  std::vector<geometry_msgs::PoseStamped> current_goals_;
};

TEST_F(ClockFromOdom, TicksAndStampsOnTheOdometrysTimeWithoutClock)
{
  const std::optional<std::vector<std::string>> clock_subscribers = subscribersOf("/clock");
  ASSERT_TRUE(clock_subscribers) << "the master did not answer getSystemState";
  EXPECT_EQ(std::count(clock_subscribers->begin(), clock_subscribers->end(), kControllerName), 0)
      << kControllerName << " subscribes /clock";

  EXPECT_EQ(runSteps(kStepsPerPhase), 0) << "lockstep ticks missed with the odometry as the only time";
  const int64_t before_goal_ns = world_.timeNs();
  const std::optional<ros::Time> stamp = acceptedGoalStamp();
  ASSERT_TRUE(stamp) << "the topic goal was not accepted within " << kGoalSteps << " odometry steps";
  const int64_t stamp_ns = static_cast<int64_t>(stamp->toNSec());
  EXPECT_GE(stamp_ns, before_goal_ns) << "current_goal stamped " << *stamp << ", before the goal was sent";
  EXPECT_LE(stamp_ns, world_.timeNs()) << "current_goal stamped " << *stamp << ", after the last odometry";
  EXPECT_EQ(stamp_ns % kOdomPeriodNs, 0) << "current_goal stamped " << *stamp << ", off the odometry grid";
}

TEST_F(ClockFromOdom, FollowsTheOdometrysTimeBack)
{
  EXPECT_EQ(runSteps(kStepsPerPhase), 0) << "lockstep ticks missed before the jump";
  world_.setTimeNs(kJumpToNs - kOdomPeriodNs);  // the next step's odometry is stamped kJumpToNs
  EXPECT_EQ(runSteps(kStepsPerPhase), 0) << "lockstep ticks missed after the odometry's time jumped back";
  const std::optional<ros::Time> stamp = acceptedGoalStamp();
  ASSERT_TRUE(stamp) << "the topic goal was not accepted after the jump";
  EXPECT_LT(static_cast<int64_t>(stamp->toNSec()), kStartNs)
      << "current_goal stamped " << *stamp << ": the controller's time did not follow the odometry back to "
      << timeFromNs(kJumpToNs);
  EXPECT_GE(static_cast<int64_t>(stamp->toNSec()), kJumpToNs) << "current_goal stamped " << *stamp;
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("test_clock_from_odom")
