// rosrun diffbot_experiments tune: K1, K2, K3 for a robot, searched on the batch engine over the starts
// of a grid (src/tune.h), minimising a statistic of the time to reach with every start reached and
// the paths bounded. Writes into --output: tuned.yaml (the --controller file with the tuned gains, for
// controller.launch / diffbot.launch controller_config:=), table.md (shipped against tuned), sweep.csv
// (both gain sets, the sweep's format) and the maps of both by scripts/plot_sweep.py. See docs/TUNE.md.

#include <ros/package.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "package_files.h"
#include "sweep.h"
#include "tune.h"
#include "diffbot_msgs/python_script.h"

namespace
{
namespace dx = diffbot_experiments;

constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr const char* kPlotScript = "plot_sweep.py";
constexpr const char* kShippedName = "shipped";
constexpr const char* kTunedName = "tuned";
/// Width of the progress bar [characters].
constexpr std::size_t kBarWidth = 40;
/// Most worker threads [-].
constexpr long kMaxThreads = 1024;
/// Most candidate evaluations --evaluations takes [-].
constexpr long kMaxEvaluations = 100000;
/// Smallest --budget: a tenth of a grid, one screened candidate [grids].
constexpr double kMinBudget = 0.1;
/// Per cent in one [-].
constexpr double kPercent = 100.0;

constexpr const char* kUsage =
    "usage: tune --config ROBOT.yaml [--controller FILE] [--grid FILE] [--objective p95|median|max]\n"
    "            [--max-path-ratio R] [--output DIR] [--threads N] [--budget GRIDS] [--evaluations N]\n"
    "            [--no-png]\n"
    "  --config FILE         the robot (e.g. diffbot_description/config/robots/heavy.yaml)\n"
    "  --controller FILE     the controller's keys, loaded first, and the file tuned.yaml copies\n"
    "                        (default: diffbot_control/config/posture_controller.yaml)\n"
    "  --grid FILE           the starts (default: diffbot_experiments/config/sweeps/default.yaml); a bare\n"
    "                        name (default, bench) is a shipped config/sweeps/ grid, as for sweep\n"
    "  --objective NAME      the statistic of time to reach to minimise (default p95)\n"
    "  --max-path-ratio R    bound on path length / straight distance of every run (default: the\n"
    "                        shipped gains' worst on the grid)\n"
    "  --output DIR          where tuned.yaml, table.md, sweep.csv and the maps go (default: tune)\n"
    "  --threads N           worker threads (default: one per core)\n"
    "  --budget GRIDS        runs simulated at most, in whole grids (default 24: about 25 s of the\n"
    "                        default grid on two cores)\n"
    "  --evaluations N       candidate gain sets evaluated at the most (default 1000)\n"
    "  --no-png              no maps (they need python3-matplotlib)\n";

struct Args
{
  std::string config;
  std::string controller;
  std::string grid;
  std::string objective = "p95";
  std::string max_path_ratio;
  std::string output = "tune";
  std::string threads;
  std::string evaluations;
  std::string budget;
  bool png = true;
};

/// A whole number from 1 to `most`, or an error line naming the option.
std::string readCount(const std::string& option, const std::string& text, long most, long& value)
{
  std::size_t used = 0;
  try
  {
    value = std::stol(text, &used);
  }
  catch (const std::exception&)
  {
    used = 0;
  }
  if (used == 0 || used != text.size() || value < 1 || value > most)
  {
    return option + " '" + text + "' must be a whole number from 1 to " + std::to_string(most);
  }
  return "";
}

/// A finite number of at least `least`, or an error line naming the option.
std::string readNumber(const std::string& option, const std::string& text, double least, double& value)
{
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value) || value < least)
  {
    return option + " '" + text + "' must be a number >= " + dx::formatNumber(least);
  }
  return "";
}

/// Parses the arguments; returns an error line, or empty. `help` is set for -h/--help.
std::string parseArgs(const std::vector<std::string>& args, Args& out, bool& help)
{
  const std::map<std::string, std::string*> valued{
    { "--config", &out.config },         { "--controller", &out.controller },
    { "--grid", &out.grid },             { "--objective", &out.objective },
    { "--max-path-ratio", &out.max_path_ratio }, { "--output", &out.output },
    { "--threads", &out.threads },       { "--evaluations", &out.evaluations },
    { "--budget", &out.budget },
  };
  for (std::size_t i = 0; i < args.size(); ++i)
  {
    help = help || args[i] == "-h" || args[i] == "--help";
    if (help)
    {
      return "";
    }
    if (args[i] == "--no-png")
    {
      out.png = false;
      continue;
    }
    const auto it = valued.find(args[i]);
    if (it == valued.end())
    {
      return "unknown argument '" + args[i] + "'";
    }
    if (++i >= args.size())
    {
      return it->first + " needs a value";
    }
    *it->second = args[i];
  }
  return out.config.empty() ? "--config ROBOT.yaml is required" : "";
}

