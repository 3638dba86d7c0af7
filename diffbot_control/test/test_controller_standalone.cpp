// The controller alone drives a kinematic fake base (controller_standalone.test): posture_controller_node
// as controller.launch runs it for any base (cmd_vel output, wall time, the shipped gains), and this
// test as the base. The base, diffbot_testing's fake world on cmd_vel in wall time, integrates a
// unicycle from the latest cmd_vel Twist exactly as received (no clamping: the test checks the limits
// instead) and publishes nav_msgs/Odometry at 30 Hz of wall time. Its timer, the subscriptions and the action client run on threads of their own, so no wait
// here depends on the test thread spinning; every wait is on a condition with a deadline.

#include <actionlib/client/simple_action_client.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iterator>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "diffbot_msgs/planar.h"
#include "diffbot_testing/fake_world.h"
#include "diffbot_testing/goals.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"

namespace
{

using diffbot_msgs::ControllerState;
using diffbot_msgs::planar::Pose2D;
using diffbot_msgs::planar::wrapAngle;
using GoToPoseClient = actionlib::SimpleActionClient<diffbot_msgs::GoToPoseAction>;
using diffbot_testing::CommandInput;
using diffbot_testing::FakeWorld;
using diffbot_testing::FakeWorldOptions;
using diffbot_testing::makeActionGoal;
using diffbot_testing::makeGoal;
using diffbot_testing::Monitor;

// The fake base's specification; test/fake_base.yaml must hold the same values (checked first), so a
// limit changed in the controller's configuration alone shows up as a command the base rejects.
constexpr double kWheelRadius = 0.05;        // r [m]
constexpr double kWheelSeparation = 0.30;    // L [m]
constexpr double kMaxWheelSpeed = 10.0;      // [rad/s]
constexpr double kMaxLinearVelocity = 0.15;  // |v| [m/s]
constexpr double kMaxAngularVelocity = 1.0;  // |omega| [rad/s]
// The controller's tolerances, config/posture_controller.yaml (checked against the parameter server).
constexpr double kXyTolerance = 0.005;  // [m]
constexpr double kYawTolerance = 0.02;  // [rad]
constexpr double kStoppingTime = 0.05;  // [s]
// The base stops the moment a zero Twist arrives; until then it moves on with the last command. The
// controller declares a goal reached only if the pose coasted on for stopping_time at the measured
// velocity is still within the tolerances, and the base's latency from an odometry sample to the zero
// that answers it is below that: at most one control period (20 ms, the first tick after the sample
// decides) plus transport. The slack covers 50 ms more latency on a loaded machine: near the goal
// |v| = K1 rho |cos alpha| <= K1 2 xy_tolerance = 0.02 m/s (rho below twice the tolerance one tick
// before), and 0.02 m/s x 50 ms = 1 mm. The yaw gets none: a goal is declared reached as its yaw
// error enters the band with the base turning towards the band's middle, so a late zero moves the
// base deeper in, not out.
constexpr double kXySlack = 0.001;  // [m]

constexpr double kOdomRate = 30.0;             // the base's odometry [Hz, wall clock]
constexpr double kStartupTimeout = 20.0;       // wall deadline for the connections [s]
constexpr double kReachDeadline = 15.0;        // wall deadline for one goal's result [s]
constexpr double kZeroDeadline = 0.5;          // wall deadline for the zero Twist once the result is in [s]
constexpr double kQuietWindow = 0.5;           // no cmd_vel may arrive for this long after that zero [s]
constexpr double kPollPeriod = 0.01;           // conditions without a callback to signal them [s]
constexpr double kLimitEpsilon = 1.0e-9;       // rounding of a command at its limit [m/s], [rad/s]
constexpr double kRelativeTolerance = 1.0e-9;  // ratios and scales compared to the law's [-]
constexpr double kMinForRatio = 1.0e-9;        // |v_law| [m/s] or |omega_law| [rad/s] a ratio is taken of
constexpr double kSmallAlpha = 1.0e-4;         // below it cos(a) sin(a) / a by its series, as the law [rad]
constexpr uint32_t kQueueSize = 10000;         // subscriptions: no message of a drive may be dropped

/// The goals through the action, one in each quadrant, each from the origin: x [m], y [m], yaw [rad].
constexpr std::array<std::array<double, 3>, 4> kQuadrantGoals = {
  { { 0.3, 0.3, 0.0 }, { -0.3, 0.3, 1.0 }, { -0.3, -0.3, -2.0 }, { 0.3, -0.3, 0.5 } }
};
/// The goal through the topic, from the origin: x [m], y [m], yaw [rad].
constexpr std::array<double, 3> kTopicGoal = { 0.2, -0.1, -0.7 };

struct TwistRecord
{
  double v = 0.0;      ///< linear.x [m/s]
  double omega = 0.0;  ///< angular.z [rad/s]
  bool planar = true;  ///< linear.y, linear.z, angular.x, angular.y all zero
  bool isZero() const { return v == 0.0 && omega == 0.0; }
};

struct ForwardedGoal
{
  std::string id;
  double x = 0.0;
  double y = 0.0;
};

FakeWorldOptions fakeBaseOptions()
{
  FakeWorldOptions options;
  options.input = CommandInput::kCmdVel;
  options.wheel_radius = kWheelRadius;
  options.wheel_separation = kWheelSeparation;
  options.publish_clock = false;
  options.wall_odom_rate = kOdomRate;
  options.base_frame = "base_footprint";
  options.command_queue = kQueueSize;
  return options;
}

/// The fake base (the kit's fake world on cmd_vel, in wall time), and a recorder of what the
/// controller sends.
class FakeBase
{
  // First, so it outlives the subscriptions and the timer whose callbacks it holds.
  ros::CallbackQueue queue_;

public:
  FakeBase() : spinner_(1, &queue_)
  {
    nh_.setCallbackQueue(&queue_);
    world_ = std::make_unique<FakeWorld>(nh_, fakeBaseOptions());
    world_->onTwist([this](const geometry_msgs::Twist& msg) { twistCallback(msg); });
    goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("goal", 10);
    state_sub_ = nh_.subscribe("controller_state", kQueueSize, &FakeBase::stateCallback, this);
    result_sub_ = nh_.subscribe("go_to_pose/result", kQueueSize, &FakeBase::resultCallback, this);
    action_goal_sub_ = nh_.subscribe("go_to_pose/goal", kQueueSize, &FakeBase::actionGoalCallback, this);
    spinner_.start();
  }

