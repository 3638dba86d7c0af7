// Integration test of path_publisher (test/path_publisher_node.test): its time is the odometry's.
// The test feeds it a second of odometry stamps in a fraction of a second of wall time, on a
// master whose /use_sim_time is true and where no /clock runs.

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>

#include <string>
#include <vector>

#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/master.h"
#include "diffbot_testing/wait.h"

namespace
{
using diffbot_testing::Latest;
using diffbot_testing::waitFor;

constexpr double kWallTimeout = 20.0;     ///< deadline of each condition [s, wall]
constexpr int kOdomMessages = 100;        ///< one second of odometry at 100 Hz [-]
constexpr double kOdomPeriod = 0.01;      ///< between two odometry stamps [s]
constexpr double kStep = 0.01;            ///< driven between two messages, above ~min_distance [m]
constexpr double kPublishGap = 0.005;     ///< between two odometry messages sent, within its queue [s, wall]
constexpr double kStartStamp = 10.0;      ///< stamp of the first odometry [s]
/// Paths published for one second of stamps at ~publish_rate 10 Hz: at 10.0, 10.1, ... 10.9 s
/// (one fewer if the odometry at one of those stamps was dropped from its queue) [-].
constexpr size_t kExpectedPaths = 10;
constexpr double kLastPathAfter = 0.9;    ///< stamp of the last path due, after the first odometry [s]

TEST(PathPublisherNode, PublishesByOdometryStampsWithoutAClock)
{
  ros::NodeHandle nh;
  Latest<nav_msgs::Path> path{ nh, "path" };
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("odom", kOdomMessages);
  ASSERT_TRUE(waitFor([&] { return odom_pub.getNumSubscribers() > 0; }, kWallTimeout)) << "path_publisher not up";
  ASSERT_TRUE(waitFor([&] { return path.publishers() > 0; }, kWallTimeout));

  const auto clock_subscribers = diffbot_testing::subscribersOf("/clock");
  ASSERT_TRUE(clock_subscribers.has_value()) << "the master did not answer";
  const std::string node = ros::names::resolve("path_publisher");
  for (const std::string& subscriber : *clock_subscribers)
  {
    EXPECT_NE(subscriber, node) << "path_publisher subscribes /clock";
  }

  for (int i = 0; i < kOdomMessages; ++i)
  {
    nav_msgs::Odometry odom;
    odom.header.stamp = ros::Time(kStartStamp + i * kOdomPeriod);
    odom.header.frame_id = "odom";
    odom.child_frame_id = "base_link";
    odom.pose.pose.position.x = i * kStep;
    odom.pose.pose.orientation.w = 1.0;
    odom_pub.publish(odom);
    ros::WallDuration(kPublishGap).sleep();  // pacing within the node's queue, not a wait for it
  }
  // The last one due: at 10.9 s (or at the next stamp, had that odometry been dropped).
  const ros::Time last_due(kStartStamp + kLastPathAfter - 0.5 * kOdomPeriod);
  ASSERT_TRUE(waitFor([&] { return path.get() && path.get()->header.stamp >= last_due; }, kWallTimeout))
      << path.count() << " paths, none stamped from " << last_due;
  // No more than one a period of stamps, though the second of them took half a second of wall time.
  EXPECT_TRUE(path.count() == kExpectedPaths || path.count() == kExpectedPaths - 1) << path.count() << " paths";
  EXPECT_GE(path.get()->poses.size(), kExpectedPaths * 9);
  EXPECT_EQ(path.get()->header.frame_id, "odom");
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("path_publisher_node_test")
