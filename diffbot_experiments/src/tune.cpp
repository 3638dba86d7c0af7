#include "tune.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>

namespace diffbot_experiments
{
namespace
{

/// Percent of the nearest-rank percentile each objective names [%].
constexpr std::size_t kMedianPercent = 50;
constexpr std::size_t kP95Percent = 95;
constexpr std::size_t kMaxPercent = 100;
constexpr std::size_t kAllPercent = 100;
/// Most significant digits a double has in decimal [-].
constexpr int kMaxDigits = 17;

/// The search's directions in log-gain space (ln K1, ln K2, ln K3): every move of one, two or three
/// gains by one step, in poll order: K1 and K2 together first (the same paths, faster or slower),
/// then one gain, then two, then three.
constexpr std::size_t kDirections = 26;
using Direction = std::array<double, 3>;

std::array<Direction, kDirections> directions()
{
  std::array<Direction, kDirections> out{};
  out[0] = { 1.0, 1.0, 0.0 };
  out[1] = { -1.0, -1.0, 0.0 };
  std::size_t n = 2;
  constexpr std::array<double, 3> kSteps{ 1.0, -1.0, 0.0 };
  for (int moved = 1; moved <= 3; ++moved)
  {
    for (const double a : kSteps)
    {
      for (const double b : kSteps)
      {
        for (const double c : kSteps)
        {
          const Direction d{ a, b, c };
          const int nonzero = (a != 0.0) + (b != 0.0) + (c != 0.0);
          if (nonzero == moved && d != out[0] && d != out[1])
          {
            out[n++] = d;
          }
        }
      }
    }
  }
  return out;
}

std::size_t objectivePercent(TuneObjective objective)
{
  switch (objective)
  {
    case TuneObjective::kMedian:
      return kMedianPercent;
    case TuneObjective::kP95:
      return kP95Percent;
    case TuneObjective::kMax:
      break;
  }
  return kMaxPercent;
}

/// 1-based nearest rank of the `percent` percentile of n values: ceil(percent n / 100), at least 1.
std::size_t nearestRank(std::size_t percent, std::size_t n)
{
  return std::max<std::size_t>(1, (percent * n + kAllPercent - 1) / kAllPercent);
}

/// The nearest-rank percentile of sorted values; NaN when there are none.
double percentile(const std::vector<double>& sorted, std::size_t percent)
{
  return sorted.empty() ? std::numeric_limits<double>::quiet_NaN() : sorted[nearestRank(percent, sorted.size()) - 1];
}

double roundDigits(double value, int digits)
{
  char text[64];
  std::snprintf(text, sizeof(text), "%.*e", digits - 1, value);
  return std::strtod(text, nullptr);
}

diffbot_control::PostureGains roundGains(const diffbot_control::PostureGains& gains, int digits)
{
  return { roundDigits(gains.k1, digits), roundDigits(gains.k2, digits), roundDigits(gains.k3, digits) };
}

using GainKey = std::array<double, 3>;

GainKey keyOf(const diffbot_control::PostureGains& gains)
{
  return { gains.k1, gains.k2, gains.k3 };
}

/// How a candidate ranks: fewer runs not reached first, then less path over the bound (the sum of
/// the excess ratios), then the objective, then the sum of the times; lower is better.
struct Score
{
  std::size_t unreached = std::numeric_limits<std::size_t>::max();
  double excess = std::numeric_limits<double>::infinity();
  double objective = std::numeric_limits<double>::infinity();
  double sum_time = std::numeric_limits<double>::infinity();

  bool feasible() const { return unreached == 0 && excess == 0.0; }

