// rostest: posture_controller_node with the real simulator (diffbot.launch in a namespace). From
// the origin the robot reaches the paper's four points A, B, C, D (seed, section III.A) through the
// goal topic and through the go_to_pose action; invalid goals are refused while a valid one runs
// on; goals in other frames are brought into odom through tf2.

#include <actionlib/client/simple_action_client.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include "diffbot_testing/goals.h"
#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/odometry.h"
#include "diffbot_testing/wait.h"

namespace
{

using diffbot_msgs::ControllerState;
using diffbot_testing::Latest;
using diffbot_testing::makeActionGoal;
using diffbot_testing::makeGoal;
using diffbot_testing::resetToOrigin;
using diffbot_testing::waitFor;
using diffbot_testing::yawOf;
using GoToPoseClient = actionlib::SimpleActionClient<diffbot_msgs::GoToPoseAction>;
using GoalState = actionlib::SimpleClientGoalState;

constexpr double kWallTimeout = 30.0;     ///< deadline of each condition [s, wall]
constexpr double kReachDeadline = 20.0;   ///< a paper point is reached within this [s, sim]
constexpr double kReactionTime = 0.3;     ///< time for the controller to react to a goal [s, sim]
constexpr double kStoppedSpeed = 1e-4;    ///< robot treated as at rest [m/s], [rad/s]
constexpr double kStartTolerance = 1e-6;  ///< the reset puts the robot at the origin within this [m]
constexpr double kGoalMatch = 1e-6;       ///< a goal in controller_state equals the one sent [m]
constexpr double kTransformMatch = 1e-3;  ///< a goal moved through tf2 equals the expected one [m, rad]

struct Point
{
  const char* name;
  double x;
  double y;
};
const Point kPaperPoints[] = { { "A", -0.1, 0.1 }, { "B", 0.1, 0.1 }, { "C", 0.1, -0.1 }, { "D", -0.1, -0.1 } };

bool contains(const std::string& text, const std::string& word)
{
  return text.find(word) != std::string::npos;
}

class ControlIntegration : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(nh_.getParam("xy_tolerance", xy_tolerance_));
    ASSERT_TRUE(nh_.getParam("yaw_tolerance", yaw_tolerance_));
    goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("goal", 10);
    ASSERT_TRUE(odom_.waitForCount(1, diffbot_testing::kStartupTimeout)) << "no odom from diffbot_sim";
    ASSERT_TRUE(diffbot_testing::waitForControllerOdometry(state_)) << "no controller_state with odometry";
    ASSERT_TRUE(waitFor([&] { return goal_pub_.getNumSubscribers() > 0; }, kWallTimeout));
    // Sim time is valid now (odometry arrived): the action clients can be built.
    main_client_ = std::make_unique<GoToPoseClient>("go_to_pose", false);
    other_client_ = std::make_unique<GoToPoseClient>("go_to_pose", false);
    ASSERT_TRUE(waitFor([&] { return main_client_->isServerConnected() && other_client_->isServerConnected(); },
                        kWallTimeout));
    reset_ = nh_.serviceClient<std_srvs::Empty>("reset");
    ASSERT_TRUE(reset_.waitForExistence(ros::Duration(kWallTimeout)));
    // goal_frame: origin (0.05, -0.05) in odom, turned by +90 degrees; latched on tf_static.
    geometry_msgs::TransformStamped goal_frame;
    goal_frame.header.stamp = ros::Time::now();
    goal_frame.header.frame_id = "odom";
    goal_frame.child_frame_id = "goal_frame";
    goal_frame.transform.translation.x = 0.05;
    goal_frame.transform.translation.y = -0.05;
    goal_frame.transform.rotation = diffbot_testing::yawQuaternion(M_PI / 2.0);
    static_broadcaster_.sendTransform(goal_frame);
    state_.onMessage([this](const ControllerState& s) {
      if (watch_first_v_ && s.status == ControllerState::ACTIVE && goalIs(s, watch_x_, watch_y_, kGoalMatch))
      {
        first_v_ = s.v;
        watch_first_v_ = false;
      }
    });
  }

  /// The robot back at the origin, at rest, and the controller has seen it there.
  void resetRobot() { resetToOrigin(reset_, odom_, state_, kStartTolerance, kStoppedSpeed, kWallTimeout); }

  static bool goalIs(const ControllerState& s, double x, double y, double tolerance)
  {
    return std::abs(s.goal.pose.position.x - x) < tolerance && std::abs(s.goal.pose.position.y - y) < tolerance;
  }

  bool stateIs(uint8_t status, double x, double y, double tolerance = kGoalMatch) const
  {
    const auto s = state_.get();
    return s && s->status == status && goalIs(*s, x, y, tolerance);
  }

  /// Waits until the robot is at rest, then checks the odometry against the goal and the tolerances.
  void expectAtRestAt(double x, double y, double yaw, const std::string& what)
  {
    diffbot_testing::expectAtRestAt(odom_, x, y, yaw, { xy_tolerance_, yaw_tolerance_, kStoppedSpeed, kWallTimeout },
                                    what);
  }

  /// Sends a topic goal and waits until controller_state reports it REACHED.
  void reachByTopic(const geometry_msgs::PoseStamped& goal, double x_odom, double y_odom, double tolerance,
                    const std::string& what)
  {
    const ros::Time sent = ros::Time::now();
    goal_pub_.publish(goal);
    ASSERT_TRUE(waitFor([&] { return stateIs(ControllerState::REACHED, x_odom, y_odom, tolerance); }, kWallTimeout))
        << what << ": not reached";
    EXPECT_LT((state_.get()->header.stamp - sent).toSec(), kReachDeadline) << what;
  }

  ros::NodeHandle nh_;
  double xy_tolerance_ = 0.0;
  double yaw_tolerance_ = 0.0;
  ros::Publisher goal_pub_;
  ros::ServiceClient reset_;
  Latest<nav_msgs::Odometry> odom_{ nh_, "odom" };
  Latest<ControllerState> state_{ nh_, "controller_state" };
  std::unique_ptr<GoToPoseClient> main_client_;
  std::unique_ptr<GoToPoseClient> other_client_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
  bool watch_first_v_ = false;
  double watch_x_ = 0.0;
  double watch_y_ = 0.0;
  double first_v_ = 0.0;
};

