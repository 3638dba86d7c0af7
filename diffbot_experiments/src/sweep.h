#pragma once

// The sweep: starts on a grid of positions x headings around a goal, for one or more gain sets, run
// by the batch engine (batch_engine.h); one CSV row per run. ROS-free; the CLI is src/sweep_main.cpp
// (rosrun diffbot_experiments sweep), the maps scripts/plot_sweep.py.
//
// The grid file (YAML), e.g. config/sweeps/default.yaml:
//   goal: {x: 0.0, y: 0.0, yaw: 0.0}          # the goal posture in odom [m, m, rad]
//   x: {min: -0.5, max: 0.5, count: 41}       # start offsets from the goal along odom x [m]
//   y: [-0.1, 0.0, 0.1]                       # ... or a list of values [m]
//   yaw: {count: 8}                           # start headings: count evenly over (-pi, pi] [rad]
//                                             # ({min, max, count} or a list as well)
//   time_limit: 30.0                          # per run, from its first controller tick [s, sim time]
//   gains:                                    # optional: gain sets (default: the configuration's)
//     - {name: paper, K1: 2.0, K2: 6.0, K3: 2.0}

#include "diffbot_experiments/batch_engine.h"
#include "diffbot_experiments/scenario.h"
#include <diffbot_control/posture_law.h>

#include <cstddef>
#include <string>
#include <vector>

namespace diffbot_experiments
{

/// Most runs a grid may have (all gain sets together) [-]: beyond it is a typo, not a sweep.
constexpr std::size_t kMaxSweepRuns = 2000000;

/// \brief One gain set of a sweep.
struct GainSet
{
  std::string name;                     ///< letters, digits, '_' or '-'; names its maps
  diffbot_control::PostureGains gains;  ///< K1 [1/s], K2 [1/s], K3 [-]
};

/// \brief A sweep: the grid of starts around one goal, or the goals of a scenario; the gain sets.
struct SweepSpec
{
  Pose2D goal;                  ///< the goal of every grid run [m, m, rad]
  std::vector<double> xs;       ///< start offsets from the goal along odom x [m]
  std::vector<double> ys;       ///< start offsets from the goal along odom y [m]
  std::vector<double> yaws;     ///< start headings [rad], each wrapped to (-pi, pi]
  double time_limit = 0.0;      ///< per run [s, sim time]
  /// The gain sets; empty: the configuration's gains alone (named "config").
  std::vector<GainSet> gain_sets;
  /// Instead of a grid: the scenario's goals, each from its start (see sweepOfScenario()).
  std::vector<BatchRun> scenario_runs;

