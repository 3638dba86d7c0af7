#pragma once

// tune: a deterministic search for the posture law's gains K1, K2, K3 (all > 0) that minimise a
// statistic of the time to reach over a sweep's starts, subject to every start reached and the
// path no longer than a bound times the straight distance. ROS-free; the CLI is src/tune_main.cpp
// (rosrun diffbot_experiments tune), the evaluation the batch engine (batch_engine.h) over the runs
// of a grid (sweep.h). See docs/TUNE.md.
//
// The search: a pattern search in log-gain space from the given gains. Its 26 directions move one,
// two or all three gains by a step (a factor exp(+-step)), in a fixed order: K1 and K2 up together
// (the same paths, faster), down together, then each gain alone, then two, then three (the path
// bound often admits only a move of two at once, e.g. faster with a smaller K3). The first
// direction that improves is taken and polled first again; when none improves the step is halved,
// until `refinements` halvings or until the budget (of runs simulated, or of candidates) is spent.
// Every candidate's gains are rounded to `significant_digits` digits (so tuned.yaml holds short
// numbers that read back as the gains evaluated) and each gain set is evaluated at most once. No
// random numbers and no clock: the same problem gives the same gains on any number of threads.
//
// A candidate is evaluated in two stages: first the runs that are hardest for the current best
// gains (the longest times and the longest path ratios); when these already show that it cannot
// beat the best (a start not reached, a path over the bound, or enough times above the best's
// statistic), the rest is not run. Such a candidate would have lost anyway, so this changes only
// the time taken (and with it how far a budget of runs reaches).

#include "diffbot_experiments/batch_engine.h"
#include <diffbot_control/posture_law.h>

