// rostest: the batch engine bound to the nodes. four_points.launch runs test/batch_engine_points.yaml
// through the simulator, the controller and the scenario runner in lockstep; this test runs the same
// starts through the batch engine (diffbot_bringup/batch_engine.h) with the same YAML files and
// requires the same summary.csv rows: the runner writes every number as the shortest text that reads
// back as the same double, so equal text is equal bits (reached, time_to_reach, position_error,
// yaw_error, path_length, min_v) for every goal, reached or out of time.

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "diffbot_experiments/batch_engine.h"
#include <diffbot_testing/main.h>
#include <diffbot_testing/wait.h>
#include "scenario_csv.h"

namespace
{

/// Wall-clock deadline for the runner's summary.csv (seven goals in lockstep at full speed) [s].
constexpr double kScenarioTimeout = 200.0;

using diffbot_experiments::BatchResult;
using diffbot_experiments::BatchRun;

TEST(BatchEngineNodes, sameRowsAsTheNodesToTheBit)
{
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::string results_dir;
  std::string scenario_path;
  std::string controller_config;
  std::string robot_config;
  int expected_reached = 0;
  ASSERT_TRUE(pnh.getParam("results_dir", results_dir) && pnh.getParam("scenario", scenario_path) &&
              pnh.getParam("controller_config", controller_config) && pnh.getParam("config", robot_config) &&
              pnh.getParam("expected_reached", expected_reached))
      << "missing ~results_dir, ~scenario, ~controller_config, ~config or ~expected_reached";

  diffbot_experiments::Scenario scenario;
  ASSERT_EQ(diffbot_experiments::loadScenarioFile(scenario_path, scenario), "");
  diffbot_experiments::EngineConfig config;
  ASSERT_EQ(diffbot_experiments::loadEngineConfig({ controller_config, robot_config }, config), "");
  // The files are the ones the nodes were given: a few of their keys on the parameter server.
  double value = 0.0;
  ASSERT_TRUE(nh.getParam("K1", value));
  EXPECT_EQ(value, config.controller.gains.k1);
  ASSERT_TRUE(nh.getParam("K2", value));
  EXPECT_EQ(value, config.controller.gains.k2);
  ASSERT_TRUE(nh.getParam("K3", value));
  EXPECT_EQ(value, config.controller.gains.k3);
  ASSERT_TRUE(nh.getParam("control_rate", value));
  EXPECT_EQ(value, config.controller.control_rate);
  ASSERT_TRUE(nh.getParam("physics_rate", value));
  EXPECT_EQ(value, config.sim.physics_rate);
  ASSERT_TRUE(nh.getParam("max_wheel_speed", value));
  EXPECT_EQ(value, config.controller.limits.max_wheel_speed);
  bool lockstep = false;
  ASSERT_TRUE(nh.getParam("lockstep", lockstep) && lockstep) << "the engine is bound to the lockstep nodes";

  // The engine first: it needs no ROS and is done long before the nodes.
  std::vector<BatchRun> runs;
  for (const diffbot_experiments::ScenarioGoal& goal : scenario.goals)
  {
    runs.push_back({ goal.name, scenario.start, goal.pose, goal.time_limit });
  }
  const std::vector<BatchResult> results = diffbot_experiments::runBatch(config, runs);

  const std::string summary_path = results_dir + "/" + diffbot_experiments::kSummaryFileName;
  ASSERT_TRUE(diffbot_testing::waitFor([&] { return std::filesystem::exists(summary_path); }, kScenarioTimeout))
      << "no " << summary_path << " within " << kScenarioTimeout << " s";
  const diffbot_testing::CsvTable summary = diffbot_testing::readCsv(summary_path);
  ASSERT_TRUE(summary.ok);
  EXPECT_EQ(summary.header_line, diffbot_experiments::kSummaryCsvHeader);
  ASSERT_EQ(summary.rows.size(), runs.size());

  std::ifstream file(summary_path);
  std::string line;
  std::getline(file, line);  // the header
  size_t reached = 0;
  for (size_t i = 0; i < runs.size(); ++i)
  {
    ASSERT_TRUE(static_cast<bool>(std::getline(file, line)));
    EXPECT_EQ(results[i].error, "") << runs[i].name;
    const std::string engine_row = diffbot_experiments::formatSummaryRow(results[i].summary);
    // Reached or out of time: the rows of both end at a stamp fixed by the goal's first tick.
    EXPECT_EQ(engine_row, line) << "goal " << runs[i].name
                                << ": the engine's row (first) differs from the nodes' (second)";
    reached += results[i].summary.reached ? 1 : 0;
  }
  // Both outcomes are compared: the scenario says how many of its goals are reached.
  EXPECT_EQ(static_cast<int>(reached), expected_reached);
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("batch_engine_nodes_test")
