// Integration test of diffbot_sim_node: topics and rates, the commanded motion, bad commands,
// the watchdog and the services, against the real node started by sim.launch.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <diffbot_msgs/SetPose.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/Empty.h>
#include <tf2/utils.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/master.h"
#include "diffbot_testing/wait.h"

namespace
{
using diffbot_testing::Latest;
using diffbot_testing::waitFor;

constexpr double kWallTimeout = 20.0;          ///< deadline of each condition [s, wall]
constexpr double kRateWindow = 2.0;            ///< window of the rate measurement [s, sim]
constexpr double kRateTolerance = 0.02;        ///< relative error of the measured rates [-]
constexpr double kSpeedTolerance = 1e-3;       ///< settled speed vs r * omega_ref [m/s]
constexpr double kStoppedSpeed = 1e-4;         ///< speed treated as stopped [m/s]
constexpr double kPoseTolerance = 1e-6;        ///< set_pose accuracy [m, rad]
constexpr double kCommandPeriod = 0.02;        ///< period of the commands the test publishes [s, wall]
constexpr double kWheelRef = 4.0;              ///< wheel reference of the straight run [rad/s]
constexpr double kSettleTime = 1.0;            ///< time for the wheel loop to settle [s, sim]
/// Reference of the last command of the watchdog test: a step down from kWheelRef, so that the odom
/// shows the period in which the simulator took it [rad/s].
constexpr double kLastWheelRef = 3.0;
/// Time from the watchdog zeroing the references to speed() < kStoppedSpeed, from r * kLastWheelRef
/// = 0.099 m/s settled: saturated braking (~2.5 m/s^2) to ~8 mm/s in 40 ms, then the 10 ms wheel
/// loop down to 0.1 mm/s; exactly 9 odom periods on diffbot_sim::Simulator with diffbot.yaml [s, sim].
constexpr double kBrakingTime = 0.09;
/// Stamps that must be equal (whole odom periods, printed with nanosecond resolution) [s, sim].
constexpr double kStampTolerance = 1e-6;
/// Delay from stamping the last command (with the test's clock) to the simulator taking it, at the
/// launch's realtime_factor 5: the test's /clock lags by up to one odom period, plus the transport
/// and the simulator's next pass over its callbacks. Measured: 0 or 1 odom period (10 runs, load
/// average 3.4-4.3 on 2 cores); 0.05 s is 10 ms of wall time [s, sim].
constexpr double kCommandLatency = 0.05;

class SimIntegration : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(nh_.getParam("wheel_radius", wheel_radius_));
    ASSERT_TRUE(nh_.getParam("odom_rate", odom_rate_));
    ASSERT_TRUE(nh_.getParam("command_timeout", command_timeout_));
    wheel_pub_ = nh_.advertise<diffbot_msgs::WheelVelocities>("wheel_cmd", 10);
    twist_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
    ASSERT_TRUE(odom_.waitForCount(1, diffbot_testing::kStartupTimeout)) << "no odom from diffbot_sim";
    ASSERT_TRUE(waitFor([&] { return wheel_pub_.getNumSubscribers() > 0 && twist_pub_.getNumSubscribers() > 0; },
                        kWallTimeout));
    // Every test starts at the origin at rest.
    ros::ServiceClient reset = nh_.serviceClient<std_srvs::Empty>("reset");
    ASSERT_TRUE(reset.waitForExistence(ros::Duration(kWallTimeout)));
    std_srvs::Empty srv;
    ASSERT_TRUE(reset.call(srv));
    ASSERT_TRUE(waitFor([&] { return speed() < kStoppedSpeed && std::abs(odom_.get()->pose.pose.position.x) < kPoseTolerance; },
                        kWallTimeout));
  }

  double speed() const
  {
    const auto odom = odom_.get();
    return std::hypot(odom->twist.twist.linear.x, odom->twist.twist.angular.z);
  }

  /// Publishes the wheel command repeatedly while waiting for the condition (as a controller does).
  bool driveUntil(double right, double left, const std::function<bool()>& condition)
  {
    diffbot_msgs::WheelVelocities cmd;
    cmd.right = right;
    cmd.left = left;
    ros::WallTime next_publish;
    return waitFor(
        [&] {
          if (ros::WallTime::now() >= next_publish)
          {
            cmd.header.stamp = ros::Time::now();
            wheel_pub_.publish(cmd);
            next_publish = ros::WallTime::now() + ros::WallDuration(kCommandPeriod);
          }
          return condition();
        },
        kWallTimeout);
  }

  ros::NodeHandle nh_;
  Latest<nav_msgs::Odometry> odom_{ nh_, "odom" };
  Latest<sensor_msgs::JointState> joints_{ nh_, "joint_states" };
  ros::Publisher wheel_pub_;
  ros::Publisher twist_pub_;
  double wheel_radius_ = 0.0;
  double odom_rate_ = 0.0;
  double command_timeout_ = 0.0;
};

