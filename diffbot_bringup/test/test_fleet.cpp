// A fleet in one simulator (fleet.launch): every robot has its own topics, TF frames and services,
// and every robot reaches the goal fleet_goals sent it. In lockstep, robots with the same goal give
// the same result to the last bit, and the same as the single robot of the four-point experiment.
//
// Private parameters: ~robots (fleet size), ~robot_prefix (default robot_), ~results_file
// (written by fleet_goals), ~identical (lockstep: equal results per goal).

#include <diffbot_msgs/SetPose.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"
#include "scenario_csv.h"

namespace
{

using diffbot_testing::kStartupTimeout;
using diffbot_testing::Latest;
using diffbot_testing::waitFor;

/// Wall-clock deadline for fleet_goals' results (start-up and every goal) [s].
constexpr double kResultsTimeout = 150.0;
/// A teleported robot must show its new pose in odometry within this [s, wall].
constexpr double kSetPoseTimeout = 10.0;
/// Tolerance of the teleported pose read back from odometry [m].
constexpr double kPoseTolerance = 1e-9;
/// How far the first robot may move meanwhile: it holds its reached goal, settling [m].
constexpr double kOtherRobotTolerance = 1e-3;
/// Where set_pose puts the last robot [m, m, rad]: away from every goal.
constexpr double kTeleportX = 1.5;
constexpr double kTeleportY = -2.5;
constexpr double kTeleportYaw = 0.75;
/// Time to reach of the four-point goals in lockstep (summary.csv of four_points.launch) [s, sim].
const std::map<std::string, double> kFourPointTimes = { { "A", 5.56 }, { "B", 3.3 }, { "C", 3.3 }, { "D", 5.56 } };
/// Tolerance of a time compared with kFourPointTimes: whole control periods, printed rounded [s].
constexpr double kTimeTolerance = 1e-6;

class Fleet : public testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ros::NodeHandle private_nh("~");
    private_nh.param("robots", robots_, 0);
    private_nh.param<std::string>("robot_prefix", prefix_, "robot_");
    private_nh.param<std::string>("results_file", results_file_, "");
    private_nh.param("identical", identical_, false);
  }

  std::string robot(int i) const { return prefix_ + std::to_string(i); }

  static inline int robots_ = 0;
  static inline std::string prefix_;
  static inline std::string results_file_;
  static inline bool identical_ = false;
  ros::NodeHandle nh_;  // the fleet's namespace
};

TEST_F(Fleet, everyRobotHasItsOwnOdometryAndFrames)
{
  ASSERT_GE(robots_, 2);
  std::vector<std::unique_ptr<Latest<nav_msgs::Odometry>>> odom;
  for (int i = 0; i < robots_; ++i)
  {
    odom.push_back(std::make_unique<Latest<nav_msgs::Odometry>>(nh_, robot(i) + "/odom"));
  }
  ASSERT_TRUE(waitFor(
      [&] {
        for (const auto& o : odom)
        {
          if (o->count() == 0)
          {
            return false;
          }
        }
        return true;
      },
      kStartupTimeout))
      << "not every robot publishes " << nh_.resolveName(robot(0)) << "/odom ...";
  for (int i = 0; i < robots_; ++i)
  {
    EXPECT_EQ(odom[i]->get()->header.frame_id, robot(i) + "/odom");
    EXPECT_EQ(odom[i]->get()->child_frame_id, robot(i) + "/base_link");
  }
}

TEST_F(Fleet, tfHoldsEveryRobot)
{
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  for (int i = 0; i < robots_; ++i)
  {
    EXPECT_TRUE(waitFor([&] { return buffer.canTransform(robot(i) + "/odom", robot(i) + "/base_link", ros::Time()); },
                        kStartupTimeout))
        << "no TF " << robot(i) << "/odom -> " << robot(i) << "/base_link";
  }
}

TEST_F(Fleet, everyRobotReachesItsGoal)
{
  ASSERT_FALSE(results_file_.empty());
  ASSERT_TRUE(waitFor([&] { return std::filesystem::exists(results_file_); }, kResultsTimeout))
      << "fleet_goals wrote no " << results_file_;
  const diffbot_testing::CsvTable table = diffbot_testing::readCsv(results_file_);
  ASSERT_TRUE(table.ok);
  ASSERT_EQ(table.rows.size(), static_cast<size_t>(robots_));
  const int goal = diffbot_testing::columnIndex(table, "goal");
  const int reached = diffbot_testing::columnIndex(table, "reached");
  const int error = diffbot_testing::columnIndex(table, "position_error");
  const int elapsed = diffbot_testing::columnIndex(table, "elapsed");
  ASSERT_GE(std::min({ goal, reached, error, elapsed }), 0) << table.header_line;
  std::map<std::string, std::vector<std::string>> first_of_goal;  // goal -> its first robot's row
  for (const auto& row : table.rows)
  {
    EXPECT_EQ(row[reached], "1") << row.front() << " did not reach goal " << row[goal];
    if (!identical_)
    {
      continue;
    }
    double time = 0.0;
    ASSERT_TRUE(diffbot_testing::parseNumber(row[elapsed], time)) << row[elapsed];
    ASSERT_EQ(kFourPointTimes.count(row[goal]), 1u) << row[goal];
    EXPECT_NEAR(time, kFourPointTimes.at(row[goal]), kTimeTolerance) << row.front() << ", goal " << row[goal];
    const auto first = first_of_goal.emplace(row[goal], row);
    if (!first.second)
    {
      // Lockstep: the same goal from rest gives the same result, bit for bit, whatever the robot.
      EXPECT_EQ(row[error], first.first->second[error]) << row.front() << " and " << first.first->second.front();
      EXPECT_EQ(row[elapsed], first.first->second[elapsed]) << row.front() << " and " << first.first->second.front();
    }
  }
}

TEST_F(Fleet, setPoseMovesOnlyItsOwnRobot)
{
  const std::string last = robot(robots_ - 1);
  Latest<nav_msgs::Odometry> moved(nh_, last + "/odom");
  Latest<nav_msgs::Odometry> other(nh_, robot(0) + "/odom");
  ASSERT_TRUE(moved.waitForCount(1) && other.waitForCount(1));
  const double other_x = other.get()->pose.pose.position.x;
  const double other_y = other.get()->pose.pose.position.y;

  ros::ServiceClient client = nh_.serviceClient<diffbot_msgs::SetPose>(last + "/set_pose");
  ASSERT_TRUE(client.waitForExistence(ros::Duration(kStartupTimeout)));
  diffbot_msgs::SetPose srv;
  srv.request.x = kTeleportX;
  srv.request.y = kTeleportY;
  srv.request.yaw = kTeleportYaw;
  ASSERT_TRUE(client.call(srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_TRUE(waitFor(
      [&] {
        const auto msg = moved.get();
        return std::abs(msg->pose.pose.position.x - kTeleportX) <= kPoseTolerance &&
               std::abs(msg->pose.pose.position.y - kTeleportY) <= kPoseTolerance;
      },
      kSetPoseTimeout))
      << last << " did not move to the set pose";
  const size_t seen = other.count();
  ASSERT_TRUE(other.waitForCount(seen + 1));
  EXPECT_NEAR(other.get()->pose.pose.position.x, other_x, kOtherRobotTolerance)
      << robot(0) << " moved with " << last;
  EXPECT_NEAR(other.get()->pose.pose.position.y, other_y, kOtherRobotTolerance)
      << robot(0) << " moved with " << last;
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("fleet_test")
