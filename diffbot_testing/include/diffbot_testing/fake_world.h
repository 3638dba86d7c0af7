#pragma once

// One fake world for the tests that play the robot themselves: a kinematic differential-drive robot
// (eq 1, integrated on exact arcs under the command it holds) driven by wheel_cmd (eq 4) or cmd_vel,
// its nav_msgs/Odometry, and /clock where the test is the clock. Time runs one of two ways:
//  - simulated, the test is the clock (options.publish_clock): step() moves the time by
//    options.step_ns and the robot with it, then publishes /clock and the odometry; runUntil() paces
//    the steps in wall time; publishClock() and publishOdom() publish one alone (a clock that lags),
//    setTimeNs() jumps.
//  - wall time (options.wall_odom_rate > 0, no /clock): a wall timer publishes the odometry, the robot
//    integrated over the steady clock between events.
// The callbacks run wherever the node handle's queue is spun (the test thread through spinOnce, or an
// AsyncSpinner of the caller's queue); the world's state is under its own mutex.

#include <diffbot_msgs/WheelVelocities.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "diffbot_msgs/planar.h"
#include "diffbot_testing/goals.h"
#include "diffbot_testing/sim_time.h"
#include "diffbot_testing/wait.h"

namespace diffbot_testing
{

using diffbot_msgs::planar::BodyVelocity;
using diffbot_msgs::planar::Pose2D;

/// Below this |omega dt| an arc is integrated as a straight line [rad].
constexpr double kStraightArc = 1.0e-9;

/// What drives the fake robot.
enum class CommandInput
{
  kNone,      ///< nothing: the robot stays where it is placed
  kWheelCmd,  ///< diffbot_msgs/WheelVelocities on `wheel_cmd` (eq 4 with r, L)
  kCmdVel,    ///< geometry_msgs/Twist on `cmd_vel`, taken as received (no clamping)
};

/// The fake world's configuration.
struct FakeWorldOptions
{
  CommandInput input = CommandInput::kWheelCmd;  ///< what drives the robot
  double wheel_radius = 0.033;                   ///< r, for wheel_cmd [m] (diffbot.yaml's)
  double wheel_separation = 0.160;               ///< L, for wheel_cmd [m] (diffbot.yaml's)
  bool publish_clock = true;                     ///< the test is the clock: advertise /clock
  int64_t start_ns = kNsPerSecond;               ///< simulated time before the first step [ns]
  int64_t step_ns = 10000000;                    ///< step(): /clock and odometry period, 100 Hz [ns, sim]
  double wall_per_step = 0.002;                  ///< runUntil(): wall pause after each step [s]
  double wall_odom_rate = 0.0;                   ///< > 0: odometry on a wall timer at this rate [Hz, wall]
  std::string odom_frame = "odom";               ///< odometry's header.frame_id
  std::string base_frame = "base_link";          ///< odometry's child_frame_id
  bool odom_twist = true;                        ///< odometry carries the robot's v, omega (in base_frame)
  uint32_t command_queue = 1000;                 ///< subscriber queue of the command [messages]
};

/**
 * \brief The pose after driving at a constant body velocity: an exact arc (a straight line when
 *        |omega dt| is below kStraightArc), yaw wrapped to (-pi, pi].
 * \param start pose [m, rad] \param body v [m/s], omega [rad/s] \param dt [s]
 */
inline Pose2D driveArc(const Pose2D& start, const BodyVelocity& body, double dt)
{
  Pose2D end = start;
  const double yaw_end = start.yaw + body.omega * dt;
  if (std::abs(body.omega * dt) > kStraightArc)
  {
    end.x += body.v / body.omega * (std::sin(yaw_end) - std::sin(start.yaw));
    end.y -= body.v / body.omega * (std::cos(yaw_end) - std::cos(start.yaw));
  }
  else
  {
    end.x += body.v * dt * std::cos(start.yaw);
    end.y += body.v * dt * std::sin(start.yaw);
  }
  end.yaw = diffbot_msgs::planar::wrapAngle(yaw_end);
  return end;
}

/**
 * \brief The fake world: /clock, a kinematic robot and its odometry (see the file's comment).
 */
class FakeWorld
{
public:
  /**
   * \param nh node handle: the topics are relative to it, the callbacks go to its queue
   * \param options the world's configuration
   */
  explicit FakeWorld(ros::NodeHandle nh, FakeWorldOptions options = FakeWorldOptions())
    : nh_(std::move(nh)), options_(std::move(options)), time_ns_(options_.start_ns)
  {
    if (options_.publish_clock)
    {
      clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    }
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
    const ros::TransportHints no_delay = ros::TransportHints().tcpNoDelay();
    if (options_.input == CommandInput::kWheelCmd)
    {
      command_sub_ = nh_.subscribe("wheel_cmd", options_.command_queue, &FakeWorld::wheelCallback, this, no_delay);
    }
    else if (options_.input == CommandInput::kCmdVel)
    {
      command_sub_ = nh_.subscribe("cmd_vel", options_.command_queue, &FakeWorld::twistCallback, this, no_delay);
    }
    last_integration_ = std::chrono::steady_clock::now();
    if (options_.wall_odom_rate > 0.0)
    {
      odom_timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / options_.wall_odom_rate),
                                        [this](const ros::WallTimerEvent&) { publishOdom(ros::Time::now()); });
    }
  }

  ~FakeWorld()
  {
    odom_timer_.stop();
    command_sub_.shutdown();
  }

  FakeWorld(const FakeWorld&) = delete;
  FakeWorld& operator=(const FakeWorld&) = delete;

  /// \brief One step of simulated time: the robot moves on for step_ns, then /clock and (when on) the
  ///        odometry are published at the new time. Neither spins nor sleeps.
  void step()
  {
    int64_t now_ns = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      advanceLocked(static_cast<double>(options_.step_ns) / kNsPerSecond);
      time_ns_ += options_.step_ns;
      now_ns = time_ns_;
    }
    publishClock(now_ns);
    if (odometry_on_)
    {
      publishOdom(timeFromNs(now_ns));
    }
  }

  /// \brief One step of runUntil(): step(), spin the global queue, the wall pause options.wall_per_step,
  ///        spin again.
  void stepPaced()
  {
    step();
    ros::spinOnce();
    ros::WallDuration(options_.wall_per_step).sleep();
    ros::spinOnce();
    if (tick_pace_)
    {
      tick_pace_();
    }
  }

  /**
   * \brief From now on stepPaced() (so runUntil() and runFor()) waits at each control tick, up to
   *        `tick_wait` of wall time, until `served(tick)` holds: on a busy machine the run slows
   *        down instead of the clock passing a tick before the node under test has served it.
   * \param control_period_ns 1 / control_rate [ns, sim]
   * \param served whether the node has served the tick [ns, sim] (evaluated after spins)
   * \param tick_wait wall deadline of one tick's wait [s]; a tick not served by then is passed
   * \param poll wall pause between two looks [s]
   */
  void paceOnTicks(int64_t control_period_ns, std::function<bool(int64_t)> served, double tick_wait, double poll)
  {
    tick_pace_ = [this, control_period_ns, served = std::move(served), tick_wait, poll] {
      serveTick(control_period_ns, served, tick_wait, poll);
    };
  }

  /**
   * \brief Steps the world until the condition holds: after each step the global queue is spun, the
   *        wall pause options.wall_per_step passes, and it is spun again before the condition is
   *        evaluated.
   * \param condition predicate evaluated after each step
   * \param sim_timeout simulated-time deadline from now [s] (infinity: none)
   * \param wall_timeout wall-clock deadline [s]
   * \return true when the condition held before either deadline
   */
  bool runUntil(const std::function<bool()>& condition, double sim_timeout, double wall_timeout)
  {
    const double end_s = static_cast<double>(timeNs()) / kNsPerSecond + sim_timeout;
    const ros::WallTime wall_end = ros::WallTime::now() + ros::WallDuration(wall_timeout);
    while (ros::ok() && static_cast<double>(timeNs()) / kNsPerSecond < end_s && ros::WallTime::now() < wall_end)
    {
      stepPaced();
      if (condition())
      {
        return true;
      }
    }
    return false;
  }

  /// \brief Steps for a span of simulated time [s] (or until the wall deadline [s]).
  void runFor(double sim_time, double wall_timeout)
  {
    runUntil([] { return false; }, sim_time, wall_timeout);
  }

  /// \brief Publishes /clock at `ns` [ns] alone (the world's own time is not changed).
  void publishClock(int64_t ns)
  {
    if (!options_.publish_clock)
    {
      return;
    }
    rosgraph_msgs::Clock clock;
    clock.clock = timeFromNs(ns);
    clock_pub_.publish(clock);
  }

  /// \brief Publishes the robot's odometry stamped `stamp` (in wall mode the robot is moved on to now first).
  void publishOdom(const ros::Time& stamp)
  {
    nav_msgs::Odometry odom;
    odom.header.stamp = stamp;
    odom.header.frame_id = options_.odom_frame;
    odom.child_frame_id = options_.base_frame;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      integrateToNowLocked();
      odom.pose.pose.position.x = pose_.x;
      odom.pose.pose.position.y = pose_.y;
      odom.pose.pose.orientation = yawQuaternion(pose_.yaw);
      if (options_.odom_twist)
      {
        const BodyVelocity body = velocityLocked();
        odom.twist.twist.linear.x = body.v;
        odom.twist.twist.angular.z = body.omega;
      }
    }
    odom_pub_.publish(odom);
  }

  /// \brief The simulated time [ns].
  int64_t timeNs() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return time_ns_;
  }

  /// \brief The simulated time.
  ros::Time time() const { return timeFromNs(timeNs()); }

  /// \brief Sets the simulated time [ns]; the next step() publishes ns + step_ns (a jump, back or on).
  void setTimeNs(int64_t ns)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    time_ns_ = ns;
  }

  /// \brief Whether step() publishes the odometry (true) or /clock alone.
  void setOdometry(bool on) { odometry_on_ = on; }

  /// \brief A held robot keeps its pose whatever it is commanded (the commands are still taken).
  void setHeld(bool held)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    integrateToNowLocked();
    held_ = held;
  }

  /// \brief Puts the robot at a pose [m, rad].
  void place(const Pose2D& pose)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    integrateToNowLocked();
    pose_ = pose;
  }

  /// \brief The robot's pose [m, rad] (in wall mode moved on to now).
  Pose2D pose()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    integrateToNowLocked();
    return pose_;
  }

  /// \brief The command the robot holds, as body velocities [m/s, rad/s].
  BodyVelocity command() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return command_;
  }

  /// \brief The header stamps of every wheel_cmd received, in order of arrival.
  std::vector<ros::Time> commandStamps() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return stamps_;
  }

  /// \brief Whether a wheel_cmd stamped exactly `stamp_ns` [ns] has arrived (lockstep ticks).
  bool commandedAt(int64_t stamp_ns) const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const ros::Time& stamp : stamps_)
    {
      if (static_cast<int64_t>(stamp.toNSec()) == stamp_ns)
      {
        return true;
      }
    }
    return false;
  }

  /**
   * \brief One step of a lockstep simulator, with the node handle's queue the global one: step(),
   *        and at a control tick (a multiple of control_period_ns) a wait for the wheel_cmd stamped
   *        with it, as diffbot_sim does with lockstep: true.
   * \param control_period_ns 1 / control_rate [ns, sim]
   * \param tick_wait wall deadline for the tick's command [s]
   * \param poll wall pause between two looks [s]
   * \return false when the tick's command did not come in time
   */
  bool lockstepStep(int64_t control_period_ns, double tick_wait, double poll)
  {
    step();
    return serveTick(control_period_ns, [this](int64_t tick) { return commandedAt(tick); }, tick_wait, poll);
  }

  /// \brief n lockstepStep()s (while ROS is up). \return the control ticks whose command did not come
  int lockstepSteps(int n, int64_t control_period_ns, double tick_wait, double poll)
  {
    int missed = 0;
    for (int i = 0; i < n && ros::ok(); ++i)
    {
      missed += lockstepStep(control_period_ns, tick_wait, poll) ? 0 : 1;
    }
    return missed;
  }

  /**
   * \brief At a control tick (the time a multiple of control_period_ns) waits up to `tick_wait` of
   *        wall time until `served(tick)` holds; off the grid, one spin.
   * \return false when the tick was not served in time
   */
  bool serveTick(int64_t control_period_ns, const std::function<bool(int64_t)>& served, double tick_wait, double poll)
  {
    const int64_t tick = timeNs();
    if (tick % control_period_ns != 0)
    {
      ros::spinOnce();
      return true;
    }
    return waitFor([&] { return served(tick); }, tick_wait, poll);
  }

  /// \brief Called for every cmd_vel after the robot took it (on the callback's thread, outside the lock).
  void onTwist(std::function<void(const geometry_msgs::Twist&)> hook) { twist_hook_ = std::move(hook); }

  /// \brief Called for every wheel_cmd after the robot took it (on the callback's thread, outside the lock).
  void onWheels(std::function<void(const diffbot_msgs::WheelVelocities&)> hook) { wheel_hook_ = std::move(hook); }

  const ros::Publisher& clockPublisher() const { return clock_pub_; }
  const ros::Publisher& odomPublisher() const { return odom_pub_; }
  const ros::Subscriber& commandSubscriber() const { return command_sub_; }
  const FakeWorldOptions& options() const { return options_; }

