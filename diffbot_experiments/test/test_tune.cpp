// tune (src/tune.h and `rosrun diffbot_experiments tune`): the search on a synthetic problem (objective,
// path bound, an infeasible start, budget, screening), the statistics, the tuned.yaml text that the
// nodes' reader loads, the search on the batch engine on 1 and 2 threads, the shipped
// config/tuned/heavy.yaml against the shipped gains on the default grid, and the tool end to end.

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
#include "tune.h"

namespace diffbot_experiments
{
namespace
{
using diffbot_control::PostureGains;
using diffbot_testing::readFile;
using diffbot_testing::runTool;
using diffbot_testing::TempDir;
using diffbot_testing::ToolRun;

/// Runs of the synthetic problem [-].
constexpr std::size_t kSyntheticRuns = 100;
/// The synthetic problem's best K2 / K1 and K3 without a path bound [-].
constexpr double kBestRatio = 3.0;
constexpr double kBestK3 = 1.5;

/// A problem with a known shape: run i is 1 + i / n times harder; its time falls with K1 (to a
/// floor, as the wheel-speed limit) and grows away from K2/K1 = 3 and K3 = 1.5; its path ratio grows
/// with K3; a run is reached only with K2 > K1. Counts the runs evaluated.
struct Synthetic
{
  std::size_t runs_evaluated = 0;