TEST_F(SimIntegration, PublishesOdomJointStatesAndTfAtOdomRate)
{
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  size_t tf_count = 0;
  ros::Subscriber tf_sub = nh_.subscribe<tf2_msgs::TFMessage>("tf", 100, [&](const tf2_msgs::TFMessage::ConstPtr& msg) {
    for (const auto& t : msg->transforms)
    {
      tf_count += (t.header.frame_id == "odom" && t.child_frame_id == "base_link") ? 1 : 0;
    }
  });
  ASSERT_TRUE(waitFor([&] { return tf_count > 0; }, kWallTimeout));
  const size_t odom_start = odom_.count();
  const size_t joints_start = joints_.count();
  const size_t tf_start = tf_count;
  const ros::Time start = odom_.get()->header.stamp;
  ASSERT_TRUE(waitFor([&] { return (odom_.get()->header.stamp - start).toSec() >= kRateWindow; }, kWallTimeout));
  const double window = (odom_.get()->header.stamp - start).toSec();
  const double expected = odom_rate_ * window;
  EXPECT_NEAR(static_cast<double>(odom_.count() - odom_start), expected, kRateTolerance * expected + 1.0);
  EXPECT_NEAR(static_cast<double>(joints_.count() - joints_start), expected, kRateTolerance * expected + 2.0);
  EXPECT_NEAR(static_cast<double>(tf_count - tf_start), expected, kRateTolerance * expected + 2.0);

  const auto odom = odom_.get();
  EXPECT_EQ(odom->header.frame_id, "odom");
  EXPECT_EQ(odom->child_frame_id, "base_link");
  const auto joints = joints_.get();
  ASSERT_EQ(joints->name.size(), 2u);
  EXPECT_EQ(joints->name[0], "left_wheel_joint");
  EXPECT_EQ(joints->name[1], "right_wheel_joint");
  EXPECT_EQ(joints->velocity.size(), 2u);
  // The odom stamp is the sim clock, and TF carries the same stamps.
  EXPECT_TRUE(waitFor([&] { return buffer.canTransform("odom", "base_link", odom_.get()->header.stamp); }, kWallTimeout));
}

TEST_F(SimIntegration, KeepsItsOwnClockOnSimulatedTime)
{
  // It sets its process's ros::Time itself (diffbot_msgs/own_clock.h): roscpp does not subscribe it to the
  // /clock it publishes, while this test (on sim time) is subscribed.
  const std::string sim = ros::names::resolve("diffbot_sim");
  std::vector<std::string> subscribers;
  ASSERT_TRUE(waitFor(
      [&] {
        subscribers = diffbot_testing::subscribersOf("/clock").value_or(std::vector<std::string>());
        return std::find(subscribers.begin(), subscribers.end(), ros::this_node::getName()) != subscribers.end();
      },
      kWallTimeout));
  EXPECT_EQ(std::find(subscribers.begin(), subscribers.end(), sim), subscribers.end()) << sim << " subscribes /clock";
  // Its time is the simulated one: its diagnostics are stamped with a tick of its clock.
  Latest<diagnostic_msgs::DiagnosticArray> diagnostics{ nh_, "/diagnostics" };
  Latest<rosgraph_msgs::Clock> clock{ nh_, "/clock" };
  ASSERT_TRUE(clock.waitForCount(1, kWallTimeout));
  const ros::Time after = clock.get()->clock;
  ASSERT_TRUE(waitFor(
      [&] {
        const auto latest = diagnostics.get();
        return latest && latest->header.stamp > after;
      },
      kWallTimeout))
      << "no diagnostics stamped after /clock " << after;
  const ros::Time stamp = diagnostics.get()->header.stamp;
  EXPECT_TRUE(waitFor([&] { return clock.get()->clock >= stamp; }, kWallTimeout))
      << "diagnostics stamped " << stamp << ", /clock stays behind at " << clock.get()->clock;
  const double ticks = stamp.toSec() * odom_rate_;
  EXPECT_NEAR(ticks, std::round(ticks), kStampTolerance * odom_rate_) << "stamp " << stamp << " is not a tick";
}

