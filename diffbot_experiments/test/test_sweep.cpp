// The sweep (diffbot_experiments/sweep.h and `rosrun diffbot_experiments sweep`): the grid file and its
// errors, the runs it makes, the paper's four points among their neighbours on the shipped grid,
// and the tool end to end (CSV, paths, maps, exit codes).

#include <gtest/gtest.h>

#include <diffbot_testing/tool_run.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sweep.h"

namespace diffbot_experiments
{
namespace
{
using diffbot_testing::runTool;
using diffbot_testing::TempDir;
using diffbot_testing::ToolRun;

constexpr double kExact = 1e-12;          ///< grid values computed from min, max, count [m or rad]
constexpr double kSameStart = 1e-9;       ///< a grid start that is a paper start [m, rad]
constexpr double kPathTolerance = 1e-6;   ///< the same relative run placed elsewhere: path length [m]

/// A grid without gain sets, and the same with two.
const std::string kGridNoGains = R"(
goal: {x: 1.0, y: -2.0, yaw: 0.5}
x: {min: -0.2, max: 0.2, count: 5}
y: [-0.1, 0.1]
yaw: {count: 4}
time_limit: 20.0
)";
const std::string kGrid = kGridNoGains + "gains: [{name: fast, K1: 3.0, K2: 8.0, K3: 2.0}, "
                                         "{name: slow, K1: 1.0, K2: 3.0, K3: 2.0}]\n";

/// kGrid with the line of `key` replaced (or appended when key is new).
std::string withLine(const std::string& key, const std::string& line)
{
  std::istringstream in(kGrid);
  std::string out;
  std::string text;
  bool replaced = false;
  while (std::getline(in, text))
  {
    if (text.rfind(key + ":", 0) == 0)
    {
      out += line + "\n";
      replaced = true;
    }
    else
    {
      out += text + "\n";
    }
  }
  return replaced ? out : out + line + "\n";
}

std::string errorOf(const std::string& yaml)
{
  SweepSpec spec;
  return parseSweepSpec(yaml, spec);
}

EngineConfig shippedConfig()
{
  EngineConfig config;
  const std::string error = loadEngineConfig({ DIFFBOT_CONTROLLER_YAML_PATH, DIFFBOT_ROBOT_YAML_PATH }, config);
  EXPECT_EQ(error, "");
  return config;
}

TEST(SweepSpec, readsEveryAxisForm)
{
  SweepSpec spec;
  ASSERT_EQ(parseSweepSpec(kGrid, spec), "");
  EXPECT_EQ(spec.goal.x, 1.0);
  EXPECT_EQ(spec.goal.y, -2.0);
  EXPECT_EQ(spec.goal.yaw, 0.5);
  ASSERT_EQ(spec.xs.size(), 5u);
  EXPECT_EQ(spec.xs.front(), -0.2);
  EXPECT_EQ(spec.xs.back(), 0.2);
  EXPECT_NEAR(spec.xs[2], 0.0, kExact);
  EXPECT_EQ(spec.ys, (std::vector<double>{ -0.1, 0.1 }));
  // {count: 4}: evenly over (-pi, pi], 0 and pi among them, -pi not.
  ASSERT_EQ(spec.yaws.size(), 4u);
  EXPECT_NEAR(spec.yaws[0], -M_PI / 2.0, kExact);
  EXPECT_NEAR(spec.yaws[1], 0.0, kExact);
  EXPECT_NEAR(spec.yaws[2], M_PI / 2.0, kExact);
  EXPECT_NEAR(spec.yaws[3], M_PI, kExact);
  EXPECT_EQ(spec.time_limit, 20.0);
  ASSERT_EQ(spec.gain_sets.size(), 2u);
  EXPECT_EQ(spec.gain_sets[0].name, "fast");
  EXPECT_EQ(spec.gain_sets[0].gains.k1, 3.0);
  EXPECT_EQ(spec.gain_sets[1].gains.k2, 3.0);
}

TEST(SweepSpec, runsAreEveryStartAroundTheGoalXSlowest)
{
  SweepSpec spec;
  ASSERT_EQ(parseSweepSpec(kGrid, spec), "");
  const std::vector<BatchRun> runs = spec.runs();
  ASSERT_EQ(runs.size(), 5u * 2u * 4u);
  EXPECT_EQ(runs[0].name, "x0_y0_h0");
  EXPECT_EQ(runs[1].name, "x0_y0_h1");
  EXPECT_EQ(runs[4].name, "x0_y1_h0");
  EXPECT_EQ(runs.back().name, "x4_y1_h3");
  // Offsets from the goal in odom axes; every run has the grid's goal and time limit.
  EXPECT_NEAR(runs.back().start.x, 1.0 + 0.2, kExact);
  EXPECT_NEAR(runs.back().start.y, -2.0 + 0.1, kExact);
  EXPECT_NEAR(runs.back().start.yaw, M_PI, kExact);
  for (const BatchRun& run : runs)
  {
    EXPECT_EQ(run.goal.x, 1.0);
    EXPECT_EQ(run.goal.yaw, 0.5);
    EXPECT_EQ(run.time_limit, 20.0);
    EXPECT_FALSE(run.keep_path);
  }
  // Without gain sets, the configuration's gains under the name "config".
  SweepSpec plain;
  ASSERT_EQ(parseSweepSpec(kGridNoGains, plain), "");
  diffbot_control::PostureGains gains;
  gains.k1 = 4.0;
  const std::vector<GainSet> sets = plain.gainSetsOr(gains);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].name, "config");
  EXPECT_EQ(sets[0].gains.k1, 4.0);
}

