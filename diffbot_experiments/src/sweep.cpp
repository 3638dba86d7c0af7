#include "sweep.h"

#include <diffbot_msgs/planar.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "yaml_fields.h"

namespace diffbot_experiments
{
namespace
{
using yaml_fields::checkKeys;
using yaml_fields::readNumber;

/// Most values one axis of a grid may have [-].
constexpr int kMaxAxisCount = 10000;
/// The name of the configuration's own gains when the grid gives no gain sets [-].
constexpr const char* kConfigGainSet = "config";

/**
 * Reads one axis: a list of numbers, or {min, max, count} (count values from min to max, both
 * included; count 1 is min alone), or for a heading axis {count} alone (count headings evenly over
 * (-pi, pi], 0 among them when count is even).
 */
/// Largest heading magnitude a grid takes [rad]: beyond a full turn each way the number is surely in
/// degrees, a common slip (90 for a quarter turn).
constexpr double kMaxHeadingMagnitude = 2.0 * M_PI;

/// Empty when |yaw| <= kMaxHeadingMagnitude; otherwise the error naming `where`, with the hint.
std::string checkHeading(double yaw, const std::string& where)
{
  if (std::abs(yaw) <= kMaxHeadingMagnitude)
  {
    return "";
  }
  std::ostringstream text;  // the hint to 6 digits: 1.5708, not every digit of the double
  text << where << " = " << formatNumber(yaw) << " is outside [-2 pi, 2 pi]: headings are radians ("
       << formatNumber(yaw) << " degrees would be " << yaw * M_PI / 180.0 << ")";
  return text.str();
}

std::string readAxis(const YAML::Node& root, const std::string& key, bool heading, std::vector<double>& values)
{
  const YAML::Node node = root[key];
  values.clear();
  if (!node)
  {
    return "grid: missing key '" + key + "'";
  }
  if (node.IsSequence())
  {
    if (node.size() == 0 || node.size() > static_cast<size_t>(kMaxAxisCount))
    {
      return "grid: '" + key + "' must list 1 to " + std::to_string(kMaxAxisCount) + " values";
    }
    for (size_t i = 0; i < node.size(); ++i)
    {
      double value = 0.0;
      const std::string error =
          yaml_fields::readScalarNumber(node[i], "grid: " + key + "[" + std::to_string(i) + "]", value);
      if (!error.empty())
      {
        return error;
      }
      values.push_back(value);
    }
    return "";
  }
  if (!node.IsMap())
  {
    return "grid: '" + key + "' must be a list of numbers or a map {min, max, count}";
  }
  const std::string where = "grid: " + key;
  std::string error = checkKeys(node, { "min", "max", "count" }, where);
  double count = 0.0;
  if (error.empty())
  {
    error = readNumber(node, "count", where, count);
  }
  if (error.empty() && (count < 1.0 || count > kMaxAxisCount || count != std::floor(count)))
  {
    std::ostringstream text;
    text << where << ": count = " << count << " must be a whole number from 1 to " << kMaxAxisCount;
    error = text.str();
  }
  if (!error.empty())
  {
    return error;
  }
  const int n = static_cast<int>(count);
  if (heading && !node["min"] && !node["max"])
  {
    for (int k = 0; k < n; ++k)
    {
      values.push_back(diffbot_msgs::planar::wrapAngle(-M_PI + (k + 1) * (2.0 * M_PI / n)));
    }
    return "";
  }
  double min = 0.0;
  double max = 0.0;
  error = readNumber(node, "min", where, min);
  if (error.empty())
  {
    error = readNumber(node, "max", where, max);
  }
  if (error.empty() && max < min)
  {
    error = where + ": max = " + formatNumber(max) + " is below min = " + formatNumber(min);
  }
  if (error.empty() && n == 1 && max != min)
  {
    error = where + ": count 1 needs min = max";
  }
  if (!error.empty())
  {
    return error;
  }
  for (int k = 0; k < n; ++k)
  {
    // Both ends exact; the values between as min + k (max - min) / (n - 1).
    values.push_back(k == n - 1 ? max : min + k * ((max - min) / std::max(1, n - 1)));
  }
  return "";
}

std::string readGainSets(const YAML::Node& root, std::vector<GainSet>& sets)
{
  sets.clear();
  const YAML::Node node = root["gains"];
  if (!node)
  {
    return "";
  }
  if (!node.IsSequence() || node.size() == 0)
  {
    return "grid: 'gains' must be a non-empty list of {name, K1, K2, K3}";
  }
  std::set<std::string> names;
  for (size_t i = 0; i < node.size(); ++i)
  {
    std::string where = "grid: gains[" + std::to_string(i) + "]";
    const YAML::Node item = node[i];
    if (!item.IsMap())
    {
      return where + ": must be a map {name, K1, K2, K3}";
    }
    std::string error = checkKeys(item, { "name", "K1", "K2", "K3" }, where);
    if (!error.empty())
    {
      return error;
    }
    GainSet set;
    if (!item["name"] || !item["name"].IsScalar() || !yaml_fields::isValidGoalName(item["name"].Scalar()))
    {
      return where + ": 'name' must be non-empty letters, digits, '_' or '-'";
    }
    set.name = item["name"].Scalar();
    if (!names.insert(set.name).second)
    {
      return where + ": duplicate name '" + set.name + "'";
    }
    where += " (" + set.name + ")";
    error = readNumber(item, "K1", where, set.gains.k1);
    if (error.empty())
    {
      error = readNumber(item, "K2", where, set.gains.k2);
    }
    if (error.empty())
    {
      error = readNumber(item, "K3", where, set.gains.k3);
    }
    if (error.empty())
    {
      const std::string invalid = set.gains.validate();
      if (!invalid.empty())
      {
        error = where + ": " + invalid;
      }
    }
    if (!error.empty())
    {
      return error;
    }
    sets.push_back(set);
  }
  return "";
}

std::string runName(size_t ix, size_t iy, size_t iyaw)
{
  return "x" + std::to_string(ix) + "_y" + std::to_string(iy) + "_h" + std::to_string(iyaw);
}

}  // namespace

std::vector<BatchRun> SweepSpec::runs() const
{
  if (!scenario_runs.empty())
  {
    return scenario_runs;
  }
  std::vector<BatchRun> out;
  out.reserve(xs.size() * ys.size() * yaws.size());
  for (size_t ix = 0; ix < xs.size(); ++ix)
  {
    for (size_t iy = 0; iy < ys.size(); ++iy)
    {
      for (size_t iyaw = 0; iyaw < yaws.size(); ++iyaw)
      {
        BatchRun run;
        run.name = runName(ix, iy, iyaw);
        run.start = { goal.x + xs[ix], goal.y + ys[iy], yaws[iyaw] };
        run.goal = goal;
        run.time_limit = time_limit;
        out.push_back(run);
      }
    }
  }
  return out;
}

std::vector<GainSet> SweepSpec::gainSetsOr(const diffbot_control::PostureGains& config_gains) const
{
  if (!gain_sets.empty())
  {
    return gain_sets;
  }
  return { GainSet{ kConfigGainSet, config_gains } };
}

std::string parseSweepSpec(const std::string& yaml_text, SweepSpec& spec)
{
  YAML::Node root;
  std::string error = yaml_fields::parseYamlMap(
      yaml_text, root, "the grid must be a map with keys goal, x, y, yaw, time_limit (and optionally gains)");
  if (error.empty())
  {
    error = checkKeys(root, { "goal", "x", "y", "yaw", "time_limit", "gains" }, "grid");
  }
  SweepSpec parsed;
  const YAML::Node goal = root["goal"];
  if (error.empty() && (!goal || !goal.IsMap()))
  {
    error = "grid: missing map 'goal' {x, y, yaw}";
  }
  if (error.empty())
  {
    error = checkKeys(goal, { "x", "y", "yaw" }, "grid: goal");
  }
  if (error.empty())
  {
    error = yaml_fields::readPose(goal, "grid: goal", parsed.goal);
  }
  if (error.empty())
  {
    error = readAxis(root, "x", false, parsed.xs);
  }
  if (error.empty())
  {
    error = readAxis(root, "y", false, parsed.ys);
  }
  if (error.empty())
  {
    error = checkHeading(parsed.goal.yaw, "grid: goal.yaw");
  }
  if (error.empty())
  {
    error = readAxis(root, "yaw", true, parsed.yaws);
  }
  for (size_t i = 0; error.empty() && i < parsed.yaws.size(); ++i)
  {
    error = checkHeading(parsed.yaws[i], "grid: yaw (value " + std::to_string(i + 1) + " of " +
                                             std::to_string(parsed.yaws.size()) + ")");
  }
  if (error.empty())
  {
    error = readNumber(root, "time_limit", "grid", parsed.time_limit);
  }
  if (error.empty() && parsed.time_limit <= 0.0)
  {
    error = "grid: time_limit = " + formatNumber(parsed.time_limit) + " must be positive [s]";
  }
  if (error.empty())
  {
    error = readGainSets(root, parsed.gain_sets);
  }
  if (!error.empty())
  {
    return error;
  }
  for (double& yaw : parsed.yaws)
  {
    yaw = diffbot_msgs::planar::wrapAngle(yaw);
  }
  const size_t total = parsed.xs.size() * parsed.ys.size() * parsed.yaws.size() *
                       std::max<size_t>(1, parsed.gain_sets.size());
  if (total > kMaxSweepRuns)
  {
    return "grid: " + std::to_string(total) + " runs, more than " + std::to_string(kMaxSweepRuns);
  }
  spec = parsed;
  return "";
}

std::string loadSweepSpec(const std::string& path, SweepSpec& spec)
{
  std::string text;
  std::string error = yaml_fields::readTextFile(path, text);
  if (error.empty())
  {
    error = parseSweepSpec(text, spec);
    if (!error.empty())
    {
      error = path + ": " + error;
    }
  }
  return error;
}

SweepSpec sweepOfScenario(const Scenario& scenario)
{
  SweepSpec spec;
  for (const ScenarioGoal& goal : scenario.goals)
  {
    BatchRun run;
    run.name = goal.name;
    run.start = scenario.start;
    run.goal = goal.pose;
    run.time_limit = goal.time_limit;
    spec.scenario_runs.push_back(run);
  }
  return spec;
}

std::string sweepCsvHeader()
{
  return std::string("gain_set,K1,K2,K3,") + kBatchCsvHeader;
}

std::string formatSweepRow(const GainSet& set, const BatchRun& run, const BatchResult& result)
{
  return set.name + "," + formatNumber(set.gains.k1) + "," + formatNumber(set.gains.k2) + "," +
         formatNumber(set.gains.k3) + "," + formatBatchRow(run, result);
}

std::string formatSweepPath(const GainSet& set, const BatchRun& run, const BatchResult& result)
{
  std::string text;
  for (const Sample& s : result.path)
  {
    text += set.name + "," + run.name;
    for (const double value : { s.t, s.x, s.y, s.phi, s.v, s.omega })
    {
      text += "," + formatNumber(value);
    }
    text += "\n";
  }
  return text;
}

}  // namespace diffbot_experiments
