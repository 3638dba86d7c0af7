#pragma once

// The default controller settings and robot geometry, READ from the files that define them, so
// that a test that says "the default gains" runs what the launch files ship (K1 2, K2 6, K3 2), not
// a copy that drifts:
// - diffbot_control/config/posture_controller.yaml: gains, tolerances, timing
//   (DIFFBOT_CONTROLLER_YAML_PATH from CMake; $DIFFBOT_CONTROLLER_YAML overrides it);
// - the robot's YAML, diffbot_description/config/diffbot.yaml: wheel geometry and max_wheel_speed
//   (DIFFBOT_YAML_PATH from CMake; $DIFFBOT_YAML overrides it, as in
//   diffbot_description/test/test_description_urdf.cpp).
// ROS-free (yaml-cpp only).

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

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

namespace diffbot_control
{
namespace test
{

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

/**
 * \brief Reads numeric keys of a YAML file.
 * \param path the file
 * \param keys each key with the variable it sets
 * \return empty on success, otherwise one line naming the file and the first missing or non-numeric key
 */
inline std::string readYamlNumbers(const std::string& path, const std::vector<std::pair<const char*, double*>>& keys)
{
  YAML::Node root;
  try
  {
    root = YAML::LoadFile(path);
  }
  catch (const YAML::Exception& e)
  {
    return "cannot read " + path + ": " + e.what();
  }
  for (const auto& [key, value] : keys)
  {
    const YAML::Node node = root[key];
    if (!node || !node.IsScalar())
    {
      return std::string("key '") + key + "' missing in " + path;
    }
    try
    {
      *value = node.as<double>();
    }
    catch (const YAML::BadConversion&)
    {
      return std::string("key '") + key + "' = '" + node.Scalar() + "' is not a number in " + path;
    }
  }
  return {};
}

/// \brief What the two files ship for the controller.
struct ShippedConfig
{
  std::string error;            ///< empty when every key below was read and is valid
  ControllerParams controller;  ///< K1, K2, K3, control_rate, tolerances, stopping_time, limits, r, L
};

/// \brief Reads both files; a missing or non-numeric key is reported in ShippedConfig::error.
inline ShippedConfig loadShippedConfig()
{
  ShippedConfig config;
  ControllerParams& c = config.controller;
  config.error = readYamlNumbers(controllerYamlPath(), {
                                                           { "K1", &c.gains.k1 },
                                                           { "K2", &c.gains.k2 },
                                                           { "K3", &c.gains.k3 },
                                                           { "control_rate", &c.control_rate },
                                                           { "xy_tolerance", &c.xy_tolerance },
                                                           { "yaw_tolerance", &c.yaw_tolerance },
                                                           { "stopping_time", &c.stopping_time },
                                                           { "odom_timeout", &c.odom_timeout },
                                                           { "patience", &c.patience },
                                                       });
  if (config.error.empty())
  {
    config.error = readYamlNumbers(shippedYamlPath(), {
                                                          { "wheel_radius", &c.wheel_radius },
                                                          { "wheel_separation", &c.wheel_separation },
                                                          { "max_wheel_speed", &c.limits.max_wheel_speed },
                                                      });
  }
  if (config.error.empty())
  {
    config.error = c.validate();
  }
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

}  // namespace test
}  // namespace diffbot_control