  TuneEvaluate evaluate()
  {
    return [this](const PostureGains& g, const std::vector<std::size_t>& indices) {
      std::vector<RunOutcome> out;
      for (const std::size_t i : indices)
      {
        const double hard = 1.0 + static_cast<double>(i) / kSyntheticRuns;
        RunOutcome o;
        o.reached = g.k2 > g.k1;
        o.time_to_reach = hard * (1.0 / g.k1 + 0.1 * g.k1 + std::pow(std::log(g.k2 / g.k1 / kBestRatio), 2) +
                                  std::pow(std::log(g.k3 / kBestK3), 2));
        o.path_ratio = i == 0 ? std::nan("") : 1.0 + 0.1 * hard * g.k3;
        o.started_in_reverse = i % 4 == 0;
        o.limited = g.k1 > 3.0;
        out.push_back(o);
      }
      runs_evaluated += indices.size();
      return out;
    };
  }
};

TEST(TuneStats, percentilesAreByNearestRankOverTheReachedRuns)
{
  std::vector<RunOutcome> outcomes;
  for (int i = 100; i >= 1; --i)
  {
    outcomes.push_back({ true, static_cast<double>(i), 1.0 + i / 1000.0, i <= 25, i <= 10 });
  }
  outcomes.push_back({ false, 1e6, 50.0, false, false });  // not reached: no time, no ratio
  const GainStats s = gainStats(outcomes);
  EXPECT_EQ(s.runs, 101u);
  EXPECT_EQ(s.reached, 100u);
  EXPECT_EQ(s.median, 50.0);
  EXPECT_EQ(s.p95, 95.0);
  EXPECT_EQ(s.max, 100.0);
  EXPECT_EQ(s.sum_time, 5050.0);
  EXPECT_DOUBLE_EQ(s.worst_path_ratio, 1.1);
  EXPECT_DOUBLE_EQ(s.reverse_share, 25.0 / 101.0);
  EXPECT_DOUBLE_EQ(s.limited_share, 10.0 / 101.0);
  EXPECT_EQ(s.objective(TuneObjective::kMedian), 50.0);
  EXPECT_EQ(s.objective(TuneObjective::kP95), 95.0);
  EXPECT_EQ(s.objective(TuneObjective::kMax), 100.0);
}

TEST(TuneObjective, namesReadBackAndOthersAreRefused)
{
  for (const TuneObjective o : { TuneObjective::kMedian, TuneObjective::kP95, TuneObjective::kMax })
  {
    TuneObjective read = o == TuneObjective::kMax ? TuneObjective::kMedian : TuneObjective::kMax;
    EXPECT_EQ(parseObjective(objectiveName(o), read), "");
    EXPECT_EQ(read, o);
  }
  TuneObjective read = TuneObjective::kP95;
  EXPECT_NE(parseObjective("mean", read).find("'mean' must be median, p95 or max"), std::string::npos);
}

TEST(TuneSearch, beatsTheStartWithinTheDefaultBoundAndScreensCandidates)
{
  Synthetic problem;
  TuneSettings settings;
  const PostureGains start{ 2.0, 6.0, 2.0 };
  const TuneResult r = tuneGains(start, kSyntheticRuns, problem.evaluate(), settings);
  ASSERT_EQ(r.error, "");
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(r.start.k1, 2.0);
  EXPECT_DOUBLE_EQ(r.max_path_ratio, r.start_stats.worst_path_ratio);  // the default bound: the start's worst
  EXPECT_LT(r.best_stats.p95, r.start_stats.p95);
  EXPECT_EQ(r.best_stats.reached, kSyntheticRuns);
  EXPECT_LE(r.best_stats.worst_path_ratio, r.max_path_ratio);
  // K3 cannot grow past the start's 2 (its path ratio would), and falls towards 1.5; K1 heads for
  // the optimum of 1 / K1 + 0.1 K1 at sqrt(10) and K2 for 3 K1.
  EXPECT_LE(r.best.k3, 2.0);
  EXPECT_NEAR(r.best.k3, kBestK3, 0.15);
  EXPECT_NEAR(r.best.k1, std::sqrt(10.0), 0.5);
  EXPECT_NEAR(r.best.k2 / r.best.k1, kBestRatio, 0.4);
  EXPECT_LE(r.evaluations, settings.max_evaluations);
  // Some candidates were screened out on the runs hardest for the best so far.
  EXPECT_LT(r.full_evaluations, r.evaluations);
  EXPECT_LT(problem.runs_evaluated, r.evaluations * kSyntheticRuns);
  // Every candidate has three significant digits.
  for (const double k : { r.best.k1, r.best.k2, r.best.k3 })
  {
    EXPECT_EQ(formatNumber(k).size() <= 4u, true) << formatNumber(k);
  }
}

TEST(TuneSearch, theSameProblemGivesTheSameGainsAgain)
{
  Synthetic a;
  Synthetic b;
  const TuneResult ra = tuneGains({ 2.0, 6.0, 2.0 }, kSyntheticRuns, a.evaluate(), TuneSettings{});
  const TuneResult rb = tuneGains({ 2.0, 6.0, 2.0 }, kSyntheticRuns, b.evaluate(), TuneSettings{});
  EXPECT_EQ(ra.best.k1, rb.best.k1);
  EXPECT_EQ(ra.best.k2, rb.best.k2);
  EXPECT_EQ(ra.best.k3, rb.best.k3);
  EXPECT_EQ(ra.evaluations, rb.evaluations);
  EXPECT_EQ(a.runs_evaluated, b.runs_evaluated);
}

TEST(TuneSearch, aTighterPathBoundIsKeptAndCostsTime)
{
  TuneSettings loose;
  loose.max_path_ratio = 10.0;  // no bound in effect: K3 goes to its optimum 1.5
  TuneSettings tight;
  tight.max_path_ratio = 1.1;   // 1 + 0.1 * 2 * K3 <= 1.1: K3 <= 0.5
  Synthetic p1;
  Synthetic p2;
  const TuneResult rl = tuneGains({ 2.0, 6.0, 2.0 }, kSyntheticRuns, p1.evaluate(), loose);
  const TuneResult rt = tuneGains({ 2.0, 6.0, 2.0 }, kSyntheticRuns, p2.evaluate(), tight);
  ASSERT_TRUE(rl.feasible);
  ASSERT_TRUE(rt.feasible) << "the search walks from an infeasible start (every path over the bound) into the bound";
  EXPECT_EQ(rt.max_path_ratio, 1.1);
  EXPECT_LE(rt.best_stats.worst_path_ratio, 1.1);
  EXPECT_LE(rt.best.k3, 0.5);
  EXPECT_NEAR(rl.best.k3, kBestK3, 0.15);
  EXPECT_GT(rt.best_stats.p95, rl.best_stats.p95);
}

TEST(TuneSearch, anUnreachedStartIsLeftForGainsThatReachEveryStart)
{
  Synthetic problem;
  // K2 < K1: no run reached; the search must first find K2 > K1 (one step up of K2).
  TuneSettings settings;
  settings.max_path_ratio = 2.0;
  const TuneResult r = tuneGains({ 2.0, 1.8, 2.0 }, kSyntheticRuns, problem.evaluate(), settings);
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.start_stats.reached, 0u);
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.best_stats.reached, kSyntheticRuns);
  EXPECT_GT(r.best.k2, r.best.k1);
}

