#pragma once

// Command-line parsing shared by identify and validate: the bag, --config and the topic options.

#include <cstdlib>
#include <string>
#include <vector>

#include "run_bag.h"

namespace diffbot_sim
{
namespace identification
{

/// \brief Arguments both tools take.
struct CommonArgs
{
  std::string bag;
  std::string config;
  BagTopics topics;
};

/**
 * \brief Consumes args[i] (and its value) when it is a common option or the bag.
 * \param[in,out] i index; advanced past a value
 * \param[out] error set when the option lacks its value or a second bag is given
 * \return true when args[i] was one of them
 */
inline bool takeCommonArg(const std::vector<std::string>& args, size_t& i, CommonArgs& out, std::string& error)
{
  const std::string& a = args[i];
  std::string* target = nullptr;
  if (a == "--config")
  {
    target = &out.config;
  }
  else if (a == "--wheel-cmd-topic")
  {
    target = &out.topics.wheel_cmd;
  }
  else if (a == "--cmd-vel-topic")
  {
    target = &out.topics.cmd_vel;
  }
  else if (a == "--joint-states-topic")
  {
    target = &out.topics.joint_states;
  }
  else if (a == "--odom-topic")
  {
    target = &out.topics.odom;
  }
  else if (a == "--left-wheel-joint")
  {
    target = &out.topics.left_joint;
  }
  else if (a == "--right-wheel-joint")
  {
    target = &out.topics.right_joint;
  }
  if (target != nullptr)
  {
    if (i + 1 >= args.size())
    {
      error = a + " needs a value";
      return true;
    }
    *target = args[++i];
    return true;
  }
  if (!a.empty() && a[0] != '-')
  {
    if (!out.bag.empty())
    {
      error = "one bag only (got '" + out.bag + "' and '" + a + "')";
    }
    out.bag = a;
    return true;
  }
  return false;
}

/// \brief Reads a positive finite number of an option, or sets error.
inline double positiveNumber(const std::string& option, const std::string& text, std::string& error)
{
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(value > 0.0) || !(value < 1e300))
  {
    error = option + " '" + text + "' must be a positive number";
    return 0.0;
  }
  return value;
}

/// Text of the common options, for --help.
constexpr const char* kCommonOptionsHelp =
    "  --wheel-cmd-topic T     wheel references (diffbot_msgs/WheelVelocities), default /wheel_cmd\n"
    "  --cmd-vel-topic T       references as geometry_msgs/Twist when the wheel topic is absent, default /cmd_vel\n"
    "  --joint-states-topic T  wheel speeds and effort (sensor_msgs/JointState), default /joint_states\n"
    "  --odom-topic T          body velocities (nav_msgs/Odometry, twist in the base frame), default /odom\n"
    "  --left-wheel-joint N, --right-wheel-joint N   joint names, default left_wheel_joint, right_wheel_joint\n";

}  // namespace identification
}  // namespace diffbot_sim
