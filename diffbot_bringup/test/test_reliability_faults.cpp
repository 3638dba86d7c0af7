// Faults with the real simulator and controller: a burst of goals (the newest wins, the action
// preempts cleanly, nothing queues up) and a controller killed and respawned (the robot stops
// within the watchdog time, the new controller takes the next goal).

#include <actionlib/client/action_client.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_srvs/Empty.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "diffbot_testing/goals.h"
#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"

namespace
{
using diffbot_testing::Latest;
using diffbot_testing::waitFor;

constexpr double kWallTimeout = 60.0;       ///< deadline of each condition [s, wall]
constexpr int kBurstGoals = 1000;           ///< goals in a burst [-]
constexpr double kBurstPeriod = 0.001;      ///< 1 kHz [s, wall]
constexpr int kActionBurstGoals = 50;       ///< goals sent through the action back to back [-]
constexpr double kStoppedSpeed = 1e-3;      ///< speed treated as stopped [m/s, rad/s]
constexpr double kBrakingAllowance = 0.5;   ///< braking time after the watchdog acts [s, sim]
/// Largest rate of controller_state during the burst, in multiples of control_rate: the controller
/// does not do extra work per goal message [-].
constexpr double kMaxStateRateFactor = 1.5;

geometry_msgs::PoseStamped pose(double x, double y)
{
  return diffbot_testing::makeGoal(x, y);
}

class Faults : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(nh_.getParam("xy_tolerance", xy_tolerance_));
    ASSERT_TRUE(nh_.getParam("command_timeout", command_timeout_));
    ASSERT_TRUE(nh_.getParam("control_rate", control_rate_));
    goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("goal", kBurstGoals);
    ASSERT_TRUE(odom_.waitForCount(1));
    ASSERT_TRUE(diffbot_testing::waitForControllerOdometry(state_)) << "the controller has no odometry";
    ASSERT_TRUE(waitFor([&] { return goal_pub_.getNumSubscribers() > 0; }, kWallTimeout));
    ros::ServiceClient reset = nh_.serviceClient<std_srvs::Empty>("reset");
    ASSERT_TRUE(reset.waitForExistence(ros::Duration(kWallTimeout)));
    std_srvs::Empty srv;
    ASSERT_TRUE(reset.call(srv));
  }

  double speed() const
  {
    const auto o = odom_.get();
    return std::hypot(o->twist.twist.linear.x, o->twist.twist.angular.z);
  }

  double distanceTo(double x, double y) const
  {
    const auto& p = odom_.get()->pose.pose.position;
    return std::hypot(p.x - x, p.y - y);
  }

  ros::NodeHandle nh_;
  Latest<nav_msgs::Odometry> odom_{ nh_, "odom" };
  Latest<diffbot_msgs::ControllerState> state_{ nh_, "controller_state" };
  Latest<diffbot_msgs::WheelVelocities> wheel_cmd_{ nh_, "wheel_cmd" };
  ros::Publisher goal_pub_;
  double xy_tolerance_ = 0.0;
  double command_timeout_ = 0.0;
  double control_rate_ = 0.0;
};