  ~FakeBase()
  {
    spinner_.stop();
    world_.reset();
    state_sub_.shutdown();
    result_sub_.shutdown();
    action_goal_sub_.shutdown();
  }

  /// Waits until `condition` (evaluated under the recorder's lock) holds or `timeout` [s, wall] passes.
  bool waitFor(const std::function<bool()>& condition, double timeout)
  {
    return monitor_.waitFor(condition, timeout, kPollPeriod);
  }

  /// Puts the base at the origin (only while it stands still).
  void resetPose() { world_->place(Pose2D()); }

  Pose2D pose() { return world_->pose(); }

  bool standsStill()
  {
    const diffbot_msgs::planar::BodyVelocity command = world_->command();
    return command.v == 0.0 && command.omega == 0.0;
  }

  const ros::Publisher& odomPublisher() const { return world_->odomPublisher(); }
  const ros::Subscriber& cmdSubscriber() const { return world_->commandSubscriber(); }

  // Everything below is read and written under the recorder's lock (waitFor's conditions, or with lock()).
  std::unique_lock<std::mutex> lock() { return monitor_.lock(); }

  std::vector<TwistRecord> twists_;
  std::vector<ControllerState> states_;
  std::vector<diffbot_msgs::GoToPoseActionResult> results_;
  std::vector<ForwardedGoal> forwarded_;  ///< go_to_pose goals published by another node (the controller)

  ros::NodeHandle nh_;
  ros::Publisher goal_pub_;
  ros::Subscriber state_sub_;
  ros::Subscriber result_sub_;
  ros::Subscriber action_goal_sub_;

private:
  void twistCallback(const geometry_msgs::Twist& msg)
  {
    TwistRecord record;
    record.v = msg.linear.x;
    record.omega = msg.angular.z;
    record.planar = msg.linear.y == 0.0 && msg.linear.z == 0.0 && msg.angular.x == 0.0 && msg.angular.y == 0.0;
    auto lock = monitor_.lock();
    twists_.push_back(record);
    monitor_.notify();
  }

