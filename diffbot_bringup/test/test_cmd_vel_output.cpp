// rostest (cmd_vel_output.test):
//  - CmdVelOutput: diffbot.launch with output:=cmd_vel, not in lockstep, in real time. From the
//    origin (the simulator's reset between goals) the robot reaches the paper's four points A, B,
//    C, D with final yaw 0, A and C through the go_to_pose action, B and D through the goal topic
//    (their results read from go_to_pose/result by the id go_to_pose/status gives them), each
//    within the controller's tolerances; for A it starts in reverse. The controller commands the
//    simulator on cmd_vel only: nothing is ever published on wheel_cmd, the simulator reports the
//    controller as its commander, and after each goal the controller's last cmd_vel is zero.
//  - CmdVelRefusal: posture_controller_node with ~output cmd_vel in a lockstep namespace (the
//    .test sets the parameters) exits at start, non-zero, with one FATAL line naming ~output and
//    lockstep, and never comes up.

#include <actionlib/client/simple_action_client.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_srvs/Empty.h>
#include <tf2/utils.h>

#include <sys/wait.h>

#include <array>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "diffbot_testing/goals.h"
#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/node_run.h"
#include "diffbot_testing/odometry.h"
#include "diffbot_testing/wait.h"
#include "diffbot_testing/watch.h"

