// One source for each default: the robot and simulator values in code (SimSettings' defaults and
// the test mirror default_params.h, which the other gtests, the fuzz target and the benchmarks use)
// agree with diffbot_description/config/diffbot.yaml, and the lockstep control_rate with
// diffbot_control/config/posture_controller.yaml. A value changed in one place only fails here.
// Also: the simulator's TurtleBot3 Burger (diffbot_description/config/robots/turtlebot3_burger.yaml)
// has every key of diffbot.yaml and the controller's Burger values.

#include <diffbot_msgs/param_reader.h>
#include <diffbot_msgs/yaml_params.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "diffbot_sim/robot_file.h"

#include "diffbot_testing/default_params.h"
#include "diffbot_sim/simulator.h"

#if !defined(DIFFBOT_YAML_PATH) || !defined(DIFFBOT_CONTROLLER_YAML_PATH) || !defined(DIFFBOT_BURGER_YAML_PATH) || \
    !defined(DIFFBOT_CONTROLLER_BURGER_YAML_PATH)
#error "DIFFBOT_YAML_PATH, DIFFBOT_CONTROLLER_YAML_PATH and the two Burger files must be defined by CMake"
#endif

namespace diffbot_sim
{
namespace
{

/// The number under a top-level key of a YAML file, read as a node reads it; fails the test when
/// it is missing or not a finite number.
double yamlNumber(const std::string& path, const std::string& key)
{
  XmlRpc::XmlRpcValue keys;
  EXPECT_EQ(diffbot_msgs::loadYamlKeys({ path }, keys), "");
  diffbot_msgs::ParamReader reader(keys);
  double value = 0.0;
  EXPECT_TRUE(reader.readDouble(key, value)) << path << ": " << reader.error();
  return value;
}

TEST(Defaults, DefaultRobotMirrorIsTheYaml)
{
  const ModelParams p = diffbot_testing::defaultParams<ModelParams>();
  for (const auto& [key, member] : modelParamKeys())
  {
    EXPECT_EQ(p.*member, yamlNumber(DIFFBOT_YAML_PATH, key)) << key;
  }
}

TEST(Defaults, SimulatorSettingsInCodeAreTheYamls)
{
  for (const SimSettings& s : { SimSettings(), diffbot_testing::defaultSettings<SimSettings>() })
  {
    EXPECT_EQ(s.physics_rate, yamlNumber(DIFFBOT_YAML_PATH, "physics_rate"));
    EXPECT_EQ(s.odom_rate, yamlNumber(DIFFBOT_YAML_PATH, "odom_rate"));
    EXPECT_EQ(s.command_timeout, yamlNumber(DIFFBOT_YAML_PATH, "command_timeout"));
    EXPECT_EQ(s.realtime_factor, yamlNumber(DIFFBOT_YAML_PATH, "realtime_factor"));
    EXPECT_EQ(s.control_rate, yamlNumber(DIFFBOT_CONTROLLER_YAML_PATH, "control_rate"));
  }
}

TEST(BurgerFile, HasEveryKeyOfTheDefaultRobotAndTheControllersBurgerValues)
{
  RobotFile burger;
  ASSERT_EQ(loadRobotFile(DIFFBOT_BURGER_YAML_PATH, burger), "");
  XmlRpc::XmlRpcValue defaults;
  ASSERT_EQ(diffbot_msgs::loadYamlKeys({ DIFFBOT_YAML_PATH }, defaults), "");
  for (const auto& entry : defaults)
  {
    EXPECT_TRUE(burger.keys.hasMember(entry.first)) << entry.first << " missing in " << DIFFBOT_BURGER_YAML_PATH;
  }
  XmlRpc::XmlRpcValue controller;
  ASSERT_EQ(diffbot_msgs::loadYamlKeys({ DIFFBOT_CONTROLLER_BURGER_YAML_PATH }, controller), "");
  ASSERT_GT(controller.size(), 0);
  diffbot_msgs::ParamReader simulator_reader(burger.keys);
  diffbot_msgs::ParamReader controller_reader(controller);
  for (const auto& entry : controller)
  {
    double in_simulator = 0.0;
    double in_controller = 0.0;
    EXPECT_TRUE(simulator_reader.readDouble(entry.first, in_simulator)) << simulator_reader.error();
    EXPECT_TRUE(controller_reader.readDouble(entry.first, in_controller)) << controller_reader.error();
    EXPECT_EQ(in_simulator, in_controller) << entry.first << ": the simulator's Burger and the controller's differ";
  }
}

}  // namespace
}  // namespace diffbot_sim