TEST_F(ControlIntegration, TopicGoalsReachTheFourPaperPoints)
{
  for (const Point& p : kPaperPoints)
  {
    resetRobot();
    first_v_ = std::numeric_limits<double>::quiet_NaN();
    watch_x_ = p.x;
    watch_y_ = p.y;
    watch_first_v_ = true;
    reachByTopic(makeGoal(p.x, p.y, 0.0), p.x, p.y, kGoalMatch, p.name);
    expectAtRestAt(p.x, p.y, 0.0, p.name);
    if (p.x < 0.0)  // A and D lie behind the robot: it starts in reverse (seed, fig. 8)
    {
      EXPECT_LT(first_v_, 0.0) << p.name << ": first v " << first_v_;
    }
    else
    {
      EXPECT_GT(first_v_, 0.0) << p.name << ": first v " << first_v_;
    }
  }
}

TEST_F(ControlIntegration, ActionGoalsReachTheFourPaperPoints)
{
  for (const Point& p : kPaperPoints)
  {
    resetRobot();
    main_client_->sendGoal(makeActionGoal(makeGoal(p.x, p.y, 0.0)));
    ASSERT_TRUE(waitFor([&] { return main_client_->getState().isDone(); }, kWallTimeout)) << p.name;
    EXPECT_EQ(main_client_->getState(), GoalState::SUCCEEDED) << p.name << ": " << main_client_->getState().getText();
    const auto result = main_client_->getResult();
    ASSERT_TRUE(result) << p.name;
    EXPECT_TRUE(result->reached) << p.name;
    EXPECT_LT(result->position_error, xy_tolerance_) << p.name;
    EXPECT_LT(std::abs(result->yaw_error), yaw_tolerance_) << p.name;
    EXPECT_GT(result->elapsed, 0.0) << p.name;
    EXPECT_LT(result->elapsed, kReachDeadline) << p.name;
    expectAtRestAt(p.x, p.y, 0.0, p.name);
  }
}

