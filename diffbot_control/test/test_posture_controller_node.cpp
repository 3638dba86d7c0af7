// posture_controller_node against the kit's fake world: this test publishes /clock and the odometry
// of a kinematic robot that follows wheel_cmd (eq 1, 4), so each check controls time exactly.

#include <actionlib_msgs/GoalStatusArray.h>
#include <actionlib/client/simple_action_client.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "diffbot_control/controller_params.h"
#include "diffbot_msgs/planar.h"
#include "diffbot_testing/fake_world.h"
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
using diffbot_msgs::planar::Pose2D;
using diffbot_msgs::planar::wrapAngle;
using diffbot_testing::FakeWorld;
using diffbot_testing::FakeWorldOptions;
using diffbot_testing::makeActionGoal;
using diffbot_testing::makeGoal;
using diffbot_testing::waitFor;
using diffbot_testing::yawOf;
using GoToPoseClient = actionlib::SimpleActionClient<diffbot_msgs::GoToPoseAction>;

constexpr int64_t kOffGridNs = 3000000;      // how far the lockstep check moves the clock off the grid [ns]
constexpr double kStartupTimeout = 10.0;     // wall deadline for connections [s]
constexpr double kWallCap = 60.0;            // wall cap of any single wait [s]
constexpr double kReachDeadline = 20.0;      // sim deadline to reach a goal [s]
constexpr double kReactionTime = 0.2;        // sim time for the controller to react to an input [s]
constexpr double kRefusalDeadline = 20.0;    // sim deadline for a refusal, including the 1 s wall tf2 wait [s]
constexpr double kXyTolerance = 0.005;       // as in posture_controller_node.test [m]
constexpr double kYawTolerance = 0.02;       // as in posture_controller_node.test [rad]
constexpr double kWheelRadius = 0.033;       // as in posture_controller_node.test [m]
constexpr double kWheelSeparation = 0.16;    // as in posture_controller_node.test [m]
constexpr double kExact = 1.0e-9;            // equality of values passed through [m, rad]
constexpr double kVelocityTolerance = 1.0e-6;  // equality of computed velocities [m/s]
constexpr int64_t kControlPeriodNs = 20000000;  // control_rate 50 Hz [ns]
constexpr int kLockstepSteps = 100;          // world steps of the lockstep check: 1 s [-]
constexpr double kTickWait = 0.5;            // wall wait for the controller's state of one tick [s]
constexpr double kTickPoll = 0.0005;         // wall pause between two looks for it [s]
constexpr double kLockstepWait = 1.0;        // wall wait for the command of one control tick [s]
constexpr char kNodeName[] = "/bot/posture_controller";

bool contains(const std::string& text, const std::string& word)
{
  return text.find(word) != std::string::npos;
}

/// The kit's world with the .test file's wheels; its steps (10 ms: odometry at 100 Hz, 2 ms of wall
/// time each: 5x faster than real time) as the kit has them.
FakeWorldOptions worldOptions()
{
  FakeWorldOptions options;
  options.wheel_radius = kWheelRadius;
  options.wheel_separation = kWheelSeparation;
  return options;
}

/// The controller's surroundings: the kit's fake world (clock, odometry of a kinematic robot on
/// wheel_cmd), the goal topic, the controller's state, log and reconfigure service.
class Rig
{
public:
  Rig()
  {
    // At each control tick the world's clock waits for the controller's state of that tick: on a
    // busy machine the run slows down, instead of the clock passing a tick before the controller
    // has served it (its reaction would then take more simulated time, and the status it
    // publishes at the tick carry a clock a step past it).
    world.paceOnTicks(
        kControlPeriodNs, [this](int64_t tick) { return stateAtOrAfter(tick); }, kTickWait, kTickPoll);
    world.onWheels([this](const diffbot_msgs::WheelVelocities& msg) {
      wheel = msg;
      wheels_finite = wheels_finite && std::isfinite(msg.right) && std::isfinite(msg.left);
    });
    state.onMessage([this](const ControllerState& msg) {
      state_stamps.push_back(msg.header.stamp);
      if (record_first_active && msg.status == ControllerState::ACTIVE)
      {
        first_active_v = msg.v;
        record_first_active = false;
      }
    });
  }