  bool operator<(const Score& other) const
  {
    if (unreached != other.unreached)
    {
      return unreached < other.unreached;
    }
    if (excess != other.excess)
    {
      return excess < other.excess;
    }
    if (objective != other.objective)
    {
      return objective < other.objective;
    }
    return sum_time < other.sum_time;
  }
};

bool overBound(const RunOutcome& outcome, double bound)
{
  return outcome.reached && std::isfinite(outcome.path_ratio) && outcome.path_ratio > bound;
}

bool violates(const RunOutcome& outcome, double bound)
{
  return !outcome.reached || overBound(outcome, bound);
}

/// A candidate evaluated on every run, or screened out (outcomes empty, score the worst).
struct Candidate
{
  diffbot_control::PostureGains gains;
  std::vector<RunOutcome> outcomes;
  GainStats stats;
  Score score;
};

Score scoreOf(const std::vector<RunOutcome>& outcomes, const GainStats& stats, TuneObjective objective, double bound)
{
  Score score;
  score.unreached = static_cast<std::size_t>(
      std::count_if(outcomes.begin(), outcomes.end(), [](const RunOutcome& o) { return !o.reached; }));
  score.excess = 0.0;
  for (const RunOutcome& o : outcomes)
  {
    score.excess += overBound(o, bound) ? o.path_ratio - bound : 0.0;
  }
  const double value = stats.objective(objective);
  score.objective = std::isnan(value) ? std::numeric_limits<double>::infinity() : value;
  score.sum_time = stats.sum_time;
  return score;
}

/// The first stage of a candidate: the `share` of the runs with the longest times of the best gains
/// and the same share with the longest path ratios, ascending.
std::vector<std::size_t> screenIndices(const std::vector<RunOutcome>& best, double share)
{
  const std::size_t n = best.size();
  const std::size_t k = std::min(n, std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(share * n))));
  std::vector<std::size_t> order(n);
  std::vector<char> chosen(n, 0);
  const auto pick = [&](auto key) {
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) > key(b); });
    for (std::size_t i = 0; i < k; ++i)
    {
      chosen[order[i]] = 1;
    }
  };
  pick([&](std::size_t i) { return best[i].reached ? best[i].time_to_reach : 0.0; });
  pick([&](std::size_t i) { return std::isfinite(best[i].path_ratio) ? best[i].path_ratio : 0.0; });
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (chosen[i] != 0)
    {
      out.push_back(i);
    }
  }
  return out;
}

}  // namespace

const char* objectiveName(TuneObjective objective)
{
  switch (objective)
  {
    case TuneObjective::kMedian:
      return "median";
    case TuneObjective::kP95:
      return "p95";
    case TuneObjective::kMax:
      break;
  }
  return "max";
}

std::string parseObjective(const std::string& text, TuneObjective& objective)
{
  for (const TuneObjective o : { TuneObjective::kMedian, TuneObjective::kP95, TuneObjective::kMax })
  {
    if (text == objectiveName(o))
    {
      objective = o;
      return "";
    }
  }
  return "objective '" + text + "' must be median, p95 or max";
}

RunOutcome runOutcome(const BatchRun& run, const BatchResult& result)
{
  RunOutcome outcome;
  outcome.reached = result.error.empty() && result.summary.reached;
  outcome.time_to_reach = result.summary.time_to_reach;
  const double distance = std::hypot(run.goal.x - run.start.x, run.goal.y - run.start.y);
  if (distance >= kMinStraightDistance)
  {
    outcome.path_ratio = result.summary.path_length / distance;
  }
  outcome.started_in_reverse = result.started_in_reverse;
  outcome.limited = result.limited;
  return outcome;
}

double GainStats::objective(TuneObjective which) const
{
  switch (which)
  {
    case TuneObjective::kMedian:
      return median;
    case TuneObjective::kP95:
      return p95;
    case TuneObjective::kMax:
      break;
  }
  return max;
}

GainStats gainStats(const std::vector<RunOutcome>& outcomes)
{
  GainStats stats;
  stats.runs = outcomes.size();
  std::vector<double> times;
  std::size_t reverse = 0;
  std::size_t limited = 0;
  for (const RunOutcome& o : outcomes)
  {
    if (o.reached)
    {
      times.push_back(o.time_to_reach);
      if (std::isfinite(o.path_ratio))
      {
        stats.worst_path_ratio = std::max(stats.worst_path_ratio, o.path_ratio);
      }
    }
    reverse += o.started_in_reverse ? 1 : 0;
    limited += o.limited ? 1 : 0;
  }
  stats.reached = times.size();
  std::sort(times.begin(), times.end());
  stats.median = percentile(times, kMedianPercent);
  stats.p95 = percentile(times, kP95Percent);
  stats.max = percentile(times, kMaxPercent);
  stats.sum_time = std::accumulate(times.begin(), times.end(), 0.0);
  if (!outcomes.empty())
  {
    stats.reverse_share = static_cast<double>(reverse) / static_cast<double>(outcomes.size());
    stats.limited_share = static_cast<double>(limited) / static_cast<double>(outcomes.size());
  }
  return stats;
}

TuneEvaluate engineEvaluator(const EngineConfig& config, const std::vector<BatchRun>& runs, unsigned threads)
{
  const auto shared = std::make_shared<const std::vector<BatchRun>>(runs);
  return [config, shared, threads](const diffbot_control::PostureGains& gains, const std::vector<std::size_t>& indices) {
    EngineConfig with_gains = config;
    with_gains.controller.gains = gains;
    std::vector<BatchRun> chosen;
    chosen.reserve(indices.size());
    for (const std::size_t i : indices)
    {
      chosen.push_back((*shared)[i]);
    }
    const std::vector<BatchResult> results = runBatch(with_gains, chosen, threads);
    std::vector<RunOutcome> outcomes;
    outcomes.reserve(results.size());
    for (std::size_t i = 0; i < results.size(); ++i)
    {
      outcomes.push_back(runOutcome(chosen[i], results[i]));
    }
    return outcomes;
  };
}