TEST(SweepSpec, errorsNameTheKeyAndTheValue)
{
  const auto expectError = [](const std::string& yaml, const std::vector<std::string>& words) {
    const std::string error = errorOf(yaml);
    ASSERT_FALSE(error.empty()) << yaml;
    EXPECT_EQ(error.find('\n'), std::string::npos) << "one line: " << error;
    for (const std::string& word : words)
    {
      EXPECT_NE(error.find(word), std::string::npos) << "'" << word << "' not in: " << error;
    }
  };
  expectError(withLine("z", "z: 1"), { "unknown key 'z'" });
  expectError(withLine("goal", ""), { "goal" });
  expectError(withLine("x", "x: {min: -0.2, max: 0.2, count: 0}"), { "x", "count = 0" });
  expectError(withLine("x", "x: {min: -0.2, max: 0.2, count: 2.5}"), { "x", "count = 2.5" });
  expectError(withLine("x", "x: {min: 0.2, max: -0.2, count: 3}"), { "x", "max = -0.2", "min = 0.2" });
  expectError(withLine("x", "x: {count: 3}"), { "x", "min" });  // {count} alone only for headings
  expectError(withLine("y", "y: [0.1, .nan]"), { "y[1]", "not finite" });
  expectError(withLine("y", "y: []"), { "y" });
  expectError(withLine("yaw", "yaw: {count: -1}"), { "yaw", "count = -1" });
  expectError(withLine("time_limit", "time_limit: 0"), { "time_limit = 0" });
  expectError(withLine("time_limit", "time_limit: abc"), { "time_limit", "abc" });
  expectError(withLine("gains", "gains: [{name: a, K1: -1, K2: 3, K3: 2}]"), { "gains[0] (a)", "K1", "-1" });
  expectError(withLine("gains", "gains: [{name: a, K1: 1, K2: 3, K3: 2}, {name: a, K1: 1, K2: 3, K3: 2}]"),
              { "duplicate name 'a'" });
  expectError(withLine("gains", "gains: [{name: 'a b', K1: 1, K2: 3, K3: 2}]"), { "name" });
  expectError("x: [", { "invalid YAML" });
  expectError("goal: {x: 0, y: 0, yaw: 0}\nx: {min: -1, max: 1, count: 2000}\ny: {min: -1, max: 1, count: 2000}\n"
              "yaw: {count: 8}\ntime_limit: 1\n",
              { "grid: 32000000 runs, more than 2000000" });

  SweepSpec spec;
  EXPECT_NE(loadSweepSpec("/nonexistent/grid.yaml", spec).find("cannot read '/nonexistent/grid.yaml'"),
            std::string::npos);
}

