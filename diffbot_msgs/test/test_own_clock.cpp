// diffbot_msgs/own_clock.h (rostest): roscpp started on wall time, put on simulated time by
// startOwnClock, and its time set by ClockFollower in the thread that takes each /clock in. No
// thread of this test serves a callback queue, so nothing else could set it.

#include <diffbot_msgs/own_clock.h>
#include <diffbot_msgs/wall_time_args.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <boost/make_shared.hpp>

namespace
{

constexpr double kDeadline = 10.0;      ///< longest wait for a condition [s, wall]
constexpr double kLook = 0.01;          ///< between two looks at a condition [s, wall]
constexpr int32_t kOtherClockSecs = 7;  ///< the other process's /clock (own_clock.test) [s]
constexpr int32_t kOwnClockSecs = 9;    ///< the /clock this process publishes [s]

/// Looks at `done` until it holds or kDeadline passes; true when it held.
template <typename Done>
bool waitFor(Done done)
{
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(kDeadline);
  while (!done() && ros::WallTime::now() < deadline)
  {
    ros::WallDuration(kLook).sleep();
  }
  return done();
}

TEST(OwnClock, StartsOnSimulatedTimeAtZero)
{
  ASSERT_TRUE(diffbot_msgs::startOwnClock()) << "the master's /use_sim_time is true";
  EXPECT_TRUE(ros::Time::isSimTime());
  EXPECT_EQ(ros::Time::now(), ros::Time(0, 0));
}

TEST(OwnClock, FollowsAnotherProcessesClockWithNoQueueServed)
{
  ros::NodeHandle nh;
  diffbot_msgs::ClockFollower follower(nh);
  EXPECT_TRUE(waitFor([] { return ros::Time::now() == ros::Time(kOtherClockSecs, 0); }))
      << "ros::Time::now() " << ros::Time::now() << " s, the other process's /clock " << kOtherClockSecs << " s";

  // A /clock of this process reaches the follower in the publishing thread: set when publish returns.
  ros::Publisher clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 1);
  ASSERT_TRUE(waitFor([&clock_pub] { return clock_pub.getNumSubscribers() > 0; })) << "the follower never connected";
  auto clock = boost::make_shared<rosgraph_msgs::Clock>();
  clock->clock = ros::Time(kOwnClockSecs, 0);
  clock_pub.publish(clock);
  EXPECT_EQ(ros::Time::now(), ros::Time(kOwnClockSecs, 0));
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  // As posture_controller_node starts: roscpp on wall time, no /clock subscription of its own.
  diffbot_msgs::WallTimeArgs args(argc, argv, diffbot_msgs::kOwnClockKey);
  ros::init(args.argc(), args.argv(), "test_own_clock");
  ros::NodeHandle nh;  // starts roscpp
  return RUN_ALL_TESTS();
}
