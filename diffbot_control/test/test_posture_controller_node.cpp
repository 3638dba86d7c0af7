// posture_controller_node against a fake world: this test publishes /clock and odometry of a
// kinematic robot that follows wheel_cmd (eq 1, 4), so each check controls time exactly.

#include <actionlib/client/simple_action_client.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "diffbot_msgs/planar.h"
#include "diffbot_testing/goals.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"

namespace
{

using diffbot_msgs::ControllerState;
using GoToPoseClient = actionlib::SimpleActionClient<diffbot_msgs::GoToPoseAction>;

constexpr double kWorldStep = 0.01;          // sim time per step of the fake world, odom at 100 Hz [s]
constexpr int kKinematicSubsteps = 10;       // Euler substeps of the kinematic robot per world step [-]
constexpr double kWallPerStep = 0.002;       // wall time per world step: 5x faster than real time [s]
constexpr double kStartupTimeout = 10.0;     // wall deadline for connections [s]
constexpr double kWallCap = 60.0;            // wall cap of any single wait [s]
constexpr double kReachDeadline = 20.0;      // sim deadline to reach a goal [s]
constexpr double kReactionTime = 0.2;        // sim time for the controller to react to an input [s]
constexpr double kRefusalDeadline = 20.0;    // sim deadline for a refusal, including the 1 s wall tf2 wait [s]
constexpr double kXyTolerance = 0.005;       // as in posture_controller_node.test [m]
constexpr double kYawTolerance = 0.02;       // as in posture_controller_node.test [rad]
constexpr double kWheelRadius = 0.033;       // [m]
constexpr double kWheelSeparation = 0.16;    // [m]
constexpr double kExact = 1.0e-9;            // equality of values passed through [m, rad]
constexpr double kVelocityTolerance = 1.0e-6;  // equality of computed velocities [m/s]
constexpr int64_t kControlPeriodNs = 20000000;  // control_rate 50 Hz [ns]
constexpr int kLockstepSteps = 100;          // world steps of the lockstep check: 1 s [-]
constexpr double kLockstepWait = 1.0;        // wall wait for the command of one control tick [s]
constexpr char kNodeName[] = "/bot/posture_controller";

double yawOf(const geometry_msgs::Quaternion& q)
{
  return tf2::getYaw(q);
}

using diffbot_testing::makeActionGoal;
using diffbot_testing::makeGoal;

/// Spins until the condition holds or the wall deadline passes (no simulated time passes).
bool waitFor(const std::function<bool()>& condition, double timeout)
{
  return diffbot_testing::waitFor(condition, timeout, kWallPerStep);
}

bool contains(const std::string& text, const std::string& word)
{
  return text.find(word) != std::string::npos;
}

/// The fake world: clock, odometry of a kinematic robot, and what the controller sends back.
class World
{
public:
  World()
  {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
    goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("goal", 10);
    wheel_sub_ = nh_.subscribe("wheel_cmd", 100, &World::wheelCallback, this);
    state_sub_ = nh_.subscribe("controller_state", 100, &World::stateCallback, this);
    rosout_sub_ = nh_.subscribe("/rosout", 1000, &World::logCallback, this);
    reconfigure_ = nh_.serviceClient<dynamic_reconfigure::Reconfigure>("posture_controller/set_parameters");
  }

  /// Advances the world by one step: kinematics with the held wheel command, /clock, odometry.
  void step()
  {
    if (moving_)
    {
      const diffbot_msgs::planar::BodyVelocity body =
          diffbot_msgs::planar::bodyFromWheelSpeeds({ wheel_.right, wheel_.left }, kWheelRadius, kWheelSeparation);
      const double dt = kWorldStep / kKinematicSubsteps;
      for (int i = 0; i < kKinematicSubsteps; ++i)
      {
        x_ += body.v * std::cos(yaw_) * dt;
        y_ += body.v * std::sin(yaw_) * dt;
        yaw_ += body.omega * dt;
      }
    }
    time_ += kWorldStep;
    rosgraph_msgs::Clock clock;
    clock.clock = ros::Time(time_);
    clock_pub_.publish(clock);
    if (publish_odom_)
    {
      nav_msgs::Odometry odom;
      odom.header.stamp = clock.clock;
      odom.header.frame_id = "odom";
      odom.child_frame_id = "base_link";
      odom.pose.pose.position.x = x_;
      odom.pose.pose.position.y = y_;
      odom.pose.pose.orientation.z = std::sin(yaw_ / 2.0);
      odom.pose.pose.orientation.w = std::cos(yaw_ / 2.0);
      odom_pub_.publish(odom);
    }
    ros::spinOnce();
    ros::WallDuration(kWallPerStep).sleep();
    ros::spinOnce();
  }

