// A node given a bad parameter (missing key, wrong type, negative mass, zero rate, non-positive
// gain) must exit non-zero at start with one error line that names the key, and never come up.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <array>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "diffbot_testing/main.h"
#include "diffbot_testing/node_run.h"

namespace
{
using diffbot_testing::errorLines;
using diffbot_testing::kTimeoutExitCode;
using diffbot_testing::NodeOutcome;
using diffbot_testing::runNode;

struct BadCase
{
  const char* name;     ///< namespace and test label
  const char* key;      ///< the key to change
  const char* yaml;     ///< its bad value, as YAML ("" = delete the key)
};

class BadConfig : public ::testing::TestWithParam<std::tuple<const char*, const char*, BadCase>>
{
};

TEST_P(BadConfig, NodeExitsAtStartNamingTheKey)
{
  const auto& [package, type, bad] = GetParam();
  const std::string ns = std::string("/bad_") + type + "_" + bad.name;
  XmlRpc::XmlRpcValue good;
  ASSERT_TRUE(ros::param::get("/good", good));
  ros::param::set(ns, good);
  if (std::string(bad.yaml).empty())
  {
    ros::param::del(ns + "/" + bad.key);
  }
  else
  {
    // rosparam parses the value as YAML, so the type is the one a user would write.
    const std::string set = std::string("rosparam set ") + ns + "/" + bad.key + " '" + bad.yaml + "'";
    ASSERT_EQ(std::system(set.c_str()), 0) << set;
  }

  const NodeOutcome outcome = runNode(package, type, ns);
  EXPECT_NE(outcome.exit_code, 0) << outcome.output;
  EXPECT_NE(outcome.exit_code, kTimeoutExitCode) << "node did not exit at start:\n" << outcome.output;
  EXPECT_EQ(errorLines(outcome.output).size(), 1u) << outcome.output;
  EXPECT_NE(outcome.output.find(bad.key), std::string::npos) << "error does not name " << bad.key << ":\n"
                                                              << outcome.output;
  // It never came up: nothing it would publish is advertised in its namespace.
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  for (const auto& topic : topics)
  {
    EXPECT_NE(topic.name.rfind(ns + "/", 0), 0u) << "topic " << topic.name << " was advertised";
  }
}

const BadCase kSimCases[] = {
  { "missing_radius", "wheel_radius", "" },
  { "string_mass", "chassis_mass", "heavy" },
  { "negative_mass", "wheel_mass", "-0.075" },
  { "zero_physics_rate", "physics_rate", "0" },
  { "zero_odom_rate", "odom_rate", "0.0" },
  { "negative_timeout", "command_timeout", "-1" },
  { "zero_force", "max_traction_force", "0" },
};

const BadCase kControllerCases[] = {
  { "missing_k1", "K1", "" },
  { "zero_k2", "K2", "0" },
  { "negative_k3", "K3", "-2.0" },
  { "string_k1", "K1", "fast" },
  { "zero_control_rate", "control_rate", "0" },
  { "negative_tolerance", "xy_tolerance", "-0.01" },
  { "zero_wheel_speed", "max_wheel_speed", "0" },
  { "missing_separation", "wheel_separation", "" },
  { "zero_stopping_time", "stopping_time", "0" },
  { "negative_linear_limit", "max_linear_velocity", "-0.2" },
  { "string_angular_limit", "max_angular_velocity", "fast" },
  { "clock_from_odom_without_lockstep", "posture_controller/clock_from_odom", "true" },
};

std::string caseName(const ::testing::TestParamInfo<BadConfig::ParamType>& info)
{
  return std::string(std::get<1>(info.param)) + "_" + std::get<2>(info.param).name;
}

INSTANTIATE_TEST_SUITE_P(Simulator, BadConfig,
                         ::testing::Combine(::testing::Values("diffbot_sim"), ::testing::Values("diffbot_sim_node"),
                                            ::testing::ValuesIn(kSimCases)),
                         caseName);
INSTANTIATE_TEST_SUITE_P(Controller, BadConfig,
                         ::testing::Combine(::testing::Values("diffbot_control"),
                                            ::testing::Values("posture_controller_node"),
                                            ::testing::ValuesIn(kControllerCases)),
                         caseName);

}  // namespace

DIFFBOT_ROSTEST_MAIN("bad_config_test")