  /// Steps the world until the condition holds or sim_timeout of simulated time has passed [s].
  bool runUntil(const std::function<bool()>& condition, double sim_timeout)
  {
    return world.runUntil(condition, sim_timeout, kWallCap);
  }

  /// Steps for a span of simulated time [s].
  void runFor(double sim_time) { world.runFor(sim_time, kWallCap); }

  /// Whether the controller's latest state is stamped at or after `tick_ns` [ns].
  bool stateAtOrAfter(int64_t tick_ns) const
  {
    const ControllerState::ConstPtr msg = state.get();
    return msg && static_cast<int64_t>(msg->header.stamp.toNSec()) >= tick_ns;
  }

  /// The controller's latest state (a default one before the first).
  ControllerState latest() const
  {
    const ControllerState::ConstPtr msg = state.get();
    return msg ? *msg : ControllerState();
  }

  bool stateIs(uint8_t status) const
  {
    const ControllerState::ConstPtr msg = state.get();
    return msg && msg->status == status;
  }

  bool stateGoalIs(double x, double y) const
  {
    const ControllerState::ConstPtr msg = state.get();
    return msg && std::abs(msg->goal.pose.position.x - x) < kExact && std::abs(msg->goal.pose.position.y - y) < kExact;
  }

  /// Number of log lines of the controller at a level whose text contains a word.
  size_t logsContaining(uint8_t level, const std::string& word) const { return log.countAt(level, { word }); }

  /// Number of wheel_cmd messages received.
  size_t wheelCount() const { return world.commandStamps().size(); }

