// rostest (drop_in_base.test): diffbot.launch as a drop-in base for a navigation stack, with the
// controller's default wheel_cmd output, not in lockstep, in real time:
//  - teleop on cmd_vel moves the idle robot, the simulator sees no second commander (no conflict
//    error on /rosout, no ERROR in its diagnostics) and the idle controller publishes nothing;
//  - a goal on the goal topic is cancelled on go_to_pose/cancel, by its id from go_to_pose/status
//    and by an empty GoalID: the robot stops on the controller's one zero command, the result is
//    cancelled and the controller goes quiet;
//  - a move_base client (actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>) reaches
//    its goal within the controller's tolerances;
//  - a 2D Pose Estimate on initialpose teleports the robot, a NaN one is refused with a warning
//    naming the field.

#include <actionlib/client/simple_action_client.h>
#include <actionlib_msgs/GoalID.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <std_srvs/Empty.h>
#include <tf2/utils.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>

#include "diffbot_testing/goals.h"
#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/odometry.h"
#include "diffbot_testing/wait.h"
#include "diffbot_testing/watch.h"

namespace
{
using diffbot_testing::CommandDiagnostics;
using diffbot_testing::GoalWatch;
using diffbot_testing::Latest;
using diffbot_testing::LogWatch;
using diffbot_testing::makeGoal;
using diffbot_testing::poseEstimate;
using diffbot_testing::waitFor;
using diffbot_testing::waitForSimTime;
using diffbot_testing::yawOf;
using MoveBaseClient = actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>;
using GoalState = actionlib::SimpleClientGoalState;

constexpr double kWallTimeout = 30.0;          ///< deadline of each condition [s, wall]
constexpr double kLogRetry = 1.0;              ///< reset is called again after this without its log line [s, wall]
constexpr double kTeleopSpeed = 0.1;           ///< teleop forward speed [m/s]
constexpr double kTeleopPeriod = 0.1;          ///< teleop publishes at 10 Hz [s, sim]
constexpr int kTeleopMessages = 20;            ///< 2 s of teleop [-]
/// Distance driven under teleop against speed x time: the wheel loop's start (~10 ms time constant,
/// 2.5 m/s^2) and the delivery of the first message lag by a few mm [m].
constexpr double kTeleopDistanceTolerance = 0.02;
constexpr double kTeleopSpeedTolerance = 0.005;  ///< odometry speed under teleop against the command [m/s]
constexpr double kStraightTolerance = 1e-3;    ///< a straight teleop drive keeps y and yaw [m, rad]
constexpr double kMovingSpeed = 0.01;          ///< |v| or |omega| above this: the robot drives [m/s, rad/s]
/// A goal is cancelled once the robot has driven this far towards it, at speed [m].
constexpr double kDrivenBeforeCancel = 0.05;
constexpr double kStoppedSpeed = 1e-3;         ///< |v| and |omega| below this: the robot has stopped [m/s, rad/s]
constexpr double kQuietSpan = 1.0;             ///< span over which a quiet controller must publish nothing [s, sim]
constexpr double kPoseTolerance = 1e-6;        ///< a teleported or reset pose is exact [m, rad]
constexpr double kRestSpeed = 1e-6;            ///< at rest after a teleport or reset [m/s, rad/s]
constexpr size_t kOdomAfterRefusal = 10;       ///< odometry messages that must still show the old pose [-]
constexpr char kConflictText[] = "come from more than one node";  ///< diffbot_sim/src/sim_robot.cpp


class DropInBase : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(nh_.getParam("xy_tolerance", xy_tolerance_));
    ASSERT_TRUE(nh_.getParam("yaw_tolerance", yaw_tolerance_));
    ASSERT_TRUE(nh_.getParam("command_timeout", command_timeout_));
    cmd_vel_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
    goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("goal", 10);
    cancel_pub_ = nh_.advertise<actionlib_msgs::GoalID>("go_to_pose/cancel", 10);
    pose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("initialpose", 10);
    ASSERT_TRUE(odom_.waitForCount(1, diffbot_testing::kStartupTimeout)) << "no odom";
    ASSERT_TRUE(waitFor(
        [&] {
          return cmd_vel_pub_.getNumSubscribers() > 0 && goal_pub_.getNumSubscribers() > 0 &&
                 cancel_pub_.getNumSubscribers() > 0 && pose_pub_.getNumSubscribers() > 0 &&
                 wheel_cmd_.publishers() > 0 && goals_.connected();
        },
        diffbot_testing::kStartupTimeout))
        << "simulator and controller not connected to the test";
    reset_ = nh_.serviceClient<std_srvs::Empty>("reset");
    ASSERT_TRUE(reset_.waitForExistence(ros::Duration(kWallTimeout)));
    // The robot at the origin at rest; the reset's log line proves the simulator's /rosout reaches us.
    ASSERT_TRUE(waitFor(
        [&] {
          const size_t before = sim_log_.count(rosgraph_msgs::Log::INFO, { "reset to the start pose" });
          std_srvs::Empty srv;
          return reset_.call(srv) &&
                 waitFor([&] { return sim_log_.count(rosgraph_msgs::Log::INFO, { "reset to the start pose" }) > before; },
                         kLogRetry);
        },
        kWallTimeout))
        << "the simulator's reset log line never arrived on /rosout";
    ASSERT_TRUE(waitFor([&] { return at(0.0, 0.0, 0.0); }, kWallTimeout)) << "reset did not bring the robot home";
    ASSERT_TRUE(waitFor([&] { return !diagnostics_.reports().empty(); }, kWallTimeout))
        << "no 'wheel command' diagnostic from the simulator";
    ASSERT_TRUE(diffbot_testing::waitForControllerOdometry(state_)) << "the controller has no odometry";
  }

  /// True when the latest odometry shows (x, y, yaw) at rest.
  bool at(double x, double y, double yaw) const
  {
    const auto odom = odom_.get();
    return odom && diffbot_testing::atRestAt(*odom, x, y, yaw, kPoseTolerance, kRestSpeed);
  }

  bool moving() const
  {
    const auto odom = odom_.get();
    return std::abs(odom->twist.twist.linear.x) > kMovingSpeed || std::abs(odom->twist.twist.angular.z) > kMovingSpeed;
  }

  bool stopped() const
  {
    const auto odom = odom_.get();
    return std::abs(odom->twist.twist.linear.x) < kStoppedSpeed &&
           std::abs(odom->twist.twist.angular.z) < kStoppedSpeed;
  }

  bool lastCommandIsZero() const
  {
    const auto command = wheel_cmd_.get();
    return command && command->right == 0.0 && command->left == 0.0;
  }

  /// Sends a goal on the goal topic and waits until it is ACTIVE and the robot has driven
  /// kDrivenBeforeCancel, still moving; \return its id.
  std::string startTopicGoal(double x, double y, const std::string& what)
  {
    const std::set<std::string> known = goals_.seen();
    const size_t commands = wheel_cmd_.count();
    const geometry_msgs::Point start = odom_.get()->pose.pose.position;
    goal_pub_.publish(makeGoal(x, y, 0.0));
    std::string id;
    EXPECT_TRUE(waitFor(
        [&] {
          id = goals_.newGoal(known, true);
          return !id.empty();
        },
        kWallTimeout))
        << what << ": no new ACTIVE goal in go_to_pose/status";
    EXPECT_TRUE(waitFor(
        [&] {
          const geometry_msgs::Point now = odom_.get()->pose.pose.position;
          return std::hypot(now.x - start.x, now.y - start.y) > kDrivenBeforeCancel && moving();
        },
        kWallTimeout))
        << what << ": the robot does not drive";
    EXPECT_GT(wheel_cmd_.count(), commands) << what << ": the controller drives without wheel_cmd";
    return id;
  }

  /// Cancels a driven goal with `cancel`: the robot stops on the controller's zero command (before
  /// the simulator's watchdog would stop it), the result is cancelled, the controller goes quiet.
  void expectCancelStops(const std::string& id, const actionlib_msgs::GoalID& cancel, const std::string& what)
  {
    ASSERT_FALSE(id.empty()) << what;
    const ros::Time sent = ros::Time::now();
    cancel_pub_.publish(cancel);
    ASSERT_TRUE(waitFor([&] { return stopped(); }, kWallTimeout)) << what << ": the robot does not stop";
    const double stop_time = (ros::Time::now() - sent).toSec();
    std::printf("%s: stopped %.3f s (sim) after the cancel\n", what.c_str(), stop_time);
    EXPECT_LT(stop_time, command_timeout_) << what << ": stopped by the watchdog, not by a zero command";

    ASSERT_TRUE(waitFor([&] { return goals_.result(id) != nullptr; }, kWallTimeout))
        << what << ": no result in go_to_pose/result for goal " << id;
    const auto* result = goals_.result(id);
    EXPECT_TRUE(diffbot_testing::cancelled(result->status.status))
        << what << ": status " << static_cast<int>(result->status.status) << " (" << result->status.text << ")";
    EXPECT_FALSE(result->result.reached) << what;

    ASSERT_TRUE(waitFor([&] { return lastCommandIsZero(); }, kWallTimeout))
        << what << ": the controller's last wheel_cmd is not zero";
    // Quiet after its one zero: nothing more on wheel_cmd, and the robot stays where it stopped.
    const size_t commands = wheel_cmd_.count();
    ASSERT_TRUE(waitForSimTime(kQuietSpan, kWallTimeout));
    EXPECT_EQ(wheel_cmd_.count(), commands) << what << ": the controller publishes after its zero command";
    EXPECT_TRUE(lastCommandIsZero()) << what;
    EXPECT_TRUE(stopped()) << what;
  }

  ros::NodeHandle nh_;
  double xy_tolerance_ = 0.0;     // [m]
  double yaw_tolerance_ = 0.0;    // [rad]
  double command_timeout_ = 0.0;  // the simulator's watchdog [s, sim]
  ros::Publisher cmd_vel_pub_;
  ros::Publisher goal_pub_;
  ros::Publisher cancel_pub_;
  ros::Publisher pose_pub_;
  ros::ServiceClient reset_;
  Latest<nav_msgs::Odometry> odom_{ nh_, "odom" };
  Latest<diffbot_msgs::WheelVelocities> wheel_cmd_{ nh_, "wheel_cmd" };
  Latest<diffbot_msgs::ControllerState> state_{ nh_, "controller_state" };
  GoalWatch goals_{ nh_, "go_to_pose" };
  const std::string sim_name_ = nh_.getNamespace() + "/diffbot_sim";
  LogWatch sim_log_{ nh_, sim_name_ };
  CommandDiagnostics diagnostics_{ nh_, sim_name_ };
};

