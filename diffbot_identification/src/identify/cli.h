#pragma once

// Command-line parsing shared by identify and validate: the bag, --config and the topic options,
// each tool's own options, the usage error, and the robot file and bag both tools start from.

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <diffbot_sim/robot_file.h>

#include "run_bag.h"

namespace diffbot_identification
{
using diffbot_sim::loadRobotFile;
using diffbot_sim::RobotFile;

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

/// Exit status of a tool when the robot file, the bag or an output is bad [-].
constexpr int kExitBadInput = 1;
/// Exit status of a tool when its command line is bad [-].
constexpr int kExitUsage = 2;

/// \brief Prints "<tool>: <message>" on stderr. \return code
inline int fail(const std::string& tool, int code, const std::string& message)
{
  std::cerr << tool << ": " << message << std::endl;
  return code;
}

/**
 * \brief Empty, or why an output file of the command line cannot be written (checked before any
 *        work, so that a bad path is a bad command line and not a late failure).
 * \param option the option that names it, for the message (e.g. "--png")
 * \param path the file; empty: not asked for
 */
inline std::string checkWritable(const std::string& option, const std::string& path)
{
  if (path.empty())
  {
    return {};
  }
  const bool existed = static_cast<bool>(std::ifstream(path));
  const bool writable = static_cast<bool>(std::ofstream(path, std::ios::app));
  if (writable && !existed)
  {
    std::remove(path.c_str());
  }
  return writable ? std::string() : option + " '" + path + "': cannot be written";
}

/// \brief One option of a tool besides the common ones.
struct ToolOption
{
  std::string name;  ///< e.g. "--output"
  bool takes_value;  ///< followed by a value
  /// Takes the value ("" for a flag); sets error when the value is bad.
  std::function<void(const std::string& value, std::string& error)> take;
};

/// \brief What both tools start from.
struct ToolInput
{
  CommonArgs args;   ///< the bag, --config and the topics
  RobotFile config;  ///< the robot file of --config
  BagRun run;        ///< the bag, read with the robot file's r and L
};

/**
 * \brief Parses a tool's command line (-h/--help, the common options and the bag, the tool's own
 *        options), then loads the robot file of --config and reads the bag with its r and L.
 * \param tool the tool's name, the prefix of its messages
 * \param usage the tool's usage text (--help adds kCommonOptionsHelp)
 * \param options the tool's own options
 * \param check the tool's check of the whole command line once a bag and --config are there:
 *        an error, or empty (may be empty itself)
 * \param[out] input the arguments, the robot file and the run
 * \return the exit status to end with at once (0 after --help, kExitUsage with the usage on a bad
 *         command line, kExitBadInput when the robot file or the bag is bad), or none: go on
 */
inline std::optional<int> startTool(const std::string& tool, const char* usage, int argc, char** argv,
                                    const std::vector<ToolOption>& options, const std::function<std::string()>& check,
                                    ToolInput& input)
{
  const std::vector<std::string> args(argv + 1, argv + argc);
  std::string error;
  for (size_t i = 0; i < args.size() && error.empty(); ++i)
  {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help")
    {
      std::cout << usage << kCommonOptionsHelp;
      return 0;
    }
    if (takeCommonArg(args, i, input.args, error))
    {
      continue;
    }
    const ToolOption* option = nullptr;
    for (const ToolOption& o : options)
    {
      option = (o.name == a && (!o.takes_value || i + 1 < args.size())) ? &o : option;
    }
    if (option == nullptr)
    {
      error = "unknown or incomplete option '" + a + "'";
      continue;
    }
    option->take(option->takes_value ? args[++i] : std::string(), error);
  }
  if (error.empty() && (input.args.bag.empty() || input.args.config.empty()))
  {
    error = "a bag and --config are required";
  }
  if (error.empty() && check)
  {
    error = check();
  }
  if (!error.empty())
  {
    std::cerr << tool << ": " << error << "\n" << usage;
    return kExitUsage;
  }
  error = loadRobotFile(input.args.config, input.config);
  if (!error.empty())
  {
    return fail(tool, kExitBadInput, error);
  }
  input.run = readRunBag(input.args.bag, input.args.topics, input.config.params.wheel_radius,
                         input.config.params.wheel_separation);
  if (!input.run.error.empty())
  {
    return fail(tool, kExitBadInput, input.run.error);
  }
  return std::nullopt;
}

}  // namespace diffbot_identification
