// Issue 12 end to end, as a user does it: `roslaunch diffbot_bringup excite.launch` records a run of
// each test robot (config/robots: heavier, centre of mass ahead, stronger motors; noise-free, from
// our simulator), `rosrun diffbot_identification identify` fits it with the default robot's file as the known
// geometry (r, L and the wheels' m_w, J_w, J_m, which the test robots share), once from the effort and
// once from the true total mass and wheel inertia, and the fitted file's values must be the test
// robot's within 1 %; `rosrun diffbot_identification validate` replays the bag's references through the fitted
// file and must stay within kPathBound of the recorded path; the four-point experiment with the
// fitted file reaches every goal. The same bag with Gaussian noise on the odometry twist and the
// wheel speeds (sigma 2 % of the run's peak |v|, |omega| and wheel speed) must give every value
// identify reports as determined within 5 %.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/JointState.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <diffbot_testing/main.h>

#include "scenario_csv.h"
#include "scenario_runs.h"

namespace
{
/// Every determined value within this of the truth on noise-free data (issue 12) [-].
constexpr double kNoiseFreeTolerance = 0.01;
/// ... within this with noise on the odometry twist and the wheel speeds (issue 12) [-].
constexpr double kNoisyTolerance = 0.05;
/// The noise: sigma as a fraction of the run's peak |v|, |omega| and wheel speed (issue 12) [-].
constexpr double kNoiseFraction = 0.02;
/// Seed of the noise: the test is deterministic.
constexpr unsigned kNoiseSeed = 12;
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
  const std::string full = "timeout -k " + std::to_string(diffbot_testing::kRunKillGrace) + " " +
                           std::to_string(kRunTimeout) + " " + command + " > " + log + " 2>&1";
  const int status = std::system(full.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

double key(const YAML::Node& file, const std::string& name)
{
  return file[name].as<double>();
}

/// True when identify wrote the key's value from the config because the run did not determine it
/// (its comment line says "not determined").
bool notDetermined(const std::string& fitted_path, const std::string& name)
{
  std::ifstream file(fitted_path);
  std::string line;
  std::string comment;
  while (std::getline(file, line))
  {
    if (line.rfind(name + ":", 0) == 0)
    {
      return comment.find("not determined") != std::string::npos;
    }
    comment = line;
  }
  return false;
}

/// Copies a bag, adding Gaussian noise (sigma: kNoiseFraction of the run's peak) to the odometry's
/// v and omega and to the joint velocities.
void writeNoisyBag(const std::string& in_path, const std::string& out_path)
{
  rosbag::Bag in(in_path, rosbag::bagmode::Read);
  double peak_v = 0.0;
  double peak_omega = 0.0;
  double peak_wheel = 0.0;
  for (const rosbag::MessageInstance& m : rosbag::View(in))
  {
    if (const auto odom = m.instantiate<nav_msgs::Odometry>())
    {
      peak_v = std::max(peak_v, std::abs(odom->twist.twist.linear.x));
      peak_omega = std::max(peak_omega, std::abs(odom->twist.twist.angular.z));
    }
    else if (const auto joints = m.instantiate<sensor_msgs::JointState>())
    {
      for (const double w : joints->velocity)
      {
        peak_wheel = std::max(peak_wheel, std::abs(w));
      }
    }
  }
  std::mt19937 random(kNoiseSeed);
  std::normal_distribution<double> unit(0.0, 1.0);
  rosbag::Bag out(out_path, rosbag::bagmode::Write);
  for (const rosbag::MessageInstance& m : rosbag::View(in))
  {
    if (const auto odom = m.instantiate<nav_msgs::Odometry>())
    {
      nav_msgs::Odometry noisy = *odom;
      noisy.twist.twist.linear.x += kNoiseFraction * peak_v * unit(random);
      noisy.twist.twist.angular.z += kNoiseFraction * peak_omega * unit(random);
      out.write(m.getTopic(), m.getTime(), noisy);
    }
    else if (const auto joints = m.instantiate<sensor_msgs::JointState>())
    {
      sensor_msgs::JointState noisy = *joints;
      for (double& w : noisy.velocity)
      {
        w += kNoiseFraction * peak_wheel * unit(random);
      }
      out.write(m.getTopic(), m.getTime(), noisy);
    }
    else
    {
      out.write(m.getTopic(), m.getTime(), m);
    }
  }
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
  const int port = diffbot_testing::freePort();
  ASSERT_NE(0, port);
  const std::string launch = "env -u ROS_NAMESPACE ROS_MASTER_URI=http://127.0.0.1:" + std::to_string(port) +
                             " roslaunch --skip-log-check -p " + std::to_string(port) +
                             " diffbot_bringup excite.launch config:=" + truth_path + " bag:=" + bag;
  ASSERT_EQ(0, run(launch, dir + "/roslaunch.log")) << diffbot_testing::readFile(dir + "/roslaunch.log");
  ASSERT_TRUE(std::filesystem::exists(bag));

  const YAML::Node truth = YAML::LoadFile(truth_path);
  const double total_mass = key(truth, "chassis_mass") + 2.0 * key(truth, "wheel_mass");
  const std::string scales[] = { "--effort", "--mass " + std::to_string(total_mass) + " --wheel-inertia " +
                                                 std::to_string(key(truth, "wheel_inertia")) };
  for (const std::string& scale : scales)
  {
    const std::string fitted = dir + "/fitted" + (scale == "--effort" ? "_effort" : "_mass") + ".yaml";
    const std::string log = fitted + ".log";
    ASSERT_EQ(0, run("rosrun diffbot_identification identify " + bag + " --config " + known + " " + scale + " --output " + fitted,
                     log))
        << diffbot_testing::readFile(log);
    std::printf("%s %s:\n%s", robot.c_str(), scale.c_str(), diffbot_testing::readFile(log).c_str());
    const YAML::Node fit = YAML::LoadFile(fitted);
    for (const char* name : kFittedKeys)
    {
      const double expected = key(truth, name);
      EXPECT_NEAR(key(fit, name), expected, kNoiseFreeTolerance * std::abs(expected)) << robot << " " << scale << " "
                                                                                       << name;
    }
    const std::string validate_log = fitted + ".validate.log";
    EXPECT_EQ(0, run("rosrun diffbot_identification validate " + bag + " --config " + fitted + " --max-position-error " +
                         std::to_string(kPathBound),
                     validate_log))
        << diffbot_testing::readFile(validate_log);
  }

  // The four-point experiment with the fitted file (from the effort) reaches every goal.
  const std::string results = dir + "/four_points";
  const int four_port = diffbot_testing::freePort();
  ASSERT_NE(0, four_port);
  const std::string four_points =
      "env -u ROS_NAMESPACE ROS_MASTER_URI=http://127.0.0.1:" + std::to_string(four_port) +
      " roslaunch --skip-log-check -p " + std::to_string(four_port) + " diffbot_bringup four_points.launch config:=" +
      dir + "/fitted_effort.yaml lockstep:=true realtime_factor:=0 rviz:=false record:=false required:=true " +
      "results_dir:=" + results;
  const int four_points_status = run(four_points, dir + "/four_points.log");
  EXPECT_TRUE(four_points_status >= 0 && four_points_status != 124 && four_points_status != 137)
      << "four_points.launch did not end by itself; log:\n" << diffbot_testing::readFile(dir + "/four_points.log");
  const diffbot_testing::CsvTable summary = diffbot_testing::readCsv(results + "/summary.csv");
  ASSERT_TRUE(summary.ok) << diffbot_testing::readFile(dir + "/four_points.log");
  const auto reached_column = std::find(summary.header.begin(), summary.header.end(), "reached");
  ASSERT_NE(reached_column, summary.header.end()) << summary.header_line;
  const auto column = static_cast<std::size_t>(reached_column - summary.header.begin());
  ASSERT_EQ(summary.rows.size(), 4u);
  for (const auto& row : summary.rows)
  {
    ASSERT_GT(row.size(), column);
    EXPECT_EQ(row[column], "1") << robot << " fitted: " << row.front() << " not reached";
  }

  // With noise: every value identify reports as determined within 5 %. m_c d may be reported as not
  // determined (a weak effect: the omega^2 and omega v terms); it is then the config's, not a fit.
  const std::string noisy_bag = dir + "/excite_noisy.bag";
  ASSERT_NO_THROW(writeNoisyBag(bag, noisy_bag));
  const std::string noisy_fit = dir + "/fitted_noisy.yaml";
  ASSERT_EQ(0, run("rosrun diffbot_identification identify " + noisy_bag + " --config " + known + " --effort --output " + noisy_fit,
                   noisy_fit + ".log"))
      << diffbot_testing::readFile(noisy_fit + ".log");
  std::printf("%s noisy --effort:\n%s", robot.c_str(), diffbot_testing::readFile(noisy_fit + ".log").c_str());
  const YAML::Node noisy = YAML::LoadFile(noisy_fit);
  for (const char* name : kFittedKeys)
  {
    if (notDetermined(noisy_fit, name))
    {
      EXPECT_STREQ(name, "com_offset") << robot << ": only m_c d may be left undetermined by the noise";
      continue;
    }
    const double expected = key(truth, name);
    EXPECT_NEAR(key(noisy, name), expected, kNoisyTolerance * std::abs(expected)) << robot << " noisy " << name;
  }
}

INSTANTIATE_TEST_SUITE_P(TestRobots, IdentifyExcite, ::testing::Values("heavy", "com_ahead", "strong_motors"));

}  // namespace

DIFFBOT_ROSTEST_MAIN("identify_excite_test")