  /// Steps until the condition holds or sim_timeout of simulated time has passed.
  bool runUntil(const std::function<bool()>& condition, double sim_timeout)
  {
    const double end = time_ + sim_timeout;
    const ros::WallTime wall_end = ros::WallTime::now() + ros::WallDuration(kWallCap);
    while (ros::ok() && time_ < end && ros::WallTime::now() < wall_end)
    {
      step();
      if (condition())
      {
        return true;
      }
    }
    return false;
  }

  /// Steps for a span of simulated time.
  void runFor(double sim_time)
  {
    runUntil([] { return false; }, sim_time);
  }

  void placeRobot(double x, double y, double yaw)
  {
    x_ = x;
    y_ = y;
    yaw_ = yaw;
  }

  bool stateIs(uint8_t status) const { return have_state_ && state_.status == status; }

  bool stateGoalIs(double x, double y) const
  {
    return have_state_ && std::abs(state_.goal.pose.position.x - x) < kExact &&
           std::abs(state_.goal.pose.position.y - y) < kExact;
  }

  /// Number of log lines of the controller at a level whose text contains a word.
  size_t logsContaining(uint8_t level, const std::string& word) const
  {
    size_t n = 0;
    for (const rosgraph_msgs::Log& log : logs_)
    {
      n += (log.level == level && contains(log.msg, word)) ? 1 : 0;
    }
    return n;
  }

  /// Sets one double of the controller's dynamic_reconfigure; returns the value the server reports back.
  double reconfigure(const std::string& name, double value)
  {
    dynamic_reconfigure::Reconfigure srv;
    dynamic_reconfigure::DoubleParameter param;
    param.name = name;
    param.value = value;
    srv.request.config.doubles.push_back(param);
    EXPECT_TRUE(reconfigure_.call(srv)) << "set_parameters " << name;
    for (const auto& d : srv.response.config.doubles)
    {
      if (d.name == name)
      {
        return d.value;
      }
    }
    ADD_FAILURE() << name << " missing from the reconfigure response";
    return std::numeric_limits<double>::quiet_NaN();
  }

  ros::NodeHandle nh_;
  ros::Publisher clock_pub_;
  ros::Publisher odom_pub_;
  ros::Publisher goal_pub_;
  ros::Subscriber wheel_sub_;
  ros::Subscriber state_sub_;
  ros::Subscriber rosout_sub_;
  ros::ServiceClient reconfigure_;

  double time_ = 1.0;  // [s, sim]
  double x_ = 0.0;
  double y_ = 0.0;
  double yaw_ = 0.0;
  bool moving_ = true;
  bool publish_odom_ = true;

  diffbot_msgs::WheelVelocities wheel_;
  size_t wheel_count_ = 0;
  bool wheels_finite_ = true;
  ControllerState state_;
  bool have_state_ = false;
  size_t state_count_ = 0;
  bool record_first_active_ = false;
  double first_active_v_ = 0.0;
  std::vector<rosgraph_msgs::Log> logs_;
  std::vector<ros::Time> state_stamps_;
  std::vector<ros::Time> wheel_stamps_;

private:
  void wheelCallback(const diffbot_msgs::WheelVelocities::ConstPtr& msg)
  {
    wheel_ = *msg;
    ++wheel_count_;
    wheel_stamps_.push_back(msg->header.stamp);
    wheels_finite_ = wheels_finite_ && std::isfinite(msg->right) && std::isfinite(msg->left);
  }

  void stateCallback(const ControllerState::ConstPtr& msg)
  {
    state_ = *msg;
    have_state_ = true;
    ++state_count_;
    state_stamps_.push_back(msg->header.stamp);
    if (record_first_active_ && msg->status == ControllerState::ACTIVE)
    {
      first_active_v_ = msg->v;
      record_first_active_ = false;
    }
  }