  void stateCallback(const ControllerState::ConstPtr& msg)
  {
    auto lock = monitor_.lock();
    states_.push_back(*msg);
    monitor_.notify();
  }

  void resultCallback(const diffbot_msgs::GoToPoseActionResult::ConstPtr& msg)
  {
    auto lock = monitor_.lock();
    results_.push_back(*msg);
    monitor_.notify();
  }

  void actionGoalCallback(const ros::MessageEvent<const diffbot_msgs::GoToPoseActionGoal>& event)
  {
    if (event.getPublisherName() == ros::this_node::getName())
    {
      return;  // this test's own action client
    }
    const auto& msg = *event.getConstMessage();
    auto lock = monitor_.lock();
    forwarded_.push_back(
        { msg.goal_id.id, msg.goal.target_pose.pose.position.x, msg.goal.target_pose.pose.position.y });
    monitor_.notify();
  }

  ros::AsyncSpinner spinner_;
  std::unique_ptr<FakeWorld> world_;
  Monitor monitor_;
};

/// One goal, driven from the origin: what the test saw of it.
struct Drive
{
  std::string label;
  Pose2D goal;
  bool finished = false;  ///< a result arrived within kReachDeadline
  std::string outcome;    ///< the final state of the goal (SimpleClientGoalState or status)
  bool succeeded = false;
  bool result_reached = false;
  double result_position_error = 0.0;   ///< [m]
  double result_yaw_error = 0.0;        ///< [rad]
  double elapsed = 0.0;                 ///< result's elapsed [s]
  bool zero_arrived = false;            ///< the last Twist was zero within kZeroDeadline of the result
  bool quiet = false;                   ///< no Twist for kQuietWindow after that zero
  std::vector<TwistRecord> twists;      ///< every cmd_vel from the goal to the end of the quiet window
  std::vector<ControllerState> states;  ///< every controller_state over the same span
  Pose2D final_pose;                    ///< the base's pose at the end of the quiet window
};

class ControllerStandalone : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    base_ = std::make_unique<FakeBase>();
    client_ = std::make_unique<GoToPoseClient>("go_to_pose", true);  // its own spin thread
  }

  static void TearDownTestSuite()
  {
    client_.reset();
    base_.reset();
  }

  void SetUp() override
  {
    FakeBase& b = *base_;
    // go_to_pose/goal: the controller's forwarding publisher and this node's action client.
    const bool connected = b.waitFor(
        [&] {
          return b.odomPublisher().getNumSubscribers() > 0 && b.goal_pub_.getNumSubscribers() > 0 &&
                 b.cmdSubscriber().getNumPublishers() > 0 && b.state_sub_.getNumPublishers() > 0 &&
                 b.result_sub_.getNumPublishers() > 0 && b.action_goal_sub_.getNumPublishers() >= 2 &&
                 client_->isServerConnected();
        },
        kStartupTimeout);
    ASSERT_TRUE(connected) << "the controller did not connect: subscribers of odom " << b.odomPublisher().getNumSubscribers()
                           << ", goal " << b.goal_pub_.getNumSubscribers() << "; publishers of cmd_vel "
                           << b.cmdSubscriber().getNumPublishers() << ", controller_state " << b.state_sub_.getNumPublishers()
                           << ", go_to_pose/result " << b.result_sub_.getNumPublishers() << ", go_to_pose/goal "
                           << b.action_goal_sub_.getNumPublishers() << "; action server "
                           << (client_->isServerConnected() ? "connected" : "not connected");
    ASSERT_TRUE(b.waitFor([&] { return !b.states_.empty(); }, kStartupTimeout)) << "no controller_state";
  }

  /// The four action goals, driven once per process and shared by the tests that check them.
  static const std::vector<Drive>& quadrantDrives()
  {
    static std::optional<std::vector<Drive>> drives;
    if (!drives)
    {
      drives.emplace();
      for (size_t i = 0; i < kQuadrantGoals.size(); ++i)
      {
        const auto& g = kQuadrantGoals[i];
        drives->push_back(driveByAction("action goal " + std::to_string(i + 1), { g[0], g[1], g[2] }));
      }
    }
    return *drives;
  }

  static Drive driveByAction(const std::string& label, const Pose2D& goal)
  {
    Drive drive = startDrive(label, goal);
    client_->sendGoal(makeActionGoal(goal.x, goal.y, goal.yaw));
    drive.finished = client_->waitForResult(ros::Duration(kReachDeadline));
    const actionlib::SimpleClientGoalState state = client_->getState();
    drive.outcome = state.toString() + " (" + state.getText() + ")";
    drive.succeeded = state == actionlib::SimpleClientGoalState::SUCCEEDED;
    if (const auto result = client_->getResult())
    {
      drive.result_reached = result->reached;
      drive.result_position_error = result->position_error;
      drive.result_yaw_error = result->yaw_error;
      drive.elapsed = result->elapsed;
    }
    if (!drive.finished)
    {
      client_->cancelGoal();
    }
    endDrive(drive);
    return drive;
  }

  /// Puts the base at the origin and marks where the drive's records start.
  static Drive startDrive(const std::string& label, const Pose2D& goal)
  {
    FakeBase& b = *base_;
    Drive drive;
    drive.label = label;
    drive.goal = goal;
    EXPECT_TRUE(b.standsStill()) << label << ": the base still moves before the goal";
    b.resetPose();
    auto lock = b.lock();
    twist_mark_ = b.twists_.size();
    state_mark_ = b.states_.size();
    return drive;
  }

  /// After the result: the zero Twist, the quiet window, the records and the final pose.
  static void endDrive(Drive& drive)
  {
    FakeBase& b = *base_;
    drive.zero_arrived =
        b.waitFor([&] { return b.twists_.size() > twist_mark_ && b.twists_.back().isZero(); }, kZeroDeadline);
    size_t count = 0;
    {
      auto lock = b.lock();
      count = b.twists_.size();
    }
    drive.quiet = !b.waitFor([&] { return b.twists_.size() > count; }, kQuietWindow);
    drive.final_pose = b.pose();
    auto lock = b.lock();
    drive.twists.assign(b.twists_.begin() + static_cast<std::ptrdiff_t>(twist_mark_), b.twists_.end());
    drive.states.assign(b.states_.begin() + static_cast<std::ptrdiff_t>(state_mark_), b.states_.end());
    std::printf("%s (%.2f, %.2f, %.2f): %s after %.2f s, %zu commands; final pose error %.5f m, %.5f rad\n",
                drive.label.c_str(), drive.goal.x, drive.goal.y, drive.goal.yaw, drive.outcome.c_str(), drive.elapsed,
                drive.twists.size(), std::hypot(drive.final_pose.x - drive.goal.x, drive.final_pose.y - drive.goal.y),
                wrapAngle(drive.goal.yaw - drive.final_pose.yaw));
  }

  /// The checks every drive passes: reached by the base itself, one zero, then quiet.
  static void expectReachedAndQuiet(const Drive& d)
  {
    SCOPED_TRACE(d.label);
    EXPECT_TRUE(d.finished) << "no result within " << kReachDeadline << " s";
    EXPECT_TRUE(d.succeeded) << d.outcome;
    EXPECT_TRUE(d.result_reached);
    EXPECT_LT(d.result_position_error, kXyTolerance);
    EXPECT_LT(std::abs(d.result_yaw_error), kYawTolerance);
    // The base's own pose, not the controller's word for it.
    EXPECT_LT(std::hypot(d.final_pose.x - d.goal.x, d.final_pose.y - d.goal.y), kXyTolerance + kXySlack);
    EXPECT_LT(std::abs(wrapAngle(d.goal.yaw - d.final_pose.yaw)), kYawTolerance);
    ASSERT_FALSE(d.twists.empty()) << "no cmd_vel at all";
    EXPECT_TRUE(d.zero_arrived) << "the last Twist within " << kZeroDeadline << " s of the result was not zero";
    EXPECT_TRUE(d.twists.back().isZero());
    EXPECT_TRUE(d.quiet) << "cmd_vel went on within " << kQuietWindow << " s after the zero";
    const auto zeros = std::count_if(d.twists.begin(), d.twists.end(), [](const TwistRecord& t) { return t.isZero(); });
    EXPECT_EQ(zeros, 1) << "exactly one zero Twist, the one that ends the drive";
    EXPECT_TRUE(std::all_of(d.twists.begin(), d.twists.end(), [](const TwistRecord& t) { return t.planar; }));
  }

  static std::unique_ptr<FakeBase> base_;
  static std::unique_ptr<GoToPoseClient> client_;
  static size_t twist_mark_;
  static size_t state_mark_;
};

