// A goal never waits for a robot that is not there, nor runs for ever: posture_controller_node with
// the shipped odom_timeout and patience against the kit's fake world (this test is the clock and
// the odometry), goals through go_to_pose and on the goal topic.

#include <actionlib/client/simple_action_client.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include <cmath>
#include <initializer_list>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "diffbot_msgs/planar.h"
#include "diffbot_testing/fake_world.h"
#include "diffbot_testing/goals.h"
#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"
#include "diffbot_testing/watch.h"

namespace
{

using diffbot_msgs::ControllerState;
using diffbot_msgs::planar::Pose2D;
using diffbot_testing::FakeWorld;
using diffbot_testing::makeActionGoal;
using diffbot_testing::makeGoal;
using diffbot_testing::waitFor;
using GoToPoseClient = actionlib::SimpleActionClient<diffbot_msgs::GoToPoseAction>;

constexpr double kStartupTimeout = 10.0;  ///< wall deadline for connections [s]
constexpr double kWallCap = 60.0;         ///< wall cap of any single wait [s]
constexpr double kReactionTime = 0.5;     ///< sim time for the controller to answer a goal [s]
constexpr double kQuietSpan = 2.0;        ///< sim time odometry runs after a refused goal [s]
constexpr double kGoalX = 0.3;            ///< a goal ahead and aside [m]
constexpr double kGoalY = 0.1;            ///< [m]
constexpr double kPeriod = 0.02;          ///< one control period at the shipped 50 Hz [s]
constexpr double kMinResultDelay = 0.05;  ///< no result sooner after the goal came (goal_ends.h) [s, wall]
constexpr char kNodeName[] = "/safety/posture_controller";
constexpr double kStartupWarningWait = 20.0;  ///< wall deadline for the start-up warning (it comes after 5 s) [s]

/// The controller's surroundings, shared by the tests in their order (one timeline): the fake
/// world, the goal topic, the controller's state and log, an action client.
struct Rig
{
  Rig()
  {
    world.setOdometry(false);  // the first test starts before any odometry
    world.onWheels([this](const diffbot_msgs::WheelVelocities& msg) {
      moved = moved || msg.right != 0.0 || msg.left != 0.0;
    });
  }

  ros::NodeHandle nh;
  FakeWorld world{ nh };
  diffbot_testing::Latest<ControllerState> state{ nh, "controller_state" };
  diffbot_testing::LogWatch log{ nh, kNodeName };
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("goal", 10);
  std::unique_ptr<GoToPoseClient> client;
  bool moved = false;  ///< a non-zero wheel_cmd has come
};

class GoalSafety : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ros::NodeHandle nh;
    ASSERT_TRUE(nh.getParam("patience", patience_));
    ASSERT_TRUE(nh.getParam("odom_timeout", odom_timeout_));
    rig_ = std::make_unique<Rig>();
    // Action clients wait for a valid (non-zero) sim time: the clock alone, no odometry.
    FakeWorld& world = rig_->world;
    ASSERT_TRUE(waitFor(
        [&] {
          world.publishClock(world.timeNs());
          return !ros::Time::now().isZero() && world.clockPublisher().getNumSubscribers() > 0 &&
                 world.odomPublisher().getNumSubscribers() > 0 && rig_->goal_pub.getNumSubscribers() > 0 &&
                 world.commandSubscriber().getNumPublishers() > 0 && rig_->state.publishers() > 0 &&
                 rig_->log.publishers() > 0;
        },
        kStartupTimeout))
        << "the controller did not connect";
    rig_->client = std::make_unique<GoToPoseClient>("go_to_pose", false);
    ASSERT_TRUE(world.runUntil([&] { return rig_->client->isServerConnected(); }, kWallCap, kWallCap));
  }

  static void TearDownTestSuite() { rig_.reset(); }

  void SetUp() override { ASSERT_TRUE(rig_ && rig_->client && rig_->client->isServerConnected()); }

  /// Sends an action goal and steps the world until it is done (or sim_timeout [s] passes).
  bool sendAndWait(double sim_timeout)
  {
    rig_->client->sendGoal(makeActionGoal(makeGoal(kGoalX, kGoalY, 0.0)));
    return rig_->world.runUntil([&] { return rig_->client->getState().isDone(); }, sim_timeout, kWallCap);
  }

  /// True when the latest controller_state has the status.
  static bool stateIs(uint8_t status)
  {
    const ControllerState::ConstPtr msg = rig_->state.get();
    return msg && msg->status == status;
  }

  /// True when the robot holds a zero command.
  static bool commandIsZero()
  {
    const diffbot_msgs::planar::BodyVelocity command = rig_->world.command();
    return command.v == 0.0 && command.omega == 0.0;
  }

  /// Lines of the controller's log at WARN containing every word.
  static size_t warnings(std::initializer_list<std::string> words)
  {
    return rig_->log.countAt(rosgraph_msgs::Log::WARN, words);
  }

  static std::unique_ptr<Rig> rig_;
  static double patience_;
  static double odom_timeout_;
};