  void logCallback(const rosgraph_msgs::Log::ConstPtr& msg)
  {
    if (msg->name == kNodeName)
    {
      logs_.push_back(*msg);
    }
  }
};

class PostureControllerNode : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    world_ = std::make_unique<World>();
    // Action clients wait for a valid (non-zero) sim time: publish the clock until this node sees it.
    rosgraph_msgs::Clock clock;
    clock.clock = ros::Time(world_->time_);
    waitFor(
        [&] {
          world_->clock_pub_.publish(clock);
          return !ros::Time::now().isZero();
        },
        kStartupTimeout);
    main_client_ = std::make_unique<GoToPoseClient>("go_to_pose", false);
    other_client_ = std::make_unique<GoToPoseClient>("go_to_pose", false);
  }

  static void TearDownTestSuite()
  {
    other_client_.reset();
    main_client_.reset();
    world_.reset();
  }

  void SetUp() override
  {
    World& w = *world_;
    ASSERT_TRUE(waitFor(
        [&] {
          return w.clock_pub_.getNumSubscribers() > 0 && w.odom_pub_.getNumSubscribers() > 0 &&
                 w.goal_pub_.getNumSubscribers() > 0 && w.wheel_sub_.getNumPublishers() > 0 &&
                 w.state_sub_.getNumPublishers() > 0;
        },
        kStartupTimeout))
        << "the controller did not connect: subscribers of /clock " << w.clock_pub_.getNumSubscribers() << ", odom "
        << w.odom_pub_.getNumSubscribers() << ", goal " << w.goal_pub_.getNumSubscribers()
        << "; publishers of wheel_cmd " << w.wheel_sub_.getNumPublishers() << ", controller_state "
        << w.state_sub_.getNumPublishers();
  }

  /// Drives a goal on the topic from (x0, y0, yaw0) until REACHED; returns false on timeout.
  bool reachByTopic(const geometry_msgs::PoseStamped& goal, double gx, double gy)
  {
    World& w = *world_;
    w.goal_pub_.publish(goal);
    return w.runUntil([&] { return w.stateIs(ControllerState::REACHED) && w.stateGoalIs(gx, gy); },
                      kReachDeadline);
  }

  bool connectClients()
  {
    return world_->runUntil([] { return main_client_->isServerConnected() && other_client_->isServerConnected(); },
                            kReachDeadline);
  }

  static std::unique_ptr<World> world_;
  static std::unique_ptr<GoToPoseClient> main_client_;
  static std::unique_ptr<GoToPoseClient> other_client_;
};

std::unique_ptr<World> PostureControllerNode::world_;
std::unique_ptr<GoToPoseClient> PostureControllerNode::main_client_;
std::unique_ptr<GoToPoseClient> PostureControllerNode::other_client_;

TEST_F(PostureControllerNode, TopicGoalReachesPaperPointAReversingFirst)
{
  World& w = *world_;
  w.placeRobot(0.0, 0.0, 0.0);
  w.runFor(kReactionTime);
  w.record_first_active_ = true;
  ASSERT_TRUE(reachByTopic(makeGoal(-0.1, 0.1, 0.0), -0.1, 0.1));
  EXPECT_LT(w.first_active_v_, 0.0) << "the robot should back up first towards A";
  EXPECT_LT(std::hypot(w.x_ + 0.1, w.y_ - 0.1), kXyTolerance);
  EXPECT_LT(std::abs(diffbot_msgs::planar::wrapAngle(w.yaw_)), kYawTolerance);
  EXPECT_LT(w.state_.rho, kXyTolerance);
  // Held: zero commands, the robot stays, REACHED goes on.
  const double x = w.x_;
  const double y = w.y_;
  w.runFor(kReactionTime);
  EXPECT_EQ(w.wheel_.right, 0.0);
  EXPECT_EQ(w.wheel_.left, 0.0);
  EXPECT_EQ(w.x_, x);
  EXPECT_EQ(w.y_, y);
  EXPECT_TRUE(w.stateIs(ControllerState::REACHED));
  EXPECT_TRUE(w.wheels_finite_);
}

