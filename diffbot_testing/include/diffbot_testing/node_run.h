#pragma once

// Running a node that must refuse its configuration: what it printed and how it exited.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace diffbot_testing
{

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
 * \param name the node's name (__name:=); empty: its own default
 */
inline NodeOutcome runNode(const std::string& package, const std::string& type, const std::string& ns,
                           const std::string& name = "")
{
  const std::string command = "timeout " + std::to_string(kNodeExitTimeout) + " rosrun " + package + " " + type +
                              " __ns:=" + ns + (name.empty() ? "" : " __name:=" + name) + " 2>&1";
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

}  // namespace diffbot_testing
