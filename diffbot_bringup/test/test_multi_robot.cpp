// Two namespaced robots driven to different goals at the same time both reach theirs, and their
// topics and TF trees stay apart.

#include <actionlib/client/simple_action_client.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <memory>
#include <string>

#include "diffbot_testing/goals.h"
#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"

namespace
{
using diffbot_testing::Latest;
using diffbot_testing::waitFor;
using Client = actionlib::SimpleActionClient<diffbot_msgs::GoToPoseAction>;

constexpr double kGoalWallTimeout = 90.0;  ///< deadline for both goals [s, wall]
constexpr double kServerTimeout = 30.0;    ///< wait for the action servers [s, wall]

struct Robot
{
  std::string ns;
  double goal_x;  ///< [m]
  double goal_y;  ///< [m]
};

TEST(MultiRobot, TwoNamespacedRobotsReachDifferentGoalsAtOnce)
{
  ros::NodeHandle nh;
  double xy_tolerance = 0.0;
  double yaw_tolerance = 0.0;
  ASSERT_TRUE(nh.getParam("robot1/xy_tolerance", xy_tolerance));
  ASSERT_TRUE(nh.getParam("robot1/yaw_tolerance", yaw_tolerance));
  const Robot robots[] = { { "robot1", -0.1, 0.1 }, { "robot2", 0.1, -0.1 } };  // the paper's A and C

  std::unique_ptr<Latest<nav_msgs::Odometry>> odom[2];
  std::unique_ptr<Latest<diffbot_msgs::ControllerState>> states[2];
  std::unique_ptr<Client> clients[2];
  // Poses carried by each robot's own TF topic.
  double tf_x[2] = { NAN, NAN };
  ros::Subscriber tf_subs[2];
  for (int i = 0; i < 2; ++i)
  {
    odom[i] = std::make_unique<Latest<nav_msgs::Odometry>>(nh, robots[i].ns + "/odom");
    states[i] = std::make_unique<Latest<diffbot_msgs::ControllerState>>(nh, robots[i].ns + "/controller_state");
    clients[i] = std::make_unique<Client>(nh, robots[i].ns + "/go_to_pose", false);
    tf_subs[i] = nh.subscribe<tf2_msgs::TFMessage>(robots[i].ns + "/tf", 100, [&tf_x, i](const tf2_msgs::TFMessage::ConstPtr& msg) {
      for (const auto& t : msg->transforms)
      {
        if (t.header.frame_id == "odom" && t.child_frame_id == "base_link")
        {
          tf_x[i] = t.transform.translation.x;
        }
      }
    });
  }
  for (int i = 0; i < 2; ++i)
  {
    ASSERT_TRUE(waitFor([&] { return clients[i]->isServerConnected(); }, kServerTimeout)) << robots[i].ns;
    ASSERT_TRUE(odom[i]->waitForCount(1)) << robots[i].ns;
    ASSERT_TRUE(diffbot_testing::waitForControllerOdometry(*states[i])) << robots[i].ns;  // it takes goals
  }
  for (int i = 0; i < 2; ++i)
  {
    diffbot_msgs::GoToPoseGoal goal;
    goal.target_pose = diffbot_testing::makeGoal(robots[i].goal_x, robots[i].goal_y);
    clients[i]->sendGoal(goal);
  }
  ASSERT_TRUE(waitFor([&] { return clients[0]->getState().isDone() && clients[1]->getState().isDone(); },
                      kGoalWallTimeout));
  for (int i = 0; i < 2; ++i)
  {
    SCOPED_TRACE(robots[i].ns);
    EXPECT_EQ(clients[i]->getState(), actionlib::SimpleClientGoalState::SUCCEEDED);
    const auto result = clients[i]->getResult();
    ASSERT_TRUE(result != nullptr);
    EXPECT_TRUE(result->reached);
    EXPECT_LT(result->position_error, xy_tolerance);
    EXPECT_LT(std::abs(result->yaw_error), yaw_tolerance);
    const auto& p = odom[i]->get()->pose.pose.position;
    EXPECT_LT(std::hypot(p.x - robots[i].goal_x, p.y - robots[i].goal_y), xy_tolerance);
    // Each TF topic carries its own robot: robot1 ends at x < 0, robot2 at x > 0.
    ASSERT_TRUE(waitFor([&] { return std::abs(tf_x[i] - p.x) < xy_tolerance; }, kServerTimeout));
  }
  // Nothing is published on the global TF topic: the trees are apart.
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  for (const auto& topic : topics)
  {
    EXPECT_NE(topic.name, "/tf") << "a node publishes on the global /tf";
    EXPECT_NE(topic.name, "/odom");
  }
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("multi_robot_test")
