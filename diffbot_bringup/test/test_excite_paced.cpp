// excite_driver paced on the clock with cmd_vel output inside a box (excite_paced.test): waits,
// with a wall deadline, for the driver to close its bag, then checks what the bag holds.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <geometry_msgs/Twist.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>

#include "diffbot_identification/excitation.h"
#include "excite_bag.h"

namespace
{
/// An effort within this fraction of r F_max counts as saturated [-].
constexpr double kEffortTolerance = 1.0e-9;
/// Poll period of the wait for the bag [s, wall].
constexpr double kPollPeriod = 0.1;
/// Fewest cmd_vel per profile tick: the timer at 50 Hz of the clock may skip a few under load [-].
constexpr double kMinCommandFraction = 0.9;

TEST(ExcitePaced, DrivesTheProfileInTheBoxAndClosesTheBag)
{
  ros::NodeHandle pnh("~");
  std::string config;
  std::string bag_path;
  double box = 0.0;
  double timeout = 90.0;
  ASSERT_TRUE(pnh.getParam("config", config));
  ASSERT_TRUE(pnh.getParam("bag", bag_path));
  ASSERT_TRUE(pnh.getParam("box", box));
  pnh.getParam("timeout", timeout);
  diffbot_sim::RobotFile robot;
  ASSERT_EQ("", diffbot_sim::loadRobotFile(config, robot));
  diffbot_identification::ExcitationOptions options;
  options.box_half_size = box;
  const diffbot_identification::ExcitationProfile profile(robot, options);

  // The driver writes <bag>.active and renames it once closed: wait for the name.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (!std::filesystem::exists(bag_path) && ros::WallTime::now() < deadline)
  {
    ros::WallDuration(kPollPeriod).sleep();
  }
  ASSERT_TRUE(std::filesystem::exists(bag_path)) << "no closed bag " << bag_path << " after " << timeout << " s";
  EXPECT_FALSE(std::filesystem::exists(bag_path + ".active"));

  rosbag::Bag bag;
  ASSERT_NO_THROW(bag.open(bag_path, rosbag::bagmode::Read));
  const diffbot_testing::ExciteBagSummary summary = diffbot_testing::summarizeExciteBag(bag);
  geometry_msgs::Twist last;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/cmd_vel")))
  {
    last = *m.instantiate<geometry_msgs::Twist>();
  }
  bag.close();

  EXPECT_EQ((std::set<std::string>{ "/cmd_vel", "/odom", "/joint_states" }), summary.topics());
  const double ticks = profile.duration() / options.control_period;
  EXPECT_GE(static_cast<double>(summary.counts.at("/cmd_vel")), kMinCommandFraction * ticks);
  EXPECT_EQ(0.0, last.linear.x);
  EXPECT_EQ(0.0, last.angular.z);
  EXPECT_EQ(0u, summary.malformed_joint_states);
  EXPECT_LE(summary.max_abs_x, box);
  EXPECT_LE(summary.max_abs_y, box);
  const double limit = robot.params.wheel_radius * robot.params.max_traction_force;
  for (int i = 0; i < 2; ++i)
  {
    EXPECT_NEAR(limit, summary.max_effort[i], kEffortTolerance * limit) << "joint " << i;
    EXPECT_NEAR(-limit, summary.min_effort[i], kEffortTolerance * limit) << "joint " << i;
  }
  std::printf("paced excitation of %s: %zu cmd_vel, %zu odom, reach %.3f m (box %.3f m)\n", config.c_str(),
              summary.counts.at("/cmd_vel"), summary.counts.at("/odom"), std::max(summary.max_abs_x, summary.max_abs_y),
              box);
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "excite_paced_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
