// Odometry loss and recovery of posture_controller_node, which runs alone: this test is its
// simulator. It publishes /clock and the odometry of a robot at rest at the origin, sends a goal
// ahead (so the controller commands non-zero wheel speeds), then stops the odometry while the clock
// runs on, and checks the diagnostics on /diagnostics (ERROR), controller_state (ODOM_TIMEOUT) and
// wheel_cmd (zero, finite); then resumes the odometry and checks that the controller recovers
// without resuming the goal the loss ended, and drives the next one.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "diffbot_testing/fake_world.h"
#include "diffbot_testing/goals.h"
#include "diffbot_testing/main.h"

namespace
{
using diffbot_testing::CommandInput;
using diffbot_testing::FakeWorld;
using diffbot_testing::FakeWorldOptions;
using diffbot_testing::nsFromSeconds;

constexpr double kWallTimeout = 30.0;       ///< deadline of each condition [s, wall]
constexpr double kStartTime = 1.0;          ///< first /clock the test publishes [s, sim]
constexpr double kWorldStep = 0.01;         ///< /clock and odometry period (odom_rate 100 Hz) [s, sim]
constexpr double kWallPerStep = 0.004;      ///< wall time between world steps (about 2.5x real time) [s]
constexpr double kGoalX = 0.5;              ///< goal ahead of the robot at rest [m]
constexpr double kZeroCommand = 0.0;        ///< wheel command while odometry is stale: exactly zero [rad/s]
constexpr double kMovingCommand = 1e-3;     ///< |wheel command| taken as "driving" [rad/s]
constexpr char kControllerHardwareId[] = "posture_controller";
constexpr char kStatusTaskSuffix[] = ": controller status";

/// The test's world: /clock and the odometry of a robot at rest, paced in wall time.
FakeWorldOptions worldOptions()
{
  FakeWorldOptions options;
  options.input = CommandInput::kNone;
  options.start_ns = nsFromSeconds(kStartTime);
  options.step_ns = nsFromSeconds(kWorldStep);
  options.wall_per_step = kWallPerStep;
  return options;
}

class OdomLoss : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(nh_.getParam("odom_timeout", odom_timeout_));
    ASSERT_TRUE(nh_.getParam("control_rate", control_rate_));
    world_.setOdometry(false);
    goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("goal", 10, true);
    wheel_sub_ = nh_.subscribe("wheel_cmd", 1000, &OdomLoss::wheelCallback, this);
    state_sub_ = nh_.subscribe("controller_state", 1000, &OdomLoss::stateCallback, this);
    diagnostics_sub_ = nh_.subscribe("/diagnostics", 100, &OdomLoss::diagnosticsCallback, this);
    ASSERT_TRUE(run([&] {
      return world_.clockPublisher().getNumSubscribers() > 0 && world_.odomPublisher().getNumSubscribers() > 0 &&
             goal_pub_.getNumSubscribers() > 0 && wheel_sub_.getNumPublishers() > 0 &&
             state_sub_.getNumPublishers() > 0 && diagnostics_sub_.getNumPublishers() > 0;
    }))
        << "posture_controller_node did not connect";
  }

  /// Steps the world (clock, odometry if on) until the condition holds or the wall deadline passes.
  bool run(const std::function<bool()>& condition)
  {
    return world_.runUntil(condition, std::numeric_limits<double>::infinity(), kWallTimeout);
  }

  void wheelCallback(const diffbot_msgs::WheelVelocities& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    wheels_.push_back(msg);
  }

  void stateCallback(const diffbot_msgs::ControllerState& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = msg;
    have_state_ = true;
  }

  void diagnosticsCallback(const diagnostic_msgs::DiagnosticArray& msg)
  {
    const std::string suffix = kStatusTaskSuffix;
    for (const diagnostic_msgs::DiagnosticStatus& status : msg.status)
    {
      if (status.hardware_id == kControllerHardwareId && status.name.size() >= suffix.size() &&
          status.name.compare(status.name.size() - suffix.size(), suffix.size(), suffix) == 0)
      {
        std::lock_guard<std::mutex> lock(mutex_);
        diagnostic_ = status;
        diagnostic_stamp_ = msg.header.stamp;
        ++diagnostic_count_;
      }
    }
  }

  /// True when a controller-status diagnostic stamped after `after` has the level.
  bool diagnosticIs(uint8_t level, const ros::Time& after)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return diagnostic_count_ > 0 && diagnostic_stamp_ > after && diagnostic_.level == level;
  }

  bool diagnosticIsNot(uint8_t level, const ros::Time& after)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return diagnostic_count_ > 0 && diagnostic_stamp_ > after && diagnostic_.level != level;
  }

  bool stateIs(uint8_t status, const ros::Time& after)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return have_state_ && state_.header.stamp > after && state_.status == status;
  }

  bool stateIsNot(uint8_t status, const ros::Time& after)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return have_state_ && state_.header.stamp > after && state_.status != status;
  }

  /// True when a wheel_cmd stamped after `after` drives (is non-zero).
  bool drivingAfter(const ros::Time& after)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const diffbot_msgs::WheelVelocities& w : wheels_)
    {
      if (w.header.stamp > after && (std::abs(w.right) > kMovingCommand || std::abs(w.left) > kMovingCommand))
      {
        return true;
      }
    }
    return false;
  }

  ros::NodeHandle nh_;
  FakeWorld world_{ nh_, worldOptions() };
  ros::Publisher goal_pub_;
  ros::Subscriber wheel_sub_;
  ros::Subscriber state_sub_;
  ros::Subscriber diagnostics_sub_;
  double odom_timeout_ = 0.0;
  double control_rate_ = 0.0;

  std::mutex mutex_;
  std::vector<diffbot_msgs::WheelVelocities> wheels_;
  diffbot_msgs::ControllerState state_;
  bool have_state_ = false;
  diagnostic_msgs::DiagnosticStatus diagnostic_;
  ros::Time diagnostic_stamp_;
  size_t diagnostic_count_ = 0;
};