private:
  /// The robot's velocity: its command, or zero while held.
  BodyVelocity velocityLocked() const { return held_ ? BodyVelocity() : command_; }

  void advanceLocked(double dt)
  {
    if (dt > 0.0)
    {
      pose_ = driveArc(pose_, velocityLocked(), dt);
    }
  }

  /// In wall mode: moves the robot on over the steady-clock time since the last call.
  void integrateToNowLocked()
  {
    if (options_.wall_odom_rate <= 0.0)
    {
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    advanceLocked(std::chrono::duration<double>(now - last_integration_).count());
    last_integration_ = now;
  }

  void takeCommand(const BodyVelocity& body)
  {
    integrateToNowLocked();
    command_ = body;
  }

  void wheelCallback(const diffbot_msgs::WheelVelocities::ConstPtr& msg)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      takeCommand(diffbot_msgs::planar::bodyFromWheelSpeeds({ msg->right, msg->left }, options_.wheel_radius,
                                                            options_.wheel_separation));
      stamps_.push_back(msg->header.stamp);
    }
    if (wheel_hook_)
    {
      wheel_hook_(*msg);
    }
  }

  void twistCallback(const geometry_msgs::Twist::ConstPtr& msg)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      takeCommand({ msg->linear.x, msg->angular.z });
    }
    if (twist_hook_)
    {
      twist_hook_(*msg);
    }
  }

  ros::NodeHandle nh_;
  FakeWorldOptions options_;
  ros::Publisher clock_pub_;
  ros::Publisher odom_pub_;
  ros::Subscriber command_sub_;
  ros::WallTimer odom_timer_;
  std::function<void(const geometry_msgs::Twist&)> twist_hook_;
  std::function<void(const diffbot_msgs::WheelVelocities&)> wheel_hook_;
  std::function<void()> tick_pace_;  ///< paceOnTicks(): the wait at each control tick, set by the test thread
  bool odometry_on_ = true;  ///< written and read by the test thread only

  mutable std::mutex mutex_;
  int64_t time_ns_ = 0;  ///< simulated time [ns]
  Pose2D pose_;
  BodyVelocity command_;
  bool held_ = false;
  std::vector<ros::Time> stamps_;
  std::chrono::steady_clock::time_point last_integration_;
};

}  // namespace diffbot_testing