#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace diffbot_experiments
{

/// \brief The statistic of time to reach that the search minimises (nearest-rank percentiles).
enum class TuneObjective
{
  kMedian,  ///< the 50th percentile
  kP95,     ///< the 95th percentile
  kMax,     ///< the largest
};

/// \brief "median", "p95" or "max".
const char* objectiveName(TuneObjective objective);

/**
 * \brief Reads an objective's name ("median", "p95", "max").
 * \param[out] objective set only on success
 * \return empty on success, otherwise one line naming the text and the choices
 */
std::string parseObjective(const std::string& text, TuneObjective& objective);

/// A start closer to its goal than this has no path ratio (its straight distance is zero) [m].
constexpr double kMinStraightDistance = 1e-9;

/// \brief One run as the search sees it.
struct RunOutcome
{
  bool reached = false;                ///< the goal was reached within the run's time limit
  double time_to_reach = 0.0;          ///< [s, sim time]; ignored when not reached
  /// Path length over the straight distance from start to goal [-]; NaN for a start on its goal.
  double path_ratio = std::numeric_limits<double>::quiet_NaN();
  bool started_in_reverse = false;     ///< the first command backed up (v < 0)
  bool limited = false;                ///< a command was scaled by the wheel-speed (velocity) limits
};

/// \brief The outcome of a batch engine run (path ratio from the run's start and goal).
RunOutcome runOutcome(const BatchRun& run, const BatchResult& result);

/// \brief What the runs of one gain set give.
struct GainStats
{
  std::size_t runs = 0;            ///< runs evaluated [-]
  std::size_t reached = 0;         ///< runs that reached their goal [-]
  double median = 0.0;             ///< median time to reach of the reached runs [s]; NaN when none
  double p95 = 0.0;                ///< 95th percentile of the same [s]; NaN when none
  double max = 0.0;                ///< the largest of the same [s]; NaN when none
  double sum_time = 0.0;           ///< sum of the same (the tie-breaker of the search) [s]
  double worst_path_ratio = 0.0;   ///< largest path ratio of the reached runs [-]; 0 when none has one
  double reverse_share = 0.0;      ///< share of the runs whose first command backed up [-]
  double limited_share = 0.0;      ///< share of the runs with a command scaled by the limits [-]

  /// \brief The statistic `objective` names [s].
  double objective(TuneObjective objective) const;
};

/// \brief The statistics of a gain set's runs (percentiles by nearest rank).
GainStats gainStats(const std::vector<RunOutcome>& outcomes);

/**
 * \brief Evaluates the gains on some of the problem's runs.
 * \param gains K1 [1/s], K2 [1/s], K3 [-], all > 0
 * \param indices which runs (ascending, each < the problem's run count)
 * \return one outcome per index, in the order of `indices`
 */
using TuneEvaluate =
    std::function<std::vector<RunOutcome>(const diffbot_control::PostureGains& gains, const std::vector<std::size_t>& indices)>;

/// \brief The batch engine as a TuneEvaluate: `config` with the gains replaced, over `runs`, on `threads` threads.
TuneEvaluate engineEvaluator(const EngineConfig& config, const std::vector<BatchRun>& runs, unsigned threads);

/// Starting step of the search in log-gain space: a factor of 2^(1/4), 19 % [-]. Larger first steps
/// are wasted where the path bound is tight: on the shipped robots every move by a factor 2 or
/// sqrt(2) breaks it.
constexpr double kDefaultTuneStep = 0.17328679513998633;
/// Halvings of the step before the search ends: the last factor is 2^(1/8), 9 % [-].
constexpr unsigned kDefaultTuneRefinements = 1;
/// Evaluations of candidate gains at the most (the starting gains included) [-].
constexpr std::size_t kDefaultTuneEvaluations = 1000;
/// Runs simulated at most, in whole grids (a screened-out candidate costs a tenth of one) [-]: the
/// search's time, about 1 s a grid of 5000 starts on two cores, 25 s for the default grid.
constexpr double kDefaultTuneBudget = 24.0;
/// Significant digits of the candidates' gains [-].
constexpr int kDefaultTuneDigits = 3;
/// Share of the runs in the first stage of a candidate's evaluation, by time and by path ratio each [-].
constexpr double kTuneScreenShare = 0.05;

/// \brief How the search runs.
struct TuneSettings
{
  TuneObjective objective = TuneObjective::kP95;  ///< what is minimised
  /// The bound on every reached run's path ratio [-]; NaN: the starting gains' worst ratio.
  double max_path_ratio = std::numeric_limits<double>::quiet_NaN();
  double initial_step = kDefaultTuneStep;              ///< [-], natural log of the first factor, > 0
  unsigned refinements = kDefaultTuneRefinements;      ///< halvings of the step [-]
  std::size_t max_evaluations = kDefaultTuneEvaluations;  ///< candidates evaluated at the most, >= 1 [-]
  /// Runs simulated at most, in whole grids of the problem's runs [-], > 0; infinity: no bound. A
  /// search stops before the candidate that would start beyond it.
  double budget = kDefaultTuneBudget;
  int significant_digits = kDefaultTuneDigits;         ///< of every candidate gain, 1 to 17 [-]

  /// \brief Empty when valid, otherwise one line naming the field and its value.
  std::string validate() const;
};

/**
 * \brief Told after each candidate evaluation (main thread).
 * \param evaluations candidates evaluated so far [-]
 * \param runs runs simulated so far [-]
 * \param best_objective the best feasible statistic so far [s]; NaN while none is feasible
 */
using TuneProgress = std::function<void(std::size_t evaluations, std::size_t runs, double best_objective)>;

/// \brief The outcome of a search.
struct TuneResult
{
  std::string error;                        ///< empty on success; otherwise why there is no result
  diffbot_control::PostureGains start;      ///< the starting gains (rounded as every candidate)
  diffbot_control::PostureGains best;       ///< the best gains found [1/s, 1/s, -]
  GainStats start_stats;                    ///< the starting gains' runs, all of them
  GainStats best_stats;                     ///< the best gains' runs, all of them
  double max_path_ratio = 0.0;              ///< the bound the search kept [-]
  /// The best reaches every start within the bound (false: not even the best one does).
  bool feasible = false;
  std::size_t evaluations = 0;              ///< candidates evaluated [-]
  std::size_t full_evaluations = 0;         ///< ... of them on every run (the others screened out) [-]
  std::size_t runs_evaluated = 0;           ///< runs simulated, all candidates together [-]
};

/**
 * \brief Searches the gains (see the header comment).
 * \param start the starting gains, all > 0 (e.g. the shipped ones)
 * \param run_count the problem's runs [-], >= 1
 * \param evaluate the evaluation of gains on runs
 * \param settings how the search runs
 * \param progress told after each evaluation (may be empty)
 * \return the result; result.error set when the input is invalid
 */
TuneResult tuneGains(const diffbot_control::PostureGains& start, std::size_t run_count, const TuneEvaluate& evaluate,
                     const TuneSettings& settings, const TuneProgress& progress = {});

/**
 * \brief A number as YAML text that rosparam (YAML 1.1) and yaml-cpp both read as this double:
 *        the shortest round-trip text, with ".0" where it has no point ("2.0", "2.0e-05").
 */
std::string formatYamlDouble(double value);

/**
 * \brief The controller's YAML with the values of its top-level K1, K2, K3 lines replaced (their
 *        comments and every other line kept), after a comment line on top.
 * \param controller_yaml the text of the --controller file (posture_controller.yaml's form)
 * \param gains the new gains
 * \param comment the first line's text (without "# ")
 * \param[out] text set only on success
 * \return empty on success, otherwise one line naming the key that is missing
 */
std::string tunedControllerYaml(const std::string& controller_yaml, const diffbot_control::PostureGains& gains,
                                const std::string& comment, std::string& text);

/// \brief A gain set's row of the comparison table.
struct TuneTableRow
{
  std::string name;                     ///< "shipped", "tuned"
  diffbot_control::PostureGains gains;  ///< its gains
  GainStats stats;                      ///< its runs
};

/// \brief The comparison table in Markdown (a header, a rule and one line per row, each ending in '\n').
std::string formatTuneTable(const std::vector<TuneTableRow>& rows);

}  // namespace diffbot_experiments