namespace
{
using diffbot_msgs::ControllerState;
using diffbot_testing::CommandDiagnostics;
using diffbot_testing::GoalWatch;
using diffbot_testing::Latest;
using diffbot_testing::makeGoal;
using diffbot_testing::resetToOrigin;
using diffbot_testing::waitFor;
using GoToPoseClient = actionlib::SimpleActionClient<diffbot_msgs::GoToPoseAction>;
using GoalState = actionlib::SimpleClientGoalState;

constexpr double kWallTimeout = 30.0;     ///< deadline of each condition [s, wall]
constexpr double kReachDeadline = 20.0;   ///< a paper point is reached within this [s, sim]
/// A commanded velocity may exceed its limit by this fraction (floating-point rounding) [-].
constexpr double kLimitSlack = 1e-9;
constexpr double kStoppedSpeed = 1e-4;    ///< robot treated as at rest [m/s], [rad/s]
constexpr double kStartTolerance = 1e-6;  ///< the reset puts the robot at the origin within this [m, rad]
constexpr double kClearSpeed = 0.01;      ///< |v| above this is the robot's first clear motion [m/s]

struct Point
{
  const char* name;
  double x;    ///< [m]
  double y;    ///< [m]
  bool action;  ///< through the go_to_pose action (else the goal topic)
};
const Point kPaperPoints[] = {
  { "A", -0.1, 0.1, true }, { "B", 0.1, 0.1, false }, { "C", 0.1, -0.1, true }, { "D", -0.1, -0.1, false }
};

class CmdVelOutput : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(nh_.getParam("xy_tolerance", xy_tolerance_));
    ASSERT_TRUE(nh_.getParam("yaw_tolerance", yaw_tolerance_));
    goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("goal", 10);
    cmd_vel_sub_ = nh_.subscribe("cmd_vel", 1000, &CmdVelOutput::cmdVelCallback, this);
    odom_.onMessage([this](const nav_msgs::Odometry& odom) {
      if (watch_first_v_ && std::abs(odom.twist.twist.linear.x) > kClearSpeed)
      {
        first_v_ = odom.twist.twist.linear.x;
        watch_first_v_ = false;
      }
    });
    ASSERT_TRUE(odom_.waitForCount(1, diffbot_testing::kStartupTimeout)) << "no odom from diffbot_sim";
    ASSERT_TRUE(diffbot_testing::waitForControllerOdometry(state_)) << "no controller_state with odometry";
    ASSERT_TRUE(waitFor([&] { return goal_pub_.getNumSubscribers() > 0 && cmd_vel_sub_.getNumPublishers() > 0 &&
                                     goals_.connected(); },
                        kWallTimeout))
        << "the controller is not connected to the test";
    // Sim time is valid now (odometry arrived): the action client can be built.
    client_ = std::make_unique<GoToPoseClient>("go_to_pose", false);
    ASSERT_TRUE(waitFor([&] { return client_->isServerConnected(); }, kWallTimeout));
    reset_ = nh_.serviceClient<std_srvs::Empty>("reset");
    ASSERT_TRUE(reset_.waitForExistence(ros::Duration(kWallTimeout)));
  }

  void cmdVelCallback(const ros::MessageEvent<const geometry_msgs::Twist>& event)
  {
    if (event.getPublisherName() == controller_name_)
    {
      ++controller_commands_;
      last_command_ = *event.getConstMessage();
      largest_v_ = std::max(largest_v_, std::abs(last_command_.linear.x));
      largest_omega_ = std::max(largest_omega_, std::abs(last_command_.angular.z));
    }
    else
    {
      other_commanders_.insert(event.getPublisherName());
    }
  }

  /// The robot back at the origin, at rest, and the controller has seen it there.
  void resetRobot() { resetToOrigin(reset_, odom_, state_, kStartTolerance, kStoppedSpeed, kWallTimeout); }

  /// Waits until the robot is at rest, then checks the odometry against the goal and the tolerances.
  void expectAtRestAt(double x, double y, double yaw, const std::string& what)
  {
    diffbot_testing::expectAtRestAt(odom_, x, y, yaw, { xy_tolerance_, yaw_tolerance_, kStoppedSpeed, kWallTimeout },
                                    what);
  }

  /// Checks a go_to_pose result of a reached goal.
  void expectReached(const diffbot_msgs::GoToPoseResult& result, const std::string& what) const
  {
    EXPECT_TRUE(result.reached) << what << ": " << result.message;
    EXPECT_LT(result.position_error, xy_tolerance_) << what;
    EXPECT_LT(std::abs(result.yaw_error), yaw_tolerance_) << what;
    EXPECT_GT(result.elapsed, 0.0) << what;
    EXPECT_LT(result.elapsed, kReachDeadline) << what;
  }

  /// Sends the point through the action and waits for its result.
  void reachByAction(const Point& p)
  {
    diffbot_msgs::GoToPoseGoal goal;
    goal.target_pose = makeGoal(p.x, p.y, 0.0);
    client_->sendGoal(goal);
    ASSERT_TRUE(waitFor([&] { return client_->getState().isDone(); }, kWallTimeout)) << p.name;
    EXPECT_EQ(client_->getState(), GoalState::SUCCEEDED) << p.name << ": " << client_->getState().getText();
    ASSERT_TRUE(client_->getResult()) << p.name;
    expectReached(*client_->getResult(), p.name);
  }

  /// Sends the point on the goal topic, finds its id in go_to_pose/status, waits for its result.
  void reachByTopic(const Point& p)
  {
    const std::set<std::string> known = goals_.seen();
    goal_pub_.publish(makeGoal(p.x, p.y, 0.0));
    std::string id;
    ASSERT_TRUE(waitFor(
        [&] {
          id = goals_.newGoal(known, false);
          return !id.empty();
        },
        kWallTimeout))
        << p.name << ": the topic goal never showed in go_to_pose/status";
    ASSERT_TRUE(waitFor([&] { return goals_.result(id) != nullptr; }, kWallTimeout))
        << p.name << ": no result for goal " << id;
    const auto* result = goals_.result(id);
    EXPECT_EQ(result->status.status, actionlib_msgs::GoalStatus::SUCCEEDED)
        << p.name << ": status " << static_cast<int>(result->status.status) << " (" << result->status.text << ")";
    expectReached(result->result, p.name);
  }

  ros::NodeHandle nh_;
  double xy_tolerance_ = 0.0;   // [m]
  double yaw_tolerance_ = 0.0;  // [rad]
  ros::Publisher goal_pub_;
  ros::Subscriber cmd_vel_sub_;
  ros::ServiceClient reset_;
  std::unique_ptr<GoToPoseClient> client_;
  Latest<nav_msgs::Odometry> odom_{ nh_, "odom" };
  Latest<ControllerState> state_{ nh_, "controller_state" };
  Latest<diffbot_msgs::WheelVelocities> wheel_cmd_{ nh_, "wheel_cmd" };
  GoalWatch goals_{ nh_, "go_to_pose" };
  CommandDiagnostics diagnostics_{ nh_, nh_.getNamespace() + "/diffbot_sim" };
  const std::string controller_name_ = nh_.getNamespace() + "/posture_controller";
  size_t controller_commands_ = 0;
  geometry_msgs::Twist last_command_;
  double largest_v_ = 0.0;      ///< largest |v| the controller commanded [m/s]
  double largest_omega_ = 0.0;  ///< largest |omega| the controller commanded [rad/s]
  std::set<std::string> other_commanders_;
  bool watch_first_v_ = false;
  double first_v_ = 0.0;  // [m/s]
};