TEST(TuneSearch, theObjectiveChosenIsTheOneMinimised)
{
  // Run i's time: K1 helps the first 90 runs and hurts the last 10 (which are the slower), so the
  // median wants a large K1 and the max a small one.
  const TuneEvaluate evaluate = [](const PostureGains& g, const std::vector<std::size_t>& indices) {
    std::vector<RunOutcome> out;
    for (const std::size_t i : indices)
    {
      const double t = i < 90 ? 1.0 / g.k1 : 2.0 + g.k1;
      out.push_back({ true, t + 1e-3 * static_cast<double>(i), 1.0, false, false });
    }
    return out;
  };
  TuneSettings median;
  median.objective = TuneObjective::kMedian;
  TuneSettings max;
  max.objective = TuneObjective::kMax;
  const TuneResult rm = tuneGains({ 2.0, 6.0, 2.0 }, kSyntheticRuns, evaluate, median);
  const TuneResult rx = tuneGains({ 2.0, 6.0, 2.0 }, kSyntheticRuns, evaluate, max);
  EXPECT_LT(rm.best_stats.median, rm.start_stats.median);
  EXPECT_LT(rx.best_stats.max, rx.start_stats.max);
  EXPECT_GT(rm.best.k1, 2.0);
  EXPECT_LT(rx.best.k1, 2.0);
  EXPECT_LT(rm.best_stats.median, rx.best_stats.median);
  EXPECT_LT(rx.best_stats.max, rm.best_stats.max);
}

TEST(TuneSearch, theBudgetAndBadSettingsAreKept)
{
  Synthetic problem;
  TuneSettings one;
  one.max_evaluations = 1;
  const TuneResult r = tuneGains({ 2.0, 6.0, 2.0 }, kSyntheticRuns, problem.evaluate(), one);
  EXPECT_EQ(r.evaluations, 1u);
  EXPECT_EQ(r.best.k1, 2.0);
  EXPECT_EQ(r.best.k2, 6.0);
  EXPECT_EQ(problem.runs_evaluated, kSyntheticRuns);
  EXPECT_EQ(r.runs_evaluated, kSyntheticRuns);

  // A budget of 3.5 grids: the search starts no candidate once 3.5 grids of runs are simulated.
  Synthetic runs_bounded;
  TuneSettings grids;
  grids.budget = 3.5;
  const TuneResult rb = tuneGains({ 2.0, 6.0, 2.0 }, kSyntheticRuns, runs_bounded.evaluate(), grids);
  EXPECT_EQ(rb.runs_evaluated, runs_bounded.runs_evaluated);
  EXPECT_GE(rb.runs_evaluated, 350u);
  EXPECT_LT(rb.runs_evaluated, 350u + kSyntheticRuns);

  TuneSettings bad;
  bad.max_path_ratio = 0.5;
  EXPECT_NE(tuneGains({ 2.0, 6.0, 2.0 }, kSyntheticRuns, problem.evaluate(), bad).error.find("max_path_ratio"),
            std::string::npos);
  TuneSettings no_budget;
  no_budget.budget = 0.0;
  EXPECT_NE(tuneGains({ 2.0, 6.0, 2.0 }, kSyntheticRuns, problem.evaluate(), no_budget).error.find("budget"),
            std::string::npos);
  EXPECT_NE(tuneGains({ 0.0, 6.0, 2.0 }, kSyntheticRuns, problem.evaluate(), TuneSettings{}).error.find("K1"),
            std::string::npos);
  EXPECT_NE(tuneGains({ 2.0, 6.0, 2.0 }, 0, problem.evaluate(), TuneSettings{}).error, "");
}