/// Redraws "tune [#####.....] 12.5/24 grids, 40 candidates, best p95 3.210 s" on stderr.
void drawProgress(double grids, double budget, std::size_t candidates, double best, const char* objective)
{
  const std::size_t filled = std::min(kBarWidth, static_cast<std::size_t>(kBarWidth * grids / budget));
  const std::string bar = std::string(filled, '#') + std::string(kBarWidth - filled, '.');
  std::fprintf(stderr, "\rtune [%s] %.1f/%g grids, %zu candidates, best %s %.3f s ", bar.c_str(), grids, budget,
               candidates, objective, best);
  std::fflush(stderr);
}

std::string fileName(const std::string& path)
{
  return std::filesystem::path(path).filename().string();
}

std::string readText(const std::string& path, std::string& text)
{
  std::ifstream file(path);
  std::stringstream buffer;
  buffer << file.rdbuf();
  if (!file)
  {
    return "cannot read '" + path + "'";
  }
  text = buffer.str();
  return "";
}

std::string writeText(const std::string& path, const std::string& text)
{
  std::ofstream file(path);
  file << text;
  file.close();
  return file ? "" : "cannot write '" + path + "'";
}

int fail(int code, const std::string& message)
{
  std::cerr << "tune: " << message << std::endl;
  return code;
}

}  // namespace