TEST_F(PostureControllerNode, ActionGoalSucceedsWithResultAndFeedback)
{
  World& w = *world_;
  ASSERT_TRUE(connectClients());
  w.placeRobot(0.0, 0.0, 0.0);
  const size_t reached_logs = w.logsContaining(rosgraph_msgs::Log::INFO, "reached after");
  size_t feedback_count = 0;
  main_client_->sendGoal(makeActionGoal(makeGoal(0.1, 0.1, 0.5)), GoToPoseClient::SimpleDoneCallback(),
                         GoToPoseClient::SimpleActiveCallback(),
                         [&](const diffbot_msgs::GoToPoseFeedbackConstPtr& f) {
                           feedback_count += std::isfinite(f->rho) && std::isfinite(f->alpha) ? 1 : 0;
                         });
  ASSERT_TRUE(w.runUntil([&] { return main_client_->getState().isDone(); }, kReachDeadline));
  EXPECT_EQ(main_client_->getState(), actionlib::SimpleClientGoalState::SUCCEEDED);
  const auto result = main_client_->getResult();
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->reached);
  EXPECT_LT(result->position_error, kXyTolerance);
  EXPECT_LT(std::abs(result->yaw_error), kYawTolerance);
  EXPECT_GT(result->elapsed, 0.0);
  EXPECT_LT(result->elapsed, kReachDeadline);
  EXPECT_TRUE(result->message.empty()) << result->message;
  EXPECT_GT(feedback_count, 0u);
  EXPECT_LT(std::hypot(w.x_ - 0.1, w.y_ - 0.1), kXyTolerance);
  EXPECT_LT(std::abs(diffbot_msgs::planar::wrapAngle(0.5 - w.yaw_)), kYawTolerance);
  // One log line per reached goal.
  EXPECT_TRUE(w.runUntil(
      [&] { return w.logsContaining(rosgraph_msgs::Log::INFO, "reached after") >= reached_logs + 1; }, kReactionTime));
  w.runFor(kReactionTime);
  EXPECT_EQ(w.logsContaining(rosgraph_msgs::Log::INFO, "reached after"), reached_logs + 1);
}

