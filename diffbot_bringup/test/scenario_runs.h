#pragma once

// Running four_points.launch as a roslaunch of its own (its own master on a free port, its own
// results directory) and comparing the result files of two runs byte for byte: shared by the
// repeatability and the lockstep stall rostests. The runner writes every number as the shortest
// text that reads back as the same double, so byte-identical files mean bit-identical results.

#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <diffbot_testing/tool_run.h>

namespace diffbot_testing
{

/// Grace after a run's wall deadline between SIGTERM and SIGKILL of its roslaunch [s, wall].
constexpr int kRunKillGrace = 10;

/// Lowest port freePort() picks [-] (above the well-known and most registered services' ports).
constexpr int kLowestTestPort = 10000;
/// Candidates freePort() tries below the ephemeral range before it takes the kernel's choice [-].
constexpr int kPortCandidates = 200;

/// True when a TCP socket can bind `port` on 127.0.0.1 now (0: any; `port` then holds the kernel's choice).
inline bool canBind(int& port)
{
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0)
  {
    return false;
  }
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = htons(static_cast<uint16_t>(port));
  socklen_t length = sizeof(address);
  const bool bound = ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
                     ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0;
  ::close(fd);
  if (bound)
  {
    port = ntohs(address.sin_port);
  }
  return bound;
}

/// A TCP port for a master of its own that nobody listens on right now, or 0 on failure. It is
/// below the kernel's ephemeral range (ip_local_port_range), so that no outgoing connection of
/// another node can take it between this call and the master's bind.
inline int freePort()
{
  int ephemeral_low = 32768;  // Linux's default when the range cannot be read
  std::ifstream("/proc/sys/net/ipv4/ip_local_port_range") >> ephemeral_low;
  if (ephemeral_low > kLowestTestPort + 1)
  {
    std::random_device seed;
    std::mt19937 random(seed());
    std::uniform_int_distribution<int> pick(kLowestTestPort, ephemeral_low - 1);
    for (int i = 0; i < kPortCandidates; ++i)
    {
      int port = pick(random);
      if (canBind(port))
      {
        return port;
      }
    }
  }
  int port = 0;
  return canBind(port) ? port : 0;
}

/// Names of the result files (goal_*.csv and summary.csv) of a directory, sorted.
inline std::vector<std::string> resultFiles(const std::filesystem::path& directory)
{
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(directory, ec))
  {
    const std::string name = entry.path().filename().string();
    const bool goal_csv = name.rfind("goal_", 0) == 0 && entry.path().extension() == ".csv";
    if (goal_csv || name == "summary.csv")
    {
      names.push_back(name);
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

/// "" when equal, otherwise the first differing line of both texts with its number.
inline std::string firstDifference(const std::string& a, const std::string& b)
{
  std::istringstream in_a(a);
  std::istringstream in_b(b);
  std::string line_a;
  std::string line_b;
  for (int line = 1;; ++line)
  {
    const bool more_a = static_cast<bool>(std::getline(in_a, line_a));
    const bool more_b = static_cast<bool>(std::getline(in_b, line_b));
    if (!more_a && !more_b)
    {
      return a == b ? "" : "same lines, different bytes (line ends)";
    }
    if (more_a != more_b || line_a != line_b)
    {
      return "line " + std::to_string(line) + ":\n  first: " + (more_a ? line_a : "<end of file>") +
             "\n  other: " + (more_b ? line_b : "<end of file>");
    }
  }
}

/**
 * \brief Every difference between the result files of two directories, one line each (empty when
 *        both hold the same files with the same bytes).
 */
inline std::vector<std::string> resultDifferences(const std::string& first, const std::string& other)
{
  std::vector<std::string> differences;
  const std::vector<std::string> files = resultFiles(first);
  if (resultFiles(other) != files)
  {
    differences.push_back("the result files of " + other + " are not those of " + first);
  }
  for (const std::string& name : files)
  {
    const std::string difference = firstDifference(readFile(first + "/" + name), readFile(other + "/" + name));
    if (!difference.empty())
    {
      differences.push_back(name + " of " + other + " differs from " + first + ", first difference at " + difference);
    }
  }
  return differences;
}

/// Lines of a failed run's log that RunResult::describe() quotes [lines].
constexpr std::size_t kLogTailLines = 40;

/// What a run of four_points.launch returned.
struct RunResult
{
  bool completed = false;  ///< roslaunch exited by itself before the wall deadline
  int status = -1;         ///< std::system's status
  double wall_time = 0.0;  ///< how long the roslaunch ran [s, wall]
  std::string log;         ///< the file that took roslaunch's output

  /// How the run ended, and for one that did not complete the last lines of its log (the CI
  /// machine's files are gone when its report is read).
  std::string describe() const
  {
    std::ostringstream text;
    text << "roslaunch ran " << wall_time << " s (wall), ";
    if (WIFEXITED(status))
    {
      text << "exit status " << WEXITSTATUS(status) << (completed ? "" : " (timeout's: the deadline passed)");
    }
    else
    {
      text << "std::system status " << status;
    }
    text << "; log " << log;
    if (!completed)
    {
      std::ifstream in(log);
      std::vector<std::string> lines;
      for (std::string line; std::getline(in, line);)
      {
        lines.push_back(line);
      }
      const std::size_t first = lines.size() > kLogTailLines ? lines.size() - kLogTailLines : 0;
      text << ", its last " << (lines.size() - first) << " lines:";
      for (std::size_t i = first; i < lines.size(); ++i)
      {
        text << "\n  " << lines[i];
      }
    }
    return text.str();
  }
};

/**
 * \brief Runs four_points.launch once in lockstep at full speed, as a child process; blocks until it ends.
 * \param ns robot namespace
 * \param results_dir where the CSVs go
 * \param log file that takes roslaunch's output
 * \param timeout wall deadline of the whole roslaunch [s]
 * \param extra_args further `name:=value` arguments of four_points.launch (e.g. config:=...)
 * \param port the master's port: 0 (the default) starts a master of the run's own on a free port;
 *        another port runs on the master already there, as a user's second launch does
 */
inline RunResult runFourPoints(const std::string& ns, const std::string& results_dir, const std::string& log,
                               double timeout, const std::string& extra_args = "", int port = 0)
{
  RunResult result;
  result.log = log;
  std::error_code ec;
  std::filesystem::create_directories(results_dir, ec);
  port = port != 0 ? port : freePort();
  if (port == 0 || ec)
  {
    return result;
  }
  const std::string command =
      "env -u ROS_NAMESPACE ROS_MASTER_URI=http://127.0.0.1:" + std::to_string(port) + " timeout -k " +
      std::to_string(kRunKillGrace) + " " + std::to_string(timeout) + " roslaunch --skip-log-check -p " +
      std::to_string(port) + " diffbot_bringup four_points.launch ns:=" + ns + " lockstep:=true " +
      "realtime_factor:=0 rviz:=false record:=false required:=true results_dir:=" + results_dir + " " + extra_args +
      " > " + log + " 2>&1";
  const auto begin = std::chrono::steady_clock::now();
  result.status = std::system(command.c_str());
  result.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  result.completed = WIFEXITED(result.status) && WEXITSTATUS(result.status) != 124 && WEXITSTATUS(result.status) != 137;
  return result;
}

/// A fresh directory under $TMPDIR (or /tmp) whose name starts with `prefix`, or "" on failure.
inline std::string makeTempDir(const std::string& prefix)
{
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/" + prefix + "_XXXXXX";
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  return ::mkdtemp(buffer.data()) != nullptr ? std::string(buffer.data()) : "";
}

}  // namespace diffbot_testing