int main(int argc, char** argv)
{
  Args args;
  bool help = false;
  std::string error = parseArgs(std::vector<std::string>(argv + 1, argv + argc), args, help);
  if (help)
  {
    std::cout << kUsage;
    return 0;
  }
  dx::TuneSettings settings;
  long threads = static_cast<long>(std::max(1u, std::thread::hardware_concurrency()));
  if (error.empty())
  {
    error = dx::parseObjective(args.objective, settings.objective);
  }
  if (error.empty() && !args.threads.empty())
  {
    error = readCount("--threads", args.threads, kMaxThreads, threads);
  }
  if (error.empty() && !args.evaluations.empty())
  {
    long evaluations = 0;
    error = readCount("--evaluations", args.evaluations, kMaxEvaluations, evaluations);
    settings.max_evaluations = static_cast<std::size_t>(evaluations);
  }
  if (error.empty() && !args.max_path_ratio.empty())
  {
    error = readNumber("--max-path-ratio", args.max_path_ratio, 1.0, settings.max_path_ratio);
  }
  if (error.empty() && !args.budget.empty())
  {
    error = readNumber("--budget", args.budget, kMinBudget, settings.budget);
  }
  if (!error.empty())
  {
    std::cerr << "tune: " << error << "\n" << kUsage;
    return kExitUsage;
  }
  if (args.controller.empty())
  {
    args.controller = dx::shippedControllerFile();
  }
  if (args.grid.empty())
  {
    args.grid = dx::packageFile("diffbot_experiments", "config/sweeps/default.yaml");
  }
  if (args.controller.empty() || args.grid.empty())
  {
    return fail(kExitFailure, "cannot find the default controller file or grid (source the workspace, or give "
                              "--controller and --grid)");
  }
  dx::EngineConfig config;
  error = dx::loadEngineConfig({ args.controller, args.config }, config);
  dx::SweepSpec spec;
  if (error.empty())
  {
    args.grid = dx::gridPath(args.grid);
    error = dx::loadSweepSpec(args.grid, spec);
  }
  std::string controller_text;
  if (error.empty())
  {
    error = readText(args.controller, controller_text);
  }
  if (!error.empty())
  {
    return fail(kExitFailure, error);
  }
  const std::vector<dx::BatchRun> runs = spec.runs();
  const unsigned thread_count = static_cast<unsigned>(threads);

  const bool bar = isatty(STDERR_FILENO) != 0;
  const auto wall_start = std::chrono::steady_clock::now();
  const dx::TuneResult result = dx::tuneGains(
      config.controller.gains, runs.size(), dx::engineEvaluator(config, runs, thread_count), settings,
      [&](std::size_t candidates, std::size_t simulated, double best) {
        if (bar)
        {
          drawProgress(static_cast<double>(simulated) / static_cast<double>(runs.size()), settings.budget, candidates,
                       best, dx::objectiveName(settings.objective));
        }
      });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (bar)
  {
    std::fputc('\n', stderr);
  }
  if (!result.error.empty())
  {
    return fail(kExitFailure, result.error);
  }
  if (!result.feasible)
  {
    return fail(kExitFailure, "no gains found that reach every start of " + fileName(args.grid) +
                                  " with paths at most " + dx::formatNumber(result.max_path_ratio) +
                                  " times the straight distance (the shipped gains reach " +
                                  std::to_string(result.start_stats.reached) + " of " + std::to_string(runs.size()) +
                                  ")");
  }

  // Both gain sets' rows for sweep.csv and the maps (the search keeps only outcomes).
  const std::vector<dx::GainSet> sets{ { kShippedName, result.start }, { kTunedName, result.best } };
  std::string csv = dx::sweepCsvHeader() + "\n";
  for (const dx::GainSet& set : sets)
  {
    dx::EngineConfig with_gains = config;
    with_gains.controller.gains = set.gains;
    const std::vector<dx::BatchResult> results = dx::runBatch(with_gains, runs, thread_count);
    for (std::size_t i = 0; i < runs.size(); ++i)
    {
      csv += dx::formatSweepRow(set, runs[i], results[i]) + "\n";
    }
  }
  const double shipped = result.start_stats.objective(settings.objective);
  const double tuned = result.best_stats.objective(settings.objective);
  const double change = kPercent * (tuned - shipped) / shipped;
  char summary[512];
  std::snprintf(summary, sizeof(summary),
                "%s on %s: %s %.3f s (shipped %.3f s, %+.1f %%), %zu of %zu starts reached, worst path ratio "
                "%.3f <= %.3f",
                fileName(args.config).c_str(), fileName(args.grid).c_str(), dx::objectiveName(settings.objective),
                tuned, shipped, change, result.best_stats.reached, runs.size(), result.best_stats.worst_path_ratio,
                result.max_path_ratio);
  std::string yaml;
  error = dx::tunedControllerYaml(controller_text, result.best,
                                  "tune (diffbot_experiments): " + fileName(args.controller) + " with K1, K2, K3 for " +
                                      std::string(summary),
                                  yaml);
  if (!error.empty())
  {
    return fail(kExitFailure, args.controller + ": " + error);
  }
  const std::string table = dx::formatTuneTable(
      { { kShippedName, result.start, result.start_stats }, { kTunedName, result.best, result.best_stats } });
  std::error_code ec;
  std::filesystem::create_directories(args.output, ec);
  for (const auto& [name, text] : { std::pair<const char*, const std::string&>{ "tuned.yaml", yaml },
                                    { "table.md", table }, { "sweep.csv", csv } })
  {
    error = writeText(args.output + "/" + name, text);
    if (!error.empty())
    {
      return fail(kExitFailure, error);
    }
  }
  std::cerr << table;
  if (args.png)
  {
    const std::string script = diffbot_msgs::findScript(kPlotScript, ros::package::getPath("diffbot_experiments"));
    if (script.empty())
    {
      return fail(kExitFailure, std::string("cannot find ") + kPlotScript + " (source the workspace, or --no-png)");
    }
    const int status = diffbot_msgs::runPythonScript(
        script, { args.output, "--side-by-side", std::string(kShippedName) + "," + kTunedName });
    if (status != 0)
    {
      return fail(kExitFailure, "the plot script failed (status " + std::to_string(status) + ")");
    }
  }
  std::printf("tune: %s; K1 %s K2 %s K3 %s; %zu candidates (%zu on every start, %.1f grids) in %.1f s on %u "
              "thread(s); %s/tuned.yaml\n",
              summary, dx::formatNumber(result.best.k1).c_str(), dx::formatNumber(result.best.k2).c_str(),
              dx::formatNumber(result.best.k3).c_str(), result.evaluations, result.full_evaluations,
              static_cast<double>(result.runs_evaluated) / static_cast<double>(runs.size()), wall, thread_count,
              args.output.c_str());
  return 0;
}