TEST(TuneYaml, numbersReadBackAsDoublesInRosparamsForm)
{
  EXPECT_EQ(formatYamlDouble(2.0), "2.0");
  EXPECT_EQ(formatYamlDouble(2.38), "2.38");
  EXPECT_EQ(formatYamlDouble(2e-05), "2.0e-05");
  EXPECT_EQ(formatYamlDouble(1.5e+20), "1.5e+20");
}

TEST(TuneYaml, theControllerFileWithTheNewGainsLoadsAsTheNodesLoadIt)
{
  const std::string shipped = readFile(DIFFBOT_CONTROLLER_YAML_PATH);
  const std::string robot = readFile(DIFFBOT_ROBOT_YAML_PATH);
  ASSERT_FALSE(shipped.empty());
  std::string text;
  ASSERT_EQ(tunedControllerYaml(shipped, { 2.83, 12.0, 1.5e-05 }, "tuned for a test", text), "");
  EXPECT_EQ(text.rfind("# tuned for a test\n", 0), 0u);
  EXPECT_NE(text.find("\nK1: 2.83                     # gain on rho"), std::string::npos) << text;
  EXPECT_NE(text.find("\nK3: 1.5e-05"), std::string::npos) << text;
  EngineConfig tuned;
  EngineConfig original;
  ASSERT_EQ(parseEngineConfig({ text, robot }, tuned), "");
  ASSERT_EQ(parseEngineConfig({ shipped, robot }, original), "");
  EXPECT_EQ(tuned.controller.gains.k1, 2.83);
  EXPECT_EQ(tuned.controller.gains.k2, 12.0);
  EXPECT_EQ(tuned.controller.gains.k3, 1.5e-05);
  // Every other line as it was.
  std::istringstream tuned_lines(text.substr(text.find('\n') + 1));
  std::istringstream shipped_lines(shipped);
  std::string a;
  std::string b;
  std::size_t lines = 0;
  while (std::getline(shipped_lines, b))
  {
    ASSERT_TRUE(static_cast<bool>(std::getline(tuned_lines, a)));
    if (b.rfind("K1:", 0) != 0 && b.rfind("K2:", 0) != 0 && b.rfind("K3:", 0) != 0)
    {
      EXPECT_EQ(a, b);
      ++lines;
    }
  }
  EXPECT_FALSE(static_cast<bool>(std::getline(tuned_lines, a)));
  EXPECT_GT(lines, 10u);
  tuned.controller.gains = original.controller.gains;
  EXPECT_EQ(tuned.controller.control_rate, original.controller.control_rate);
  EXPECT_EQ(tuned.controller.patience, original.controller.patience);

  std::string none;
  EXPECT_NE(tunedControllerYaml("K1: 1.0\nK3: 2.0\n", { 1.0, 2.0, 3.0 }, "", none).find("no top-level K2"),
            std::string::npos);
  EXPECT_EQ(none, "");
}

TEST(TuneTable, hasARowPerGainSetWithItsNumbers)
{
  GainStats s;
  s.runs = 8;
  s.reached = 8;
  s.median = 1.5;
  s.p95 = 2.25;
  s.max = 3.0;
  s.worst_path_ratio = 1.75;
  s.reverse_share = 0.25;
  s.limited_share = 0.5;
  const std::string table = formatTuneTable({ { "shipped", { 2.0, 6.0, 2.0 }, s } });
  EXPECT_NE(table.find("| shipped | 2 | 6 | 2 | 8 / 8 | 1.500 | 2.250 | 3.000 | 1.750 | 25.0 % | 50.0 % |\n"),
            std::string::npos)
      << table;
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 3);
}

/// A small grid around the goal for the engine tests: 5 x 5 x 4 starts.
std::vector<BatchRun> smallGridRuns()
{
  SweepSpec spec;
  EXPECT_EQ(parseSweepSpec("goal: {x: 0.0, y: 0.0, yaw: 0.0}\nx: {min: -0.2, max: 0.2, count: 5}\n"
                           "y: {min: -0.2, max: 0.2, count: 5}\nyaw: {count: 4}\ntime_limit: 30.0\n",
                           spec),
            "");
  return spec.runs();
}