  /// \brief Runs of one gain set: x varies slowest, then y, then yaw; or the scenario's runs.
  std::vector<BatchRun> runs() const;
  /// \brief The gain sets the sweep runs: gain_sets, or one named "config" with `config_gains`.
  std::vector<GainSet> gainSetsOr(const diffbot_control::PostureGains& config_gains) const;
};

/**
 * \brief Reads a grid file's text (see the header comment).
 * \param yaml_text the YAML
 * \param[out] spec set only on success
 * \return empty on success, otherwise one line naming the key and the problem
 */
std::string parseSweepSpec(const std::string& yaml_text, SweepSpec& spec);

/**
 * \brief Reads a grid file.
 * \param path the file
 * \param[out] spec set only on success
 * \return empty on success, otherwise one line starting with the path
 */
std::string loadSweepSpec(const std::string& path, SweepSpec& spec);

/**
 * \brief The sweep of a scenario (e.g. config/four_points.yaml, Fig. 6): each goal once from the
 *        scenario's start, with its own time limit.
 */
SweepSpec sweepOfScenario(const Scenario& scenario);

/// \brief Header of the sweep CSV: the gain set, then the batch engine's columns (kBatchCsvHeader).
std::string sweepCsvHeader();

/// \brief One sweep CSV row (without the newline).
std::string formatSweepRow(const GainSet& set, const BatchRun& run, const BatchResult& result);

/// \brief Header of the paths CSV: gain set, run, then the runner's t, x, y, phi, v, omega.
constexpr const char* kSweepPathsHeader = "gain_set,run,t,x,y,phi,v,omega";

/// \brief The rows of a run's kept path (BatchResult::path), each ending in '\n'.
std::string formatSweepPath(const GainSet& set, const BatchRun& run, const BatchResult& result);

// ---- shards: a sweep split into N parts, run apart (sweep --shard K/N), merged (sweep merge) ------
//
// The sweep's runs in CSV order (gain set slowest, then the grid's order, see SweepSpec::runs()) are
// cut into N contiguous blocks, shard K (1-based) holding runs [floor((K-1) T / N), floor(K T / N)) of
// the T runs: fixed by K, N and the grid alone, not by threads or hosts. With N > T some shards are
// empty (header only), so a job array sized apart from the grid still merges.
//
// A shard's file, <output>/shard_<K>_of_<N>.csv: one metadata line, then the sweep CSV of its runs:
//   # diffbot_experiments sweep shard K/N runs BEGIN-END of T paths 0|1 fingerprint <16 hex digits>
//   gain_set,K1,K2,K3,run,...                   (sweepCsvHeader())
//   <END - BEGIN rows>
// BEGIN-END is the half-open range of the shard's runs in the whole sweep's order; paths 1: the
// shard's paths are in shard_<K>_of_<N>_paths.csv (kSweepPathsHeader, then the rows). The
// fingerprint (sweepFingerprint()) is of the runs, the gain sets and the robot and controller files:
// shards of different sweeps do not merge.

/// Most shards a sweep may be cut into [-] (as many as it may have runs).
constexpr std::size_t kMaxShards = kMaxSweepRuns;

/// \brief What a shard file's first line says (see above).
struct ShardHeader
{
  std::size_t index = 0;   ///< K, 1-based [-]
  std::size_t count = 0;   ///< N [-]
  std::size_t begin = 0;   ///< first run of the shard in the whole sweep's order, 0-based [-]
  std::size_t end = 0;     ///< one past its last run [-]
  std::size_t total = 0;   ///< runs of the whole sweep, all gain sets [-]
  bool paths = false;      ///< the shard's paths file is there (sweep --paths)
  std::string fingerprint; ///< sweepFingerprint() of the sweep
};

/// \brief A contiguous range of runs [begin, end) in the whole sweep's order [-].
struct RunRange
{
  std::size_t begin = 0;  ///< first run [-]
  std::size_t end = 0;    ///< one past the last run [-]
};

/**
 * \brief Parses the value of --shard: "K/N", whole numbers, 1 <= K <= N <= kMaxShards.
 * \param text e.g. "2/3"
 * \param[out] index K, set only on success
 * \param[out] count N, set only on success
 * \return empty on success, otherwise one line quoting the text
 */
std::string parseShardArg(const std::string& text, std::size_t& index, std::size_t& count);

/**
 * \brief The runs of shard `index` (1-based) of `count` of a sweep of `total` runs: the contiguous
 *        block [floor((index-1) total / count), floor(index total / count)); empty when count > total
 *        leaves it none. Needs 1 <= index <= count.
 */
RunRange shardRange(std::size_t index, std::size_t count, std::size_t total);

/**
 * \brief The fingerprint of a sweep: 16 hex digits of a 64-bit FNV-1a hash of every run (name,
 *        start, goal, time limit), every gain set (name, K1, K2, K3) and the texts of the robot and
 *        controller files, in order. Not of the threads, the host or the paths (--paths).
 * \param runs the runs of one gain set (SweepSpec::runs())
 * \param sets the gain sets (SweepSpec::gainSetsOr())
 * \param config_texts the configuration files' texts, in load order
 */
std::string sweepFingerprint(const std::vector<BatchRun>& runs, const std::vector<GainSet>& sets,
                             const std::vector<std::string>& config_texts);

/// \brief A shard's file name: "shard_<index>_of_<count>.csv".
std::string shardFileName(std::size_t index, std::size_t count);

/// \brief A shard's paths file name: "shard_<index>_of_<count>_paths.csv".
std::string shardPathsFileName(std::size_t index, std::size_t count);

/// \brief True for a name shardFileName() makes (of some K and N), not for its paths file.
bool isShardFileName(const std::string& name);

/// \brief A shard file's first line (without the newline).
std::string formatShardHeader(const ShardHeader& header);

/**
 * \brief Reads a shard file's first line, strictly: it must be exactly what formatShardHeader()
 *        writes, with 1 <= K <= N and BEGIN-END = shardRange(K, N, T).
 * \param line the line, without the newline
 * \param[out] header set only on success
 * \return empty on success, otherwise one line saying what is wrong
 */
std::string parseShardHeader(const std::string& line, ShardHeader& header);

/// \brief One shard as merge reads it.
struct ShardFile
{
  std::string source;  ///< its path, naming it in errors
  std::string text;    ///< the whole shard file
  std::string paths;   ///< the whole paths file (when the header says paths 1), else empty
};

/// \brief A whole sweep, merged from its shards.
struct MergedSweep
{
  std::string csv;            ///< sweep.csv, byte-identical to the unsharded sweep's
  std::string paths;          ///< paths.csv when the shards kept paths, else empty
  std::size_t runs = 0;       ///< rows of csv [-]
  std::size_t reached = 0;    ///< of them, reached [-]
  std::size_t gain_sets = 0;  ///< distinct gain sets among the rows [-]
  std::size_t shards = 0;     ///< N [-]
};

/**
 * \brief Checks the shards of one sweep and joins them: every K of 1..N exactly once, the same N,
 *        T, paths flag and fingerprint, each with the sweep CSV header and its range's row count.
 * \param shards the shard files, in any order
 * \param[out] merged set only on success
 * \return empty on success, otherwise one line naming the shard file(s) and the problem
 */
std::string mergeShards(const std::vector<ShardFile>& shards, MergedSweep& merged);

}  // namespace diffbot_experiments
