#pragma once

// The default controller settings and robot geometry, READ from the files that define them, so
// that a test that says "the default gains" runs what the launch files ship (K1 2, K2 6, K3 2), not
// a copy that drifts:
// - diffbot_control/config/posture_controller.yaml: gains, tolerances, timing
//   (DIFFBOT_CONTROLLER_YAML_PATH from CMake; $DIFFBOT_CONTROLLER_YAML overrides it);
// - the robot's YAML, diffbot_description/config/diffbot.yaml: wheel geometry and max_wheel_speed
//   (DIFFBOT_YAML_PATH from CMake; $DIFFBOT_YAML overrides it, as in
//   diffbot_description/test/test_description_urdf.cpp).
// Read with the nodes' ParamReader rules on the files' keys (diffbot_msgs/yaml_params.h); no ROS master.

#include <diffbot_msgs/param_reader.h>
#include <diffbot_msgs/yaml_params.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "diffbot_control/controller_params.h"

#ifndef DIFFBOT_YAML_PATH
#error "DIFFBOT_YAML_PATH (the path of the default robot's YAML) must be defined by CMake"
#endif
#ifndef DIFFBOT_CONTROLLER_YAML_PATH
#error "DIFFBOT_CONTROLLER_YAML_PATH (the path of config/posture_controller.yaml) must be defined by CMake"
#endif

namespace diffbot_testing
{
using diffbot_control::ControllerParams;
using diffbot_control::readControllerKeys;


/// \brief The value of an environment variable when set and not empty, otherwise a default.
inline std::string envOr(const char* name, const std::string& fallback)
{
  const char* value = std::getenv(name);
  return (value != nullptr && *value != '\0') ? std::string(value) : fallback;
}

/// \brief The robot YAML's path: $DIFFBOT_YAML when set, otherwise the compiled-in DIFFBOT_YAML_PATH.
inline std::string shippedYamlPath()
{
  return envOr("DIFFBOT_YAML", DIFFBOT_YAML_PATH);
}

/// \brief The controller YAML's path: $DIFFBOT_CONTROLLER_YAML or DIFFBOT_CONTROLLER_YAML_PATH.
inline std::string controllerYamlPath()
{
  return envOr("DIFFBOT_CONTROLLER_YAML", DIFFBOT_CONTROLLER_YAML_PATH);
}

/// \brief The keys of one YAML file as a node reads them from the parameter server (yaml_params.h).
inline std::string readYamlKeys(const std::string& path, XmlRpc::XmlRpcValue& keys)
{
  return diffbot_msgs::loadYamlKeys({ path }, keys);
}

/// \brief What the two files ship for the controller.
struct ShippedConfig
{
  std::string error;            ///< empty when every key below was read and is valid
  ControllerParams controller;  ///< K1, K2, K3, control_rate, tolerances, stopping_time, limits, r, L
};

/// Keys the tests take from the robot's YAML: its wheel geometry and wheel-speed limit. Its other
/// keys (in a workspace without diffbot_description, the Burger's velocity limits and
/// stopping_time) stay out: the tests are of the default robot with the shipped controller.
constexpr const char* kRobotKeys[] = { "wheel_radius", "wheel_separation", "max_wheel_speed" };

/**
 * \brief Reads both files with the node's key table and rules (readControllerKeys on a
 *        ParamReader); a missing or bad key is reported in ShippedConfig::error.
 */
inline ShippedConfig loadShippedConfig()
{
  ShippedConfig config;
  XmlRpc::XmlRpcValue keys;
  XmlRpc::XmlRpcValue robot;
  config.error = readYamlKeys(controllerYamlPath(), keys);
  if (config.error.empty())
  {
    config.error = readYamlKeys(shippedYamlPath(), robot);
  }
  if (!config.error.empty())
  {
    return config;
  }
  for (const char* key : kRobotKeys)
  {
    if (robot.hasMember(key))
    {
      keys[key] = robot[key];
    }
  }
  diffbot_msgs::ParamReader reader(keys);
  ControllerParams& c = config.controller;
  readControllerKeys(reader, c);
  reader.readDouble("wheel_radius", c.wheel_radius);
  reader.readDouble("wheel_separation", c.wheel_separation);
  if (reader.ok())
  {
    reader.fail(c.validate());
  }
  config.error = reader.error();
  return config;
}

/// \brief The files, read once per test binary.
inline const ShippedConfig& shippedConfig()
{
  static const ShippedConfig config = loadShippedConfig();
  return config;
}

/// \brief Fails the whole test binary (no test runs) when the files cannot be read.
class ShippedConfigEnvironment : public ::testing::Environment
{
public:
  void SetUp() override { ASSERT_EQ(shippedConfig().error, "") << "the shipped configuration is needed"; }
};

/**
 * \brief The body of a test binary's main(): gtest, with ShippedConfigEnvironment and any further
 *        environments (gtest owns them).
 */
inline int runTestsWithShippedConfig(int argc, char** argv, const std::vector<::testing::Environment*>& more = {})
{
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new ShippedConfigEnvironment);
  for (::testing::Environment* environment : more)
  {
    ::testing::AddGlobalTestEnvironment(environment);
  }
  return RUN_ALL_TESTS();
}

}  // namespace diffbot_testing