TEST_F(CmdVelOutput, FourPaperPointsThroughCmdVel)
{
  for (const Point& p : kPaperPoints)
  {
    resetRobot();
    const size_t commands = controller_commands_;
    const size_t reports = diagnostics_.reports().size();
    first_v_ = std::numeric_limits<double>::quiet_NaN();
    watch_first_v_ = true;
    if (p.action)
    {
      reachByAction(p);
    }
    else
    {
      reachByTopic(p);
    }
    expectAtRestAt(p.x, p.y, 0.0, p.name);
    if (std::string(p.name) == "A")  // behind the robot: it starts in reverse (seed, fig. 8)
    {
      EXPECT_LT(first_v_, 0.0) << p.name << ": first clear odom v " << first_v_;
    }
    // Driven on cmd_vel, which the simulator took from the controller; one zero at the end.
    EXPECT_GT(controller_commands_, commands) << p.name << ": no cmd_vel from the controller";
    EXPECT_GT(diagnostics_.commandedBy(controller_name_, reports), 0u)
        << p.name << ": the simulator never reported the controller as its commander:\n"
        << diagnostics_.dump(reports);
    EXPECT_EQ(diagnostics_.errors(reports), 0u) << p.name << ":\n" << diagnostics_.dump(reports);
    ASSERT_TRUE(waitFor([&] { return last_command_.linear.x == 0.0 && last_command_.angular.z == 0.0; }, kWallTimeout))
        << p.name << ": the controller's last cmd_vel is not zero";
  }
  EXPECT_TRUE(other_commanders_.empty()) << "cmd_vel from another node: " << *other_commanders_.begin();
  // Within the robot's limits (a Burger's 0.22 m/s and 2.84 rad/s; .inf for the default robot).
  double max_v = 0.0;
  double max_omega = 0.0;
  ASSERT_TRUE(nh_.getParam("max_linear_velocity", max_v) && nh_.getParam("max_angular_velocity", max_omega));
  EXPECT_LE(largest_v_, max_v * (1.0 + kLimitSlack)) << "|v| above max_linear_velocity";
  EXPECT_LE(largest_omega_, max_omega * (1.0 + kLimitSlack)) << "|omega| above max_angular_velocity";
  std::printf("largest commanded |v| %.4f m/s (limit %g), |omega| %.4f rad/s (limit %g)\n", largest_v_, max_v,
              largest_omega_, max_omega);
  // Nothing on wheel_cmd, which nobody even advertises.
  EXPECT_EQ(wheel_cmd_.count(), 0u) << "wheel_cmd published with output cmd_vel";
  EXPECT_EQ(wheel_cmd_.publishers(), 0u);
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  for (const auto& topic : topics)
  {
    EXPECT_NE(topic.name, nh_.resolveName("wheel_cmd")) << "wheel_cmd is advertised";
  }
}

// ---- ~output cmd_vel with lockstep: refused at start ----------------------------------------

using diffbot_testing::errorLines;
using diffbot_testing::kTimeoutExitCode;
using diffbot_testing::NodeOutcome;
using diffbot_testing::runNode;

TEST(CmdVelRefusal, LockstepWithCmdVelOutputExitsAtStart)
{
  const std::string ns = "/refuse";  // its parameters: cmd_vel_output.test
  bool lockstep = false;
  std::string output;
  ASSERT_TRUE(ros::param::get(ns + "/lockstep", lockstep) && lockstep) << ns << "/lockstep is not true";
  ASSERT_TRUE(ros::param::get(ns + "/posture_controller/output", output));
  ASSERT_EQ(output, "cmd_vel");

  const NodeOutcome outcome = runNode("diffbot_control", "posture_controller_node", ns);
  EXPECT_NE(outcome.exit_code, 0) << outcome.output;
  EXPECT_NE(outcome.exit_code, kTimeoutExitCode) << "the controller did not exit at start:\n" << outcome.output;
  const std::vector<std::string> errors = errorLines(outcome.output);
  ASSERT_EQ(errors.size(), 1u) << outcome.output;
  EXPECT_NE(errors[0].find("[FATAL]"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("output"), std::string::npos) << "does not name ~output: " << errors[0];
  EXPECT_NE(errors[0].find("lockstep"), std::string::npos) << "does not name lockstep: " << errors[0];
  // It never came up: nothing it would publish is advertised in its namespace.
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  for (const auto& topic : topics)
  {
    EXPECT_NE(topic.name.rfind(ns + "/", 0), 0u) << "topic " << topic.name << " was advertised";
  }
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("cmd_vel_output_test")
