// The four-point experiment is bit-for-bit repeatable in lockstep: the test runs
// four_points.launch (lockstep, as fast as possible) several times, each in its own roslaunch with
// its own master on a free port and its own results directory, and requires byte-identical
// goal_*.csv and summary.csv files. It also bounds the wall time of one run.
//
// Private parameters: ~runs (default 2), ~run_timeout [s, wall] (default 120),
// ~max_run_wall_time [s, wall] (default 60), ~base_dir (default a fresh directory in $TMPDIR).

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <chrono>
#include <sstream>
#include <string>
#include <vector>

#include "diffbot_testing/main.h"
#include "scenario_csv.h"
#include "scenario_runs.h"

namespace
{

/// Runs of the scenario compared with the first [-].
constexpr int kDefaultRuns = 2;
/// Wall-clock deadline of one roslaunch (timeout(1) kills it after this) [s].
constexpr double kDefaultRunTimeout = 120.0;
/// A lockstep run at full speed must take at most this, roslaunch start-up included [s, wall].
constexpr double kDefaultMaxRunWallTime = 60.0;
/// Goals of four_points.yaml [-].
constexpr size_t kFourPointGoals = 4;
/// Column of summary.csv that says whether the goal was reached.
constexpr size_t kReachedColumn = 4;

class LockstepRepeat : public testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ros::NodeHandle private_nh("~");
    private_nh.param("runs", runs_, kDefaultRuns);
    private_nh.param("run_timeout", run_timeout_, kDefaultRunTimeout);
    private_nh.param("max_run_wall_time", max_run_wall_time_, kDefaultMaxRunWallTime);
    std::string base;
    private_nh.param<std::string>("base_dir", base, "");
    base_dir_ = base.empty() ? diffbot_testing::makeTempDir("diffbot_lockstep") : base;
  }

  /**
   * Runs four_points.launch once in lockstep at full speed with its own master.
   * \param index run number, names the results directory and the log
   * \param[out] wall_time duration of the roslaunch [s, wall]
   * \return the results directory
   */
  static std::string runScenario(int index, double& wall_time)
  {
    const std::string dir = base_dir_ + "/run" + std::to_string(index);
    const std::string log = base_dir_ + "/run" + std::to_string(index) + ".log";
    const diffbot_testing::RunResult result = diffbot_testing::runFourPoints("lockstep_repeat", dir, log, run_timeout_);
    wall_time = result.wall_time;
    EXPECT_TRUE(result.completed) << "run " << index << " did not complete within " << run_timeout_
                                  << " s (wall): " << result.describe();
    return dir;
  }

  static inline int runs_ = kDefaultRuns;
  static inline double run_timeout_ = kDefaultRunTimeout;            // [s, wall]
  static inline double max_run_wall_time_ = kDefaultMaxRunWallTime;  // [s, wall]
  static inline std::string base_dir_;
};

TEST_F(LockstepRepeat, runsGiveByteIdenticalResults)
{
  ASSERT_FALSE(base_dir_.empty()) << "no temporary directory";
  ASSERT_GE(runs_, 2);
  std::vector<std::string> dirs;
  std::ostringstream wall_times;
  for (int i = 0; i < runs_; ++i)
  {
    double wall_time = 0.0;
    dirs.push_back(runScenario(i, wall_time));
    wall_times << (i == 0 ? "" : " ") << wall_time;
    std::cout << "lockstep_repeat: run " << i << " took " << wall_time << " s (wall), results in " << dirs.back()
              << std::endl;
    EXPECT_LE(wall_time, max_run_wall_time_) << "run " << i << " is too slow for a lockstep run at full speed";
  }
  RecordProperty("run_wall_times_s", wall_times.str());

  // The first run is complete and successful ...
  const diffbot_testing::CsvTable summary = diffbot_testing::readCsv(dirs.front() + "/summary.csv");
  ASSERT_TRUE(summary.ok) << "no summary.csv in " << dirs.front();
  ASSERT_EQ(summary.rows.size(), kFourPointGoals);
  for (const auto& row : summary.rows)
  {
    ASSERT_GT(row.size(), kReachedColumn);
    EXPECT_EQ(row[kReachedColumn], "1") << "goal " << row.front() << " not reached";
  }
  const std::vector<std::string> files = diffbot_testing::resultFiles(dirs.front());
  ASSERT_EQ(files.size(), kFourPointGoals + 1) << "goal_*.csv and summary.csv in " << dirs.front();

  // ... and every other run wrote the same files, byte for byte (every number at full precision).
  for (size_t i = 1; i < dirs.size(); ++i)
  {
    for (const std::string& difference : diffbot_testing::resultDifferences(dirs.front(), dirs[i]))
    {
      ADD_FAILURE() << "run " << i << ": " << difference;
    }
  }
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("lockstep_repeat_test")