  /// Sets one double of the controller's dynamic_reconfigure; returns the value the server reports back.
  double reconfigure(const std::string& name, double value)
  {
    dynamic_reconfigure::Reconfigure srv;
    dynamic_reconfigure::DoubleParameter param;
    param.name = name;
    param.value = value;
    srv.request.config.doubles.push_back(param);
    EXPECT_TRUE(reconfigure_client.call(srv)) << "set_parameters " << name;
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

  ros::NodeHandle nh;
  FakeWorld world{ nh, worldOptions() };
  diffbot_testing::Latest<ControllerState> state{ nh, "controller_state" };
  diffbot_testing::Latest<geometry_msgs::PoseStamped> current_goal{ nh, "current_goal" };
  diffbot_testing::LogWatch log{ nh, kNodeName };
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("goal", 10);
  ros::ServiceClient reconfigure_client =
      nh.serviceClient<dynamic_reconfigure::Reconfigure>("posture_controller/set_parameters");

  diffbot_msgs::WheelVelocities wheel;  ///< the latest wheel_cmd
  bool wheels_finite = true;            ///< every wheel_cmd so far was finite
  std::vector<ros::Time> state_stamps;  ///< stamps of every controller_state
  bool record_first_active = false;     ///< take the v of the next ACTIVE state
  double first_active_v = 0.0;          ///< [m/s]
};

class PostureControllerNode : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    rig_ = std::make_unique<Rig>();
    // Action clients wait for a valid (non-zero) sim time: publish the clock until this node sees it.
    waitFor(
        [&] {
          rig_->world.publishClock(rig_->world.timeNs());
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
    rig_.reset();
  }

  void SetUp() override
  {
    const FakeWorld& world = rig_->world;
    ASSERT_TRUE(waitFor(
        [&] {
          return world.clockPublisher().getNumSubscribers() > 0 && world.odomPublisher().getNumSubscribers() > 0 &&
                 rig_->goal_pub.getNumSubscribers() > 0 && world.commandSubscriber().getNumPublishers() > 0 &&
                 rig_->state.publishers() > 0;
        },
        kStartupTimeout))
        << "the controller did not connect: subscribers of /clock " << world.clockPublisher().getNumSubscribers()
        << ", odom " << world.odomPublisher().getNumSubscribers() << ", goal " << rig_->goal_pub.getNumSubscribers()
        << "; publishers of wheel_cmd " << world.commandSubscriber().getNumPublishers() << ", controller_state "
        << rig_->state.publishers();
  }

  /// Drives a goal on the topic until REACHED; returns false on timeout.
  bool reachByTopic(const geometry_msgs::PoseStamped& goal, double gx, double gy)
  {
    Rig& w = *rig_;
    w.goal_pub.publish(goal);
    return w.runUntil([&] { return w.stateIs(ControllerState::REACHED) && w.stateGoalIs(gx, gy); }, kReachDeadline);
  }

  bool connectClients()
  {
    return rig_->runUntil([] { return main_client_->isServerConnected() && other_client_->isServerConnected(); },
                          kReachDeadline);
  }

  static std::unique_ptr<Rig> rig_;
  static std::unique_ptr<GoToPoseClient> main_client_;
  static std::unique_ptr<GoToPoseClient> other_client_;
};

std::unique_ptr<Rig> PostureControllerNode::rig_;
std::unique_ptr<GoToPoseClient> PostureControllerNode::main_client_;
std::unique_ptr<GoToPoseClient> PostureControllerNode::other_client_;

TEST_F(PostureControllerNode, TopicGoalReachesPaperPointAReversingFirst)
{
  Rig& w = *rig_;
  w.world.place(Pose2D{});
  w.runFor(kReactionTime);
  w.record_first_active = true;
  ASSERT_TRUE(reachByTopic(makeGoal(-0.1, 0.1, 0.0), -0.1, 0.1));
  EXPECT_LT(w.first_active_v, 0.0) << "the robot should back up first towards A";
  const Pose2D reached = w.world.pose();
  EXPECT_LT(std::hypot(reached.x + 0.1, reached.y - 0.1), kXyTolerance);
  EXPECT_LT(std::abs(wrapAngle(reached.yaw)), kYawTolerance);
  EXPECT_LT(w.latest().rho, kXyTolerance);
  // Held: zero commands, the robot stays, REACHED goes on.
  w.runFor(kReactionTime);
  EXPECT_EQ(w.wheel.right, 0.0);
  EXPECT_EQ(w.wheel.left, 0.0);
  EXPECT_EQ(w.world.pose().x, reached.x);
  EXPECT_EQ(w.world.pose().y, reached.y);
  EXPECT_TRUE(w.stateIs(ControllerState::REACHED));
  EXPECT_TRUE(w.wheels_finite);
}

TEST_F(PostureControllerNode, ActionGoalSucceedsWithResultAndFeedback)
{
  Rig& w = *rig_;
  ASSERT_TRUE(connectClients());
  w.world.place(Pose2D{});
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
  const Pose2D pose = w.world.pose();
  EXPECT_LT(std::hypot(pose.x - 0.1, pose.y - 0.1), kXyTolerance);
  EXPECT_LT(std::abs(wrapAngle(0.5 - pose.yaw)), kYawTolerance);
  // One log line per reached goal.
  EXPECT_TRUE(w.runUntil(
      [&] { return w.logsContaining(rosgraph_msgs::Log::INFO, "reached after") >= reached_logs + 1; }, kReactionTime));
  w.runFor(kReactionTime);
  EXPECT_EQ(w.logsContaining(rosgraph_msgs::Log::INFO, "reached after"), reached_logs + 1);
}

TEST_F(PostureControllerNode, InvalidGoalsAreRefusedWhileAValidGoalRuns)
{
  Rig& w = *rig_;
  ASSERT_TRUE(connectClients());
  w.world.place(Pose2D{});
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
    w.goal_pub.publish(bad);
    ++topic_refusals;
    EXPECT_TRUE(w.runUntil(
        [&] { return w.logsContaining(rosgraph_msgs::Log::WARN, "refused") >= warnings_before + topic_refusals; },
        kRefusalDeadline));
    EXPECT_TRUE(stillRunning());
  }