TEST_F(OdomLoss, ErrorWhileOdometryStopsAndRecoveryWhenItReturns)
{
  using diagnostic_msgs::DiagnosticStatus;
  using diffbot_msgs::ControllerState;

  // No odometry yet: ERROR "no odometry".
  ASSERT_TRUE(run([&] { return diagnosticIs(DiagnosticStatus::ERROR, ros::Time(kStartTime)); }))
      << "no ERROR diagnostic before the first odometry";
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_NE(diagnostic_.message.find("no odometry"), std::string::npos) << diagnostic_.message;
  }

  // Odometry at rest and, once the controller has it (it refuses goals before), a goal ahead:
  // ACTIVE, non-zero commands, diagnostics OK.
  world_.setOdometry(true);
  const ros::Time odom_start = world_.time();
  ASSERT_TRUE(run([&] { return stateIsNot(ControllerState::ODOM_TIMEOUT, odom_start); })) << "odometry not seen";
  goal_pub_.publish(diffbot_testing::makeGoal(kGoalX, 0.0));
  ASSERT_TRUE(run([&] { return stateIs(ControllerState::ACTIVE, odom_start); })) << "the goal was not driven";
  const ros::Time active = world_.time();
  ASSERT_TRUE(run([&] { return diagnosticIs(DiagnosticStatus::OK, active); }))
      << "diagnostics not OK while driving";
  ASSERT_TRUE(drivingAfter(odom_start));

  // Odometry stops, the clock runs on.
  world_.setOdometry(false);
  const ros::Time stop = world_.time();
  ASSERT_TRUE(run([&] { return stateIs(ControllerState::ODOM_TIMEOUT, stop); }))
      << "controller_state never reported ODOM_TIMEOUT";
  const ros::Time timed_out = world_.time();
  ASSERT_TRUE(run([&] { return diagnosticIs(DiagnosticStatus::ERROR, timed_out); }))
      << "the controller's diagnostics did not turn ERROR while odometry was stale";
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_NE(diagnostic_.message.find("odom_timeout"), std::string::npos) << diagnostic_.message;
  }
  EXPECT_GE((timed_out - stop).toSec(), odom_timeout_) << "ODOM_TIMEOUT before odom_timeout";

  // Odometry resumes: recovery by itself, without the goal the loss aborted.
  world_.setOdometry(true);
  const ros::Time resume = world_.time();
  ASSERT_TRUE(run([&] { return stateIsNot(ControllerState::ODOM_TIMEOUT, resume); }))
      << "ODOM_TIMEOUT did not clear when odometry returned";
  const ros::Time recovered = world_.time();
  ASSERT_TRUE(run([&] { return diagnosticIsNot(DiagnosticStatus::ERROR, recovered); }))
      << "diagnostics stayed ERROR after odometry returned";
  EXPECT_TRUE(stateIs(ControllerState::IDLE, recovered)) << "the aborted goal was resumed";
  EXPECT_FALSE(drivingAfter(resume)) << "the controller drove to the aborted goal";
  // The next goal is driven.
  const ros::Time next_goal = world_.time();
  goal_pub_.publish(diffbot_testing::makeGoal(kGoalX, 0.0));
  ASSERT_TRUE(run([&] { return drivingAfter(next_goal); })) << "the controller did not drive the next goal";

  // Every wheel_cmd from odom_timeout (plus one control period) after the stop until the resume:
  // zero and finite.
  const ros::Duration control_period(1.0 / control_rate_);
  const ros::Time zero_from = stop + ros::Duration(odom_timeout_) + control_period;
  std::lock_guard<std::mutex> lock(mutex_);
  size_t checked = 0;
  for (const diffbot_msgs::WheelVelocities& w : wheels_)
  {
    if (w.header.stamp < zero_from || w.header.stamp > resume)
    {
      continue;
    }
    ++checked;
    EXPECT_TRUE(std::isfinite(w.right) && std::isfinite(w.left)) << "at " << w.header.stamp;
    EXPECT_EQ(w.right, kZeroCommand) << "at " << w.header.stamp;
    EXPECT_EQ(w.left, kZeroCommand) << "at " << w.header.stamp;
  }
  EXPECT_GT(checked, 0u) << "no wheel_cmd while odometry was stale";
}