TEST_F(PostureControllerNode, InvalidGoalsAreRefusedWhileAValidGoalRuns)
{
  World& w = *world_;
  ASSERT_TRUE(connectClients());
  w.placeRobot(0.0, 0.0, 0.0);
  const double gx = 1.0;
  const double gy = 0.5;
  main_client_->sendGoal(makeActionGoal(makeGoal(gx, gy, 1.0)));
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::ACTIVE) && w.stateGoalIs(gx, gy); },
                         kReactionTime));
  const size_t warnings_before = w.logsContaining(rosgraph_msgs::Log::WARN, "refused");
  const auto stillRunning = [&] {
    return w.stateGoalIs(gx, gy) && main_client_->getState() == actionlib::SimpleClientGoalState::ACTIVE;
  };

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  // On the topic: NaN position, a tilted quaternion, an infinite position.
  geometry_msgs::PoseStamped bad_x = makeGoal(0.2, 0.2, 0.0);
  bad_x.pose.position.x = nan;
  geometry_msgs::PoseStamped tilted = makeGoal(0.2, 0.2, 0.0);
  tilted.pose.orientation.x = std::sin(0.3);
  tilted.pose.orientation.w = std::cos(0.3);
  geometry_msgs::PoseStamped bad_y = makeGoal(0.2, 0.2, 0.0);
  bad_y.pose.position.y = inf;
  // Topic goals are taken one per control tick, the newest: each is refused before the next is sent.
  size_t topic_refusals = 0;
  for (const auto& bad : { bad_x, tilted, bad_y })
  {
    w.goal_pub_.publish(bad);
    ++topic_refusals;
    EXPECT_TRUE(w.runUntil(
        [&] { return w.logsContaining(rosgraph_msgs::Log::WARN, "refused") >= warnings_before + topic_refusals; },
        kRefusalDeadline));
    EXPECT_TRUE(stillRunning());
  }

  // Through the action: zero quaternion, quaternion of length 1.5, a frame tf2 does not know.
  struct ActionCase
  {
    geometry_msgs::PoseStamped pose;
    std::string expected;
  };
  std::vector<ActionCase> action_cases;
  geometry_msgs::PoseStamped zero_q = makeGoal(0.2, 0.2, 0.0);
  zero_q.pose.orientation.w = 0.0;
  action_cases.push_back({ zero_q, "target_pose.pose.orientation is a quaternion of zero length" });
  geometry_msgs::PoseStamped long_q = makeGoal(0.2, 0.2, 0.0);
  long_q.pose.orientation.w = 1.5;
  action_cases.push_back({ long_q, "target_pose.pose.orientation has length 1.5" });
  action_cases.push_back({ makeGoal(0.2, 0.2, 0.0, "nowhere"), "header.frame_id 'nowhere'" });
  for (const ActionCase& c : action_cases)
  {
    other_client_->sendGoal(makeActionGoal(c.pose));
    ASSERT_TRUE(w.runUntil([&] { return other_client_->getState().isDone(); }, kRefusalDeadline)) << c.expected;
    EXPECT_EQ(other_client_->getState(), actionlib::SimpleClientGoalState::ABORTED) << c.expected;
    EXPECT_TRUE(contains(other_client_->getState().getText(), c.expected)) << other_client_->getState().getText();
    const auto result = other_client_->getResult();
    ASSERT_TRUE(result);
    EXPECT_FALSE(result->reached);
    EXPECT_TRUE(contains(result->message, c.expected)) << result->message;
    // The valid goal runs on (or has been reached meanwhile), never preempted.
    EXPECT_TRUE(stillRunning() || main_client_->getState() == actionlib::SimpleClientGoalState::SUCCEEDED);
  }

  // Exactly one warning per refused goal, each saying why.
  const size_t refused = 6;
  EXPECT_TRUE(w.runUntil(
      [&] { return w.logsContaining(rosgraph_msgs::Log::WARN, "refused") >= warnings_before + refused; },
      kReactionTime));
  w.runFor(kReactionTime);
  EXPECT_EQ(w.logsContaining(rosgraph_msgs::Log::WARN, "refused"), warnings_before + refused);
  EXPECT_EQ(w.logsContaining(rosgraph_msgs::Log::WARN, "pose.position.x = nan is not finite"), 1u);
  EXPECT_EQ(w.logsContaining(rosgraph_msgs::Log::WARN, "pose.position.y = inf is not finite"), 1u);
  EXPECT_EQ(w.logsContaining(rosgraph_msgs::Log::WARN, "tilts the robot out of the plane"), 1u);

  ASSERT_TRUE(w.runUntil([&] { return main_client_->getState().isDone(); }, kReachDeadline));
  EXPECT_EQ(main_client_->getState(), actionlib::SimpleClientGoalState::SUCCEEDED);
  EXPECT_LT(std::hypot(w.x_ - gx, w.y_ - gy), kXyTolerance);
  EXPECT_TRUE(w.wheels_finite_);
}

TEST_F(PostureControllerNode, NearlyUnitQuaternionIsNormalisedWithAWarning)
{
  World& w = *world_;
  w.placeRobot(0.0, 0.0, 0.0);
  geometry_msgs::PoseStamped goal = makeGoal(0.05, 0.02, 0.3);
  goal.pose.orientation.z *= 1.005;
  goal.pose.orientation.w *= 1.005;
  ASSERT_TRUE(reachByTopic(goal, 0.05, 0.02));
  EXPECT_NEAR(yawOf(w.state_.goal.pose.orientation), 0.3, kExact);
  EXPECT_TRUE(w.runUntil([&] { return w.logsContaining(rosgraph_msgs::Log::WARN, "normalised") == 1; },
                         kReactionTime));
}

