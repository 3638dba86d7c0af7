// The same launch on a shared master gives the same result as on a fresh one (issue 24): a
// TurtleBot3 Burger's controller.launch leaves its velocity limits in the namespace, and the
// four-point experiment of a faster robot started next on that master must not be limited by
// them. Its summary must be the fresh master's, byte for byte.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <signal.h>

#include <fstream>
#include <sstream>
#include <string>

#include <diffbot_testing/main.h>
#include <diffbot_testing/tool_run.h>
#include <diffbot_testing/wait.h>

#include "scenario_runs.h"

namespace
{
using diffbot_testing::waitFor;

/// The faster robot: the default robot with wheels that may turn this fast [rad/s] (its goal A
/// takes 4.66 s on a fresh master; the Burger's 0.22 m/s made it 5.12 s).
constexpr double kFastWheelSpeed = 15.0;
/// Wall deadlines: the master coming up, the Burger's controller being up or gone [s].
constexpr double kMasterTimeout = 30.0;
constexpr double kControllerTimeout = 60.0;
/// Wall deadline of one four-point run [s].
constexpr double kRunTimeout = 120.0;
/// The namespace both launches use.
constexpr const char* kNamespace = "shared";

/// Runs a shell command with ROS_MASTER_URI at `port` (diffbot_testing::runTool, its output in `dir`).
diffbot_testing::ToolRun onMaster(int port, const std::string& dir, const std::string& command)
{
  return diffbot_testing::runTool(
      "env -u ROS_NAMESPACE ROS_MASTER_URI=http://127.0.0.1:" + std::to_string(port) + " " + command, dir);
}

/// Starts a command in a process group of its own in the background; its group id (0 on failure).
int startInBackground(int port, const std::string& dir, const std::string& command, const std::string& log)
{
  return std::atoi(onMaster(port, dir, "setsid " + command + " > " + log + " 2>&1 < /dev/null & echo $!").out.c_str());
}

bool processAlive(int pid)
{
  return pid > 0 && ::kill(pid, 0) == 0;
}

class SharedMaster : public ::testing::Test
{
protected:
  void TearDown() override
  {
    for (int group : { controller_group_, master_group_ })
    {
      if (group > 0)
      {
        ::kill(-group, SIGINT);
        waitFor([&] { return !processAlive(group); }, kControllerTimeout);
        ::kill(-group, SIGKILL);
      }
    }
  }

  int master_group_ = 0;
  int controller_group_ = 0;
};

TEST_F(SharedMaster, FourPointsAfterTheBurgersControllerGiveTheFreshMastersSummary)
{
  ros::NodeHandle private_nh("~");
  std::string default_robot;
  std::string burger;
  ASSERT_TRUE(private_nh.getParam("default_robot", default_robot)) << "~default_robot (diffbot.yaml) is not set";
  ASSERT_TRUE(private_nh.getParam("burger", burger)) << "~burger (turtlebot3_burger.yaml) is not set";
  const diffbot_testing::TempDir dir("diffbot_shared_master");
  ASSERT_FALSE(dir.path().empty());
  // The faster robot: diffbot.yaml with max_wheel_speed raised.
  const std::string robot = dir.path() + "/fast.yaml";
  {
    std::string text = diffbot_testing::readFile(default_robot);
    const std::size_t at = text.find("\nmax_wheel_speed:");
    ASSERT_NE(at, std::string::npos);
    const std::size_t end = text.find('\n', at + 1);
    std::ostringstream line;
    line << "\nmax_wheel_speed: " << kFastWheelSpeed << ".0";
    text.replace(at, end - at, line.str());
    std::ofstream(robot) << text;
  }
  const std::string args = "config:=" + robot;

  // On a fresh master.
  const diffbot_testing::RunResult fresh = diffbot_testing::runFourPoints(
      kNamespace, dir.path() + "/fresh", dir.path() + "/fresh.log", kRunTimeout, args);
  ASSERT_TRUE(fresh.completed) << fresh.describe();

  // On a master where the Burger's controller.launch ran first, in the same namespace.
  const int port = diffbot_testing::freePort();
  ASSERT_NE(port, 0);
  master_group_ = startInBackground(port, dir.path(), "roscore -p " + std::to_string(port), dir.path() + "/roscore.log");
  ASSERT_TRUE(waitFor([&] { return onMaster(port, dir.path(), "rosparam list").exit_code == 0; }, kMasterTimeout))
      << "roscore did not come up (log: " << dir.path() << "/roscore.log)";
  controller_group_ = startInBackground(port, dir.path(),
                                        "roslaunch --skip-log-check diffbot_control controller.launch ns:=" +
                                            std::string(kNamespace) + " config:=" + burger,
                                        dir.path() + "/burger.log");
  const std::string node = "/" + std::string(kNamespace) + "/posture_controller";
  const auto registered = [&] {
    const diffbot_testing::ToolRun nodes = onMaster(port, dir.path(), "rosnode list");
    return nodes.exit_code == 0 && ("\n" + nodes.out).find("\n" + node + "\n") != std::string::npos;
  };
  ASSERT_TRUE(waitFor(registered, kControllerTimeout))
      << "the Burger's controller did not come up (log: " << dir.path() << "/burger.log)";
  const diffbot_testing::ToolRun limit =
      onMaster(port, dir.path(), "rosparam get /" + std::string(kNamespace) + "/max_linear_velocity");
  ASSERT_EQ(limit.exit_code, 0) << limit.err;
  EXPECT_EQ(limit.out, "0.22\n") << "the Burger's limit is what the next launch must not inherit";
  ::kill(-controller_group_, SIGINT);
  ASSERT_TRUE(waitFor([&] { return !processAlive(controller_group_); }, kControllerTimeout))
      << "the Burger's controller.launch did not end";
  controller_group_ = 0;

  const diffbot_testing::RunResult shared = diffbot_testing::runFourPoints(
      kNamespace, dir.path() + "/shared", dir.path() + "/shared.log", kRunTimeout, args, port);
  ASSERT_TRUE(shared.completed) << shared.describe();
  EXPECT_EQ(diffbot_testing::readFile(dir.path() + "/shared/summary.csv"),
            diffbot_testing::readFile(dir.path() + "/fresh/summary.csv"))
      << "the summary after the Burger's controller.launch differs from a fresh master's";
  EXPECT_FALSE(diffbot_testing::readFile(dir.path() + "/fresh/summary.csv").empty());
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("shared_master_test")