std::string TuneSettings::validate() const
{
  if (!(std::isnan(max_path_ratio) || (std::isfinite(max_path_ratio) && max_path_ratio >= 1.0)))
  {
    return "max_path_ratio " + formatNumber(max_path_ratio) + " must be finite and >= 1 (or NaN: the start's worst)";
  }
  if (!(std::isfinite(initial_step) && initial_step > 0.0))
  {
    return "initial_step " + formatNumber(initial_step) + " must be finite and > 0";
  }
  if (max_evaluations < 1)
  {
    return "max_evaluations must be at least 1";
  }
  if (!(budget > 0.0))
  {
    return "budget " + formatNumber(budget) + " must be > 0 grids";
  }
  if (significant_digits < 1 || significant_digits > kMaxDigits)
  {
    return "significant_digits " + std::to_string(significant_digits) + " must be from 1 to 17";
  }
  return "";
}

TuneResult tuneGains(const diffbot_control::PostureGains& start, std::size_t run_count, const TuneEvaluate& evaluate_runs,
                     const TuneSettings& settings, const TuneProgress& progress)
{
  TuneResult result;
  result.error = settings.validate();
  if (result.error.empty())
  {
    result.error = start.validate();
  }
  if (result.error.empty() && run_count == 0)
  {
    result.error = "no runs to tune on";
  }
  if (result.error.empty() && !evaluate_runs)
  {
    result.error = "no evaluation";
  }
  if (!result.error.empty())
  {
    return result;
  }
  const auto evaluate = [&](const diffbot_control::PostureGains& gains, const std::vector<std::size_t>& indices) {
    result.runs_evaluated += indices.size();
    return evaluate_runs(gains, indices);
  };
  const double max_runs = settings.budget * static_cast<double>(run_count);
  const auto budgetLeft = [&] {
    return result.evaluations < settings.max_evaluations && static_cast<double>(result.runs_evaluated) < max_runs;
  };
  std::vector<std::size_t> all(run_count);
  std::iota(all.begin(), all.end(), 0);
  const auto report = [&](double best_objective) {
    if (progress)
    {
      progress(result.evaluations, result.runs_evaluated, best_objective);
    }
  };

  Candidate best;
  best.gains = roundGains(start, settings.significant_digits);
  best.outcomes = evaluate(best.gains, all);
  best.stats = gainStats(best.outcomes);
  ++result.evaluations;
  ++result.full_evaluations;
  const double bound = std::isnan(settings.max_path_ratio) ? best.stats.worst_path_ratio : settings.max_path_ratio;
  best.score = scoreOf(best.outcomes, best.stats, settings.objective, bound);
  result.start = best.gains;
  result.start_stats = best.stats;
  result.max_path_ratio = bound;
  report(best.score.feasible() ? best.score.objective : std::numeric_limits<double>::quiet_NaN());

  const std::size_t rank = nearestRank(objectivePercent(settings.objective), run_count);
  std::map<GainKey, Score> seen{ { keyOf(best.gains), best.score } };

  // A candidate evaluated, screened against the best first when the best is feasible.
  const auto assess = [&](const diffbot_control::PostureGains& gains) {
    Candidate c;
    c.gains = gains;
    std::vector<RunOutcome> outcomes(run_count);
    std::vector<char> done(run_count, 0);
    if (best.score.feasible())
    {
      const std::vector<std::size_t> screen = screenIndices(best.outcomes, kTuneScreenShare);
      const std::vector<RunOutcome> first = evaluate(gains, screen);
      std::size_t above = 0;
      for (std::size_t j = 0; j < screen.size(); ++j)
      {
        if (violates(first[j], bound))
        {
          return c;  // infeasible: worse than the feasible best
        }
        above += first[j].time_to_reach > best.score.objective ? 1 : 0;
        outcomes[screen[j]] = first[j];
        done[screen[j]] = 1;
      }
      // At least n - rank + 1 times above the best's statistic: at most rank - 1 are at or below it,
      // so the rank-th is above it.
      if (above >= run_count - rank + 1)
      {
        return c;
      }
    }
    std::vector<std::size_t> rest;
    for (std::size_t i = 0; i < run_count; ++i)
    {
      if (done[i] == 0)
      {
        rest.push_back(i);
      }
    }
    const std::vector<RunOutcome> second = evaluate(gains, rest);
    for (std::size_t j = 0; j < rest.size(); ++j)
    {
      outcomes[rest[j]] = second[j];
    }
    c.outcomes = std::move(outcomes);
    c.stats = gainStats(c.outcomes);
    c.score = scoreOf(c.outcomes, c.stats, settings.objective, bound);
    ++result.full_evaluations;
    return c;
  };

  const std::array<Direction, kDirections> kDirection = directions();
  double step = settings.initial_step;
  unsigned halvings = 0;
  std::size_t first_direction = 0;
  bool budget_left = budgetLeft();
  while (budget_left)
  {
    bool improved = false;
    for (std::size_t j = 0; j < kDirections && budget_left && !improved; ++j)
    {
      // The last direction that improved first, then the others in their fixed order.
      const std::size_t d = j == 0 ? first_direction : (j <= first_direction ? j - 1 : j);
      const diffbot_control::PostureGains gains = roundGains(
          { std::exp(std::log(best.gains.k1) + step * kDirection[d][0]),
            std::exp(std::log(best.gains.k2) + step * kDirection[d][1]),
            std::exp(std::log(best.gains.k3) + step * kDirection[d][2]) },
          settings.significant_digits);
      if (seen.count(keyOf(gains)) != 0 || !gains.validate().empty())
      {
        continue;  // evaluated before (no better than the best then, so not now), or rounded to 0
      }
      Candidate c = assess(gains);
      ++result.evaluations;
      seen.emplace(keyOf(gains), c.score);
      if (c.score < best.score)
      {
        best = std::move(c);
        first_direction = d;
        improved = true;
      }
      report(best.score.feasible() ? best.score.objective : std::numeric_limits<double>::quiet_NaN());
      budget_left = budgetLeft();
    }
    if (!improved && budget_left)
    {
      if (halvings == settings.refinements)
      {
        break;
      }
      step /= 2.0;
      ++halvings;
    }
  }
  result.best = best.gains;
  result.best_stats = best.stats;
  result.feasible = best.score.feasible();
  return result;
}