TEST(TuneEngine, theSameGainsOnOneAndTwoThreads)
{
  EngineConfig config;
  ASSERT_EQ(loadEngineConfig({ DIFFBOT_CONTROLLER_YAML_PATH, DIFFBOT_HEAVY_YAML_PATH }, config), "");
  const std::vector<BatchRun> runs = smallGridRuns();
  TuneSettings settings;
  settings.max_evaluations = 60;
  const TuneResult one = tuneGains(config.controller.gains, runs.size(), engineEvaluator(config, runs, 1), settings);
  const TuneResult two = tuneGains(config.controller.gains, runs.size(), engineEvaluator(config, runs, 2), settings);
  ASSERT_EQ(one.error, "");
  ASSERT_TRUE(one.feasible);
  EXPECT_EQ(one.best.k1, two.best.k1);
  EXPECT_EQ(one.best.k2, two.best.k2);
  EXPECT_EQ(one.best.k3, two.best.k3);
  EXPECT_EQ(one.best_stats.p95, two.best_stats.p95);
  EXPECT_EQ(one.best_stats.sum_time, two.best_stats.sum_time);
  EXPECT_EQ(one.evaluations, two.evaluations);
  EXPECT_LT(one.best_stats.p95, one.start_stats.p95);
  EXPECT_EQ(one.best_stats.reached, runs.size());
}

TEST(TuneEngine, theShippedTunedHeavyFileBeatsTheShippedGainsOnTheDefaultGrid)
{
  EngineConfig shipped;
  EngineConfig tuned;
  ASSERT_EQ(loadEngineConfig({ DIFFBOT_CONTROLLER_YAML_PATH, DIFFBOT_HEAVY_YAML_PATH }, shipped), "");
  ASSERT_EQ(loadEngineConfig({ DIFFBOT_TUNED_HEAVY_YAML_PATH, DIFFBOT_HEAVY_YAML_PATH }, tuned), "");
  SweepSpec spec;
  ASSERT_EQ(loadSweepSpec(DIFFBOT_DEFAULT_GRID_PATH, spec), "");
  const std::vector<BatchRun> runs = spec.runs();
  std::vector<GainStats> stats;
  for (const EngineConfig* config : { &shipped, &tuned })
  {
    const std::vector<BatchResult> results = runBatch(*config, runs, 2);
    std::vector<RunOutcome> outcomes;
    for (std::size_t i = 0; i < runs.size(); ++i)
    {
      outcomes.push_back(runOutcome(runs[i], results[i]));
    }
    stats.push_back(gainStats(outcomes));
  }
  EXPECT_EQ(stats[1].reached, runs.size());
  EXPECT_LE(stats[1].worst_path_ratio, stats[0].worst_path_ratio);
  EXPECT_LT(stats[1].p95, stats[0].p95);
  // Only the gains differ from the shipped controller file.
  EXPECT_FALSE(tuned.controller.gains.k1 == shipped.controller.gains.k1 &&
               tuned.controller.gains.k2 == shipped.controller.gains.k2 &&
               tuned.controller.gains.k3 == shipped.controller.gains.k3);
  tuned.controller.gains = shipped.controller.gains;
  EXPECT_EQ(tuned.controller.xy_tolerance, shipped.controller.xy_tolerance);
  EXPECT_EQ(tuned.controller.stopping_time, shipped.controller.stopping_time);
  EXPECT_EQ(tuned.controller.patience, shipped.controller.patience);
}

std::string tuneCommand(const std::string& args)
{
  return std::string(TUNE_EXE) + " --controller '" + DIFFBOT_CONTROLLER_YAML_PATH + "' " + args;
}

