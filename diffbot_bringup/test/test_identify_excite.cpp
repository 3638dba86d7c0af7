// Issue 12 end to end, as a user does it: `roslaunch diffbot_bringup excite.launch` records a run of
// each test robot (config/robots: heavier, centre of mass ahead, stronger motors; noise-free, from
// our simulator), `rosrun diffbot_sim identify` fits it with the default robot's file as the known
// geometry (r, L and the wheels' m_w, J_w, J_m, which the test robots share), once from the effort and
// once from the true total mass and wheel inertia, and the fitted file's values must be the test
// robot's within 1 %; `rosrun diffbot_sim validate` replays the bag's references through the fitted
// file and must stay within kPathBound of the recorded path.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <diffbot_testing/main.h>

#include "scenario_runs.h"

namespace
{
/// Every determined value within this of the truth on noise-free data (issue 12) [-].
constexpr double kNoiseFreeTolerance = 0.01;
/// The fitted file's replay of the references leaves the recorded path by less than this [m].
constexpr double kPathBound = 0.005;
/// A launch and a fit each end within this [s, wall].
constexpr int kRunTimeout = 120;
/// The keys the fit determines (issue 12: K_in, F_max, and M, I, m_c d split into the robot's keys).
const char* const kFittedKeys[] = { "wheel_loop_gain", "max_traction_force", "chassis_mass", "chassis_inertia",
                                    "com_offset" };

std::string param(const std::string& name)
{
  std::string value;
  ros::NodeHandle("~").getParam(name, value);
  return value;
}

/// Runs a shell command with a time limit; returns its exit status (-1 when it did not exit).
int run(const std::string& command, const std::string& log)
{
  const std::string full = "timeout -k " + std::to_string(diffbot_test::kRunKillGrace) + " " +
                           std::to_string(kRunTimeout) + " " + command + " > " + log + " 2>&1";
  const int status = std::system(full.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

double key(const YAML::Node& file, const std::string& name)
{
  return file[name].as<double>();
}

class IdentifyExcite : public ::testing::TestWithParam<std::string>
{
};

TEST_P(IdentifyExcite, FittedFileGivesTheRobotsValues)
{
  const std::string robot = GetParam();
  const std::string truth_path = param("robots_dir") + "/" + robot + ".yaml";
  const std::string known = param("default_robot");
  const std::string dir = param("base_dir") + "/" + robot;
  std::filesystem::create_directories(dir);
  const std::string bag = dir + "/excite.bag";
  const int port = diffbot_test::freePort();
  ASSERT_NE(0, port);
  const std::string launch = "env -u ROS_NAMESPACE ROS_MASTER_URI=http://127.0.0.1:" + std::to_string(port) +
                             " roslaunch --skip-log-check -p " + std::to_string(port) +
                             " diffbot_bringup excite.launch config:=" + truth_path + " bag:=" + bag;
  ASSERT_EQ(0, run(launch, dir + "/roslaunch.log")) << diffbot_test::readFile(dir + "/roslaunch.log");
  ASSERT_TRUE(std::filesystem::exists(bag));

  const YAML::Node truth = YAML::LoadFile(truth_path);
  const double total_mass = key(truth, "chassis_mass") + 2.0 * key(truth, "wheel_mass");
  const std::string scales[] = { "--effort", "--mass " + std::to_string(total_mass) + " --wheel-inertia " +
                                                 std::to_string(key(truth, "wheel_inertia")) };
  for (const std::string& scale : scales)
  {
    const std::string fitted = dir + "/fitted" + (scale == "--effort" ? "_effort" : "_mass") + ".yaml";
    const std::string log = fitted + ".log";
    ASSERT_EQ(0, run("rosrun diffbot_sim identify " + bag + " --config " + known + " " + scale + " --output " + fitted,
                     log))
        << diffbot_test::readFile(log);
    std::printf("%s %s:\n%s", robot.c_str(), scale.c_str(), diffbot_test::readFile(log).c_str());
    const YAML::Node fit = YAML::LoadFile(fitted);
    for (const char* name : kFittedKeys)
    {
      const double expected = key(truth, name);
      EXPECT_NEAR(key(fit, name), expected, kNoiseFreeTolerance * std::abs(expected)) << robot << " " << scale << " "
                                                                                       << name;
    }
    const std::string validate_log = fitted + ".validate.log";
    EXPECT_EQ(0, run("rosrun diffbot_sim validate " + bag + " --config " + fitted + " --max-position-error " +
                         std::to_string(kPathBound),
                     validate_log))
        << diffbot_test::readFile(validate_log);
  }
}

INSTANTIATE_TEST_SUITE_P(TestRobots, IdentifyExcite, ::testing::Values("heavy", "com_ahead", "strong_motors"));

}  // namespace

DIFFBOT_ROSTEST_MAIN("identify_excite_test")