TEST_F(SimIntegration, StraightCommandMovesForwardAtWheelSpeedTimesRadius)
{
  const double start_time = odom_.get()->header.stamp.toSec();
  ASSERT_TRUE(driveUntil(kWheelRef, kWheelRef,
                         [&] { return odom_.get()->header.stamp.toSec() - start_time > kSettleTime; }));
  const auto odom = odom_.get();
  EXPECT_NEAR(odom->twist.twist.linear.x, wheel_radius_ * kWheelRef, kSpeedTolerance);
  EXPECT_NEAR(odom->twist.twist.angular.z, 0.0, kSpeedTolerance);
  EXPECT_GT(odom->pose.pose.position.x, 0.0);
  EXPECT_NEAR(odom->pose.pose.position.y, 0.0, kPoseTolerance);
  const auto joints = joints_.get();
  EXPECT_NEAR(joints->velocity[0], kWheelRef, kSpeedTolerance / wheel_radius_);
  EXPECT_NEAR(joints->velocity[1], kWheelRef, kSpeedTolerance / wheel_radius_);
  EXPECT_GT(joints->position[0], 0.0);
}

TEST_F(SimIntegration, OppositeCommandTurnsCounterClockwise)
{
  // right forward, left backward: positive yaw rate (REP 103)
  const double start_time = odom_.get()->header.stamp.toSec();
  ASSERT_TRUE(driveUntil(kWheelRef, -kWheelRef,
                         [&] { return odom_.get()->header.stamp.toSec() - start_time > kSettleTime; }));
  EXPECT_GT(odom_.get()->twist.twist.angular.z, 0.0);
  EXPECT_NEAR(odom_.get()->twist.twist.linear.x, 0.0, kSpeedTolerance);
}

