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

}  // namespace diffbot_experiments