std::unique_ptr<FakeBase> ControllerStandalone::base_;
std::unique_ptr<GoToPoseClient> ControllerStandalone::client_;
size_t ControllerStandalone::twist_mark_ = 0;
size_t ControllerStandalone::state_mark_ = 0;

TEST_F(ControllerStandalone, ParametersAreTheFakeBasesAndTheShippedTolerancesOnWallTime)
{
  EXPECT_FALSE(ros::Time::isSimTime()) << "use_sim_time must stay unset: the test runs on wall time";
  const std::pair<const char*, double> expected[] = {
    { "wheel_radius", kWheelRadius },
    { "wheel_separation", kWheelSeparation },
    { "max_wheel_speed", kMaxWheelSpeed },
    { "max_linear_velocity", kMaxLinearVelocity },
    { "max_angular_velocity", kMaxAngularVelocity },
    { "xy_tolerance", kXyTolerance },
    { "yaw_tolerance", kYawTolerance },
    { "stopping_time", kStoppingTime },
  };
  for (const auto& [key, value] : expected)
  {
    double actual = 0.0;
    ASSERT_TRUE(base_->nh_.getParam(key, actual)) << key;
    EXPECT_EQ(actual, value) << key;
  }
}

TEST_F(ControllerStandalone, ActionGoalInEachQuadrantIsReachedThenTheControllerIsQuiet)
{
  const std::vector<Drive>& drives = quadrantDrives();
  ASSERT_EQ(drives.size(), kQuadrantGoals.size());
  for (const Drive& d : drives)
  {
    expectReachedAndQuiet(d);
  }
}