TEST_F(SimIntegration, WatchdogStopsTheRobotWhenCommandsStop)
{
  // Every odom message from here on (stamp, v, omega).
  struct Sample
  {
    ros::Time stamp;
    double v;      // [m/s]
    double omega;  // [rad/s]
  };
  std::vector<Sample> samples;
  odom_.onMessage([&](const nav_msgs::Odometry& msg) {
    samples.push_back({ msg.header.stamp, msg.twist.twist.linear.x, msg.twist.twist.angular.z });
  });
  struct ClearHook  // the hook refers to samples: removed on every way out of the test
  {
    Latest<nav_msgs::Odometry>& odom;
    ~ClearHook() { odom.onMessage(nullptr); }
  } clear_hook{ odom_ };
  // Drive until settled at cruise (should the test's commands stall and the watchdog act on the
  // way, the robot speeds up again when they resume).
  const double start_time = odom_.get()->header.stamp.toSec();
  const double cruise = wheel_radius_ * kWheelRef;  // [m/s]
  ASSERT_TRUE(driveUntil(kWheelRef, kWheelRef, [&] {
    const auto odom = odom_.get();
    return odom->header.stamp.toSec() - start_time > kSettleTime &&
           std::abs(odom->twist.twist.linear.x - cruise) < kSpeedTolerance;
  }));
  // The last command: a step down to kLastWheelRef, then nothing until the robot is at rest.
  diffbot_msgs::WheelVelocities last;
  last.right = kLastWheelRef;
  last.left = kLastWheelRef;
  last.header.stamp = ros::Time::now();
  wheel_pub_.publish(last);
  ASSERT_TRUE(waitFor([&] { return speed() < kStoppedSpeed; }, kWallTimeout));

  // The simulator took the last command one period before the first odom that slows down from
  // cruise; the watchdog fired one period before the first odom below the last command's speed;
  // the robot came to rest at the first odom below kStoppedSpeed.
  const double period = 1.0 / odom_rate_;
  const double last_cruise = wheel_radius_ * kLastWheelRef;  // [m/s]
  const auto slowing = std::find_if(samples.begin(), samples.end(), [&](const Sample& s) {
    return s.stamp > last.header.stamp && s.v < cruise - kSpeedTolerance;
  });
  ASSERT_NE(slowing, samples.end()) << "the last command was never taken";
  const auto braking = std::find_if(slowing, samples.end(), [&](const Sample& s) {
    return s.v < last_cruise - kSpeedTolerance;
  });
  ASSERT_NE(braking, samples.end()) << "no odom shows the robot braking";
  const auto stopped = std::find_if(braking, samples.end(), [&](const Sample& s) {
    return std::hypot(s.v, s.omega) < kStoppedSpeed;
  });
  ASSERT_NE(stopped, samples.end());
  const ros::Time taken = slowing->stamp - ros::Duration(period);
  const ros::Time fired = braking->stamp - ros::Duration(period);
  std::printf("last command stamped %.4f s, taken %.4f s later; watchdog %.4f s after it, at rest %.4f s after "
              "that (command_timeout %.3f s)\n",
              last.header.stamp.toSec(), (taken - last.header.stamp).toSec(), (fired - taken).toSec(),
              (stopped->stamp - fired).toSec(), command_timeout_);

  // On the simulator's stamps: the watchdog fires when the command's age reaches command_timeout
  // exactly (a command is fresh while younger; ages are whole steps), and braking takes exactly
  // kBrakingTime.
  const double watchdog_after = (fired - taken).toSec();  // [s, sim]
  EXPECT_GE(watchdog_after, command_timeout_ - kStampTolerance) << "watchdog before command_timeout";
  EXPECT_LE(watchdog_after, command_timeout_ + kStampTolerance) << "watchdog later than command_timeout";
  EXPECT_NEAR((stopped->stamp - fired).toSec(), kBrakingTime, kStampTolerance) << "braking time";
  // Against the test's clock: taken at or after its stamp, within kCommandLatency; so the robot is
  // at rest within the timeout plus the braking time (plus the latency).
  EXPECT_GE((taken - last.header.stamp).toSec(), -kStampTolerance) << "taken before it was sent";
  EXPECT_LE((taken - last.header.stamp).toSec(), kCommandLatency) << "the simulator took the command late";
  const double at_rest = (stopped->stamp - last.header.stamp).toSec();  // [s, sim]
  EXPECT_GE(at_rest, command_timeout_ + kBrakingTime - kStampTolerance) << "stopped before the watchdog should act";
  EXPECT_LE(at_rest, command_timeout_ + kBrakingTime + kCommandLatency)
      << "watchdog too slow";
}

TEST_F(SimIntegration, NonFiniteCommandsAreRefusedAndTheLastValidIsKept)
{
  const double start_time = odom_.get()->header.stamp.toSec();
  ASSERT_TRUE(driveUntil(kWheelRef, kWheelRef,
                         [&] { return odom_.get()->header.stamp.toSec() - start_time > kSettleTime; }));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  geometry_msgs::Twist bad_twist;
  bad_twist.linear.x = nan;
  twist_pub_.publish(bad_twist);
  const double bad_start = odom_.get()->header.stamp.toSec();
  // A stream of bad commands: refused; the last valid command is held until the watchdog.
  ASSERT_TRUE(driveUntil(inf, nan, [&] { return odom_.get()->header.stamp.toSec() - bad_start > command_timeout_ / 2.0; }));
  EXPECT_NEAR(odom_.get()->twist.twist.linear.x, wheel_radius_ * kWheelRef, kSpeedTolerance);
  EXPECT_TRUE(std::isfinite(odom_.get()->pose.pose.position.x));
  // ... and after command_timeout the watchdog brakes, since no valid command came.
  ASSERT_TRUE(waitFor([&] { return speed() < kStoppedSpeed; }, kWallTimeout));
}