TEST_F(PostureControllerNode, GoalsInAnotherFrameAreBroughtIntoOdom)
{
  World& w = *world_;
  ASSERT_TRUE(connectClients());
  tf2_ros::StaticTransformBroadcaster broadcaster;
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time(w.time_);
  t.header.frame_id = "odom";
  t.child_frame_id = "target";
  t.transform.translation.x = 0.1;
  t.transform.translation.y = -0.05;
  t.transform.rotation.z = std::sin(M_PI / 4.0);
  t.transform.rotation.w = std::cos(M_PI / 4.0);
  broadcaster.sendTransform(t);

  // (0.1, 0) in "target" is (0.1, 0.05) in odom, yaw pi/2.
  w.placeRobot(0.0, 0.0, 0.0);
  ASSERT_TRUE(reachByTopic(makeGoal(0.1, 0.0, 0.0, "target"), 0.1, 0.05));
  EXPECT_NEAR(yawOf(w.state_.goal.pose.orientation), M_PI / 2.0, 1e-6);
  EXPECT_LT(std::hypot(w.x_ - 0.1, w.y_ - 0.05), kXyTolerance);
  EXPECT_LT(std::abs(diffbot_msgs::planar::wrapAngle(M_PI / 2.0 - w.yaw_)), kYawTolerance);

  // Through the action, with a leading slash: (0, 0.1) yaw -pi/2 in "target" is (0, -0.05), yaw 0.
  main_client_->sendGoal(makeActionGoal(makeGoal(0.0, 0.1, -M_PI / 2.0, "/target")));
  ASSERT_TRUE(w.runUntil([&] { return main_client_->getState().isDone(); }, kReachDeadline));
  EXPECT_EQ(main_client_->getState(), actionlib::SimpleClientGoalState::SUCCEEDED);
  EXPECT_LT(std::hypot(w.x_ - 0.0, w.y_ + 0.05), kXyTolerance);
  EXPECT_LT(std::abs(diffbot_msgs::planar::wrapAngle(w.yaw_)), kYawTolerance);
}

TEST_F(PostureControllerNode, NewGoalPreemptsTheRunningOne)
{
  World& w = *world_;
  ASSERT_TRUE(connectClients());
  w.placeRobot(0.0, 0.0, 0.0);
  main_client_->sendGoal(makeActionGoal(makeGoal(1.0, 0.0, 0.0)));
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::ACTIVE) && w.stateGoalIs(1.0, 0.0); },
                         kReactionTime));
  w.goal_pub_.publish(makeGoal(0.0, 0.05, 0.0));
  ASSERT_TRUE(w.runUntil([&] { return main_client_->getState().isDone(); }, kReactionTime));
  EXPECT_EQ(main_client_->getState(), actionlib::SimpleClientGoalState::PREEMPTED);
  EXPECT_TRUE(contains(main_client_->getState().getText(), "preempted")) << main_client_->getState().getText();
  ASSERT_TRUE(main_client_->getResult());
  EXPECT_FALSE(main_client_->getResult()->reached);
  EXPECT_TRUE(w.runUntil([&] { return w.stateGoalIs(0.0, 0.05); }, kReactionTime));
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::REACHED); }, kReachDeadline));
}

TEST_F(PostureControllerNode, CancelStopsTheRobot)
{
  World& w = *world_;
  ASSERT_TRUE(connectClients());
  w.placeRobot(0.0, 0.0, 0.0);
  main_client_->sendGoal(makeActionGoal(makeGoal(1.0, 0.3, 0.0)));
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::ACTIVE) && w.stateGoalIs(1.0, 0.3); },
                         kReactionTime));
  w.runFor(kReactionTime);
  EXPECT_NE(w.wheel_.right, 0.0);
  main_client_->cancelGoal();
  ASSERT_TRUE(w.runUntil([&] { return main_client_->getState().isDone(); }, kReactionTime));
  EXPECT_EQ(main_client_->getState(), actionlib::SimpleClientGoalState::PREEMPTED);
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::IDLE); }, kReactionTime));
  w.runFor(kReactionTime);
  EXPECT_EQ(w.wheel_.right, 0.0);
  EXPECT_EQ(w.wheel_.left, 0.0);
  const double x = w.x_;
  const size_t after_cancel = w.wheel_count_;
  w.runFor(kReactionTime);
  EXPECT_EQ(w.x_, x);
  EXPECT_EQ(w.wheel_count_, after_cancel) << "commands after the one zero that ended the goal";
}