/// One check over many commands: every failure counted, the first few described, reported once.
class Violations
{
public:
  explicit Violations(std::string what) : what_(std::move(what)) {}

  void check(bool ok, const std::string& label, size_t index, const std::function<std::string()>& describe)
  {
    ++checked_;
    if (ok)
    {
      return;
    }
    if (examples_.size() < kExamples)
    {
      examples_.push_back(label + ", command " + std::to_string(index) + ": " + describe());
    }
    ++failed_;
  }

  void expectNone() const
  {
    std::string text;
    for (const std::string& example : examples_)
    {
      text += "\n  " + example;
    }
    EXPECT_EQ(failed_, 0u) << what_ << ": " << failed_ << " of " << checked_ << " commands fail, e.g." << text;
  }

private:
  static constexpr size_t kExamples = 3;
  std::string what_;
  size_t checked_ = 0;
  size_t failed_ = 0;
  std::vector<std::string> examples_;
};

std::string describe(const char* name, double value, const char* of, double reference)
{
  std::ostringstream text;
  text.precision(12);
  text << name << " " << value << " " << of << " " << reference;
  return text.str();
}

TEST_F(ControllerStandalone, EveryCommandIsWithinTheLimitsAndScaledAlongTheLaw)
{
  double k1 = 0.0;
  double k2 = 0.0;
  double k3 = 0.0;
  ASSERT_TRUE(base_->nh_.getParam("K1", k1) && base_->nh_.getParam("K2", k2) && base_->nh_.getParam("K3", k3));
  Violations linear_limit("|linear.x| <= max_linear_velocity " + std::to_string(kMaxLinearVelocity) + " m/s");
  Violations angular_limit("|angular.z| <= max_angular_velocity " + std::to_string(kMaxAngularVelocity) + " rad/s");
  Violations wheel_limit("both wheels (v +- omega L / 2) / r <= max_wheel_speed " + std::to_string(kMaxWheelSpeed) +
                         " rad/s");
  Violations unscaled("a command within every limit is the law's own");
  Violations ratio("a scaled command keeps omega / v of the law (v / v_law == omega / omega_law)");
  Violations scale("a scaled command is the law's times the largest factor in (0, 1] within every limit");
  size_t commands = 0;
  size_t scaled = 0;
  size_t scaled_by_linear_limit = 0;
  size_t ratio_checks = 0;
  double smallest_scale = 1.0;
  for (const Drive& d : quadrantDrives())
  {
    for (size_t i = 0; i < d.twists.size(); ++i)
    {
      const TwistRecord& t = d.twists[i];
      const double right = (t.v + t.omega * kWheelSeparation / 2.0) / kWheelRadius;
      const double left = (t.v - t.omega * kWheelSeparation / 2.0) / kWheelRadius;
      const double wheel = std::max(std::abs(right), std::abs(left));
      linear_limit.check(std::abs(t.v) <= kMaxLinearVelocity + kLimitEpsilon, d.label, i,
                         [&] { return describe("v", t.v, "m/s, limit", kMaxLinearVelocity); });
      angular_limit.check(std::abs(t.omega) <= kMaxAngularVelocity + kLimitEpsilon, d.label, i,
                          [&] { return describe("omega", t.omega, "rad/s, limit", kMaxAngularVelocity); });
      wheel_limit.check(wheel <= kMaxWheelSpeed + kLimitEpsilon, d.label, i,
                        [&] { return describe("wheel", wheel, "rad/s, limit", kMaxWheelSpeed); });
    }
    // Every tick that drives publishes its Twist and then its ACTIVE state, each on its own connection
    // in order: the n-th driving Twist belongs to the n-th ACTIVE state.
    std::vector<TwistRecord> driving;
    std::copy_if(d.twists.begin(), d.twists.end(), std::back_inserter(driving),
                 [](const TwistRecord& t) { return !t.isZero(); });
    std::vector<ControllerState> active;
    std::copy_if(d.states.begin(), d.states.end(), std::back_inserter(active),
                 [](const ControllerState& s) { return s.status == ControllerState::ACTIVE; });
    ASSERT_EQ(driving.size(), active.size()) << d.label << ": driving Twists and ACTIVE states do not pair up";
    for (size_t i = 0; i < driving.size(); ++i)
    {
      const TwistRecord& t = driving[i];
      const ControllerState& s = active[i];
      ASSERT_TRUE(t.v == s.v && t.omega == s.omega)
          << d.label << ": driving Twist " << i << " (" << t.v << ", " << t.omega
          << ") is not the command of ACTIVE state " << i << " (" << s.v << ", " << s.omega << ")";
      // The unscaled law from the errors of the same tick.
      const double cos_sin_over_alpha = std::abs(s.alpha) < kSmallAlpha ?
                                            1.0 - 2.0 * s.alpha * s.alpha / 3.0 :
                                            std::cos(s.alpha) * std::sin(s.alpha) / s.alpha;
      const double v_law = k1 * s.rho * std::cos(s.alpha);
      const double omega_law = k2 * s.alpha + k1 * cos_sin_over_alpha * (s.alpha + k3 * s.delta);
      const double wheel_law = (std::abs(v_law) + std::abs(omega_law) * kWheelSeparation / 2.0) / kWheelRadius;
      // The largest factor in (0, 1] that keeps all three within the base's limits.
      double expected_scale = 1.0;
      const std::pair<double, double> bounds[] = { { std::abs(v_law), kMaxLinearVelocity },
                                                   { std::abs(omega_law), kMaxAngularVelocity },
                                                   { wheel_law, kMaxWheelSpeed } };
      for (const auto& [magnitude, limit] : bounds)
      {
        if (magnitude > limit)
        {
          expected_scale = std::min(expected_scale, limit / magnitude);
        }
      }
      ++commands;
      if (expected_scale == 1.0)
      {
        unscaled.check(
            std::abs(t.v - v_law) <= kRelativeTolerance * std::abs(v_law) &&
                std::abs(t.omega - omega_law) <= kRelativeTolerance * std::abs(omega_law),
            d.label, i,
            [&] { return describe("v", t.v, "of", v_law) + ", " + describe("omega", t.omega, "of", omega_law); });
        continue;
      }
      ++scaled;
      smallest_scale = std::min(smallest_scale, expected_scale);
      const bool has_v = std::abs(v_law) > kMinForRatio;
      const bool has_omega = std::abs(omega_law) > kMinForRatio;
      const double scale_v = has_v ? t.v / v_law : expected_scale;
      const double scale_omega = has_omega ? t.omega / omega_law : expected_scale;
      const auto what = [&] {
        return describe("v", t.v, "of", v_law) + ", " + describe("omega", t.omega, "of", omega_law) + ", " +
               describe("v / v_law", scale_v, "omega / omega_law", scale_omega) + ", expected factor " +
               std::to_string(expected_scale);
      };
      if (has_v && has_omega)
      {
        ++ratio_checks;
        ratio.check(std::abs(scale_v - scale_omega) <= kRelativeTolerance, d.label, i, what);
      }
      scale.check(std::abs(scale_v - expected_scale) <= kRelativeTolerance &&
                      std::abs(scale_omega - expected_scale) <= kRelativeTolerance,
                  d.label, i, what);
      if (std::abs(v_law) > kMaxLinearVelocity && std::abs(std::abs(t.v) - kMaxLinearVelocity) <= kLimitEpsilon)
      {
        ++scaled_by_linear_limit;
      }
    }
  }
  std::printf("%zu driving commands, %zu scaled (smallest factor %.3f), %zu at the linear limit, %zu ratio checks\n",
              commands, scaled, smallest_scale, scaled_by_linear_limit, ratio_checks);
  for (const Violations* v : { &linear_limit, &angular_limit, &wheel_limit, &unscaled, &ratio, &scale })
  {
    v->expectNone();
  }
  EXPECT_GT(scaled_by_linear_limit, 0u) << "no command was scaled by max_linear_velocity: the check is vacuous";
  EXPECT_GT(ratio_checks, 0u) << "no scaled command with both v and omega: the ratio check is vacuous";
}

