// rostest: the scenario runner run directly (as by rosrun) against a running robot: its exit code
// says whether every goal was reached, a goal over its time limit is cancelled, and a failing run
// leaves no summary.csv behind.

#include <diffbot_msgs/ControllerState.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "scenario_csv.h"

namespace
{

/// Exit codes of the runner (diffbot_bringup/scenario_runner.h).
constexpr int kExitAllReached = 0;
constexpr int kExitGoalMissed = 1;
constexpr int kExitSetupError = 2;
/// Time limit far too short for any goal [s, sim time].
constexpr double kTooShortTimeLimit = 0.3;
/// Wall-clock deadline for the controller to publish a state after the runner ended [s].
constexpr double kStateTimeout = 10.0;

class ExitCode : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ros::NodeHandle pnh("~");
    ASSERT_TRUE(pnh.getParam("results_dir", base_dir_));
    std::filesystem::create_directories(base_dir_);
  }

  /// Writes a scenario file with one goal and returns its path.
  std::string writeScenario(const std::string& file, const std::string& goal) const
  {
    const std::string path = base_dir_ + "/" + file;
    std::ofstream out(path);
    out << "name: exit_code_test\nstart: {x: 0.0, y: 0.0, yaw: 0.0}\ngoals:\n  - " << goal << "\n";
    return path;
  }

  /**
   * Runs the runner binary in this test's namespace and returns its exit code (-1 when it did not
   * exit normally). An empty scenario leaves the ~scenario parameter out.
   */
  int runRunner(const std::string& name, const std::string& scenario, const std::string& results_dir) const
  {
    std::string command = std::string(SCENARIO_RUNNER_EXE) + " __name:=" + name +
                          " __ns:=" + ros::this_node::getNamespace() + " _results_dir:=" + results_dir;
    if (!scenario.empty())
    {
      command += " _scenario:=" + scenario;
    }
    command += " > " + base_dir_ + "/" + name + ".log 2>&1";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::string base_dir_;
};

TEST_F(ExitCode, zeroWhenEveryGoalIsReached)
{
  const std::string dir = base_dir_ + "/reached";
  const std::string scenario = writeScenario("reached.yaml", "{name: B, x: 0.1, y: 0.1, yaw: 0.0, time_limit: 30.0}");
  EXPECT_EQ(runRunner("runner_reached", scenario, dir), kExitAllReached);
  const diffbot_testing::CsvTable summary = diffbot_testing::readCsv(dir + "/summary.csv");
  ASSERT_TRUE(summary.ok);
  ASSERT_EQ(summary.rows.size(), 1u);
  ASSERT_EQ(summary.rows[0].size(), 10u);
  EXPECT_EQ(summary.rows[0][0], "B");
  EXPECT_EQ(summary.rows[0][4], "1");
  EXPECT_TRUE(std::filesystem::exists(dir + "/goal_B.csv"));
}

TEST_F(ExitCode, oneWhenAGoalMissesItsTimeLimitAndTheGoalIsCancelled)
{
  const std::string dir = base_dir_ + "/missed";
  const std::string scenario = writeScenario(
      "missed.yaml", "{name: A, x: -0.1, y: 0.1, yaw: 0.0, time_limit: " + std::to_string(kTooShortTimeLimit) + "}");
  EXPECT_EQ(runRunner("runner_missed", scenario, dir), kExitGoalMissed);
  const diffbot_testing::CsvTable summary = diffbot_testing::readCsv(dir + "/summary.csv");
  ASSERT_TRUE(summary.ok);
  ASSERT_EQ(summary.rows.size(), 1u);
  ASSERT_EQ(summary.rows[0].size(), 10u);
  EXPECT_EQ(summary.rows[0][4], "0");
  EXPECT_EQ(summary.rows[0][5], "nan") << "time_to_reach of a goal not reached";
  // The rows cover the time limit, not more.
  const diffbot_testing::CsvTable rows = diffbot_testing::readCsv(dir + "/goal_A.csv");
  ASSERT_TRUE(rows.ok);
  ASSERT_FALSE(rows.rows.empty());
  double last_t = 0.0;
  ASSERT_TRUE(diffbot_testing::parseNumber(rows.rows.back()[0], last_t));
  EXPECT_GE(last_t, kTooShortTimeLimit * 0.5);
  EXPECT_LE(last_t, kTooShortTimeLimit * 2.0);

  // The timed-out goal was cancelled: the controller no longer drives.
  ros::NodeHandle nh;
  diffbot_testing::Latest<diffbot_msgs::ControllerState> state(nh, "controller_state");
  ASSERT_TRUE(state.waitForCount(1, kStateTimeout));
  const size_t count = state.count();
  ASSERT_TRUE(state.waitForCount(count + 1, kStateTimeout));
  EXPECT_NE(state.get()->status, diffbot_msgs::ControllerState::ACTIVE) << state.get()->message;
}

TEST_F(ExitCode, twoForABadScenarioAndNoStaleSummaryIsLeft)
{
  const std::string dir = base_dir_ + "/bad";
  std::filesystem::create_directories(dir);
  {
    std::ofstream stale(dir + "/summary.csv");
    stale << "goal,goal_x,goal_y,goal_yaw,reached,time_to_reach,position_error,yaw_error,path_length,min_v\n"
             "A,0,0,0,1,1,0,0,0,0\n";
  }
  EXPECT_EQ(runRunner("runner_bad", base_dir_ + "/does_not_exist.yaml", dir), kExitSetupError);
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.csv")) << "a stale summary would pass for this run";

  const std::string invalid = writeScenario("invalid.yaml", "{name: A, x: -0.1, y: 0.1, yaw: 0.0}");
  EXPECT_EQ(runRunner("runner_invalid", invalid, dir), kExitSetupError);
  EXPECT_EQ(runRunner("runner_no_scenario", "", dir), kExitSetupError);
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.csv"));
}

}  // namespace

int main(int argc, char** argv)
{
  return diffbot_testing::runRostests(argc, argv, "scenario_exit_code_test", diffbot_testing::removeResultsDirIfPassed);
}