TEST(SweepSpec, aHeadingBeyondAFullTurnIsRefusedWithTheHintThatHeadingsAreRadians)
{
  const std::string list = errorOf(withLine("yaw", "yaw: [0.0, 90]"));
  EXPECT_NE(list.find("grid: yaw (value 2 of 2) = 90 is outside [-2 pi, 2 pi]: headings are radians"), std::string::npos)
      << list;
  EXPECT_NE(list.find("90 degrees would be 1.5708"), std::string::npos) << list;
  const std::string range = errorOf(withLine("yaw", "yaw: {min: -180, max: 180, count: 4}"));
  EXPECT_NE(range.find("headings are radians"), std::string::npos) << range;
  const std::string goal = errorOf(withLine("goal", "goal: {x: 1.0, y: -2.0, yaw: 45}"));
  EXPECT_NE(goal.find("grid: goal.yaw = 45 is outside"), std::string::npos) << goal;
  EXPECT_EQ(errorOf(withLine("yaw", "yaw: [-6.28, 6.28]")), "") << "a full turn each way is still a heading";
}

TEST(SweepSpec, everyShippedGridIsValid)
{
  const std::filesystem::path folder = std::filesystem::path(DIFFBOT_DEFAULT_GRID_PATH).parent_path();
  size_t grids = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder))
  {
    if (entry.path().extension() == ".yaml")
    {
      SweepSpec spec;
      EXPECT_EQ(loadSweepSpec(entry.path().string(), spec), "") << entry.path();
      EXPECT_FALSE(spec.runs().empty()) << entry.path();
      ++grids;
    }
  }
  EXPECT_GE(grids, 3u) << "default, gains and bench in " << folder;
}

TEST(SweepSpec, aScenarioIsEachGoalFromItsStart)
{
  Scenario scenario;
  ASSERT_EQ(loadScenarioFile(DIFFBOT_FOUR_POINTS_YAML_PATH, scenario), "");
  const SweepSpec spec = sweepOfScenario(scenario);
  const std::vector<BatchRun> runs = spec.runs();
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].name, "A");
  EXPECT_EQ(runs[0].goal.x, -0.1);
  EXPECT_EQ(runs[0].goal.y, 0.1);
  EXPECT_EQ(runs[3].name, "D");
  for (const BatchRun& run : runs)
  {
    EXPECT_EQ(run.start.x, 0.0);
    EXPECT_EQ(run.start.yaw, 0.0);
    EXPECT_EQ(run.time_limit, 30.0);
  }
}

TEST(SweepSpec, thePaperPointsAreOnTheShippedGridAndBehaveThereAsInTheExperiment)
{
  // The shipped map's grid (goal at the origin) holds each paper start seen from its goal (start -
  // goal, heading 0), and the law, invariant under moving start and goal together, gives there the
  // four-point experiment's result: the same time to the goal, the same path, the same reversal.
  SweepSpec grid;
  ASSERT_EQ(loadSweepSpec(DIFFBOT_DEFAULT_GRID_PATH, grid), "");
  Scenario scenario;
  ASSERT_EQ(loadScenarioFile(DIFFBOT_FOUR_POINTS_YAML_PATH, scenario), "");
  const std::vector<BatchRun> paper = sweepOfScenario(scenario).runs();
  const std::vector<BatchRun> all = grid.runs();
  std::vector<BatchRun> on_grid;
  for (const BatchRun& run : paper)
  {
    const double x = grid.goal.x + run.start.x - run.goal.x;
    const double y = grid.goal.y + run.start.y - run.goal.y;
    const auto found = std::find_if(all.begin(), all.end(), [&](const BatchRun& g) {
      return std::abs(g.start.x - x) < kSameStart && std::abs(g.start.y - y) < kSameStart &&
             std::abs(g.start.yaw) < kSameStart;
    });
    ASSERT_NE(found, all.end()) << "paper point " << run.name << " is not on the grid";
    on_grid.push_back(*found);
  }
  const EngineConfig config = shippedConfig();
  const std::vector<BatchResult> there = runBatch(config, on_grid, 2);
  const std::vector<BatchResult> experiment = runBatch(config, paper, 2);
  const double period = 1.0 / config.controller.control_rate;
  for (size_t i = 0; i < paper.size(); ++i)
  {
    SCOPED_TRACE("paper point " + paper[i].name + " at grid run " + on_grid[i].name);
    ASSERT_TRUE(there[i].summary.reached);
    ASSERT_TRUE(experiment[i].summary.reached);
    EXPECT_NEAR(there[i].summary.time_to_reach, experiment[i].summary.time_to_reach, period * 1.01);
    EXPECT_NEAR(there[i].summary.path_length, experiment[i].summary.path_length, kPathTolerance);
    EXPECT_EQ(there[i].started_in_reverse, experiment[i].started_in_reverse);
  }
}