  // Through the action: zero quaternion, a NaN in the quaternion, a frame tf2 does not know.
  struct ActionCase
  {
    geometry_msgs::PoseStamped pose;
    std::string expected;
  };
  std::vector<ActionCase> action_cases;
  geometry_msgs::PoseStamped zero_q = makeGoal(0.2, 0.2, 0.0);
  zero_q.pose.orientation.w = 0.0;
  action_cases.push_back({ zero_q, "target_pose.pose.orientation is a quaternion of zero length" });
  geometry_msgs::PoseStamped nan_q = makeGoal(0.2, 0.2, 0.0);
  nan_q.pose.orientation.z = nan;
  action_cases.push_back({ nan_q, "target_pose.pose.orientation.z = nan is not finite" });
  // What was waited for and how long, and tf2's own words (not its "timeout was 0").
  action_cases.push_back({ makeGoal(0.2, 0.2, 0.0, "nowhere"),
                           "header.frame_id 'nowhere' cannot be transformed into 'odom': waited 1 s (wall clock) "
                           "for the transform at the latest time; tf2: " });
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
  const Pose2D pose = w.world.pose();
  EXPECT_LT(std::hypot(pose.x - gx, pose.y - gy), kXyTolerance);
  EXPECT_TRUE(w.wheels_finite);
}

TEST_F(PostureControllerNode, AnyNonUnitQuaternionIsNormalisedWithAWarningAsMoveBaseDoes)
{
  Rig& w = *rig_;
  w.world.place(Pose2D{});
  geometry_msgs::PoseStamped goal = makeGoal(0.05, 0.02, 0.3);
  goal.pose.orientation.z *= 1.005;
  goal.pose.orientation.w *= 1.005;
  ASSERT_TRUE(reachByTopic(goal, 0.05, 0.02));
  EXPECT_NEAR(yawOf(w.latest().goal.pose.orientation), 0.3, kExact);
  EXPECT_TRUE(w.runUntil([&] { return w.logsContaining(rosgraph_msgs::Log::WARN, "normalised") == 1; },
                         kReactionTime));
  // {z: 0.5, w: 1}, length 1.118: what a hand-typed rostopic goal looks like.
  geometry_msgs::PoseStamped typed = makeGoal(0.0, 0.05, 0.0);
  typed.pose.orientation.z = 0.5;
  typed.pose.orientation.w = 1.0;
  ASSERT_TRUE(reachByTopic(typed, 0.0, 0.05));
  EXPECT_NEAR(yawOf(w.latest().goal.pose.orientation), 2.0 * std::atan2(0.5, 1.0), kExact);
  EXPECT_TRUE(w.runUntil(
      [&] { return w.logsContaining(rosgraph_msgs::Log::WARN, "orientation has length 1.118") == 1; }, kReactionTime));
  EXPECT_EQ(w.logsContaining(rosgraph_msgs::Log::WARN, "normalised"), 2u) << "one warning per goal";
}

TEST_F(PostureControllerNode, GoalsInAnotherFrameAreBroughtIntoOdom)
{
  Rig& w = *rig_;
  ASSERT_TRUE(connectClients());
  tf2_ros::StaticTransformBroadcaster broadcaster;
  geometry_msgs::TransformStamped t;
  t.header.stamp = w.world.time();
  t.header.frame_id = "odom";
  t.child_frame_id = "target";
  t.transform.translation.x = 0.1;
  t.transform.translation.y = -0.05;
  t.transform.rotation = diffbot_testing::yawQuaternion(M_PI / 2.0);
  broadcaster.sendTransform(t);

  // (0.1, 0) in "target" is (0.1, 0.05) in odom, yaw pi/2.
  w.world.place(Pose2D{});
  ASSERT_TRUE(reachByTopic(makeGoal(0.1, 0.0, 0.0, "target"), 0.1, 0.05));
  EXPECT_NEAR(yawOf(w.latest().goal.pose.orientation), M_PI / 2.0, 1e-6);
  // current_goal, what rviz draws: the goal as accepted, in odom.
  const geometry_msgs::PoseStamped::ConstPtr drawn = w.current_goal.get();
  ASSERT_TRUE(drawn != nullptr) << "no current_goal";
  EXPECT_EQ(drawn->header.frame_id, "odom");
  EXPECT_NEAR(drawn->pose.position.x, 0.1, 1e-9);
  EXPECT_NEAR(drawn->pose.position.y, 0.05, 1e-9);
  EXPECT_NEAR(yawOf(drawn->pose.orientation), M_PI / 2.0, 1e-6);
  const Pose2D in_target = w.world.pose();
  EXPECT_LT(std::hypot(in_target.x - 0.1, in_target.y - 0.05), kXyTolerance);
  EXPECT_LT(std::abs(wrapAngle(M_PI / 2.0 - in_target.yaw)), kYawTolerance);

  // Through the action, with a leading slash: (0, 0.1) yaw -pi/2 in "target" is (0, -0.05), yaw 0.
  main_client_->sendGoal(makeActionGoal(makeGoal(0.0, 0.1, -M_PI / 2.0, "/target")));
  ASSERT_TRUE(w.runUntil([&] { return main_client_->getState().isDone(); }, kReachDeadline));
  EXPECT_EQ(main_client_->getState(), actionlib::SimpleClientGoalState::SUCCEEDED);
  ASSERT_TRUE(w.current_goal.get() != nullptr);
  EXPECT_NEAR(w.current_goal.get()->pose.position.y, -0.05, 1e-9) << "current_goal is the action's goal too";
  const Pose2D by_action = w.world.pose();
  EXPECT_LT(std::hypot(by_action.x - 0.0, by_action.y + 0.05), kXyTolerance);
  EXPECT_LT(std::abs(wrapAngle(by_action.yaw)), kYawTolerance);
}