TEST_F(ControlIntegration, InvalidGoalsAreRefusedWhileAValidOneRuns)
{
  resetRobot();
  const double gx = 1.2;
  const double gy = 0.8;
  const double gyaw = 2.0;
  main_client_->sendGoal(makeActionGoal(makeGoal(gx, gy, gyaw)));
  ASSERT_TRUE(waitFor([&] { return stateIs(ControllerState::ACTIVE, gx, gy); }, kWallTimeout));
  const auto mainRunsOn = [&] {
    const GoalState s = main_client_->getState();
    return s == GoalState::SUCCEEDED || (s == GoalState::ACTIVE && stateIs(ControllerState::ACTIVE, gx, gy));
  };

  geometry_msgs::PoseStamped nan_goal = makeGoal(0.1, 0.1, 0.0);
  nan_goal.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  geometry_msgs::PoseStamped tilted = makeGoal(0.1, 0.1, 0.0);
  tilted.pose.orientation.y = std::sin(0.5);
  tilted.pose.orientation.w = std::cos(0.5);
  for (const auto& bad : { nan_goal, tilted })
  {
    goal_pub_.publish(bad);
    ASSERT_TRUE(diffbot_testing::waitForSimTime(kReactionTime, kWallTimeout));
    EXPECT_TRUE(mainRunsOn());
  }

  geometry_msgs::PoseStamped zero_q = makeGoal(0.1, 0.1, 0.0);
  zero_q.pose.orientation.w = 0.0;
  other_client_->sendGoal(makeActionGoal(zero_q));
  ASSERT_TRUE(waitFor([&] { return other_client_->getState().isDone(); }, kWallTimeout));
  EXPECT_EQ(other_client_->getState(), GoalState::ABORTED);
  EXPECT_TRUE(contains(other_client_->getState().getText(), "orientation is a quaternion of zero length"))
      << other_client_->getState().getText();
  EXPECT_TRUE(mainRunsOn());

  other_client_->sendGoal(makeActionGoal(makeGoal(0.1, 0.1, 0.0, "no_such_frame")));
  ASSERT_TRUE(waitFor([&] { return other_client_->getState().isDone(); }, kWallTimeout));
  EXPECT_EQ(other_client_->getState(), GoalState::ABORTED);
  EXPECT_TRUE(contains(other_client_->getState().getText(), "header.frame_id 'no_such_frame'"))
      << other_client_->getState().getText();
  ASSERT_TRUE(other_client_->getResult());
  EXPECT_FALSE(other_client_->getResult()->reached);
  EXPECT_TRUE(mainRunsOn());

  ASSERT_TRUE(waitFor([&] { return main_client_->getState().isDone(); }, kWallTimeout));
  EXPECT_EQ(main_client_->getState(), GoalState::SUCCEEDED) << main_client_->getState().getText();
  expectAtRestAt(gx, gy, gyaw, "the valid goal");
}

TEST_F(ControlIntegration, GoalsInOtherFramesAreBroughtIntoOdom)
{
  // goal_frame (broadcast in SetUp): origin (0.05, -0.05), turned by +90 deg.
  // (0.1, 0) yaw 0 in goal_frame is (0.05, 0.05) yaw pi/2 in odom.
  resetRobot();
  reachByTopic(makeGoal(0.1, 0.0, 0.0, "goal_frame"), 0.05, 0.05, kTransformMatch, "topic goal in goal_frame");
  EXPECT_NEAR(yawOf(state_.get()->goal.pose.orientation), M_PI / 2.0, kTransformMatch);
  expectAtRestAt(0.05, 0.05, M_PI / 2.0, "topic goal in goal_frame");

  // (0, 0.1) yaw -pi/2 in goal_frame is (-0.05, -0.05) yaw 0 in odom.
  resetRobot();
  main_client_->sendGoal(makeActionGoal(makeGoal(0.0, 0.1, -M_PI / 2.0, "goal_frame")));
  ASSERT_TRUE(waitFor([&] { return main_client_->getState().isDone(); }, kWallTimeout));
  EXPECT_EQ(main_client_->getState(), GoalState::SUCCEEDED) << main_client_->getState().getText();
  expectAtRestAt(-0.05, -0.05, 0.0, "action goal in goal_frame");

  // A goal 10 cm ahead and 5 cm left of the robot at the time of the odometry that shows it at the
  // origin: base_link from the simulator's TF at that stamp.
  resetRobot();
  geometry_msgs::PoseStamped ahead = makeGoal(0.1, 0.05, 0.3, "base_link");
  ahead.header.stamp = odom_.get()->header.stamp;
  reachByTopic(ahead, 0.1, 0.05, kTransformMatch, "topic goal in base_link");
  expectAtRestAt(0.1, 0.05, 0.3, "topic goal in base_link");
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("control_integration_test")