std::unique_ptr<Rig> GoalSafety::rig_;
double GoalSafety::patience_ = 0.0;
double GoalSafety::odom_timeout_ = 0.0;

TEST_F(GoalSafety, AGoalBeforeAnyOdometryIsAbortedAndNothingMovesWhenOdometryComes)
{
  FakeWorld& world = rig_->world;
  GoToPoseClient& client = *rig_->client;
  const std::string reason = "no odometry on /safety/odom yet";
  // A few seconds after its start without odometry, the controller says so by itself.
  EXPECT_TRUE(waitFor(
      [&] {
        world.publishClock(world.timeNs());
        return warnings({ "no odometry on /safety/odom in 5 s", "is the base running" }) == 1;
      },
      kStartupWarningWait))
      << "no start-up warning about the missing odometry";
  const ros::WallTime sent = ros::WallTime::now();
  ASSERT_TRUE(sendAndWait(kReactionTime)) << "the goal was not answered";
  EXPECT_GE((ros::WallTime::now() - sent).toSec(), kMinResultDelay)
      << "a result sooner than a SimpleActionClient can take it (ros/actionlib#206)";
  EXPECT_EQ(client.getState(), actionlib::SimpleClientGoalState::ABORTED);
  const auto result = client.getResult();
  ASSERT_TRUE(result);
  EXPECT_FALSE(result->reached);
  EXPECT_NE(result->message.find(reason), std::string::npos) << result->message;
  // The goal topic's goal too: forwarded, then refused with one warning of its own.
  ASSERT_TRUE(world.runUntil([&] { return warnings({ "refused", reason }) == 1; }, kReactionTime, kWallCap));
  rig_->goal_pub.publish(makeGoal(kGoalX, kGoalY, 0.0));
  EXPECT_TRUE(world.runUntil([&] { return warnings({ "refused", reason }) == 2; }, kReactionTime, kWallCap))
      << "no warning for the topic goal";
  world.runFor(kReactionTime, kWallCap);
  EXPECT_EQ(warnings({ reason }), 2u) << "one warning per goal";

  // The robot appears: it is not driven to the old goals.
  world.setOdometry(true);
  ASSERT_TRUE(world.runUntil([&] { return stateIs(ControllerState::IDLE); }, kReactionTime, kWallCap))
      << "the controller did not see the odometry";
  world.runFor(kQuietSpan, kWallCap);
  EXPECT_TRUE(stateIs(ControllerState::IDLE));
  EXPECT_FALSE(rig_->moved) << "a wheel_cmd that drives";
  EXPECT_TRUE(world.commandStamps().empty()) << "the controller is quiet while idle";
  const Pose2D pose = world.pose();
  EXPECT_EQ(pose.x, 0.0);
  EXPECT_EQ(pose.y, 0.0);
  EXPECT_EQ(pose.yaw, 0.0);
}

