// One source for each default: the values in code (PostureGains, ControllerParams and the
// dynamic_reconfigure defaults of cfg/PostureController.cfg) agree with the YAML files the launch
// files load (config/posture_controller.yaml; the wheel geometry and max_wheel_speed of the default
// robot's YAML, diffbot_description/config/diffbot.yaml). A default changed in one place and not the
// other fails here. In a workspace without diffbot_description (the controller alone) the robot's
// defaults have no file to agree with: that case is skipped, saying so.

#include <gtest/gtest.h>

#include "diffbot_control/PostureControllerConfig.h"
#include "diffbot_control/controller_params.h"
#include "diffbot_control/posture_law.h"
#include "shipped_config.h"

#ifndef DIFFBOT_DEFAULT_ROBOT_PRESENT
#error "DIFFBOT_DEFAULT_ROBOT_PRESENT (1 when diffbot_description/config/diffbot.yaml is in the workspace) must be defined"
#endif

namespace diffbot_control
{
namespace
{

const ControllerParams& shipped()
{
  return diffbot_testing::shippedConfig().controller;
}

TEST(Defaults, GainsInCodeAreTheYamls)
{
  const PostureGains code;
  EXPECT_EQ(code.k1, shipped().gains.k1);
  EXPECT_EQ(code.k2, shipped().gains.k2);
  EXPECT_EQ(code.k3, shipped().gains.k3);
}

TEST(Defaults, ControllerParamsInCodeAreTheControllerYamls)
{
  const ControllerParams code;
  EXPECT_EQ(code.control_rate, shipped().control_rate);
  EXPECT_EQ(code.xy_tolerance, shipped().xy_tolerance);
  EXPECT_EQ(code.yaw_tolerance, shipped().yaw_tolerance);
  EXPECT_EQ(code.stopping_time, shipped().stopping_time);
  EXPECT_EQ(code.odom_timeout, shipped().odom_timeout);
  EXPECT_EQ(code.patience, shipped().patience);
  EXPECT_EQ(code.limits.max_linear_velocity, kNoLimit);  // optional keys: unset, no limit
  EXPECT_EQ(code.limits.max_angular_velocity, kNoLimit);
}

TEST(Defaults, ReconfigureDefaultsAreTheControllerYamls)
{
  const PostureControllerConfig& cfg = PostureControllerConfig::__getDefault__();
  EXPECT_EQ(cfg.K1, shipped().gains.k1);
  EXPECT_EQ(cfg.K2, shipped().gains.k2);
  EXPECT_EQ(cfg.K3, shipped().gains.k3);
  EXPECT_EQ(cfg.xy_tolerance, shipped().xy_tolerance);
  EXPECT_EQ(cfg.yaw_tolerance, shipped().yaw_tolerance);
}

TEST(Defaults, RobotDefaultsInCodeAreTheDefaultRobots)
{
  if (!DIFFBOT_DEFAULT_ROBOT_PRESENT)
  {
    GTEST_SKIP() << "diffbot_description/config/diffbot.yaml is not in this workspace (the controller alone)";
  }
  const ControllerParams code;
  EXPECT_EQ(code.wheel_radius, shipped().wheel_radius);
  EXPECT_EQ(code.wheel_separation, shipped().wheel_separation);
  EXPECT_EQ(code.limits.max_wheel_speed, shipped().limits.max_wheel_speed);
  EXPECT_EQ(PostureControllerConfig::__getDefault__().max_wheel_speed, shipped().limits.max_wheel_speed);
}

}  // namespace
}  // namespace diffbot_control

int main(int argc, char** argv)
{
  return diffbot_testing::runTestsWithShippedConfig(argc, argv);
}