TEST_F(DropInBase, TeleopMovesTheIdleBaseWithoutAConflict)
{
  const size_t commands = wheel_cmd_.count();
  const size_t reports = diagnostics_.reports().size();
  const nav_msgs::Odometry start = *odom_.get();
  geometry_msgs::Twist twist;
  twist.linear.x = kTeleopSpeed;
  for (int i = 0; i < kTeleopMessages; ++i)
  {
    cmd_vel_pub_.publish(twist);
    ASSERT_TRUE(waitForSimTime(kTeleopPeriod, kWallTimeout));
  }
  const nav_msgs::Odometry end = *odom_.get();
  const double span = (end.header.stamp - start.header.stamp).toSec();
  const double distance = end.pose.pose.position.x - start.pose.pose.position.x;
  std::printf("teleop: %.4f m in %.3f s (sim) at %.4f m/s\n", distance, span, end.twist.twist.linear.x);
  EXPECT_NEAR(distance, kTeleopSpeed * span, kTeleopDistanceTolerance) << "teleop did not drive the robot";
  EXPECT_NEAR(end.twist.twist.linear.x, kTeleopSpeed, kTeleopSpeedTolerance);
  EXPECT_NEAR(end.pose.pose.position.y, 0.0, kStraightTolerance);
  EXPECT_NEAR(yawOf(end), 0.0, kStraightTolerance);

  // The simulator's watchdog stops the robot once the teleop is over.
  ASSERT_TRUE(waitFor([&] { return stopped(); }, kWallTimeout)) << "the robot does not stop after the teleop";
  // One more diagnostic report after the stop, so the whole teleop is covered by the reports.
  const size_t reports_at_stop = diagnostics_.reports().size();
  ASSERT_TRUE(waitFor([&] { return diagnostics_.reports().size() > reports_at_stop; }, kWallTimeout));

  // The simulator had one commander, the teleop, and said so.
  EXPECT_EQ(sim_log_.count(rosgraph_msgs::Log::ERROR, { kConflictText }), 0u) << "conflict logged:\n"
                                                                                << sim_log_.dump();
  EXPECT_EQ(diagnostics_.errors(reports), 0u) << diagnostics_.dump(reports);
  EXPECT_GT(diagnostics_.commandedBy(ros::this_node::getName(), reports), 0u)
      << "the simulator never reported the teleop as its commander:\n"
      << diagnostics_.dump(reports);
  // The idle controller kept quiet all along.
  EXPECT_EQ(wheel_cmd_.count(), commands) << "the idle controller published on wheel_cmd during the teleop";
}