TEST_F(GoalSafety, AGoalOfABaseThatIgnoresItsCommandsIsAbortedAfterPatienceWithTheReason)
{
  FakeWorld& world = rig_->world;
  GoToPoseClient& client = *rig_->client;
  world.setOdometry(true);
  world.setHeld(true);  // takes its commands, never moves
  ASSERT_TRUE(world.runUntil([&] { return stateIs(ControllerState::IDLE); }, kReactionTime, kWallCap));
  const size_t before = warnings({ "aborted: no progress for" });
  const ros::Time sent = world.time();
  ASSERT_TRUE(sendAndWait(patience_ + 2.0 * kReactionTime)) << "no end within patience";
  const double ended_after = (world.time() - sent).toSec();
  EXPECT_EQ(client.getState(), actionlib::SimpleClientGoalState::ABORTED);
  const auto result = client.getResult();
  ASSERT_TRUE(result);
  EXPECT_FALSE(result->reached);
  std::ostringstream patience_text;
  patience_text << "(patience " << patience_ << " s)";
  EXPECT_NE(result->message.find("no progress for"), std::string::npos) << result->message;
  EXPECT_NE(result->message.find(patience_text.str()), std::string::npos) << result->message;
  EXPECT_GE(result->elapsed, patience_);
  EXPECT_LE(result->elapsed, patience_ + 2.0 * kPeriod);
  EXPECT_GE(ended_after, patience_) << "aborted before its patience";
  EXPECT_TRUE(world.runUntil([&] { return warnings({ "aborted: no progress for" }) == before + 1; }, kReactionTime,
                             kWallCap))
      << "no warning";
  // Stopped: the last command is zero, and the controller is quiet.
  EXPECT_TRUE(world.runUntil([&] { return commandIsZero(); }, kReactionTime, kWallCap));
  const size_t commands = world.commandStamps().size();
  world.runFor(kReactionTime, kWallCap);
  EXPECT_EQ(world.commandStamps().size(), commands) << "commands after the abort's zero";
  EXPECT_EQ(warnings({ "aborted: no progress for" }), before + 1) << "one warning";
  EXPECT_TRUE(stateIs(ControllerState::IDLE));
  world.setHeld(false);
}

TEST_F(GoalSafety, OdometryThatStopsAbortsTheGoalAndItsReturnDoesNotResumeIt)
{
  FakeWorld& world = rig_->world;
  GoToPoseClient& client = *rig_->client;
  const std::string reason = "odometry on /safety/odom is";
  world.setOdometry(true);
  world.place(Pose2D{});
  ASSERT_TRUE(world.runUntil([&] { return stateIs(ControllerState::IDLE); }, kReactionTime, kWallCap));
  const size_t before = warnings({ reason });
  client.sendGoal(makeActionGoal(makeGoal(kGoalX, kGoalY, 0.0)));
  ASSERT_TRUE(world.runUntil([&] { return stateIs(ControllerState::ACTIVE); }, kReactionTime, kWallCap));
  world.setOdometry(false);
  const ros::Time stopped = world.time();
  ASSERT_TRUE(world.runUntil([&] { return client.getState().isDone(); }, odom_timeout_ + kReactionTime, kWallCap))
      << "the goal did not end while odometry was away";
  EXPECT_GE((world.time() - stopped).toSec(), odom_timeout_);
  EXPECT_EQ(client.getState(), actionlib::SimpleClientGoalState::ABORTED);
  const auto result = client.getResult();
  ASSERT_TRUE(result);
  EXPECT_NE(result->message.find(reason), std::string::npos) << result->message;
  EXPECT_NE(result->message.find("not resumed"), std::string::npos) << result->message;
  EXPECT_TRUE(world.runUntil([&] { return warnings({ "aborted:", reason }) == before + 1; }, kReactionTime, kWallCap));
  ASSERT_TRUE(world.runUntil([&] { return commandIsZero(); }, kReactionTime, kWallCap)) << "no zero command";

  // The odometry returns: the robot stays where it stopped, and no second warning.
  world.setOdometry(true);
  ASSERT_TRUE(world.runUntil([&] { return stateIs(ControllerState::IDLE); }, kReactionTime, kWallCap));
  const Pose2D at_return = world.pose();
  world.runFor(kQuietSpan, kWallCap);
  EXPECT_EQ(world.pose().x, at_return.x);
  EXPECT_EQ(world.pose().y, at_return.y);
  EXPECT_TRUE(stateIs(ControllerState::IDLE));
  EXPECT_EQ(warnings({ reason }), before + 1) << "one warning";
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("test_goal_safety")
