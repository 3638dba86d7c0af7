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


// ---- shards: sweep --shard K/N and sweep merge ----------------------------------------------------

TEST(SweepShard, theShardsAreContiguousBlocksThatCoverEveryRunOnce)
{
  EXPECT_EQ(shardRange(1, 3, 48).begin, 0u);
  EXPECT_EQ(shardRange(1, 3, 48).end, 16u);
  EXPECT_EQ(shardRange(3, 3, 48).begin, 32u);
  EXPECT_EQ(shardRange(3, 3, 48).end, 48u);
  for (const size_t total : { 0u, 1u, 2u, 7u, 48u, 5000u })
  {
    for (const size_t count : { 1u, 2u, 3u, 7u, 60u })
    {
      SCOPED_TRACE(std::to_string(count) + " shards of " + std::to_string(total) + " runs");
      size_t next = 0;
      for (size_t k = 1; k <= count; ++k)
      {
        const RunRange range = shardRange(k, count, total);
        EXPECT_EQ(range.begin, next) << "shard " << k;
        EXPECT_GE(range.end, range.begin);
        EXPECT_LE(range.end - range.begin, total / count + 1) << "even to one run";
        next = range.end;
      }
      EXPECT_EQ(next, total);
    }
  }
  // More shards than runs: some are empty, none holds two runs.
  EXPECT_EQ(shardRange(1, 4, 2).end - shardRange(1, 4, 2).begin, 0u);
  EXPECT_EQ(shardRange(4, 4, 2).end - shardRange(4, 4, 2).begin, 1u);
}

TEST(SweepShard, theShardArgumentIsKOfNCountedFromOne)
{
  size_t k = 0;
  size_t n = 0;
  ASSERT_EQ(parseShardArg("2/3", k, n), "");
  EXPECT_EQ(k, 2u);
  EXPECT_EQ(n, 3u);
  ASSERT_EQ(parseShardArg("1/1", k, n), "");
  EXPECT_EQ(k, 1u);
  for (const char* bad : { "0/3", "4/3", "3", "/3", "2/", "a/3", "2/0", "-1/3", "+1/3", " 2/3", "2/3x", "2/3/4",
                           "1/99999999" })
  {
    k = 7;
    const std::string error = parseShardArg(bad, k, n);
    EXPECT_NE(error.find(std::string("--shard '") + bad + "'"), std::string::npos) << error;
    EXPECT_NE(error.find("K counts from 1"), std::string::npos) << error;
    EXPECT_EQ(k, 7u) << bad << ": unchanged on error";
  }
}

