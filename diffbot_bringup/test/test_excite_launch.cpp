// excite.launch end to end: the test runs `roslaunch diffbot_bringup excite.launch` for one robot
// file with its own master (scenario_runs.h), as a user does, and checks what it leaves: the launch
// ended by itself within the wall bound, the driver exited 0, the bag is closed (no .active) and
// holds /wheel_cmd (every tick of the profile, exactly the profile's references, one control
// period apart), /odom and /joint_states over the whole run without a gap, and the joint efforts
// reached r F_max of both signs on both wheels: the run saturated the wheel loop. It prints the
// wall time of the whole roslaunch (start-up included). The bag begins at the driver's first tick,
// and the simulator, which has no commander before the driver, ran at most at real time until then.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <diffbot_msgs/WheelVelocities.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/JointState.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "diffbot_identification/excitation.h"
#include "excite_bag.h"
#include "scenario_runs.h"

namespace
{
/// An effort within this fraction of r F_max counts as saturated [-].
constexpr double kEffortTolerance = 1.0e-9;
/// Stamps that differ from the expected one by less than this are the same [s].
constexpr double kStampTolerance = 1.0e-6;
/// The simulator's odom_rate / control_rate in diffbot.yaml and the launch (100 Hz / 50 Hz) [-].
constexpr int kOdomPerTick = 2;

struct Params
{
  std::string config;
  std::string base_dir;
  double run_timeout = 120.0;
  double max_run_wall_time = 60.0;
};

Params readParams()
{
  ros::NodeHandle pnh("~");
  Params p;
  pnh.getParam("config", p.config);
  pnh.getParam("base_dir", p.base_dir);
  pnh.getParam("run_timeout", p.run_timeout);
  pnh.getParam("max_run_wall_time", p.max_run_wall_time);
  return p;
}

/// How roslaunch reports the end of the driver (a required node): the line after "REQUIRED process
/// [excite_driver-N] has died!", "process has finished cleanly" for exit code 0, "process has died
/// [pid P, exit code N, ...]" otherwise ("" when there is none).
std::string driverEnd(const std::string& log)
{
  const std::string text = std::regex_replace(log, std::regex("\x1b\\[[0-9;]*m"), "");
  std::smatch match;
  if (std::regex_search(text, match, std::regex("REQUIRED process \\[excite_driver-[0-9]+\\] has died!\\s*\n([^\n]*)")))
  {
    return match[1].str();
  }
  return "";
}

TEST(ExciteLaunch, RecordsACompleteSaturatingRunAndExits)
{
  const Params p = readParams();
  ASSERT_FALSE(p.config.empty()) << "~config not set";
  diffbot_sim::RobotFile robot;
  ASSERT_EQ("", diffbot_sim::loadRobotFile(p.config, robot));
  const diffbot_identification::ExcitationProfile profile(robot, diffbot_identification::ExcitationOptions());
  const double period = diffbot_identification::ExcitationOptions().control_period;

  ASSERT_FALSE(p.base_dir.empty()) << "~base_dir not set";
  const std::string dir = p.base_dir;  // an anonymous name of its own (the .test file)
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  ASSERT_FALSE(ec) << dir << ": " << ec.message();
  const std::string bag_path = dir + "/excite.bag";
  const std::string log_path = dir + "/roslaunch.log";
  const int port = diffbot_testing::freePort();
  ASSERT_NE(0, port);
  const std::string command =
      "env -u ROS_NAMESPACE ROS_MASTER_URI=http://127.0.0.1:" + std::to_string(port) + " timeout -k " +
      std::to_string(diffbot_testing::kRunKillGrace) + " " + std::to_string(p.run_timeout) +
      " roslaunch --skip-log-check -p " + std::to_string(port) + " diffbot_bringup excite.launch config:=" +
      p.config + " bag:=" + bag_path + " > " + log_path + " 2>&1";
  const auto begin = std::chrono::steady_clock::now();
  const int status = std::system(command.c_str());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  const std::string log = diffbot_testing::readFile(log_path);
  std::printf("excite.launch for %s: %.1f s of wall time for %.2f s of excitation (log %s)\n", p.config.c_str(), wall,
              profile.duration(), log_path.c_str());

  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 124 && WEXITSTATUS(status) != 137)
      << "roslaunch did not end by itself within " << p.run_timeout << " s; log:\n" << log;
  EXPECT_LT(wall, p.max_run_wall_time);
  const std::string end = driverEnd(log);
  EXPECT_NE(std::string::npos, end.find("finished cleanly")) << "the driver did not exit 0: '" << end << "'\n" << log;
  EXPECT_FALSE(std::filesystem::exists(bag_path + ".active")) << "the bag was left open";
  ASSERT_TRUE(std::filesystem::exists(bag_path)) << log;

