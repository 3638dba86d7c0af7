#pragma once

// Shared helpers of the diffbot rostest integration tests: waiting on a condition with a deadline
// (never sleep-and-hope), latest-message capture, and named tolerances.

#include <diffbot_msgs/ControllerState.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <sys/wait.h>
#include <tf2/utils.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace diffbot_test
{

/// Wall-clock deadline used by default for conditions that depend on nodes starting [s].
constexpr double kStartupTimeout = 30.0;
/// Period at which waitFor() polls callbacks and the condition [s, wall].
constexpr double kPollPeriod = 0.002;

/**
 * \brief Spins the global callback queue until the condition holds or the wall-clock deadline passes.
 * \param condition predicate evaluated after each spin
 * \param timeout wall-clock deadline [s]
 * \return true when the condition held before the deadline
 */
inline bool waitFor(const std::function<bool()>& condition, double timeout)
{
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok())
  {
    ros::spinOnce();
    if (condition())
    {
      return true;
    }
    if (ros::WallTime::now() > deadline)
    {
      return false;
    }
    ros::WallDuration(kPollPeriod).sleep();
  }
  return false;
}

/**
 * \brief Spins until the simulated clock has advanced by the given duration (or a wall deadline).
 * \param duration simulated time to wait [s]
 * \param wall_timeout wall-clock deadline [s]
 * \return true when sim time advanced by duration
 */
inline bool waitForSimTime(double duration, double wall_timeout)
{
  const ros::Time start = ros::Time::now();
  return waitFor([&] { return (ros::Time::now() - start).toSec() >= duration; }, wall_timeout);
}

/**
 * \brief A planar goal pose.
 * \param x [m] \param y [m] \param yaw [rad] \param frame frame id of the header
 */
inline geometry_msgs::PoseStamped makeGoal(double x, double y, double yaw = 0.0, const std::string& frame = "odom")
{
  geometry_msgs::PoseStamped goal;
  goal.header.frame_id = frame;
  goal.pose.position.x = x;
  goal.pose.position.y = y;
  tf2::Quaternion rotation;
  rotation.setRPY(0.0, 0.0, yaw);
  goal.pose.orientation = tf2::toMsg(rotation);
  return goal;
}

/**
 * \brief Whether odometry shows the robot at the origin of odom, heading 0, at rest.
 * \param odom the odometry
 * \param position_tolerance largest distance from the origin [m] and |yaw| [rad]
 * \param speed_tolerance largest |v| [m/s] and |omega| [rad/s]
 */
inline bool atOriginAtRest(const nav_msgs::Odometry& odom, double position_tolerance, double speed_tolerance)
{
  return std::hypot(odom.pose.pose.position.x, odom.pose.pose.position.y) < position_tolerance &&
         std::abs(tf2::getYaw(odom.pose.pose.orientation)) < position_tolerance &&
         std::abs(odom.twist.twist.linear.x) < speed_tolerance && std::abs(odom.twist.twist.angular.z) < speed_tolerance;
}

/**
 * \brief Whether the controller has seen the robot at the origin: idle, or with a goal whose rho is
 *        the goal's distance from the origin.
 * \param state the latest controller_state
 * \param tolerance [m]
 */
inline bool controllerSeesOrigin(const diffbot_msgs::ControllerState& state, double tolerance)
{
  return state.status == diffbot_msgs::ControllerState::IDLE ||
         std::abs(state.rho - std::hypot(state.goal.pose.position.x, state.goal.pose.position.y)) < tolerance;
}

/// Longest time a node that must refuse its configuration may take to exit [s, wall].
constexpr int kNodeExitTimeout = 30;
/// Exit code of timeout(1) when it had to kill the node [-].
constexpr int kTimeoutExitCode = 124;

/// \brief What a node run by runNode() printed and how it ended.
struct NodeOutcome
{
  int exit_code = -1;  ///< exit status; -1 when it did not exit normally
  std::string output;  ///< stdout and stderr
};

/**
 * \brief Runs a node in a namespace (rosrun, bounded by timeout(1)) and waits for it to exit.
 * \param package, type the node \param ns its namespace
 */
inline NodeOutcome runNode(const std::string& package, const std::string& type, const std::string& ns)
{
  const std::string command = "timeout " + std::to_string(kNodeExitTimeout) + " rosrun " + package + " " + type +
                              " __ns:=" + ns + " 2>&1";
  NodeOutcome outcome;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr)
  {
    return outcome;
  }
  std::array<char, 512> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr)
  {
    outcome.output += buffer.data();
  }
  const int status = pclose(pipe);
  outcome.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return outcome;
}

/// \brief The lines of a node's output that are errors (ROS_ERROR or ROS_FATAL).
inline std::vector<std::string> errorLines(const std::string& output)
{
  std::istringstream lines(output);
  std::string line;
  std::vector<std::string> errors;
  while (std::getline(lines, line))
  {
    if (line.find("[FATAL]") != std::string::npos || line.find("[ERROR]") != std::string::npos)
    {
      errors.push_back(line);
    }
  }
  return errors;
}

/**
 * \brief Subscribes to a topic and keeps the latest message and a count.
 */
template <typename Msg>
class Latest
{
public:
  /// \param nh node handle \param topic topic name, relative to nh \param queue subscriber queue size
  Latest(ros::NodeHandle& nh, const std::string& topic, uint32_t queue = 100)
  {
    sub_ = nh.subscribe<Msg>(topic, queue, [this](const typename Msg::ConstPtr& msg) {
      std::lock_guard<std::mutex> lock(mutex_);
      msg_ = msg;
      ++count_;
      if (on_message_)
      {
        on_message_(*msg);
      }
    });
  }

  /// \brief Latest message, or nullptr before the first.
  typename Msg::ConstPtr get() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return msg_;
  }

  /// \brief Number of messages received.
  size_t count() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return count_;
  }

  /// \brief Waits (wall deadline) until at least n messages have arrived in total.
  bool waitForCount(size_t n, double timeout = kStartupTimeout)
  {
    return waitFor([&] { return count() >= n; }, timeout);
  }

  /// \brief Optional hook called for every message in the callback (for recording series).
  void onMessage(std::function<void(const Msg&)> hook) { on_message_ = std::move(hook); }

  /// \brief Number of publishers connected.
  uint32_t publishers() const { return sub_.getNumPublishers(); }

private:
  ros::Subscriber sub_;
  mutable std::mutex mutex_;
  typename Msg::ConstPtr msg_;
  size_t count_ = 0;
  std::function<void(const Msg&)> on_message_;
};

}  // namespace diffbot_test
