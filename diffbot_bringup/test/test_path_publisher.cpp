// Unit test of the path_publisher bookkeeping (PathAccumulator): decimation by distance and
// angle, the length cap and clearing on odometry jumps; and when a changed path is published
// (PublishSchedule). Offline gtest, no ROS master.

#include "path_publisher.h"

#include <gtest/gtest.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

namespace
{

using diffbot_bringup::PathAccumulator;
using diffbot_bringup::PathSettings;
using diffbot_bringup::PublishSchedule;
using Result = PathAccumulator::Result;

geometry_msgs::PoseStamped pose(double t, double x, double y, double yaw, const char* frame = "odom")
{
  geometry_msgs::PoseStamped p;
  p.header.frame_id = frame;
  p.header.stamp = ros::Time(t);
  p.pose.position.x = x;
  p.pose.position.y = y;
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, yaw);
  p.pose.orientation = tf2::toMsg(q);
  return p;
}

PathSettings settings()
{
  PathSettings s;
  s.min_distance = 0.01;
  s.min_angle = 0.1;
  s.max_poses = 100;
  s.jump_distance = 0.05;
  return s;
}

TEST(PathAccumulator, FirstPoseIsAppendedWithFrame)
{
  PathAccumulator acc(settings());
  EXPECT_EQ(acc.add(pose(1.0, 0.0, 0.0, 0.0, "robot1/odom")), Result::kAppended);
  ASSERT_EQ(acc.path().poses.size(), 1u);
  EXPECT_EQ(acc.path().header.frame_id, "robot1/odom");
  EXPECT_EQ(acc.path().header.stamp, ros::Time(1.0));
}

TEST(PathAccumulator, SkipsSmallMotionAppendsMoveOrTurn)
{
  PathAccumulator acc(settings());
  acc.add(pose(0.00, 0.0, 0.0, 0.0));
  EXPECT_EQ(acc.add(pose(0.01, 0.005, 0.0, 0.0)), Result::kSkipped);   // 5 mm < 10 mm
  EXPECT_EQ(acc.add(pose(0.02, 0.009, 0.0, 0.05)), Result::kSkipped);  // 9 mm, 0.05 rad
  EXPECT_EQ(acc.add(pose(0.03, 0.012, 0.0, 0.0)), Result::kAppended);  // moved 12 mm
  EXPECT_EQ(acc.add(pose(0.04, 0.012, 0.0, 0.15)), Result::kAppended);  // turned 0.15 rad in place
  EXPECT_EQ(acc.path().poses.size(), 3u);
  // The header follows every offered pose, appended or not.
  EXPECT_EQ(acc.add(pose(0.05, 0.012, 0.0, 0.16)), Result::kSkipped);
  EXPECT_EQ(acc.path().header.stamp, ros::Time(0.05));
}

TEST(PathAccumulator, TurnAcrossPiIsSmall)
{
  PathAccumulator acc(settings());
  acc.add(pose(0.0, 0.0, 0.0, 3.1));
  // 3.1 and -3.1 rad are 0.083 rad apart across +-pi: below min_angle
  EXPECT_EQ(acc.add(pose(0.1, 0.0, 0.0, -3.1)), Result::kSkipped);
  EXPECT_EQ(acc.add(pose(0.2, 0.0, 0.0, -2.9)), Result::kAppended);  // 0.283 rad
}

TEST(PathAccumulator, CapsLengthDroppingOldest)
{
  PathSettings s = settings();
  s.max_poses = 5;
  PathAccumulator acc(s);
  for (int i = 0; i < 20; ++i)
  {
    acc.add(pose(0.1 * i, 0.02 * i, 0.0, 0.0));
  }
  ASSERT_EQ(acc.path().poses.size(), 5u);
  EXPECT_DOUBLE_EQ(acc.path().poses.front().pose.position.x, 0.02 * 15);
  EXPECT_DOUBLE_EQ(acc.path().poses.back().pose.position.x, 0.02 * 19);
}

TEST(PathAccumulator, ClearsOnTeleport)
{
  PathAccumulator acc(settings());
  for (int i = 0; i < 10; ++i)
  {
    acc.add(pose(0.1 * i, -0.02 * i, 0.0, 0.0));
  }
  ASSERT_EQ(acc.path().poses.size(), 10u);
  // reset: back to the origin from x = -0.18
  EXPECT_EQ(acc.add(pose(1.0, 0.0, 0.0, 0.0)), Result::kCleared);
  ASSERT_EQ(acc.path().poses.size(), 1u);
  EXPECT_DOUBLE_EQ(acc.path().poses.front().pose.position.x, 0.0);
  EXPECT_EQ(acc.jumps(), 1u);
}

TEST(PathAccumulator, ClearsWhenTimeRunsBackwards)
{
  PathAccumulator acc(settings());
  acc.add(pose(5.0, 0.0, 0.0, 0.0));
  acc.add(pose(5.1, 0.02, 0.0, 0.0));
  EXPECT_EQ(acc.add(pose(0.5, 0.02, 0.0, 0.0)), Result::kCleared);
  EXPECT_EQ(acc.path().poses.size(), 1u);
}

TEST(PathAccumulator, ClearsWhenFrameChanges)
{
  PathAccumulator acc(settings());
  acc.add(pose(0.0, 0.0, 0.0, 0.0, "odom"));
  EXPECT_EQ(acc.add(pose(0.1, 0.0, 0.0, 0.0, "map")), Result::kCleared);
  EXPECT_EQ(acc.path().header.frame_id, "map");
}

TEST(PathAccumulator, SlowDriftIsNotAJump)
{
  // Many small steps, each below jump_distance, add up to more than jump_distance.
  PathAccumulator acc(settings());
  for (int i = 0; i <= 100; ++i)
  {
    EXPECT_NE(acc.add(pose(0.01 * i, 0.003 * i, 0.0, 0.0)), Result::kCleared);
  }
  EXPECT_EQ(acc.jumps(), 0u);
  // 3 mm steps: a pose every 4th step (12 mm > min_distance 10 mm), i = 0, 4, ..., 100
  EXPECT_EQ(acc.path().poses.size(), 26u);
}

TEST(PublishSchedule, AtMostOncePerPeriodOfStampsAndAtOnceWhenTheyRunBackwards)
{
  PublishSchedule schedule(0.1);
  EXPECT_TRUE(schedule.due(ros::Time(5.0)));   // the first
  EXPECT_FALSE(schedule.due(ros::Time(5.05)));
  EXPECT_FALSE(schedule.due(ros::Time(5.09)));
  EXPECT_TRUE(schedule.due(ros::Time(5.1)));    // a period after the last publication
  EXPECT_FALSE(schedule.due(ros::Time(5.15)));
  EXPECT_TRUE(schedule.due(ros::Time(1.0)));    // backwards: a restarted clock
  EXPECT_FALSE(schedule.due(ros::Time(1.01)));
  EXPECT_TRUE(schedule.due(ros::Time(1.2)));
}

}  // namespace

int main(int argc, char** argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