TEST_F(PostureControllerNode, NewGoalPreemptsTheRunningOne)
{
  Rig& w = *rig_;
  ASSERT_TRUE(connectClients());
  w.world.place(Pose2D{});
  main_client_->sendGoal(makeActionGoal(makeGoal(1.0, 0.0, 0.0)));
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::ACTIVE) && w.stateGoalIs(1.0, 0.0); },
                         kReactionTime));
  w.goal_pub.publish(makeGoal(0.0, 0.05, 0.0));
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
  Rig& w = *rig_;
  ASSERT_TRUE(connectClients());
  w.world.place(Pose2D{});
  main_client_->sendGoal(makeActionGoal(makeGoal(1.0, 0.3, 0.0)));
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::ACTIVE) && w.stateGoalIs(1.0, 0.3); },
                         kReactionTime));
  w.runFor(kReactionTime);
  EXPECT_NE(w.wheel.right, 0.0);
  main_client_->cancelGoal();
  ASSERT_TRUE(w.runUntil([&] { return main_client_->getState().isDone(); }, kReactionTime));
  EXPECT_EQ(main_client_->getState(), actionlib::SimpleClientGoalState::PREEMPTED);
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::IDLE); }, kReactionTime));
  w.runFor(kReactionTime);
  EXPECT_EQ(w.wheel.right, 0.0);
  EXPECT_EQ(w.wheel.left, 0.0);
  const double x = w.world.pose().x;
  const size_t after_cancel = w.wheelCount();
  w.runFor(kReactionTime);
  EXPECT_EQ(w.world.pose().x, x);
  EXPECT_EQ(w.wheelCount(), after_cancel) << "commands after the one zero that ended the goal";
}

TEST_F(PostureControllerNode, TicksFallOnTheControlGridAsALockstepSimulatorNeeds)
{
  // A lockstep simulator stops at every multiple of the control period until a wheel_cmd stamped
  // with that time arrives. Here the world does the same, from a clock moved off the grid first.
  Rig& w = *rig_;
  // Commands flow while a goal is driven: a far goal, the robot frozen, so it stays ACTIVE.
  w.world.setHeld(true);
  w.world.place(Pose2D{});
  w.goal_pub.publish(makeGoal(5.0, 0.0, 0.0));
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::ACTIVE) && w.stateGoalIs(5.0, 0.0); },
                         kReactionTime));
  w.world.setTimeNs(w.world.timeNs() + kOffGridNs);
  w.runFor(kReactionTime);
  const int64_t off_grid_ns = w.world.timeNs();  // back on the 10 ms grid of the clock
  const int64_t step_ns = w.world.options().step_ns;
  w.world.setTimeNs((off_grid_ns + step_ns - 1) / step_ns * step_ns);
  w.runFor(kReactionTime);
  w.state_stamps.clear();
  const size_t first_command = w.wheelCount();
  size_t missed = 0;
  for (int i = 0; i < kLockstepSteps; ++i)
  {
    w.world.stepPaced();
    const int64_t tick_ns = w.world.timeNs();
    if (tick_ns % kControlPeriodNs == 0)
    {
      const ros::Time tick = diffbot_testing::timeFromNs(tick_ns);
      missed += waitFor(
                    [&] {
                      const std::vector<ros::Time> stamps = w.world.commandStamps();
                      return stamps.size() > first_command && stamps.back() >= tick;
                    },
                    kLockstepWait) ?
                    0 :
                    1;
    }
  }
  EXPECT_EQ(missed, 0u);
  const std::vector<ros::Time> all_commands = w.world.commandStamps();
  const std::vector<ros::Time> wheel_stamps(all_commands.begin() + static_cast<std::ptrdiff_t>(first_command),
                                            all_commands.end());
  ASSERT_GT(wheel_stamps.size(), 10u);
  const std::vector<const std::vector<ros::Time>*> series = { &w.state_stamps, &wheel_stamps };
  for (const std::vector<ros::Time>* stamps : series)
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
  w.world.setHeld(false);
}