/// The shipped default grid (5000 starts) with the shipped controller and `robot_yaml`, with
/// turn_in_place as given.
std::vector<BatchResult> defaultGridResults(const std::string& robot_yaml, bool turn_in_place,
                                            std::vector<BatchRun>& runs)
{
  SweepSpec grid;
  EXPECT_EQ(loadSweepSpec(DIFFBOT_DEFAULT_GRID_PATH, grid), "");
  EngineConfig config;
  EXPECT_EQ(loadEngineConfig({ DIFFBOT_CONTROLLER_YAML_PATH, robot_yaml }, config), "");
  config.controller.turn_in_place = turn_in_place;
  runs = grid.runs();
  return runBatch(config, runs, 2);
}

/// A start on the goal's position with another heading: the law's weak spot.
bool turnedOnTheGoal(const BatchRun& run)
{
  return std::hypot(run.start.x - run.goal.x, run.start.y - run.goal.y) < kSameStart &&
         std::abs(std::remainder(run.start.yaw - run.goal.yaw, 2.0 * M_PI)) > kSameStart;
}

TEST(SweepPatience, everyStartOfTheDefaultGridIsReachedWithTheShippedPatience)
{
  // The patience aborts a goal whose Lyapunov function stops falling; the slowest converging starts
  // (on the goal turned away, 12.3 s) must not be cut off by it.
  std::vector<BatchRun> runs;
  const std::vector<BatchResult> results = defaultGridResults(DIFFBOT_ROBOT_YAML_PATH, false, runs);
  EngineConfig config;
  ASSERT_EQ(loadEngineConfig({ DIFFBOT_CONTROLLER_YAML_PATH, DIFFBOT_ROBOT_YAML_PATH }, config), "");
  size_t reached = 0;
  double slowest = 0.0;
  for (size_t i = 0; i < results.size(); ++i)
  {
    EXPECT_TRUE(results[i].summary.reached) << runs[i].name;
    reached += results[i].summary.reached ? 1 : 0;
    slowest = std::max(slowest, results[i].summary.time_to_reach);
  }
  EXPECT_EQ(reached, runs.size());
  EXPECT_GT(slowest, 2.0 * config.controller.patience) << "no start slower than the patience: nothing was shown";
}

TEST(SweepTurnInPlace, theTurnedStartsOnTheGoalAreReachedWithinTwoSecondsForTheDefaultAndComAheadRobots)
{
  for (const std::string& robot : { std::string(DIFFBOT_ROBOT_YAML_PATH), std::string(DIFFBOT_COM_AHEAD_YAML_PATH) })
  {
    SCOPED_TRACE(robot);
    std::vector<BatchRun> runs;
    const std::vector<BatchResult> with = defaultGridResults(robot, true, runs);
    size_t turned = 0;
    size_t reached = 0;
    for (size_t i = 0; i < runs.size(); ++i)
    {
      reached += with[i].summary.reached ? 1 : 0;
      if (!turnedOnTheGoal(runs[i]))
      {
        continue;
      }
      ++turned;
      EXPECT_TRUE(with[i].summary.reached) << runs[i].name;
      EXPECT_LT(with[i].summary.time_to_reach, 2.0) << runs[i].name;
      EXPECT_LT(with[i].summary.position_error, 0.005) << runs[i].name;
    }
    EXPECT_EQ(turned, 7u) << "the grid's 8 headings on the goal, less the goal's own";
    EXPECT_EQ(reached, runs.size()) << "every start, with turn_in_place";
  }
  // Without it the robot with its centre of mass ahead reaches none of them: why the option exists.
  std::vector<BatchRun> runs;
  const std::vector<BatchResult> without = defaultGridResults(DIFFBOT_COM_AHEAD_YAML_PATH, false, runs);
  for (size_t i = 0; i < runs.size(); ++i)
  {
    if (turnedOnTheGoal(runs[i]))
    {
      EXPECT_FALSE(without[i].summary.reached) << runs[i].name;
    }
  }
}