std::size_t lineCount(const std::string& text)
{
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(TuneTool, writesTheTunedFileTheTableAndTheMapsTheSameOnOneAndTwoThreads)
{
  TempDir dir("tune_tool");
  ASSERT_FALSE(dir.path().empty());
  const std::string grid = dir.path() + "/grid.yaml";
  {
    std::ofstream out(grid);
    out << "goal: {x: 0.0, y: 0.0, yaw: 0.0}\nx: {min: -0.2, max: 0.2, count: 3}\ny: [-0.1, 0.1]\nyaw: {count: 4}\n"
           "time_limit: 30.0\n";
  }
  const std::string common = "--config '" + std::string(DIFFBOT_HEAVY_YAML_PATH) + "' --grid '" + grid +
                             "' --evaluations 10 --output '" + dir.path();
  const ToolRun two = runTool(tuneCommand(common + "/two' --threads 2"), dir.path());
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(lineCount(two.out), 1u) << "one closing line on stdout: " << two.out;
  EXPECT_EQ(two.out.rfind("tune: heavy.yaml on grid.yaml: p95 ", 0), 0u) << two.out;
  EXPECT_NE(two.out.find("24 of 24 starts reached"), std::string::npos) << two.out;
  const std::string yaml = readFile(dir.path() + "/two/tuned.yaml");
  EngineConfig config;
  ASSERT_EQ(parseEngineConfig({ yaml, readFile(DIFFBOT_HEAVY_YAML_PATH) }, config), "");
  EXPECT_NE(two.out.find("K1 " + formatNumber(config.controller.gains.k1) + " K2 " +
                         formatNumber(config.controller.gains.k2) + " K3 " + formatNumber(config.controller.gains.k3)),
            std::string::npos)
      << two.out;
  const std::string table = readFile(dir.path() + "/two/table.md");
  EXPECT_NE(table.find("| shipped | 2 | 6 | 2 | 24 / 24 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| tuned | "), std::string::npos) << table;
  const std::string csv = readFile(dir.path() + "/two/sweep.csv");
  EXPECT_EQ(lineCount(csv), 1u + 2u * 24u);
  EXPECT_NE(csv.find("\nshipped,2,6,2,"), std::string::npos);
  EXPECT_NE(csv.find("\ntuned,"), std::string::npos);
  for (const char* png : { "shipped_vs_tuned_time_to_reach.png", "shipped_vs_tuned_path_length.png",
                           "tuned_time_to_reach.png" })
  {
    const std::string path = dir.path() + "/two/" + png;
    ASSERT_TRUE(std::filesystem::exists(path)) << path << "\n" << two.err;
    EXPECT_EQ(readFile(path).substr(1, 3), "PNG") << path;
  }

  const ToolRun one = runTool(tuneCommand(common + "/one' --threads 1 --no-png"), dir.path());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_EQ(readFile(dir.path() + "/one/tuned.yaml"), yaml);
  EXPECT_EQ(readFile(dir.path() + "/one/table.md"), table);
  EXPECT_EQ(readFile(dir.path() + "/one/sweep.csv"), csv);
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/one/tuned_time_to_reach.png"));
}

TEST(TuneTool, badCommandLinesExitTwoAndBadDataOne)
{
  TempDir dir("tune_tool");
  ASSERT_FALSE(dir.path().empty());
  const std::string robot = " --config '" + std::string(DIFFBOT_ROBOT_YAML_PATH) + "'";
  for (const std::string& args : { std::string(""), robot + " --objective mean", robot + " --threads 0",
                                   robot + " --evaluations x", robot + " --max-path-ratio 0.5", robot + " --budget 0", robot + " --bogus",
                                   robot + " --output" })
  {
    const ToolRun run = runTool(tuneCommand(args), dir.path());
    EXPECT_EQ(run.exit_code, 2) << args << "\n" << run.err;
    EXPECT_EQ(run.err.rfind("tune: ", 0), 0u) << run.err;
    EXPECT_NE(run.err.find("usage: tune"), std::string::npos) << run.err;
  }
  const std::string bad_grid = dir.path() + "/bad.yaml";
  {
    std::ofstream out(bad_grid);
    out << "goal: {x: 0.0, y: 0.0, yaw: 0.0}\nx: [0.1]\ny: [0.1]\nyaw: [0.0]\ntime_limit: -1.0\n";
  }
  for (const std::string& args : { std::string(" --config '") + dir.path() + "/no_such_robot.yaml'",
                                   robot + " --grid '" + bad_grid + "'" })
  {
    const ToolRun run = runTool(tuneCommand(args + " --output '" + dir.path() + "/out'"), dir.path());
    EXPECT_EQ(run.exit_code, 1) << args << "\n" << run.err;
    EXPECT_EQ(lineCount(run.err), 1u) << run.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path() + "/out/tuned.yaml"));
  }
}

}  // namespace
}  // namespace diffbot_experiments

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