std::string formatYamlDouble(double value)
{
  std::string text = formatNumber(value);
  if (!std::isfinite(value) || text.find('.') != std::string::npos)
  {
    return text;
  }
  const std::size_t exponent = text.find_first_of("eE");
  text.insert(exponent == std::string::npos ? text.size() : exponent, ".0");
  return text;
}

std::string tunedControllerYaml(const std::string& controller_yaml, const diffbot_control::PostureGains& gains,
                                const std::string& comment, std::string& text)
{
  const std::array<std::pair<const char*, double>, 3> keys{ {
      { "K1", gains.k1 }, { "K2", gains.k2 }, { "K3", gains.k3 } } };
  std::array<bool, 3> found{ false, false, false };
  std::istringstream in(controller_yaml);
  std::string out = "# " + comment + "\n";
  std::string line;
  while (std::getline(in, line))
  {
    for (std::size_t k = 0; k < keys.size(); ++k)
    {
      const std::string key = keys[k].first;
      const std::size_t colon = line.find(':');
      if (found[k] || line.compare(0, key.size(), key) != 0 || colon == std::string::npos ||
          line.find_first_not_of(' ', key.size()) != colon)
      {
        continue;
      }
      // Keep the comment in its column when the new value fits before it.
      const std::size_t hash = line.find(" #", colon);
      const std::string value = line.substr(0, colon + 1) + " " + formatYamlDouble(keys[k].second);
      std::string replaced = value;
      if (hash != std::string::npos)
      {
        replaced += value.size() < hash ? std::string(hash - value.size(), ' ') : std::string();
        replaced += line.substr(hash);
      }
      line = replaced;
      found[k] = true;
    }
    out += line + "\n";
  }
  for (std::size_t k = 0; k < keys.size(); ++k)
  {
    if (!found[k])
    {
      return std::string("the controller file has no top-level ") + keys[k].first + " line to replace";
    }
  }
  text = out;
  return "";
}

std::string formatTuneTable(const std::vector<TuneTableRow>& rows)
{
  std::string out =
      "| gain set | K1 [1/s] | K2 [1/s] | K3 [-] | reached | median [s] | p95 [s] | max [s] | worst path ratio [-] | "
      "started in reverse | held by the limit |\n"
      "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const TuneTableRow& row : rows)
  {
    char line[512];
    const GainStats& s = row.stats;
    std::snprintf(line, sizeof(line), "| %s | %s | %s | %s | %zu / %zu | %.3f | %.3f | %.3f | %.3f | %.1f %% | %.1f %% |\n",
                  row.name.c_str(), formatNumber(row.gains.k1).c_str(), formatNumber(row.gains.k2).c_str(),
                  formatNumber(row.gains.k3).c_str(), s.reached, s.runs, s.median, s.p95, s.max, s.worst_path_ratio,
                  100.0 * s.reverse_share, 100.0 * s.limited_share);
    out += line;
  }
  return out;
}

}  // namespace diffbot_experiments
