// rosrun diffbot_experiments sweep: the four-point experiment for every start on a grid around a goal
// (or for a scenario's goals), for one or more gain sets, in-process by the batch engine on every
// core. Writes sweep.csv (one row per run), optionally paths.csv, and the maps drawn by
// scripts/plot_sweep.py. With --shard K/N, the K-th of N parts of the runs into a shard file, and
// `sweep merge DIR...` joins the shards into the one sweep.csv (and maps). See
// diffbot_experiments/README.md, docs/SWEEP.md and src/sweep.h.

#include <ros/package.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "package_files.h"
#include "sweep.h"
#include "yaml_fields.h"
#include "diffbot_msgs/python_script.h"

namespace
{
using diffbot_experiments::BatchResult;
using diffbot_experiments::BatchRun;
using diffbot_experiments::EngineConfig;
using diffbot_experiments::GainSet;
using diffbot_experiments::RunRange;
using diffbot_experiments::SweepSpec;

constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr const char* kPlotScript = "plot_sweep.py";
/// Most runs whose paths --paths writes (the paths CSV has one row per 10 ms of each) [-].
constexpr size_t kMaxPathRuns = 1000;
/// Width of the progress bar [characters].
constexpr int kBarWidth = 40;
/// How often the progress bar is redrawn [ms].
constexpr int kProgressPeriodMs = 200;

constexpr const char* kUsage =
    "usage: sweep (--grid FILE | --scenario FILE) [--config ROBOT.yaml] [--controller FILE]\n"
    "             [--output DIR] [--threads N] [--paths] [--no-png] [--mark SCENARIO] [--shard K/N]\n"
    "       sweep merge [--output DIR] [--no-png] [--mark SCENARIO] SHARD_DIR...\n"
    "  --grid FILE        starts on a grid around a goal, gain sets; a bare name (default, gains)\n"
    "                     is a shipped config/sweeps/ grid\n"
    "  --scenario FILE    a scenario's goals from its start instead (e.g. config/four_points.yaml: Fig. 6)\n"
    "  --config FILE      the robot (default: diffbot_description/config/diffbot.yaml)\n"
    "  --controller FILE  the controller's keys, loaded first (default: diffbot_control/config/posture_controller.yaml)\n"
    "  --output DIR       where sweep.csv, paths.csv and the maps go (default: sweep)\n"
    "  --threads N        worker threads (default: one per core)\n"
    "  --paths            also write every run's path (paths.csv, at most 1000 runs)\n"
    "  --no-png           no maps (they need python3-matplotlib)\n"
    "  --mark SCENARIO    mark a scenario's starts, seen from its goals, on the maps (config/four_points.yaml)\n"
    "  --shard K/N        only the K-th (1 to N) of N contiguous parts of the runs, into DIR/shard_K_of_N.csv;\n"
    "                     no maps (sweep merge draws them)\n"
    "  merge SHARD_DIR... the shard files (shard_K_of_N.csv) in the folders, every K once, into the one\n"
    "                     sweep.csv (and paths.csv, maps) of the whole sweep in --output\n";

int fail(int code, const std::string& message)
{
  std::cerr << "sweep: " << message << std::endl;
  return code;
}

struct Args
{
  std::string grid;
  std::string scenario;
  std::string config;
  std::string controller;
  std::string output = "sweep";
  std::string mark;
  unsigned threads = 0;
  bool paths = false;
  bool png = true;
  std::size_t shard_index = 0;  ///< K of --shard K/N (1-based); 0: the whole sweep
  std::size_t shard_count = 0;  ///< N of --shard K/N
  std::vector<std::string> inputs;  ///< sweep merge: the shard folders (or shard files)
};

/// Parses the arguments of a sweep, or with `merge` those after "merge" (--output, --no-png, --mark
/// and the shard folders); returns an error line, or empty. `help` is set for -h/--help.
std::string parseArgs(const std::vector<std::string>& args, bool merge, Args& out, bool& help)
{
  for (size_t i = 0; i < args.size(); ++i)
  {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help")
    {
      help = true;
      return "";
    }
    if (merge && a.rfind('-', 0) != 0)
    {
      out.inputs.push_back(a);
      continue;
    }
    if (merge && a != "--output" && a != "--no-png" && a != "--mark")
    {
      return "merge: unknown argument '" + a + "'";
    }
    if (a == "--paths")
    {
      out.paths = true;
      continue;
    }
    if (a == "--no-png")
    {
      out.png = false;
      continue;
    }
    std::string* target = a == "--grid"       ? &out.grid
                          : a == "--scenario" ? &out.scenario
                          : a == "--config"   ? &out.config
                          : a == "--controller" ? &out.controller
                          : a == "--output"   ? &out.output
                          : a == "--mark"     ? &out.mark
                                              : nullptr;
    if (target == nullptr && a != "--threads" && a != "--shard")
    {
      return "unknown argument '" + a + "'";
    }
    if (i + 1 >= args.size())
    {
      return a + " needs a value";
    }
    const std::string& value = args[++i];
    if (target != nullptr)
    {
      *target = value;
      continue;
    }
    if (a == "--shard")
    {
      const std::string error = diffbot_experiments::parseShardArg(value, out.shard_index, out.shard_count);
      if (!error.empty())
      {
        return error;
      }
      continue;
    }
    size_t used = 0;
    long threads = -1;
    try
    {
      threads = std::stol(value, &used);
    }
    catch (const std::exception&)
    {
      used = 0;
    }
    if (used != value.size() || threads < 1 || threads > 1024)
    {
      return "--threads '" + value + "' must be a whole number from 1 to 1024";
    }
    out.threads = static_cast<unsigned>(threads);
  }
  if (merge)
  {
    return out.inputs.empty() ? "merge: give the folders of the shards" : "";
  }
  if (out.grid.empty() == out.scenario.empty())
  {
    return "give one of --grid or --scenario";
  }
  if (out.shard_count != 0 && !out.mark.empty())
  {
    return "--mark is for the maps, which sweep merge draws: give it there, not with --shard";
  }
  return "";
}

/// Draws "[#####.....]  45 % 4500/10000 runs" on the terminal while the batch runs.
class ProgressBar
{
public:
  ProgressBar(size_t total, bool enabled) : total_(total)
  {
    if (enabled)
    {
      drawer_ = std::thread([this] {
        while (!stop_)
        {
          draw();
          std::this_thread::sleep_for(std::chrono::milliseconds(kProgressPeriodMs));
        }
      });
    }
  }
  ~ProgressBar() { finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Runs finished so far, all gain sets together [-].
  std::atomic<size_t> finished{ 0 };

  void finish()
  {
    if (drawer_.joinable())
    {
      stop_ = true;
      drawer_.join();
      draw();
      std::fputc('\n', stderr);
    }
  }

private:
  void draw() const
  {
    const size_t done = finished.load();
    const int filled = total_ == 0 ? kBarWidth : static_cast<int>(kBarWidth * done / total_);
    const std::string bar = std::string(filled, '#') + std::string(kBarWidth - filled, '.');
    std::fprintf(stderr, "\rsweep [%s] %3d %% %zu/%zu runs", bar.c_str(),
                 total_ == 0 ? 100 : static_cast<int>(100 * done / total_), done, total_);
    std::fflush(stderr);
  }

  size_t total_;
  std::atomic<bool> stop_{ false };
  std::thread drawer_;
};

/// Draws the maps of the sweep in `output` by plot_sweep.py; returns the exit code (0: drawn).
int drawMaps(const std::string& output, const std::string& mark)
{
  const std::string script = diffbot_msgs::findScript(kPlotScript, ros::package::getPath("diffbot_experiments"));
  if (script.empty())
  {
    return fail(kExitFailure, std::string("cannot find ") + kPlotScript + " (source the workspace, or --no-png)");
  }
  std::vector<std::string> plot_args{ output };
  if (!mark.empty())
  {
    plot_args.insert(plot_args.end(), { "--mark", mark });
  }
  const int status = diffbot_msgs::runPythonScript(script, plot_args);
  if (status != 0)
  {
    return fail(kExitFailure, "the plot script failed (status " + std::to_string(status) + ")");
  }
  return 0;
}

/// Writes `text` to `path` whole or not at all (a temporary file, then renamed); false on failure.
bool writeWhole(const std::string& path, const std::string& text)
{
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary);
    out << text;
    out.close();
    if (!out)
    {
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  return !ec;
}

/// sweep merge: reads the shard files of the folders, merges them, writes sweep.csv (paths.csv), the maps.
int mergeMain(const Args& args)
{
  std::vector<std::string> files;
  for (const std::string& input : args.inputs)
  {
    std::error_code ec;
    if (std::filesystem::is_regular_file(input, ec))
    {
      files.push_back(input);
      continue;
    }
    if (!std::filesystem::is_directory(input, ec))
    {
      return fail(kExitFailure, "merge: '" + input + "' is no folder of shards");
    }
    std::vector<std::string> found;
    for (const auto& entry : std::filesystem::directory_iterator(input, ec))
    {
      if (diffbot_experiments::isShardFileName(entry.path().filename().string()))
      {
        found.push_back(entry.path().string());
      }
    }
    if (found.empty())
    {
      return fail(kExitFailure, "merge: '" + input + "' holds no shard file (shard_K_of_N.csv)");
    }
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  }
  std::vector<diffbot_experiments::ShardFile> shards;
  for (const std::string& file : files)
  {
    diffbot_experiments::ShardFile shard;
    shard.source = file;
    std::string error = diffbot_experiments::yaml_fields::readTextFile(file, shard.text);
    if (!error.empty())
    {
      return fail(kExitFailure, "merge: " + error);
    }
    // Its paths file beside it, when there (mergeShards() checks it against the header).
    const std::string paths_file = file.substr(0, file.size() - std::string(".csv").size()) + "_paths.csv";
    error = std::filesystem::exists(paths_file)
                ? diffbot_experiments::yaml_fields::readTextFile(paths_file, shard.paths)
                : "";
    if (!error.empty())
    {
      return fail(kExitFailure, "merge: " + error);
    }
    shards.push_back(shard);
  }
  diffbot_experiments::MergedSweep merged;
  const std::string error = diffbot_experiments::mergeShards(shards, merged);
  if (!error.empty())
  {
    return fail(kExitFailure, "merge: " + error);
  }
  std::error_code ec;
  std::filesystem::create_directories(args.output, ec);
  const std::string csv_path = args.output + "/sweep.csv";
  if (ec || !writeWhole(csv_path, merged.csv) ||
      (!merged.paths.empty() && !writeWhole(args.output + "/paths.csv", merged.paths)))
  {
    return fail(kExitFailure, "merge: cannot write into '" + args.output + "'");
  }
  std::printf("sweep merge: %zu shards, %zu runs (%zu gain set%s), %zu reached, %zu not; %s\n", merged.shards,
              merged.runs, merged.gain_sets, merged.gain_sets == 1 ? "" : "s", merged.reached,
              merged.runs - merged.reached, csv_path.c_str());
  std::fflush(stdout);
  return args.png ? drawMaps(args.output, args.mark) : 0;
}

}  // namespace

int main(int argc, char** argv)
{
  const bool merge = argc > 1 && std::string(argv[1]) == "merge";
  Args args;
  bool help = false;
  const std::string usage_error =
      parseArgs(std::vector<std::string>(argv + (merge ? 2 : 1), argv + argc), merge, args, help);
  if (help)
  {
    std::cout << kUsage;
    return 0;
  }
  if (!usage_error.empty())
  {
    std::cerr << "sweep: " << usage_error << "\n" << kUsage;
    return kExitUsage;
  }
  if (merge)
  {
    return mergeMain(args);
  }
  if (args.controller.empty())
  {
    args.controller = diffbot_experiments::shippedControllerFile();
  }
  if (args.config.empty())
  {
    args.config = diffbot_experiments::packageFile("diffbot_description", "config/diffbot.yaml");
  }
  if (args.controller.empty() || args.config.empty())
  {
    return fail(kExitFailure, "cannot find the default configuration (source the workspace, or give --config and "
                              "--controller)");
  }
  EngineConfig config;
  std::string error = diffbot_experiments::loadEngineConfig({ args.controller, args.config }, config);
  if (!error.empty())
  {
    return fail(kExitFailure, error);
  }
  SweepSpec spec;
  if (!args.grid.empty())
  {
    error = diffbot_experiments::loadSweepSpec(diffbot_experiments::gridPath(args.grid), spec);
  }
  else
  {
    diffbot_experiments::Scenario scenario;
    error = diffbot_experiments::loadScenarioFile(args.scenario, scenario);
    spec = diffbot_experiments::sweepOfScenario(scenario);
  }
  if (!error.empty())
  {
    return fail(kExitFailure, error);
  }
  std::vector<BatchRun> runs = spec.runs();
  const std::vector<GainSet> sets = spec.gainSetsOr(config.controller.gains);
  const size_t total = runs.size() * sets.size();
  if (args.paths && total > kMaxPathRuns)
  {
    return fail(kExitFailure, "--paths: " + std::to_string(total) + " runs, more than " +
                                  std::to_string(kMaxPathRuns) + " (their paths would fill the disk)");
  }
  for (BatchRun& run : runs)
  {
    run.keep_path = args.paths;
  }
  std::vector<EngineConfig> configs;
  for (const GainSet& set : sets)
  {
    EngineConfig with_gains = config;
    with_gains.controller.gains = set.gains;
    error = with_gains.validate();
    if (!error.empty())
    {
      return fail(kExitFailure, "gain set '" + set.name + "': " + error);
    }
    configs.push_back(with_gains);
  }
  // The runs of this shard, [range.begin, range.end) of the sweep's order (gain set slowest), or all.
  const bool sharded = args.shard_count != 0;
  const RunRange range = sharded ? diffbot_experiments::shardRange(args.shard_index, args.shard_count, total)
                                 : RunRange{ 0, total };
  const size_t count = range.end - range.begin;
  diffbot_experiments::ShardHeader shard;
  if (sharded)
  {
    std::vector<std::string> config_texts;
    for (const std::string& file : { args.controller, args.config })
    {
      config_texts.emplace_back();
      error = diffbot_experiments::yaml_fields::readTextFile(file, config_texts.back());
      if (!error.empty())
      {
        return fail(kExitFailure, error);
      }
    }
    shard = { args.shard_index, args.shard_count, range.begin, range.end, total, args.paths,
              diffbot_experiments::sweepFingerprint(runs, sets, config_texts) };
  }
  // A shard's files are written under a temporary name and renamed when whole: a shard cut short
  // (its job killed) leaves no shard file for merge to take.
  const std::string temporary = sharded ? ".tmp" : "";
  std::error_code ec;
  std::filesystem::create_directories(args.output, ec);
  const std::string csv_path =
      args.output + "/" +
      (sharded ? diffbot_experiments::shardFileName(args.shard_index, args.shard_count) : "sweep.csv");
  const std::string paths_path =
      args.output + "/" +
      (sharded ? diffbot_experiments::shardPathsFileName(args.shard_index, args.shard_count) : "paths.csv");
  std::ofstream csv(csv_path + temporary);
  if (ec || !csv)
  {
    return fail(kExitFailure, "cannot write '" + csv_path + temporary + "'");
  }
  std::ofstream paths;
  if (args.paths)
  {
    paths.open(paths_path + temporary);
    paths << diffbot_experiments::kSweepPathsHeader << "\n";
  }

  const unsigned threads = args.threads != 0 ? args.threads : std::max(1u, std::thread::hardware_concurrency());
  const auto wall_start = std::chrono::steady_clock::now();
  std::vector<std::vector<BatchResult>> results(sets.size());
  std::vector<size_t> first_run(sets.size(), 0);  // of gain set k, results[k][i] is runs[first_run[k] + i]
  {
    ProgressBar bar(count, isatty(STDERR_FILENO) != 0);
    size_t before = 0;
    for (size_t k = 0; k < sets.size(); ++k)
    {
      const size_t set_begin = k * runs.size();
      const size_t lo = std::max(range.begin, set_begin);
      const size_t hi = std::min(range.end, set_begin + runs.size());
      if (lo >= hi)
      {
        continue;
      }
      first_run[k] = lo - set_begin;
      const std::vector<BatchRun> part(runs.begin() + static_cast<std::ptrdiff_t>(lo - set_begin),
                                       runs.begin() + static_cast<std::ptrdiff_t>(hi - set_begin));
      results[k] = diffbot_experiments::runBatch(configs[k], part, threads,
                                                 [&bar, before](size_t done) { bar.finished = before + done; });
      before += hi - lo;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  if (sharded)
  {
    csv << diffbot_experiments::formatShardHeader(shard) << "\n";
  }
  csv << diffbot_experiments::sweepCsvHeader() << "\n";
  size_t reached = 0;
  double simulated = 0.0;
  for (size_t k = 0; k < sets.size(); ++k)
  {
    for (size_t i = 0; i < results[k].size(); ++i)
    {
      const BatchResult& result = results[k][i];
      const BatchRun& run = runs[first_run[k] + i];
      if (!result.error.empty())
      {
        return fail(kExitFailure, result.error);
      }
      csv << diffbot_experiments::formatSweepRow(sets[k], run, result) << "\n";
      if (args.paths)
      {
        paths << diffbot_experiments::formatSweepPath(sets[k], run, result);
      }
      reached += result.summary.reached ? 1 : 0;
      simulated += result.simulated_time;
    }
  }
  csv.close();
  paths.close();
  if (!csv || (args.paths && !paths))
  {
    return fail(kExitFailure, "writing to '" + args.output + "' failed");
  }
  if (sharded)
  {
    std::filesystem::rename(csv_path + temporary, csv_path, ec);
    if (!ec && args.paths)
    {
      std::filesystem::rename(paths_path + temporary, paths_path, ec);
    }
    if (ec)
    {
      return fail(kExitFailure, "cannot write '" + csv_path + "': " + ec.message());
    }
  }
  const std::string part = sharded ? "shard " + std::to_string(args.shard_index) + "/" +
                                         std::to_string(args.shard_count) + " (runs " + std::to_string(range.begin) +
                                         "-" + std::to_string(range.end) + " of " + std::to_string(total) + "): "
                                   : "";
  std::printf("sweep: %s%zu runs (%zu gain set%s), %zu reached, %zu not; %.1f robot-seconds simulated in %.3f s wall "
              "on %u threads: %.0f runs/s, %.0f robot-s/s (%.0f per thread); %s\n",
              part.c_str(), count, sets.size(), sets.size() == 1 ? "" : "s", reached, count - reached, simulated, wall,
              threads, count / wall, simulated / wall, simulated / wall / threads, csv_path.c_str());
  std::fflush(stdout);
  return args.png && !sharded ? drawMaps(args.output, args.mark) : 0;
}