TEST_F(DropInBase, TopicGoalsAreCancelledByIdAndByAnEmptyGoalId)
{
  const std::string id = startTopicGoal(0.5, 0.5, "goal cancelled by id");
  actionlib_msgs::GoalID by_id;
  by_id.id = id;
  expectCancelStops(id, by_id, "goal cancelled by id");

  // An empty GoalID (no id, zero stamp) cancels every goal, the running topic goal among them.
  const std::string other = startTopicGoal(-0.5, -0.5, "goal cancelled by an empty GoalID");
  EXPECT_NE(other, id);
  expectCancelStops(other, actionlib_msgs::GoalID(), "goal cancelled by an empty GoalID");
}

TEST_F(DropInBase, MoveBaseGoalIsReachedWithinTheTolerances)
{
  // Built now that sim time runs (odometry has arrived), as actionlib clients must be.
  MoveBaseClient client("move_base", false);
  ASSERT_TRUE(waitFor([&] { return client.isServerConnected(); }, kWallTimeout)) << "no move_base server";
  constexpr double kX = -0.1;
  constexpr double kY = 0.1;
  constexpr double kYaw = 0.0;
  move_base_msgs::MoveBaseGoal goal;
  goal.target_pose = makeGoal(kX, kY, kYaw, "odom");
  client.sendGoal(goal);
  ASSERT_TRUE(waitFor([&] { return client.getState().isDone(); }, kWallTimeout)) << "move_base goal not done";
  EXPECT_EQ(client.getState(), GoalState::SUCCEEDED) << client.getState().getText();
  ASSERT_TRUE(waitFor([&] { return stopped(); }, kWallTimeout)) << "the robot does not stop at the goal";
  const auto odom = odom_.get();
  const double position_error = std::hypot(odom->pose.pose.position.x - kX, odom->pose.pose.position.y - kY);
  const double yaw_error = std::remainder(kYaw - yawOf(*odom), 2.0 * M_PI);
  std::printf("move_base goal: at rest with position error %.5f m, yaw error %.5f rad\n", position_error, yaw_error);
  EXPECT_LT(position_error, xy_tolerance_);
  EXPECT_LT(std::abs(yaw_error), yaw_tolerance_);
}