TEST_F(ControllerStandalone, TopicGoalIsReachedAsAGoToPoseGoal)
{
  FakeBase& b = *base_;
  const Pose2D goal{ kTopicGoal[0], kTopicGoal[1], kTopicGoal[2] };
  Drive drive = startDrive("topic goal", goal);
  size_t forwarded_mark = 0;
  size_t result_mark = 0;
  {
    auto lock = b.lock();
    forwarded_mark = b.forwarded_.size();
    result_mark = b.results_.size();
  }
  b.goal_pub_.publish(makeGoal(goal.x, goal.y, goal.yaw));

  // The controller forwards the pose as a go_to_pose goal of its own, and ends it in go_to_pose/result.
  std::string id;
  std::optional<diffbot_msgs::GoToPoseActionResult> result;
  drive.finished = b.waitFor(
      [&] {
        for (size_t i = forwarded_mark; i < b.forwarded_.size() && id.empty(); ++i)
        {
          if (b.forwarded_[i].x == goal.x && b.forwarded_[i].y == goal.y)
          {
            id = b.forwarded_[i].id;
          }
        }
        for (size_t i = result_mark; i < b.results_.size() && !id.empty() && !result; ++i)
        {
          if (b.results_[i].status.goal_id.id == id)
          {
            result = b.results_[i];
          }
        }
        return result.has_value();
      },
      kReachDeadline);
  if (result)
  {
    drive.succeeded = result->status.status == actionlib_msgs::GoalStatus::SUCCEEDED;
    drive.outcome = "status " + std::to_string(result->status.status) + " (" + result->status.text + ")";
    drive.result_reached = result->result.reached;
    drive.result_position_error = result->result.position_error;
    drive.result_yaw_error = result->result.yaw_error;
    drive.elapsed = result->result.elapsed;
  }
  endDrive(drive);
  EXPECT_FALSE(id.empty()) << "the topic goal was not forwarded on go_to_pose/goal";
  ASSERT_TRUE(result) << "no go_to_pose/result for the forwarded goal '" << id << "'";
  EXPECT_EQ(result->status.status, actionlib_msgs::GoalStatus::SUCCEEDED) << drive.outcome;
  expectReachedAndQuiet(drive);
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("test_controller_standalone")