TEST_F(Faults, BurstOfGoalsNewestWins)
{
  // 1000 goals at 1 kHz on the topic, each a little different; the last one is B.
  const size_t states_before = state_.count();
  const ros::Time sim_start = ros::Time::now();
  for (int i = 0; i < kBurstGoals && ros::ok(); ++i)
  {
    const double f = static_cast<double>(i) / kBurstGoals;
    goal_pub_.publish(i + 1 == kBurstGoals ? pose(0.1, 0.1) : pose(-0.2 * f, 0.2 * f));
    ros::WallDuration(kBurstPeriod).sleep();
    ros::spinOnce();
  }
  const double burst_sim = (ros::Time::now() - sim_start).toSec();
  const double states = static_cast<double>(state_.count() - states_before);
  EXPECT_LE(states, kMaxStateRateFactor * control_rate_ * burst_sim + 2.0) << "controller did extra work per goal";
  ASSERT_TRUE(waitFor(
      [&] {
        const auto s = state_.get();
        return s && s->status == diffbot_msgs::ControllerState::REACHED &&
               std::abs(s->goal.pose.position.x - 0.1) < 1e-9 && std::abs(s->goal.pose.position.y - 0.1) < 1e-9;
      },
      kWallTimeout))
      << "the newest goal B was not reached";
  EXPECT_LT(distanceTo(0.1, 0.1), xy_tolerance_);

  // Through the action, over one connection so the order is kept: all but the last are
  // preempted, the last succeeds.
  actionlib::ActionClient<diffbot_msgs::GoToPoseAction> client(nh_, "go_to_pose");
  ASSERT_TRUE(waitFor([&] { return client.isServerConnected(); }, kWallTimeout));
  std::vector<actionlib::ClientGoalHandle<diffbot_msgs::GoToPoseAction>> handles;
  for (int i = 0; i < kActionBurstGoals; ++i)
  {
    diffbot_msgs::GoToPoseGoal goal;
    goal.target_pose = (i + 1 == kActionBurstGoals) ? pose(0.1, -0.1) : pose(0.05, 0.05 * i / kActionBurstGoals);
    handles.push_back(client.sendGoal(goal));
    // 1 kHz: actionlib's client drops goals itself beyond its publisher queue (10) when sent
    // back to back, before they reach the server.
    ros::WallDuration(kBurstPeriod).sleep();
  }
  const auto done = [](const actionlib::ClientGoalHandle<diffbot_msgs::GoToPoseAction>& h) {
    return h.getCommState() == actionlib::CommState::DONE;
  };
  const bool all_done = waitFor([&] {
    for (const auto& h : handles)
    {
      if (!done(h))
        return false;
    }
    return true;
  }, kWallTimeout);
  std::string pending;
  for (size_t i = 0; i < handles.size(); ++i)
  {
    pending += done(handles[i]) ? "" : " " + std::to_string(i) + ":" + handles[i].getCommState().toString();
  }
  ASSERT_TRUE(all_done) << "goals without a final state:" << pending;
  for (int i = 0; i + 1 < kActionBurstGoals; ++i)
  {
    const auto state = handles[i].getTerminalState();
    EXPECT_TRUE(state == actionlib::TerminalState::PREEMPTED || state == actionlib::TerminalState::RECALLED)
        << "goal " << i << " ended " << state.toString();
  }
  EXPECT_EQ(handles.back().getTerminalState(), actionlib::TerminalState::SUCCEEDED);
  EXPECT_TRUE(handles.back().getResult() && handles.back().getResult()->reached);
  EXPECT_LT(distanceTo(0.1, -0.1), xy_tolerance_);
}

TEST_F(Faults, KilledControllerStopsTheRobotAndItsRespawnTakesTheNextGoal)
{
  // Drive towards a far goal, then kill the controller mid-way.
  goal_pub_.publish(pose(1.0, 0.5));
  ASSERT_TRUE(waitFor([&] { return speed() > 10.0 * kStoppedSpeed; }, kWallTimeout));
  const std::string controller = nh_.resolveName("posture_controller");
  ASSERT_EQ(std::system(("rosnode kill " + controller + " >/dev/null 2>&1").c_str()), 0);
  const ros::Time killed = ros::Time::now();
  ASSERT_TRUE(waitFor([&] { return speed() < kStoppedSpeed; }, kWallTimeout)) << "robot did not stop";
  EXPECT_LT((ros::Time::now() - killed).toSec(), command_timeout_ + kBrakingAllowance)
      << "robot stopped later than the watchdog allows";

  // The respawned controller (a new process: state messages again) takes the next goal.
  const size_t before = state_.count();
  ASSERT_TRUE(waitFor([&] { return state_.count() > before + 10; }, kWallTimeout)) << "controller not respawned";
  ASSERT_TRUE(diffbot_testing::waitForControllerOdometry(state_)) << "the respawned controller has no odometry";
  ASSERT_TRUE(waitFor([&] { return goal_pub_.getNumSubscribers() > 0; }, kWallTimeout));
  const auto at = odom_.get()->pose.pose.position;
  goal_pub_.publish(pose(at.x - 0.1, at.y + 0.1));
  ASSERT_TRUE(waitFor(
      [&] {
        const auto s = state_.get();
        return s->status == diffbot_msgs::ControllerState::REACHED &&
               std::abs(s->goal.pose.position.x - (at.x - 0.1)) < 1e-9;
      },
      kWallTimeout));
  EXPECT_LT(distanceTo(at.x - 0.1, at.y + 0.1), xy_tolerance_);
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("reliability_faults_test")
