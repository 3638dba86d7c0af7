#pragma once

// The default robot and its controller settings, READ from the one file that defines them,
// diffbot_bringup/config/diffbot.yaml, so that a test that says "the default gains" or "the default
// robot" runs what the launch files ship (K1 2, K2 6, K3 2), not a copy that drifts (PostureGains'
// defaults are 1 / 3 / 2).
//
// The path is compiled in (DIFFBOT_YAML_PATH, from CMake); the environment variable DIFFBOT_YAML
// overrides it, as in diffbot_bringup/test/description_urdf_test.cpp. ROS-free (yaml-cpp only).

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "diffbot_control/controller_params.h"
#include "diffbot_sim/model_params.h"

#ifndef DIFFBOT_YAML_PATH
#error "DIFFBOT_YAML_PATH (the path of diffbot_bringup/config/diffbot.yaml) must be defined by CMake"
#endif

namespace diffbot_control
{
namespace test
{

/// \brief What diffbot.yaml ships: the robot, the controller and the simulator's physics step.
struct ShippedConfig
{
  std::string path;                 ///< the YAML file read
  std::string error;                ///< empty when every key below was read
  diffbot_sim::ModelParams robot;   ///< the physical keys (paper section II)
  ControllerParams controller;      ///< K1, K2, K3, control_rate, tolerances, limits, r, L
  double physics_rate = 0.0;        ///< simulator integration rate [Hz]
};

/// \brief The YAML's path: $DIFFBOT_YAML when set, otherwise the compiled-in DIFFBOT_YAML_PATH.
inline std::string shippedYamlPath()
{
  const char* value = std::getenv("DIFFBOT_YAML");
  return (value != nullptr && *value != '\0') ? std::string(value) : std::string(DIFFBOT_YAML_PATH);
}

/// \brief Reads the YAML; a missing or non-numeric key is reported in ShippedConfig::error.
inline ShippedConfig loadShippedConfig(const std::string& path = shippedYamlPath())
{
  ShippedConfig config;
  config.path = path;
  YAML::Node root;
  try
  {
    root = YAML::LoadFile(path);
  }
  catch (const YAML::Exception& e)
  {
    config.error = "cannot read " + path + ": " + e.what();
    return config;
  }
  const auto read = [&](const char* key, double& value) {
    if (!config.error.empty())
    {
      return;
    }
    const YAML::Node node = root[key];
    if (!node || !node.IsScalar())
    {
      config.error = std::string("key '") + key + "' missing in " + path;
      return;
    }
    try
    {
      value = node.as<double>();
    }
    catch (const YAML::BadConversion&)
    {
      config.error = std::string("key '") + key + "' = '" + node.Scalar() + "' is not a number in " + path;
    }
  };
  diffbot_sim::ModelParams& r = config.robot;
  read("wheel_radius", r.wheel_radius);
  read("wheel_separation", r.wheel_separation);
  read("chassis_mass", r.chassis_mass);
  read("wheel_mass", r.wheel_mass);
  read("chassis_inertia", r.chassis_inertia);
  read("wheel_inertia", r.wheel_inertia);
  read("wheel_inertia_diameter", r.wheel_inertia_diameter);
  read("com_offset", r.com_offset);
  read("wheel_loop_gain", r.wheel_loop_gain);
  read("max_traction_force", r.max_traction_force);
  ControllerParams& c = config.controller;
  read("K1", c.gains.k1);
  read("K2", c.gains.k2);
  read("K3", c.gains.k3);
  read("control_rate", c.control_rate);
  read("xy_tolerance", c.xy_tolerance);
  read("yaw_tolerance", c.yaw_tolerance);
  read("max_wheel_speed", c.max_wheel_speed);
  read("odom_timeout", c.odom_timeout);
  c.wheel_radius = r.wheel_radius;
  c.wheel_separation = r.wheel_separation;
  read("physics_rate", config.physics_rate);
  if (config.error.empty() && !(std::isfinite(config.physics_rate) && config.physics_rate > 0.0))
  {
    config.error = "physics_rate must be a finite number > 0 in " + path;
  }
  if (config.error.empty())
  {
    config.error = r.validate();
  }
  if (config.error.empty())
  {
    config.error = c.validate();
  }
  return config;
}

/// \brief The YAML, read once per test binary.
inline const ShippedConfig& shippedConfig()
{
  static const ShippedConfig config = loadShippedConfig();
  return config;
}

/// \brief Fails the whole test binary (no test runs) when the YAML cannot be read.
class ShippedConfigEnvironment : public ::testing::Environment
{
public:
  void SetUp() override { ASSERT_EQ(shippedConfig().error, "") << "the shipped configuration is needed"; }
};

}  // namespace test
}  // namespace diffbot_control