TEST(SweepSpec, rowsHaveTheHeadersColumns)
{
  const auto columns = [](const std::string& line) { return std::count(line.begin(), line.end(), ',') + 1; };
  GainSet set{ "paper", {} };
  BatchRun run{ "A", {}, { -0.1, 0.1, 0.0 }, 30.0 };
  run.keep_path = true;
  const BatchResult result = runOne(shippedConfig(), run);
  const std::string row = formatSweepRow(set, run, result);
  EXPECT_EQ(columns(row), columns(sweepCsvHeader()));
  EXPECT_EQ(row.rfind("paper,2,6,2,A,", 0), 0u) << row;
  const std::string path = formatSweepPath(set, run, result);
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(static_cast<size_t>(std::count(path.begin(), path.end(), '\n')), result.path.size());
  EXPECT_EQ(columns(path.substr(0, path.find('\n'))), columns(kSweepPathsHeader));
}

// ---- the tool -----------------------------------------------------------------------------------

std::string sweepCommand(const std::string& args)
{
  return std::string(SWEEP_EXE) + " --controller '" + DIFFBOT_CONTROLLER_YAML_PATH + "' --config '" +
         DIFFBOT_ROBOT_YAML_PATH + "' " + args;
}

size_t lineCount(const std::string& text)
{
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(SweepTool, writesOneRowPerRunAndTheMaps)
{
  TempDir dir("sweep_tool");
  ASSERT_FALSE(dir.path().empty());
  const std::string grid = dir.path() + "/grid.yaml";
  {
    std::ofstream out(grid);
    out << withLine("x", "x: {min: -0.2, max: 0.2, count: 3}");
  }
  const std::string output = dir.path() + "/out";
  const ToolRun run = runTool(sweepCommand("--grid '" + grid + "' --output '" + output + "' --threads 2"), dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string csv = diffbot_testing::readFile(output + "/sweep.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), sweepCsvHeader());
  EXPECT_EQ(lineCount(csv), 1u + 2u * 3u * 2u * 4u);  // header + gain sets x xs x ys x headings
  EXPECT_NE(run.out.find("sweep: 48 runs (2 gain sets)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("robot-s/s"), std::string::npos) << run.out;
  EXPECT_EQ(lineCount(run.out), 1u) << "one line on stdout, the maps on stderr: " << run.out;
  EXPECT_NE(run.err.find("plot_sweep: wrote " + output + "/fast_time_to_reach.png"), std::string::npos) << run.err;
  for (const char* set : { "fast", "slow" })
  {
    for (const char* map : { "_time_to_reach.png", "_path_length.png", "_reverse.png", "_failed.png" })
    {
      const std::string png = output + "/" + set + map;
      ASSERT_TRUE(std::filesystem::exists(png)) << png << "\n" << run.err;
      EXPECT_EQ(diffbot_testing::readFile(png).substr(1, 3), "PNG") << png;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(output + "/paths.csv"));
}

TEST(SweepTool, mapsWithoutSpreadSaySo)
{
  TempDir dir("sweep_tool");
  ASSERT_FALSE(dir.path().empty());
  // No start reached (0.1 s is too short for any), and four starts a nanometre apart: one time to
  // reach (it is counted in control periods).
  const std::string none = dir.path() + "/none.yaml";
  std::ofstream(none) << withLine("time_limit", "time_limit: 0.1");
  const ToolRun unreached = runTool(sweepCommand("--grid '" + none + "' --output '" + dir.path() + "/none'"), dir.path());
  ASSERT_EQ(unreached.exit_code, 0) << unreached.err;
  EXPECT_NE(unreached.err.find("fast_time_to_reach.png (time to reach [s]: no start reached)"), std::string::npos)
      << unreached.err;
  const std::string one = dir.path() + "/one.yaml";
  std::ofstream(one) << "goal: {x: 1.0, y: -2.0, yaw: 0.5}\nx: [0.1, 0.100000001]\ny: [0.1, 0.100000001]\nyaw: [0.0]\n"
                         "time_limit: 20.0\n"
                         "gains: [{name: fast, K1: 3.0, K2: 8.0, K3: 2.0}]\n";
  const ToolRun single = runTool(sweepCommand("--grid '" + one + "' --output '" + dir.path() + "/one'"), dir.path());
  ASSERT_EQ(single.exit_code, 0) << single.err;
  EXPECT_NE(single.err.find("fast_time_to_reach.png (time to reach [s]: every reached start "), std::string::npos)
      << single.err;
}

TEST(SweepTool, aBareGridNameIsTheShippedGridOfThatName)
{
  TempDir dir("sweep_bare_name");
  ASSERT_FALSE(dir.path().empty());
  const std::string in_dir = "cd '" + dir.path() + "' && ";
  const ToolRun shipped = runTool(in_dir + sweepCommand("--grid default --no-png --output shipped"), dir.path());
  EXPECT_EQ(shipped.exit_code, 0) << shipped.err;
  EXPECT_NE(shipped.out.find("sweep: 5000 runs (1 gain set)"), std::string::npos) << shipped.out;
  // A file of that name where the tool runs comes first; a name that is neither fails naming it.
  {
    std::ofstream local(dir.path() + "/default.yaml");
    local << withLine("x", "x: [0.1]");
  }
  const ToolRun here = runTool(in_dir + sweepCommand("--grid default.yaml --no-png --output here"), dir.path());
  EXPECT_EQ(here.exit_code, 0) << here.err;
  EXPECT_NE(here.out.find("sweep: 16 runs (2 gain sets)"), std::string::npos) << "the local file: " << here.out;
  const ToolRun none = runTool(in_dir + sweepCommand("--grid no_such_grid --no-png"), dir.path());
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("no_such_grid"), std::string::npos) << none.err;
}

TEST(SweepTool, aScenarioWithPathsDrawsFigure6)
{
  TempDir dir("sweep_paths");
  const std::string output = dir.path() + "/out";
  const ToolRun run = runTool(
      sweepCommand(std::string("--scenario '") + DIFFBOT_FOUR_POINTS_YAML_PATH + "' --paths --output '" + output + "'"),
      dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("4 runs (1 gain set), 4 reached, 0 not"), std::string::npos) << run.out;
  const std::string paths = diffbot_testing::readFile(output + "/paths.csv");
  EXPECT_EQ(paths.substr(0, paths.find('\n')), kSweepPathsHeader);
  EXPECT_GT(lineCount(paths), 4u * 100u);  // every 10 ms of four runs of over a second
  EXPECT_TRUE(std::filesystem::exists(output + "/config_paths.png")) << run.err;
}

TEST(SweepTool, badInputFailsWithOneLine)
{
  TempDir dir("sweep_bad");
  const std::string grid = dir.path() + "/grid.yaml";
  {
    std::ofstream out(grid);
    out << withLine("time_limit", "time_limit: -1");
  }
  const ToolRun bad_grid = runTool(sweepCommand("--grid '" + grid + "' --no-png --output '" + dir.path() + "'"),
                                   dir.path());
  EXPECT_EQ(bad_grid.exit_code, 1);
  EXPECT_EQ(lineCount(bad_grid.err), 1u) << bad_grid.err;
  EXPECT_NE(bad_grid.err.find(grid + ": grid: time_limit = -1"), std::string::npos) << bad_grid.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/sweep.csv"));

  const ToolRun no_grid = runTool(sweepCommand("--no-png"), dir.path());
  EXPECT_EQ(no_grid.exit_code, 2);
  EXPECT_NE(no_grid.err.find("give one of --grid or --scenario"), std::string::npos) << no_grid.err;

  const ToolRun threads = runTool(sweepCommand("--grid '" + grid + "' --threads 0"), dir.path());
  EXPECT_EQ(threads.exit_code, 2);
  EXPECT_NE(threads.err.find("--threads '0'"), std::string::npos) << threads.err;

  const ToolRun too_many_paths =
      runTool(sweepCommand(std::string("--grid '") + DIFFBOT_DEFAULT_GRID_PATH + "' --paths --no-png --output '" +
                           dir.path() + "'"),
              dir.path());
  EXPECT_EQ(too_many_paths.exit_code, 1);
  EXPECT_NE(too_many_paths.err.find("--paths: 5000 runs, more than 1000"), std::string::npos) << too_many_paths.err;
}

}  // namespace
}  // namespace diffbot_experiments

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