TEST_F(DropInBase, PoseEstimateTeleportsAndANanOneIsRefused)
{
  constexpr double kX = 0.3;
  constexpr double kY = -0.2;
  constexpr double kYaw = 1.0;
  pose_pub_.publish(poseEstimate(kX, kY, kYaw));
  ASSERT_TRUE(waitFor([&] { return at(kX, kY, kYaw); }, kWallTimeout)) << "initialpose did not teleport the robot";

  const auto warnings = [&] {
    return sim_log_.count(rosgraph_msgs::Log::WARN, { "refused initialpose", "pose.pose.position.x" });
  };
  const size_t before = warnings();
  auto nan_pose = poseEstimate(0.0, 0.0, 0.0);
  nan_pose.pose.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  pose_pub_.publish(nan_pose);
  EXPECT_TRUE(waitFor([&] { return warnings() > before; }, kWallTimeout))
      << "no warning naming pose.pose.position.x from the simulator; its lines:\n"
      << sim_log_.dump();
  // The refusal is served before the odometry that follows it: those still show the old pose.
  ASSERT_TRUE(odom_.waitForCount(odom_.count() + kOdomAfterRefusal, kWallTimeout));
  EXPECT_TRUE(at(kX, kY, kYaw)) << "a NaN pose estimate moved the robot";
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("drop_in_base_test")
