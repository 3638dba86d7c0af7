// One source for each default: the robot and simulator values in code (SimSettings' defaults and
// the test mirror default_params.h, which the other gtests, the fuzz target and the benchmarks use)
// agree with diffbot_description/config/diffbot.yaml, and the lockstep control_rate with
// diffbot_control/config/posture_controller.yaml. A value changed in one place only fails here.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "diffbot_testing/default_params.h"
#include "diffbot_sim/simulator.h"

#if !defined(DIFFBOT_YAML_PATH) || !defined(DIFFBOT_CONTROLLER_YAML_PATH)
#error "DIFFBOT_YAML_PATH and DIFFBOT_CONTROLLER_YAML_PATH must be defined by CMake"
#endif

namespace diffbot_sim
{
namespace
{

/// The number under a top-level key of a YAML file; fails the test when it is missing.
double yamlNumber(const std::string& path, const std::string& key)
{
  const YAML::Node root = YAML::LoadFile(path);
  EXPECT_TRUE(root[key] && root[key].IsScalar()) << "key '" << key << "' missing in " << path;
  return root[key] ? root[key].as<double>() : 0.0;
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

}  // namespace
}  // namespace diffbot_sim