TEST_F(PostureControllerNode, TicksFallOnTheControlGridAsALockstepSimulatorNeeds)
{
  // A lockstep simulator stops at every multiple of the control period until a wheel_cmd stamped
  // with that time arrives. Here the world does the same, from a clock moved off the grid first.
  World& w = *world_;
  // Commands flow while a goal is driven: a far goal, the robot frozen, so it stays ACTIVE.
  w.moving_ = false;
  w.placeRobot(0.0, 0.0, 0.0);
  w.goal_pub_.publish(makeGoal(5.0, 0.0, 0.0));
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::ACTIVE) && w.stateGoalIs(5.0, 0.0); },
                         kReactionTime));
  w.time_ += 0.003;
  w.runFor(kReactionTime);
  w.time_ = std::ceil(w.time_ / kWorldStep) * kWorldStep;  // back on the 10 ms grid of the clock
  w.runFor(kReactionTime);
  w.state_stamps_.clear();
  w.wheel_stamps_.clear();
  size_t missed = 0;
  for (int i = 0; i < kLockstepSteps; ++i)
  {
    w.step();
    const ros::Time tick(w.time_);
    if (static_cast<int64_t>(tick.toNSec()) % kControlPeriodNs == 0)
    {
      missed += waitFor([&] { return !w.wheel_stamps_.empty() && w.wheel_stamps_.back() >= tick; },
                         kLockstepWait) ? 0 : 1;
    }
  }
  EXPECT_EQ(missed, 0u);
  ASSERT_GT(w.wheel_stamps_.size(), 10u);
  for (const auto* stamps : { &w.state_stamps_, &w.wheel_stamps_ })
  {
    for (size_t i = 0; i < stamps->size(); ++i)
    {
      EXPECT_EQ(static_cast<int64_t>((*stamps)[i].toNSec()) % kControlPeriodNs, 0) << (*stamps)[i];
      if (i > 0)
      {
        EXPECT_EQ(static_cast<int64_t>(((*stamps)[i] - (*stamps)[i - 1]).toNSec()), kControlPeriodNs) << (*stamps)[i];
      }
    }
  }
  w.moving_ = true;
}

TEST_F(PostureControllerNode, GainsAndTolerancesAreReconfigurableAndInvalidValuesRefused)
{
  World& w = *world_;
  ASSERT_TRUE(waitFor([&] { return w.reconfigure_.exists(); }, kStartupTimeout));
  w.moving_ = false;  // a frozen robot: the commands depend on the gains only
  w.placeRobot(0.0, 0.0, 0.0);
  w.goal_pub_.publish(makeGoal(0.05, 0.0, 0.0));  // rho 0.05 straight ahead: v = K1 rho, omega = 0
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::ACTIVE) && w.stateGoalIs(0.05, 0.0); },
                         kReactionTime));
  EXPECT_NEAR(w.state_.v, 0.05, kVelocityTolerance);

  EXPECT_EQ(w.reconfigure("K1", 2.0), 2.0);
  EXPECT_TRUE(w.runUntil([&] { return std::abs(w.state_.v - 0.10) < kVelocityTolerance; }, kReactionTime));
  EXPECT_EQ(w.reconfigure("K1", 0.0), 2.0);  // refused: the previous value stays
  EXPECT_EQ(w.reconfigure("K1", -3.0), 2.0);
  EXPECT_EQ(w.reconfigure("K2", std::numeric_limits<double>::quiet_NaN()), 3.0);
  w.runFor(kReactionTime);
  EXPECT_NEAR(w.state_.v, 0.10, kVelocityTolerance);
  // 0 and -3 (clamped to the lower bound 0 by dynamic_reconfigure) each give one error.
  EXPECT_TRUE(w.runUntil([&] { return w.logsContaining(rosgraph_msgs::Log::ERROR, "'K1' = 0") == 2; },
                         kReactionTime));
  EXPECT_TRUE(w.runUntil([&] { return w.logsContaining(rosgraph_msgs::Log::ERROR, "'K2' = nan") == 1; },
                         kReactionTime));
  EXPECT_EQ(w.reconfigure("max_wheel_speed", 1.0), 1.0);  // v = 0.1 needs 3 rad/s: scaled to 1
  EXPECT_TRUE(w.runUntil([&] { return std::abs(w.wheel_.right - 1.0) < kVelocityTolerance; }, kReactionTime));
  EXPECT_EQ(w.reconfigure("max_wheel_speed", 6.0), 6.0);
  EXPECT_EQ(w.reconfigure("K1", 1.0), 1.0);

  // A wider position tolerance makes the goal 5 cm ahead count as reached.
  EXPECT_EQ(w.reconfigure("xy_tolerance", 0.1), 0.1);
  EXPECT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::REACHED); }, kReactionTime));
  EXPECT_EQ(w.reconfigure("xy_tolerance", kXyTolerance), kXyTolerance);
  w.moving_ = true;
}

