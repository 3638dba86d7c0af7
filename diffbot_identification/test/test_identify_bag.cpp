// The identification tools on bags written here with rosbag::Bag from runs simulated in-process:
// a bag without /odom fails with one line; a whole bag goes through `identify` (robot file with
// every key) and `validate` (the fitted robot reproduces the path within a bound).

#include <diffbot_msgs/WheelVelocities.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/JointState.h>
#include <tf2/LinearMath/Quaternion.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../src/identify/write_robot_file.h"
#include "../src/identify/run_bag.h"
#include "identification_runs.h"

namespace diffbot_identification
{
namespace
{
using diffbot_identification::RunData;

/// Bag times start here, as a simulator's /clock would not start at 0 [s].
constexpr double kBagStart = 100.0;
/// The fitted robot replays the noise-free run within this distance of its path [m].
constexpr double kPathBound = 0.005;

struct TempDir
{
  TempDir()
  {
    char pattern[] = "/tmp/test_identify_bag_XXXXXX";
    path = mkdtemp(pattern);
  }
  ~TempDir()
  {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
  std::string path;
};

void writeBag(const std::string& path, const RunData& data, bool with_odom)
{
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  for (const auto& ref : data.references)
  {
    diffbot_msgs::WheelVelocities w;
    w.header.stamp = ros::Time(kBagStart + ref.time);
    w.right = ref.speeds.right;
    w.left = ref.speeds.left;
    bag.write("/wheel_cmd", w.header.stamp, w);
  }
  for (const auto& s : data.samples)
  {
    const ros::Time stamp(kBagStart + s.time);
    sensor_msgs::JointState js;
    js.header.stamp = stamp;
    js.name = { "left_wheel_joint", "right_wheel_joint" };
    js.position = { 0.0, 0.0 };
    js.velocity = { s.wheels.left, s.wheels.right };
    js.effort = { s.effort.left, s.effort.right };
    bag.write("/joint_states", stamp, js);
    if (with_odom)
    {
      nav_msgs::Odometry o;
      o.header.stamp = stamp;
      o.header.frame_id = "odom";
      o.child_frame_id = "base_link";
      o.pose.pose.position.x = s.x;
      o.pose.pose.position.y = s.y;
      tf2::Quaternion q;
      q.setRPY(0.0, 0.0, s.yaw);
      o.pose.pose.orientation.x = q.x();
      o.pose.pose.orientation.y = q.y();
      o.pose.pose.orientation.z = q.z();
      o.pose.pose.orientation.w = q.w();
      o.twist.twist.linear.x = s.v;
      o.twist.twist.angular.z = s.omega;
      bag.write("/odom", stamp, o);
    }
  }
  bag.close();
}

/// Writes the robot file of a truth: the shipped file's keys, the physical ones from the truth.
void writeConfig(const std::string& path, const ModelParams& p)
{
  std::ofstream out(path);
  out.precision(10);
  out << "wheel_radius: " << p.wheel_radius << "\nwheel_separation: " << p.wheel_separation
      << "\nchassis_mass: " << p.chassis_mass << "\nwheel_mass: " << p.wheel_mass
      << "\nchassis_inertia: " << p.chassis_inertia << "\nwheel_inertia: " << p.wheel_inertia
      << "\nwheel_inertia_diameter: " << p.wheel_inertia_diameter << "\ncom_offset: " << p.com_offset
      << "\nwheel_loop_gain: " << p.wheel_loop_gain << "\nmax_traction_force: " << p.max_traction_force
      << "\nmax_wheel_speed: 6.0\nphysics_rate: 1000.0\nodom_rate: 100.0\ncommand_timeout: 0.5\nrealtime_factor: 1.0\n";
}

struct ToolRun
{
  int status = -1;
  std::string out;
  std::string err;
};

ToolRun runTool(const std::string& command, const std::string& dir)
{
  ToolRun r;
  const std::string out = dir + "/stdout.txt";
  const std::string err = dir + "/stderr.txt";
  const int status = std::system((command + " >'" + out + "' 2>'" + err + "'").c_str());
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

TEST(IdentifyBag, WithoutOdomFailsWithOneLine)
{
  TempDir dir;
  diffbot_testing::RunSpec spec;
  spec.duration = 3.0;
  const RunData data = diffbot_testing::simulateRun(diffbot_testing::comAheadRobot(), spec);
  const std::string bag = dir.path + "/no_odom.bag";
  writeBag(bag, data, false);

  const auto run = diffbot_identification::readRunBag(bag, {}, 0.033, 0.16);
  EXPECT_NE(run.error.find("/odom"), std::string::npos) << run.error;
  EXPECT_EQ(run.error.find('\n'), std::string::npos) << run.error;

  const std::string config = dir.path + "/robot.yaml";
  writeConfig(config, diffbot_testing::comAheadRobot());
  const ToolRun tool = runTool(std::string(IDENTIFY_EXE) + " '" + bag + "' --config '" + config + "'", dir.path);
  EXPECT_EQ(tool.status, 1);
  EXPECT_TRUE(tool.out.empty()) << tool.out;
  ASSERT_FALSE(tool.err.empty());
  EXPECT_EQ(tool.err.find('\n'), tool.err.size() - 1) << "more than one line: " << tool.err;
  EXPECT_NE(tool.err.find("no /odom"), std::string::npos) << tool.err;
}

TEST(IdentifyBag, ExitStatusTwoForABadCommandLineOneForBadData)
{
  TempDir dir;
  diffbot_testing::RunSpec spec;
  spec.duration = 3.0;
  const std::string bag = dir.path + "/run.bag";
  writeBag(bag, diffbot_testing::simulateRun(diffbot_testing::comAheadRobot(), spec), true);
  const std::string config = dir.path + "/robot.yaml";
  writeConfig(config, diffbot_testing::comAheadRobot());
  const std::string run = " '" + bag + "' --config '" + config + "'";
  struct Case
  {
    std::string command;   ///< the tool and its arguments
    int status;            ///< the exit status it must end with
    std::string names;     ///< what its first line of stderr must name
  };
  const std::vector<Case> cases = {
    { IDENTIFY_EXE + run + " --effort --mass 2 --wheel-inertia 1e-4", 2, "--effort and --mass" },
    { IDENTIFY_EXE + run + " --mass 2", 2, "--mass and --wheel-inertia go together" },
    { IDENTIFY_EXE + run + " --output /proc/fitted.yaml", 2, "--output '/proc/fitted.yaml'" },
    { IDENTIFY_EXE + run + " --no-such-option", 2, "--no-such-option" },
    { VALIDATE_EXE + run + " --png /proc/x.png", 2, "--png '/proc/x.png'" },
    { VALIDATE_EXE + run + " --csv /proc/x.csv", 2, "--csv '/proc/x.csv'" },
    { std::string(IDENTIFY_EXE) + " '" + dir.path + "/none.bag' --config '" + config + "'", 1, "none.bag" },
    { std::string(VALIDATE_EXE) + " '" + bag + "' --config '" + dir.path + "/none.yaml'", 1, "none.yaml" },
  };
  for (const Case& c : cases)
  {
    const ToolRun tool = runTool(c.command, dir.path);
    EXPECT_EQ(tool.status, c.status) << c.command << "\n" << tool.err;
    const std::string first_line = tool.err.substr(0, tool.err.find('\n'));
    EXPECT_NE(first_line.find(c.names), std::string::npos) << c.command << "\n" << tool.err;
  }
}

TEST(IdentifyBag, FittedRobotFileReproducesThePath)
{
  TempDir dir;
  const ModelParams truth = diffbot_testing::strongerRobot();
  const RunData data = diffbot_testing::simulateRun(truth, diffbot_testing::RunSpec{});
  const std::string bag = dir.path + "/run.bag";
  writeBag(bag, data, true);
  // The config the run is fitted from: the default robot (other K_in, F_max).
  const std::string config = dir.path + "/robot.yaml";
  writeConfig(config, diffbot_testing::defaultParams<ModelParams>());
  const std::string fitted = dir.path + "/fitted.yaml";

  const ToolRun id = runTool(std::string(IDENTIFY_EXE) + " '" + bag + "' --config '" + config + "' --effort --output '" +
                             fitted + "'",
                         dir.path);
  ASSERT_EQ(id.status, 0) << id.out << id.err;
  std::printf("%s", id.out.c_str());
  EXPECT_NE(id.out.find("K_in/M"), std::string::npos);

  // Every key of a robot file, each with a comment; the fitted absolute values are the truth's.
  RobotFile file;
  ASSERT_EQ(loadRobotFile(fitted, file), "");
  for (const std::string& key : diffbot_identification::robotFileKeys())
  {
    EXPECT_TRUE(file.keys.hasMember(key)) << key;
  }
  constexpr double kTolerance = 0.01;  // [-]
  EXPECT_NEAR(file.params.wheel_loop_gain, truth.wheel_loop_gain, kTolerance * truth.wheel_loop_gain);
  EXPECT_NEAR(file.params.max_traction_force, truth.max_traction_force, kTolerance * truth.max_traction_force);
  EXPECT_NEAR(file.params.effectiveMass(), truth.effectiveMass(), kTolerance * truth.effectiveMass());
  EXPECT_NEAR(file.params.effectiveInertia(), truth.effectiveInertia(), kTolerance * truth.effectiveInertia());

  std::ostringstream bound;
  bound << kPathBound;
  const ToolRun val = runTool(std::string(VALIDATE_EXE) + " '" + bag + "' --config '" + fitted + "' --csv '" + dir.path +
                              "/v.csv' --max-position-error " + bound.str(),
                          dir.path);
  std::printf("%s", val.out.c_str());
  EXPECT_EQ(val.status, 0) << val.out << val.err;

  // DIFFBOT_IDENTIFY_EXAMPLE=<dir>: keep the bag, the files and the plot (docs/IDENTIFY.md's example).
  const char* example = std::getenv("DIFFBOT_IDENTIFY_EXAMPLE");
  if (example != nullptr)
  {
    for (const char* name : { "run.bag", "robot.yaml", "fitted.yaml" })
    {
      std::filesystem::copy_file(dir.path + "/" + name, std::string(example) + "/" + name,
                                 std::filesystem::copy_options::overwrite_existing);
    }
    const ToolRun png = runTool(std::string(VALIDATE_EXE) + " '" + bag + "' --config '" + fitted + "' --png '" +
                                    example + "/identify_validation.png'",
                                dir.path);
    EXPECT_EQ(png.status, 0) << png.out << png.err;
  }
}

}  // namespace
}  // namespace diffbot_identification