TEST_F(PostureControllerNode, ActionStatusComesAtActionlibsRateOfRosTime)
{
  // The status of both actions is published from the controller's ticks (TickedActionServer), as
  // actionlib's own timer would: every 1 / actionlib_status_frequency (default 5 Hz) of ROS time.
  Rig& w = *rig_;
  constexpr double kWindow = 2.0;            // [s, sim time]
  constexpr double kActionlibPeriod = 0.2;   // 1 / 5 Hz [s]
  std::vector<ros::Time> go_to_pose;
  std::vector<ros::Time> move_base;
  const auto record = [](std::vector<ros::Time>& stamps) {
    return [&stamps](const actionlib_msgs::GoalStatusArray::ConstPtr& msg) { stamps.push_back(msg->header.stamp); };
  };
  ros::Subscriber a = w.nh.subscribe<actionlib_msgs::GoalStatusArray>("go_to_pose/status", 100, record(go_to_pose));
  ros::Subscriber b = w.nh.subscribe<actionlib_msgs::GoalStatusArray>("move_base/status", 100, record(move_base));
  // The status topic is latched: the last status comes on connecting, without the clock moving.
  ASSERT_TRUE(waitFor([&] { return !go_to_pose.empty() && !move_base.empty(); }, kStartupTimeout));
  go_to_pose.clear();
  move_base.clear();
  w.runFor(kWindow);
  for (const std::vector<ros::Time>* stamps : { &go_to_pose, &move_base })
  {
    const double expected = kWindow / kActionlibPeriod;
    EXPECT_NEAR(static_cast<double>(stamps->size()), expected, 2.0);
    for (size_t i = 1; i < stamps->size(); ++i)
    {
      EXPECT_GE(((*stamps)[i] - (*stamps)[i - 1]).toSec(), kActionlibPeriod - 1e-9) << (*stamps)[i];
    }
  }
  ros::NodeHandle params;
  EXPECT_FALSE(params.hasParam("go_to_pose/actionlib_status_frequency")) << "the key is set only while actionlib reads it";
}