/// Runs the node in a namespace holding the test's parameters with one key changed or removed.
struct BadParamCase
{
  std::string key;
  std::optional<XmlRpc::XmlRpcValue> value;  ///< empty: the key is missing
  std::string expected;                     ///< text the single output line must contain
  std::string output;                       ///< the node's ~output (empty: not set)
};

TEST_F(PostureControllerNode, BadParametersExitNonZeroWithOneLineNamingTheKey)
{
  // Everything the controller reads: the wheel geometry and its own keys (none of the simulator's).
  const char* keys[] = { "wheel_radius", "wheel_separation", "K1", "K2", "K3", "control_rate", "xy_tolerance",
                         "yaw_tolerance", "stopping_time", "max_wheel_speed", "odom_timeout" };
  const std::vector<BadParamCase> cases = {
    { "K1", XmlRpc::XmlRpcValue(-1.0), "parameter '/bad0/K1' = -1 is invalid", "" },
    { "K2", std::nullopt, "parameter '/bad1/K2' is missing", "" },
    { "K3", XmlRpc::XmlRpcValue("strong"), "parameter '/bad2/K3' = ", "" },
    { "control_rate", XmlRpc::XmlRpcValue(0), "parameter '/bad3/control_rate' = 0 is invalid", "" },
    { "odom_timeout", XmlRpc::XmlRpcValue(-0.5), "parameter '/bad4/odom_timeout' = -0.5 is invalid", "" },
    { "wheel_radius", XmlRpc::XmlRpcValue(0.0), "parameter '/bad5/wheel_radius' = 0 is invalid", "" },
    { "xy_tolerance", XmlRpc::XmlRpcValue(true), "parameter '/bad6/xy_tolerance' = ", "" },
    { "stopping_time", XmlRpc::XmlRpcValue(0.0), "parameter '/bad7/stopping_time' = 0 is invalid", "" },
    { "max_linear_velocity", XmlRpc::XmlRpcValue(-0.2), "parameter '/bad8/max_linear_velocity' = -0.2 is invalid", "" },
    // A Twist has no stamp: lockstep needs wheel_cmd.
    { "lockstep", XmlRpc::XmlRpcValue(true), "'~output' = 'cmd_vel' cannot be used with '/bad9/lockstep' = true",
      "cmd_vel" },
    { "K1", XmlRpc::XmlRpcValue(2.0), "parameter '/bad10/bad_params_10/output' = 'spin' is invalid", "spin" },
  };
  for (size_t i = 0; i < cases.size(); ++i)
  {
    const BadParamCase& c = cases[i];
    const std::string ns = "/bad" + std::to_string(i);
    for (const char* key : keys)
    {
      XmlRpc::XmlRpcValue value;
      ASSERT_TRUE(ros::param::get(std::string("/bot/") + key, value)) << key;
      if (c.key != key)
      {
        ros::param::set(ns + "/" + key, value);
      }
      else if (c.value)
      {
        ros::param::set(ns + "/" + key, *c.value);
      }
    }
    if (std::find(std::begin(keys), std::end(keys), c.key) == std::end(keys) && c.value)
    {
      ros::param::set(ns + "/" + c.key, *c.value);  // an optional key
    }
    if (!c.output.empty())
    {
      ros::param::set(ns + "/bad_params_" + std::to_string(i) + "/output", c.output);
    }
    const std::string command = std::string(POSTURE_CONTROLLER_EXECUTABLE) + " __ns:=" + ns +
                                " __name:=bad_params_" + std::to_string(i) + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::array<char, 512> buffer{};
    std::vector<std::string> lines;
    while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr)
    {
      std::string line(buffer.data());
      if (!line.empty() && line.back() == '\n')
      {
        line.pop_back();
      }
      if (!line.empty())
      {
        lines.push_back(line);
      }
    }
    const int status = pclose(pipe);
    ASSERT_TRUE(WIFEXITED(status)) << c.key;
    EXPECT_NE(WEXITSTATUS(status), 0) << c.key;
    ASSERT_EQ(lines.size(), 1u) << c.key << ": " << (lines.empty() ? "" : lines.front());
    EXPECT_TRUE(contains(lines.front(), c.expected)) << lines.front();
    EXPECT_TRUE(contains(lines.front(), "FATAL")) << lines.front();
  }
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("test_posture_controller_node")