TEST_F(SimIntegration, TwistCommandIsTurnedIntoWheelSpeeds)
{
  constexpr double kLinear = 0.1;  // [m/s]
  geometry_msgs::Twist twist;
  twist.linear.x = kLinear;
  const double start_time = odom_.get()->header.stamp.toSec();
  ros::WallTime next;
  ASSERT_TRUE(waitFor(
      [&] {
        if (ros::WallTime::now() >= next)
        {
          twist_pub_.publish(twist);
          next = ros::WallTime::now() + ros::WallDuration(kCommandPeriod);
        }
        return odom_.get()->header.stamp.toSec() - start_time > kSettleTime;
      },
      kWallTimeout));
  EXPECT_NEAR(odom_.get()->twist.twist.linear.x, kLinear, kSpeedTolerance);
}

TEST_F(SimIntegration, SetPoseTeleportsAndRefusesNonFinite)
{
  ros::ServiceClient set_pose = nh_.serviceClient<diffbot_msgs::SetPose>("set_pose");
  ASSERT_TRUE(set_pose.waitForExistence(ros::Duration(kWallTimeout)));
  diffbot_msgs::SetPose srv;
  srv.request.x = 1.5;
  srv.request.y = -0.5;
  srv.request.yaw = 3.0 * M_PI / 2.0;  // wrapped to -pi/2
  ASSERT_TRUE(set_pose.call(srv));
  EXPECT_TRUE(srv.response.success);
  ASSERT_TRUE(waitFor([&] { return std::abs(odom_.get()->pose.pose.position.x - 1.5) < kPoseTolerance; }, kWallTimeout));
  const auto odom = odom_.get();
  EXPECT_NEAR(odom->pose.pose.position.y, -0.5, kPoseTolerance);
  EXPECT_NEAR(tf2::getYaw(odom->pose.pose.orientation), -M_PI / 2.0, kPoseTolerance);

  srv.request.x = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(set_pose.call(srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_FALSE(srv.response.message.empty());
  EXPECT_TRUE(std::isfinite(odom_.get()->pose.pose.position.x));
}

/// The launch file runs a second commander (rostopic pub, 3 rad/s on both wheels).
class SimConflict : public SimIntegration
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(odom_.waitForCount(1, diffbot_testing::kStartupTimeout)) << "no odom from diffbot_sim";
    ASSERT_TRUE(nh_.getParam("wheel_radius", wheel_radius_));
    ASSERT_TRUE(nh_.getParam("command_timeout", command_timeout_));
    wheel_pub_ = nh_.advertise<diffbot_msgs::WheelVelocities>("wheel_cmd", 10);
    ASSERT_TRUE(waitFor([&] { return wheel_pub_.getNumSubscribers() > 0; }, kWallTimeout));
  }
};

TEST_F(SimConflict, TwoCommandersBrakeUntilOneStops)
{
  constexpr double kOtherWheelRef = 3.0;  // the other commander's reference [rad/s]
  // Alone, the other commander drives the robot.
  ASSERT_TRUE(waitFor([&] { return odom_.get()->twist.twist.linear.x > wheel_radius_ * kOtherWheelRef / 2.0; },
                      kWallTimeout));
  // While we command too, every command is refused and the robot brakes to a stop, and stays stopped.
  ASSERT_TRUE(driveUntil(kWheelRef, kWheelRef, [&] { return speed() < kStoppedSpeed; }));
  const double stopped_at = odom_.get()->header.stamp.toSec();
  ASSERT_TRUE(driveUntil(kWheelRef, kWheelRef,
                         [&] { return odom_.get()->header.stamp.toSec() - stopped_at > 2.0 * command_timeout_; }));
  EXPECT_LT(speed(), kStoppedSpeed);
  // When we stop, the remaining commander is obeyed again after command_timeout.
  ASSERT_TRUE(waitFor([&] { return odom_.get()->twist.twist.linear.x > wheel_radius_ * kOtherWheelRef / 2.0; },
                      kWallTimeout));
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("sim_integration_test")