  rosbag::Bag bag;
  ASSERT_NO_THROW(bag.open(bag_path, rosbag::bagmode::Read));

  // /wheel_cmd: ticks 0 .. N of the profile, N = duration / period, the last one zero.
  std::vector<diffbot_msgs::WheelVelocities> commands;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/wheel_cmd")))
  {
    commands.push_back(*m.instantiate<diffbot_msgs::WheelVelocities>());
  }
  // The first is the zero the driver answers the first tick the simulator waits at for it (the
  // bag's first tick); the profile starts one period later.
  const long ticks = std::lround(profile.duration() / period);
  ASSERT_EQ(static_cast<std::size_t>(ticks + 2), commands.size());
  EXPECT_EQ(0.0, commands.front().right);
  EXPECT_EQ(0.0, commands.front().left);
  const ros::Time first_tick = commands.front().header.stamp;
  commands.erase(commands.begin());
  const ros::Time start = commands.front().header.stamp;
  EXPECT_NEAR(period, (start - first_tick).toSec(), kStampTolerance);
  // In lockstep without a commander the simulator runs at most at real time: the driver found it
  // at a simulated time below the wall time of the whole launch.
  EXPECT_LT(first_tick.toSec(), wall) << "the simulator ran ahead of real time before the driver connected";
  int mismatches = 0;
  for (long k = 0; k <= ticks; ++k)
  {
    const diffbot_msgs::WheelVelocities& c = commands[static_cast<std::size_t>(k)];
    const double t = static_cast<double>(k) * period;
    const diffbot_identification::WheelSpeeds expected = profile.at(t);
    if (std::abs((c.header.stamp - start).toSec() - t) > kStampTolerance || c.right != expected.right ||
        c.left != expected.left)
    {
      if (++mismatches <= 5)
      {
        ADD_FAILURE() << "wheel_cmd " << k << " at " << (c.header.stamp - start).toSec() << " s: (" << c.right << ", "
                      << c.left << "), the profile at " << t << " s: (" << expected.right << ", " << expected.left
                      << ")";
      }
    }
  }
  EXPECT_EQ(0, mismatches);
  const ros::Time last = commands.back().header.stamp;

  // /odom and /joint_states: every odometry period from the first command to the last.
  const double odom_period = period / kOdomPerTick;
  std::map<std::string, std::vector<double>> stamps;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(std::vector<std::string>{ "/odom", "/joint_states" })))
  {
    EXPECT_GE(m.getTime(), first_tick) << m.getTopic() << ": recorded from before the bag's first tick";
    if (auto odom = m.instantiate<nav_msgs::Odometry>())
    {
      stamps["/odom"].push_back((odom->header.stamp - start).toSec());
      EXPECT_EQ("base_link", odom->child_frame_id);
    }
    else if (auto joints = m.instantiate<sensor_msgs::JointState>())
    {
      stamps["/joint_states"].push_back((joints->header.stamp - start).toSec());
    }
  }
  const diffbot_testing::ExciteBagSummary summary = diffbot_testing::summarizeExciteBag(bag);
  bag.close();
  EXPECT_EQ(0u, summary.malformed_joint_states);
  EXPECT_EQ((std::set<std::string>{ "/wheel_cmd", "/odom", "/joint_states" }), summary.topics());
  const double run = (last - start).toSec();
  for (const char* topic : { "/odom", "/joint_states" })
  {
    std::vector<double> in_run;
    for (double t : stamps[topic])
    {
      if (t >= -kStampTolerance && t <= run + kStampTolerance)
      {
        in_run.push_back(t);
      }
    }
    const std::size_t expected = static_cast<std::size_t>(ticks * kOdomPerTick + 1);
    ASSERT_EQ(expected, in_run.size()) << topic << ": not every odometry period of the run was recorded";
    for (std::size_t i = 1; i < in_run.size(); ++i)
    {
      ASSERT_NEAR(odom_period, in_run[i] - in_run[i - 1], kStampTolerance) << topic << " at " << in_run[i];
    }
  }
  // Saturation: the effort tau = r F reached r F_max both ways on both wheels.
  const double limit = robot.params.wheel_radius * robot.params.max_traction_force;
  for (int i = 0; i < 2; ++i)
  {
    EXPECT_NEAR(limit, summary.max_effort[i], kEffortTolerance * limit) << "joint " << i;
    EXPECT_NEAR(-limit, summary.min_effort[i], kEffortTolerance * limit) << "joint " << i;
  }
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "excite_launch_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