TEST_F(OdomLoss, ClockJumpingBackResumesControlWithinTwoPeriods)
{
  using diffbot_msgs::ControllerState;
  constexpr double kBeforeJump = 200.0;  ///< a clock far ahead of the earlier test's [s, sim]
  constexpr double kAfterJump = 100.0;   ///< where the clock jumps back to [s, sim]
  const double control_period = 1.0 / control_rate_;

  // Driving on a timeline at 200 s, once the controller has its odometry (it refuses goals before).
  world_.setTimeNs(nsFromSeconds(kBeforeJump));
  world_.setOdometry(true);
  const ros::Time start = world_.time();
  ASSERT_TRUE(run([&] { return stateIsNot(ControllerState::ODOM_TIMEOUT, start); })) << "odometry not seen";
  goal_pub_.publish(diffbot_testing::makeGoal(kGoalX, 0.0));
  ASSERT_TRUE(run([&] { return stateIs(ControllerState::ACTIVE, start) && drivingAfter(start); }))
      << "the goal was not driven before the jump";

  // The clock and the odometry jump back by 100 s: control resumes on the new timeline within
  // two control periods (plus one world step for the odometry to arrive), and drives.
  world_.setTimeNs(nsFromSeconds(kAfterJump));
  const ros::Time jump(kAfterJump);
  const ros::Time deadline(kAfterJump + 2.0 * control_period + kWorldStep);
  ASSERT_TRUE(run([&] {
    std::lock_guard<std::mutex> lock(mutex_);
    return have_state_ && state_.header.stamp > jump && state_.header.stamp < ros::Time(kBeforeJump);
  })) << "no controller_state on the new timeline";
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_LE(state_.header.stamp, deadline) << "control resumed later than two periods after the jump";
    EXPECT_EQ(state_.status, ControllerState::ACTIVE) << state_.message;
  }
  ASSERT_TRUE(run([&] {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const diffbot_msgs::WheelVelocities& w : wheels_)
    {
      if (w.header.stamp > jump && w.header.stamp < ros::Time(kBeforeJump) && std::isfinite(w.right) &&
          std::isfinite(w.left) && (std::abs(w.right) > kMovingCommand || std::abs(w.left) > kMovingCommand))
      {
        return true;
      }
    }
    return false;
  })) << "no finite driving command on the new timeline";
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("reliability_odom_loss_test")