TEST_F(PostureControllerNode, GainsAndTolerancesAreReconfigurableAndInvalidValuesRefused)
{
  Rig& w = *rig_;
  ASSERT_TRUE(waitFor([&] { return w.reconfigure_client.exists(); }, kStartupTimeout));
  w.world.setHeld(true);  // a frozen robot: the commands depend on the gains only
  w.world.place(Pose2D{});
  w.goal_pub.publish(makeGoal(0.05, 0.0, 0.0));  // rho 0.05 straight ahead: v = K1 rho, omega = 0
  ASSERT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::ACTIVE) && w.stateGoalIs(0.05, 0.0); },
                         kReactionTime));
  EXPECT_NEAR(w.latest().v, 0.05, kVelocityTolerance);

  EXPECT_EQ(w.reconfigure("K1", 2.0), 2.0);
  EXPECT_TRUE(w.runUntil([&] { return std::abs(w.latest().v - 0.10) < kVelocityTolerance; }, kReactionTime));
  EXPECT_EQ(w.reconfigure("K1", 0.0), 2.0);  // refused: the previous value stays
  EXPECT_EQ(w.reconfigure("K1", -3.0), 2.0);
  EXPECT_EQ(w.reconfigure("K2", std::numeric_limits<double>::quiet_NaN()), 3.0);
  w.runFor(kReactionTime);
  EXPECT_NEAR(w.latest().v, 0.10, kVelocityTolerance);
  // 0 and -3 (clamped to the lower bound 0 by dynamic_reconfigure) each give one error.
  EXPECT_TRUE(w.runUntil([&] { return w.logsContaining(rosgraph_msgs::Log::ERROR, "'K1' = 0") == 2; },
                         kReactionTime));
  EXPECT_TRUE(w.runUntil([&] { return w.logsContaining(rosgraph_msgs::Log::ERROR, "'K2' = nan") == 1; },
                         kReactionTime));
  EXPECT_EQ(w.reconfigure("max_wheel_speed", 1.0), 1.0);  // v = 0.1 needs 3 rad/s: scaled to 1
  EXPECT_TRUE(w.runUntil([&] { return std::abs(w.wheel.right - 1.0) < kVelocityTolerance; }, kReactionTime));
  EXPECT_EQ(w.reconfigure("max_wheel_speed", 6.0), 6.0);
  EXPECT_EQ(w.reconfigure("K1", 1.0), 1.0);

  // A wider position tolerance makes the goal 5 cm ahead count as reached.
  EXPECT_EQ(w.reconfigure("xy_tolerance", 0.1), 0.1);
  EXPECT_TRUE(w.runUntil([&] { return w.stateIs(ControllerState::REACHED); }, kReactionTime));
  EXPECT_EQ(w.reconfigure("xy_tolerance", kXyTolerance), kXyTolerance);
  w.world.setHeld(false);
}

/// A reader for readControllerKeys() that only collects the names of the keys it requires.
struct RequiredKeys
{
  std::vector<std::string> names;
  void readDouble(const std::string& key, double& /*value*/) { names.push_back(key); }
  void readDouble(const std::string& /*key*/, double& /*value*/, double /*default_value*/) {}
  void readLimit(const std::string& /*key*/, double& /*value*/, double /*default_value*/) {}
  void readBool(const std::string& /*key*/, bool& /*value*/, bool /*default_value*/) {}
};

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
  // Everything the controller requires: the wheel geometry and its own keys (none of the simulator's).
  RequiredKeys required;
  diffbot_control::ControllerParams unused;
  diffbot_control::readControllerKeys(required, unused);
  std::vector<std::string> keys = { "wheel_radius", "wheel_separation" };
  keys.insert(keys.end(), required.names.begin(), required.names.end());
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
    for (const std::string& key : keys)
    {
      XmlRpc::XmlRpcValue value;
      ASSERT_TRUE(ros::param::get("/bot/" + key, value)) << key;
      if (c.key != key)
      {
        ros::param::set(ns + "/" + key, value);
      }
      else if (c.value)
      {
        ros::param::set(ns + "/" + key, *c.value);
      }
    }
    if (std::find(keys.begin(), keys.end(), c.key) == keys.end() && c.value)
    {
      ros::param::set(ns + "/" + c.key, *c.value);  // an optional key
    }
    if (!c.output.empty())
    {
      ros::param::set(ns + "/bad_params_" + std::to_string(i) + "/output", c.output);
    }
    const diffbot_testing::NodeOutcome outcome =
        diffbot_testing::runNode("diffbot_control", "posture_controller_node", ns, "bad_params_" + std::to_string(i));
    std::vector<std::string> lines;
    std::istringstream output(outcome.output);
    for (std::string line; std::getline(output, line);)
    {
      if (!line.empty())
      {
        lines.push_back(line);
      }
    }
    ASSERT_GE(outcome.exit_code, 0) << c.key << ": did not exit normally";
    EXPECT_NE(outcome.exit_code, 0) << c.key;
    // timeout(1) reports 124 when it had to stop the node, 128 + n for a signal.
    EXPECT_LT(outcome.exit_code, diffbot_testing::kTimeoutExitCode) << c.key << ": stopped, not exited";
    ASSERT_EQ(lines.size(), 1u) << c.key << ": " << (lines.empty() ? "" : lines.front());
    EXPECT_TRUE(contains(lines.front(), c.expected)) << lines.front();
    EXPECT_TRUE(contains(lines.front(), "FATAL")) << lines.front();
  }
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("test_posture_controller_node")
