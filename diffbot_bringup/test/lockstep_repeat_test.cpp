// The four-point experiment is bit-for-bit repeatable in lockstep: the test runs
// four_points.launch (lockstep, as fast as possible) several times, each in its own roslaunch with
// its own master on a free port and its own results directory, and requires byte-identical
// goal_*.csv and summary.csv files. It also bounds the wall time of one run.
//
// Private parameters: ~runs (default 2), ~run_timeout [s, wall] (default 120),
// ~max_run_wall_time [s, wall] (default 60), ~base_dir (default a fresh directory in $TMPDIR).

#include <gtest/gtest.h>
#include <ros/ros.h>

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
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "scenario_csv.h"

namespace
{

/// Runs of the scenario compared with the first [-].
constexpr int kDefaultRuns = 2;
/// Wall-clock deadline of one roslaunch (timeout(1) kills it after this) [s].
constexpr double kDefaultRunTimeout = 120.0;
/// Grace after the deadline between SIGTERM and SIGKILL of roslaunch [s, wall].
constexpr int kKillGrace = 10;
/// A lockstep run at full speed must take at most this, roslaunch start-up included [s, wall].
constexpr double kDefaultMaxRunWallTime = 60.0;
/// Goals of four_points.yaml [-].
constexpr size_t kFourPointGoals = 4;
/// Column of summary.csv that says whether the goal was reached.
constexpr size_t kReachedColumn = 4;

/// A TCP port nobody listens on right now (the kernel's choice for port 0), or 0 on failure.
int freePort()
{
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0)
  {
    return 0;
  }
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof(address);
  int port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0)
  {
    port = ntohs(address.sin_port);
  }
  ::close(fd);
  return port;
}

std::string readFile(const std::filesystem::path& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Names of the result files (goal_*.csv and summary.csv) of a directory, sorted.
std::vector<std::string> resultFiles(const std::filesystem::path& directory)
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
std::string firstDifference(const std::string& a, const std::string& b)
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

class LockstepRepeat : public testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ros::NodeHandle private_nh("~");
    private_nh.param("runs", runs_, kDefaultRuns);
    private_nh.param("run_timeout", run_timeout_, kDefaultRunTimeout);
    private_nh.param("max_run_wall_time", max_run_wall_time_, kDefaultMaxRunWallTime);
    std::string base;
    private_nh.param<std::string>("base_dir", base, "");
    if (base.empty())
    {
      const char* tmp = std::getenv("TMPDIR");
      std::string pattern = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/diffbot_lockstep_XXXXXX";
      std::vector<char> buffer(pattern.begin(), pattern.end());
      buffer.push_back('\0');
      base = ::mkdtemp(buffer.data()) != nullptr ? std::string(buffer.data()) : "";
    }
    base_dir_ = base;
  }

  /**
   * Runs four_points.launch once in lockstep at full speed with its own master.
   * \param index run number, names the results directory and the log
   * \param[out] wall_time duration of the roslaunch [s, wall]
   * \return the results directory
   */
  static std::string runScenario(int index, double& wall_time)
  {
    const std::string dir = base_dir_ + "/run" + std::to_string(index);
    std::filesystem::create_directories(dir);
    const int port = freePort();
    EXPECT_NE(port, 0) << "no free TCP port";
    const std::string log = base_dir_ + "/run" + std::to_string(index) + ".log";
    const std::string command =
        "env -u ROS_NAMESPACE ROS_MASTER_URI=http://127.0.0.1:" + std::to_string(port) + " timeout -k " +
        std::to_string(kKillGrace) + " " + std::to_string(run_timeout_) + " roslaunch --skip-log-check -p " +
        std::to_string(port) + " diffbot_bringup four_points.launch ns:=lockstep_repeat lockstep:=true " +
        "realtime_factor:=0 rviz:=false record:=false required:=true results_dir:=" + dir + " > " + log + " 2>&1";
    const auto begin = std::chrono::steady_clock::now();
    const int status = std::system(command.c_str());
    wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 124 && WEXITSTATUS(status) != 137)
        << "run " << index << " hit the wall deadline of " << run_timeout_ << " s (log: " << log << ")";
    return dir;
  }

  static inline int runs_ = kDefaultRuns;
  static inline double run_timeout_ = kDefaultRunTimeout;            // [s, wall]
  static inline double max_run_wall_time_ = kDefaultMaxRunWallTime;  // [s, wall]
  static inline std::string base_dir_;
};

TEST_F(LockstepRepeat, runsGiveByteIdenticalResults)
{
  ASSERT_FALSE(base_dir_.empty()) << "no temporary directory";
  ASSERT_GE(runs_, 2);
  std::vector<std::string> dirs;
  std::ostringstream wall_times;
  for (int i = 0; i < runs_; ++i)
  {
    double wall_time = 0.0;
    dirs.push_back(runScenario(i, wall_time));
    wall_times << (i == 0 ? "" : " ") << wall_time;
    std::cout << "lockstep_repeat: run " << i << " took " << wall_time << " s (wall), results in " << dirs.back()
              << std::endl;
    EXPECT_LE(wall_time, max_run_wall_time_) << "run " << i << " is too slow for a lockstep run at full speed";
  }
  RecordProperty("run_wall_times_s", wall_times.str());

  // The first run is complete and successful ...
  const diffbot_test::CsvTable summary = diffbot_test::readCsv(dirs.front() + "/summary.csv");
  ASSERT_TRUE(summary.ok) << "no summary.csv in " << dirs.front();
  ASSERT_EQ(summary.rows.size(), kFourPointGoals);
  for (const auto& row : summary.rows)
  {
    ASSERT_GT(row.size(), kReachedColumn);
    EXPECT_EQ(row[kReachedColumn], "1") << "goal " << row.front() << " not reached";
  }
  const std::vector<std::string> files = resultFiles(dirs.front());
  ASSERT_EQ(files.size(), kFourPointGoals + 1) << "goal_*.csv and summary.csv in " << dirs.front();

  // ... and every other run wrote the same files, byte for byte.
  for (size_t i = 1; i < dirs.size(); ++i)
  {
    EXPECT_EQ(resultFiles(dirs[i]), files) << dirs[i];
    for (const std::string& name : files)
    {
      const std::string first = readFile(dirs.front() + "/" + name);
      const std::string other = readFile(dirs[i] + "/" + name);
      EXPECT_TRUE(first == other) << name << " of run " << i << " differs from run 0 ("
                                  << dirs.front() << ", " << dirs[i] << "), first difference at "
                                  << firstDifference(first, other);
    }
  }
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "lockstep_repeat_test");
  return RUN_ALL_TESTS();
}