TEST(SweepShard, theHeaderReadsBackAndNothingElseReadsAsOne)
{
  const ShardHeader header{ 2, 3, 16, 32, 48, true, "0123456789abcdef" };
  const std::string line = formatShardHeader(header);
  EXPECT_EQ(line, "# diffbot_experiments sweep shard 2/3 runs 16-32 of 48 paths 1 fingerprint 0123456789abcdef");
  ShardHeader back;
  ASSERT_EQ(parseShardHeader(line, back), "");
  EXPECT_EQ(back.index, 2u);
  EXPECT_EQ(back.count, 3u);
  EXPECT_EQ(back.begin, 16u);
  EXPECT_EQ(back.end, 32u);
  EXPECT_EQ(back.total, 48u);
  EXPECT_TRUE(back.paths);
  EXPECT_EQ(back.fingerprint, "0123456789abcdef");
  const auto replaced = [&line](const std::string& from, const std::string& to) {
    std::string text = line;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  for (const std::string& bad : { sweepCsvHeader(), std::string(), replaced("2/3", "4/3"), replaced("16-32", "16-33"),
                                  replaced("paths 1", "paths 2"), replaced("0123456789abcdef", "0123456789ABCDEF"),
                                  replaced("0123456789abcdef", "0123"), replaced(" of 48", " of 048"),
                                  replaced(" runs", "  runs"), line + " x" })
  {
    ShardHeader untouched;
    const std::string error = parseShardHeader(bad, untouched);
    EXPECT_FALSE(error.empty()) << bad;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    EXPECT_EQ(untouched.count, 0u) << bad;
  }
  ShardHeader range;
  EXPECT_EQ(parseShardHeader(replaced("16-32", "0-16"), range), "shard 2/3 of 48 runs must hold runs 16-32, not 0-16");
}

TEST(SweepShard, theFingerprintIsOfTheRunsTheGainsAndTheConfiguration)
{
  SweepSpec spec;
  ASSERT_EQ(parseSweepSpec(kGrid, spec), "");
  const std::vector<BatchRun> runs = spec.runs();
  const std::vector<GainSet> sets = spec.gainSetsOr({});
  const std::vector<std::string> config{ "control_rate: 50.0\n", "wheel_radius: 0.05\n" };
  const std::string fingerprint = sweepFingerprint(runs, sets, config);
  EXPECT_EQ(fingerprint.size(), 16u);
  EXPECT_EQ(fingerprint.find_first_not_of("0123456789abcdef"), std::string::npos) << fingerprint;
  EXPECT_EQ(sweepFingerprint(runs, sets, config), fingerprint) << "the same sweep, the same fingerprint";
  std::vector<BatchRun> moved = runs;
  moved[5].start.x = std::nextafter(moved[5].start.x, 1.0);
  EXPECT_NE(sweepFingerprint(moved, sets, config), fingerprint) << "a start one ulp off";
  std::vector<BatchRun> longer = runs;
  longer.back().time_limit += 1.0;
  EXPECT_NE(sweepFingerprint(longer, sets, config), fingerprint) << "a time limit";
  std::vector<GainSet> gains = sets;
  gains[1].gains.k3 = 2.5;
  EXPECT_NE(sweepFingerprint(runs, gains, config), fingerprint) << "a gain";
  EXPECT_NE(sweepFingerprint(runs, sets, { config[0], "wheel_radius: 0.06\n" }), fingerprint) << "the robot";
  EXPECT_NE(sweepFingerprint(runs, sets, { config[0] + config[1], "" }), fingerprint) << "where the files split";
  std::vector<BatchRun> with_paths = runs;
  with_paths[0].keep_path = true;
  EXPECT_EQ(sweepFingerprint(with_paths, sets, config), fingerprint) << "not of --paths";
}

TEST(SweepShard, shardFileNamesAreKOfN)
{
  EXPECT_EQ(shardFileName(2, 3), "shard_2_of_3.csv");
  EXPECT_EQ(shardPathsFileName(2, 3), "shard_2_of_3_paths.csv");
  EXPECT_TRUE(isShardFileName(shardFileName(12, 100)));
  for (const std::string& other : { shardPathsFileName(2, 3), shardFileName(2, 3) + ".tmp", std::string("sweep.csv"),
                                    std::string("shard_0_of_3.csv"), std::string("shard_2_of_3.csv~") })
  {
    EXPECT_FALSE(isShardFileName(other)) << other;
  }
}

/// A shard file of a made-up sweep of `total` runs in `count` shards: rows "<set>,run<i>,...,<reached>".
ShardFile fakeShard(size_t index, size_t count, size_t total, const std::string& fingerprint = "00000000000000aa")
{
  const RunRange range = shardRange(index, count, total);
  ShardFile shard;
  shard.source = "dir/" + shardFileName(index, count);
  shard.text = formatShardHeader({ index, count, range.begin, range.end, total, false, fingerprint }) + "\n" +
               sweepCsvHeader() + "\n";
  const std::string header = sweepCsvHeader();
  const auto columns = static_cast<size_t>(std::count(header.begin(), header.end(), ',') + 1);
  for (size_t i = range.begin; i < range.end; ++i)
  {
    std::string row = (i < total / 2 ? "fast" : "slow") + std::string(",") + std::to_string(i);
    for (size_t c = 2; c < columns; ++c)
    {
      row += c == 11 ? (i % 3 == 0 ? ",1" : ",0") : ",7";  // column 11: reached
    }
    shard.text += row + "\n";
  }
  return shard;
}

/// The whole sweep.csv the fake shards of a sweep of `total` runs make.
std::string fakeSweepCsv(size_t total)
{
  std::string csv = sweepCsvHeader() + "\n";
  for (size_t k = 1; k <= 3; ++k)
  {
    const std::string text = fakeShard(k, 3, total).text;
    csv += text.substr(text.find('\n', text.find('\n') + 1) + 1);
  }
  return csv;
}

TEST(SweepShard, mergeJoinsTheShardsInTheirOrderWhateverTheOrderGiven)
{
  const std::string header = sweepCsvHeader();
  ASSERT_EQ(std::count(header.begin(), header.begin() + static_cast<std::ptrdiff_t>(header.find(",reached,")), ','), 10)
      << "fakeShard puts 'reached' in column 11";
  MergedSweep merged;
  ASSERT_EQ(mergeShards({ fakeShard(3, 3, 10), fakeShard(1, 3, 10), fakeShard(2, 3, 10) }, merged), "");
  EXPECT_EQ(merged.csv, fakeSweepCsv(10));
  EXPECT_EQ(merged.runs, 10u);
  EXPECT_EQ(merged.shards, 3u);
  EXPECT_EQ(merged.gain_sets, 2u);
  EXPECT_EQ(merged.reached, 4u) << "runs 0, 3, 6, 9";
  EXPECT_EQ(merged.paths, "") << "no paths kept";
  // More shards than runs: the empty ones merge too.
  MergedSweep few;
  ASSERT_EQ(mergeShards({ fakeShard(1, 3, 2), fakeShard(2, 3, 2), fakeShard(3, 3, 2) }, few), "");
  EXPECT_EQ(few.csv, fakeSweepCsv(2));
  EXPECT_EQ(few.runs, 2u);
}

TEST(SweepShard, mergeRefusesAMissingDuplicatedForeignOrCutShardWithOneLine)
{
  const auto refusal = [](const std::vector<ShardFile>& shards) {
    MergedSweep merged;
    merged.runs = 99;
    const std::string error = mergeShards(shards, merged);
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    EXPECT_EQ(merged.runs, 99u) << "untouched on error";
    return error;
  };
  EXPECT_EQ(refusal({ fakeShard(1, 3, 10), fakeShard(3, 3, 10) }), "shard 2/3 missing: 2 of 3 shards given");
  EXPECT_EQ(refusal({ fakeShard(2, 4, 10) }), "shards 1/4, 3/4, 4/4 missing: 1 of 4 shards given");
  ShardFile copy = fakeShard(2, 3, 10);
  copy.source = "other/shard_2_of_3.csv";
  EXPECT_EQ(refusal({ fakeShard(1, 3, 10), fakeShard(2, 3, 10), copy, fakeShard(3, 3, 10) }),
            "shard 2/3 twice: dir/shard_2_of_3.csv and other/shard_2_of_3.csv");
  EXPECT_NE(refusal({ fakeShard(1, 3, 10), fakeShard(2, 3, 10, "00000000000000bb"), fakeShard(3, 3, 10) })
                .find("are shards of different sweeps (fingerprint 00000000000000bb vs 00000000000000aa)"),
            std::string::npos);
  EXPECT_NE(refusal({ fakeShard(1, 3, 10), fakeShard(2, 3, 12), fakeShard(3, 3, 10) }).find("different sweeps"),
            std::string::npos);
  EXPECT_NE(refusal({ fakeShard(1, 2, 10), fakeShard(2, 3, 10) }).find("different numbers of shards"),
            std::string::npos);
  ShardFile cut = fakeShard(2, 3, 10);
  cut.text.resize(cut.text.size() - 5);
  EXPECT_EQ(refusal({ fakeShard(1, 3, 10), cut, fakeShard(3, 3, 10) }),
            "dir/shard_2_of_3.csv: shard 2/3 has 2 whole rows, its header says 3 (cut short?)");
  ShardFile plain = fakeShard(2, 3, 10);
  plain.text = plain.text.substr(plain.text.find('\n') + 1);  // a sweep.csv, no shard header
  EXPECT_NE(refusal({ plain }).find("not a shard file"), std::string::npos);
  ShardFile no_columns = fakeShard(1, 1, 0);
  no_columns.text = no_columns.text.substr(0, no_columns.text.find('\n') + 1) + "a,b\n";
  EXPECT_NE(refusal({ no_columns }).find("not the sweep CSV header"), std::string::npos);
  EXPECT_EQ(refusal({}), "no shards to merge");
}

TEST(SweepShard, mergeJoinsThePathsOfShardsThatKeptThem)
{
  const auto withPaths = [](size_t index, const std::string& rows) {
    ShardFile shard = fakeShard(index, 2, 4);
    shard.text.replace(shard.text.find("paths 0"), 7, "paths 1");
    shard.paths = std::string(kSweepPathsHeader) + "\n" + rows;
    return shard;
  };
  MergedSweep merged;
  ASSERT_EQ(mergeShards({ withPaths(2, "slow,3,0,1,2,3,4,5\n"), withPaths(1, "fast,0,0,1,2,3,4,5\n") }, merged), "");
  EXPECT_EQ(merged.paths, std::string(kSweepPathsHeader) + "\nfast,0,0,1,2,3,4,5\nslow,3,0,1,2,3,4,5\n");
  ShardFile lost = withPaths(2, "");
  lost.paths.clear();
  EXPECT_NE(mergeShards({ withPaths(1, ""), lost }, merged).find("kept paths, but its _paths.csv is missing"),
            std::string::npos);
  EXPECT_NE(mergeShards({ withPaths(1, ""), fakeShard(2, 2, 4) }, merged)
                .find("dir/shard_1_of_2.csv kept paths (--paths), dir/shard_2_of_2.csv did not"),
            std::string::npos);
}

/// GNU parallel's version line, or a failure: the project installs it (tools/debian-packages.txt).
::testing::AssertionResult gnuParallelInstalled(const std::string& dir)
{
  const ToolRun version = runTool("parallel --version", dir);
  if (version.exit_code != 0 || version.out.find("GNU parallel") == std::string::npos)
  {
    return ::testing::AssertionFailure() << "GNU parallel is not installed (Debian package 'parallel', listed in "
                                            "tools/debian-packages.txt; moreutils' parallel is another tool): "
                                         << version.out << version.err;
  }
  return ::testing::AssertionSuccess();
}

TEST(SweepShardTool, threeShardsThroughGnuParallelMergeIntoTheSingleRunsBytes)
{
  TempDir dir("sweep_shards");
  ASSERT_FALSE(dir.path().empty());
  ASSERT_TRUE(gnuParallelInstalled(dir.path()));
  const std::string grid = dir.path() + "/grid.yaml";
  std::ofstream(grid) << withLine("x", "x: {min: -0.2, max: 0.2, count: 3}");  // 48 runs, 2 gain sets
  const std::string whole = dir.path() + "/whole";
  const ToolRun single =
      runTool(sweepCommand("--grid '" + grid + "' --paths --no-png --threads 2 --output '" + whole + "'"), dir.path());
  ASSERT_EQ(single.exit_code, 0) << single.err;

  // The three shards, as a user runs them: GNU parallel starts the sweep once per K (one thread each).
  const std::string shards = dir.path() + "/shards";
  const ToolRun parallel = runTool("parallel --will-cite --halt now,fail=1 " +
                                       sweepCommand("--grid '" + grid + "' --paths --threads 1 --output '" + shards +
                                                    "' --shard {}/3") +
                                       " ::: 1 2 3",
                                   dir.path());
  ASSERT_EQ(parallel.exit_code, 0) << parallel.out << parallel.err;
  EXPECT_EQ(lineCount(parallel.out), 3u) << "one closing line per shard: " << parallel.out;
  EXPECT_NE(parallel.out.find("sweep: shard 2/3 (runs 16-32 of 48): 16 runs (2 gain sets)"), std::string::npos)
      << parallel.out;
  const std::string first_line = diffbot_testing::readFile(shards + "/shard_1_of_3.csv");
  EXPECT_EQ(first_line.rfind("# diffbot_experiments sweep shard 1/3 runs 0-16 of 48 paths 1 fingerprint ", 0), 0u)
      << first_line.substr(0, first_line.find('\n'));
  EXPECT_FALSE(std::filesystem::exists(shards + "/fast_time_to_reach.png")) << "a shard draws no maps";

  const std::string merged = dir.path() + "/merged";
  const ToolRun merge =
      runTool(std::string(SWEEP_EXE) + " merge --output '" + merged + "' '" + shards + "'", dir.path());
  ASSERT_EQ(merge.exit_code, 0) << merge.err;
  EXPECT_EQ(merge.out.rfind("sweep merge: 3 shards, 48 runs (2 gain sets), ", 0), 0u) << merge.out;
  EXPECT_EQ(lineCount(merge.out), 1u) << merge.out;
  const std::string expected = diffbot_testing::readFile(whole + "/sweep.csv");
  ASSERT_EQ(lineCount(expected), 49u);
  EXPECT_TRUE(diffbot_testing::readFile(merged + "/sweep.csv") == expected) << "sweep.csv not byte-identical";
  const std::string expected_paths = diffbot_testing::readFile(whole + "/paths.csv");
  ASSERT_GT(lineCount(expected_paths), 48u);
  EXPECT_TRUE(diffbot_testing::readFile(merged + "/paths.csv") == expected_paths) << "paths.csv not byte-identical";
  EXPECT_EQ(diffbot_testing::readFile(merged + "/slow_time_to_reach.png").substr(1, 3), "PNG") << merge.err;

  // Refused with one line and exit 1: a missing shard, a duplicated one, one of another grid.
  const auto refused = [&dir](const std::string& inputs, const std::string& words) {
    const ToolRun run =
        runTool(std::string(SWEEP_EXE) + " merge --no-png --output '" + dir.path() + "/refused' " + inputs, dir.path());
    EXPECT_EQ(run.exit_code, 1) << inputs;
    EXPECT_EQ(lineCount(run.err), 1u) << run.err;
    EXPECT_NE(run.err.find(words), std::string::npos) << run.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path() + "/refused/sweep.csv"));
  };
  const auto shard = [&shards](int k) { return "'" + shards + "/shard_" + std::to_string(k) + "_of_3.csv' "; };
  refused(shard(1) + shard(3), "sweep: merge: shard 2/3 missing: 2 of 3 shards given");
  const std::string copy = dir.path() + "/copy";
  std::filesystem::create_directories(copy);
  for (const char* file : { "/shard_2_of_3.csv", "/shard_2_of_3_paths.csv" })
  {
    std::filesystem::copy_file(shards + file, copy + file);
  }
  refused("'" + shards + "' '" + copy + "'", "sweep: merge: shard 2/3 twice: ");
  const std::string other_grid = dir.path() + "/other.yaml";
  std::ofstream(other_grid) << withLine("x", "x: {min: -0.2, max: 0.25, count: 3}");
  const std::string other = dir.path() + "/other";
  const ToolRun other_run =
      runTool(sweepCommand("--grid '" + other_grid + "' --paths --output '" + other + "' --shard 2/3"), dir.path());
  ASSERT_EQ(other_run.exit_code, 0) << other_run.err;
  refused(shard(1) + "'" + other + "/shard_2_of_3.csv' " + shard(3), "are shards of different sweeps");
  refused("'" + dir.path() + "'", "holds no shard file");
}

TEST(SweepShardTool, aBadShardOrMergeCommandLineExitsWithTwo)
{
  TempDir dir("sweep_shard_usage");
  const std::string grid =
      std::string(" --grid '") + DIFFBOT_DEFAULT_GRID_PATH + "' --no-png --output '" + dir.path() + "'";
  for (const std::string& bad : { sweepCommand(grid + " --shard 0/3"), sweepCommand(grid + " --shard 4/3"),
                                  sweepCommand(grid + " --shard 3"), sweepCommand(grid + " --shard 1/2 --mark x.yaml"),
                                  std::string(SWEEP_EXE) + " merge", std::string(SWEEP_EXE) + " merge --output",
                                  std::string(SWEEP_EXE) + " merge --threads 2 '" + dir.path() + "'" })
  {
    const ToolRun run = runTool(bad, dir.path());
    EXPECT_EQ(run.exit_code, 2) << bad << "\n" << run.err;
    EXPECT_NE(run.err.find("usage: sweep"), std::string::npos) << run.err;
  }
  EXPECT_TRUE(std::filesystem::is_empty(std::filesystem::path(dir.path()) / "tool_stdout.txt"));
}

}  // namespace
}  // namespace diffbot_experiments

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
