#include "sweep.h"

#include <diffbot_msgs/planar.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <regex>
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

/// The start of a shard file's first line [-].
constexpr const char* kShardMagic = "# diffbot_experiments sweep shard";
/// FNV-1a, 64 bits: the offset basis and the prime [-].
constexpr std::uint64_t kFnvOffsetBasis = 14695981039346656037ULL;
constexpr std::uint64_t kFnvPrime = 1099511628211ULL;
/// Digits of the fingerprint: 64 bits in hex [-].
constexpr int kFingerprintDigits = 16;
/// Most missing shards a merge error lists by number [-].
constexpr std::size_t kMaxListedShards = 10;
/// Most digits of a shard number: kMaxShards has 7 [-].
constexpr std::size_t kMaxShardDigits = 7;

/// A whole number of 1 to kMaxShardDigits digits (no sign, no spaces); false otherwise.
bool parseCount(const std::string& text, std::size_t& value)
{
  if (text.empty() || text.size() > kMaxShardDigits ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
  {
    return false;
  }
  value = std::stoul(text);
  return true;
}

/// Splits off the first line of `text` (without its '\n'); `rest` is what follows it.
bool splitFirstLine(const std::string& text, std::string& line, std::string& rest)
{
  const size_t newline = text.find('\n');
  if (newline == std::string::npos)
  {
    return false;
  }
  line = text.substr(0, newline);
  rest = text.substr(newline + 1);
  return true;
}

/// Empty when `body` is whole lines (empty, or ending in '\n'); `lines` set to their number.
bool wholeLines(const std::string& body, std::size_t& lines)
{
  lines = static_cast<std::size_t>(std::count(body.begin(), body.end(), '\n'));
  return body.empty() || body.back() == '\n';
}

std::string shardName(const ShardHeader& header)
{
  return "shard " + std::to_string(header.index) + "/" + std::to_string(header.count);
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

std::string parseShardArg(const std::string& text, std::size_t& index, std::size_t& count)
{
  const size_t slash = text.find('/');
  std::size_t k = 0;
  std::size_t n = 0;
  if (slash == std::string::npos || !parseCount(text.substr(0, slash), k) || !parseCount(text.substr(slash + 1), n) ||
      k < 1 || n > kMaxShards || k > n)
  {
    return "--shard '" + text + "' must be K/N, whole numbers with 1 <= K <= N <= " + std::to_string(kMaxShards) +
           " (K counts from 1)";
  }
  index = k;
  count = n;
  return "";
}

RunRange shardRange(std::size_t index, std::size_t count, std::size_t total)
{
  // total and count are at most kMaxSweepRuns: the products fit in 64 bits.
  return { (index - 1) * total / count, index * total / count };
}

std::string sweepFingerprint(const std::vector<BatchRun>& runs, const std::vector<GainSet>& sets,
                             const std::vector<std::string>& config_texts)
{
  std::string text;
  for (const BatchRun& run : runs)
  {
    text += "run," + run.name;
    for (const double value :
         { run.start.x, run.start.y, run.start.yaw, run.goal.x, run.goal.y, run.goal.yaw, run.time_limit })
    {
      text += "," + formatNumber(value);
    }
    text += "\n";
  }
  for (const GainSet& set : sets)
  {
    text += "gains," + set.name + "," + formatNumber(set.gains.k1) + "," + formatNumber(set.gains.k2) + "," +
            formatNumber(set.gains.k3) + "\n";
  }
  for (const std::string& config : config_texts)
  {
    text += "file," + std::to_string(config.size()) + "\n" + config;  // the size: no two splits hash alike
  }
  std::uint64_t hash = kFnvOffsetBasis;
  for (const char c : text)
  {
    hash = (hash ^ static_cast<unsigned char>(c)) * kFnvPrime;
  }
  char digits[kFingerprintDigits + 1];
  std::snprintf(digits, sizeof(digits), "%016" PRIx64, hash);
  return digits;
}

std::string shardFileName(std::size_t index, std::size_t count)
{
  return "shard_" + std::to_string(index) + "_of_" + std::to_string(count) + ".csv";
}

std::string shardPathsFileName(std::size_t index, std::size_t count)
{
  return "shard_" + std::to_string(index) + "_of_" + std::to_string(count) + "_paths.csv";
}

bool isShardFileName(const std::string& name)
{
  static const std::regex pattern("shard_[1-9][0-9]*_of_[1-9][0-9]*\\.csv");
  return std::regex_match(name, pattern);
}

std::string formatShardHeader(const ShardHeader& header)
{
  return std::string(kShardMagic) + " " + std::to_string(header.index) + "/" + std::to_string(header.count) +
         " runs " + std::to_string(header.begin) + "-" + std::to_string(header.end) + " of " +
         std::to_string(header.total) + " paths " + (header.paths ? "1" : "0") + " fingerprint " + header.fingerprint;
}

std::string parseShardHeader(const std::string& line, ShardHeader& header)
{
  const std::string expected = std::string("not a shard file: its first line must be '") + kShardMagic +
                               " K/N runs BEGIN-END of TOTAL paths 0|1 fingerprint HEX'";
  if (line.rfind(kShardMagic, 0) != 0)
  {
    return expected;
  }
  std::istringstream in(line.substr(std::string(kShardMagic).size()));
  std::string shard, runs_word, range, of_word, total, paths_word, paths, fingerprint_word, fingerprint;
  in >> shard >> runs_word >> range >> of_word >> total >> paths_word >> paths >> fingerprint_word >> fingerprint;
  ShardHeader parsed;
  const size_t dash = range.find('-');
  if (!in || runs_word != "runs" || of_word != "of" || paths_word != "paths" || fingerprint_word != "fingerprint" ||
      dash == std::string::npos || !parseShardArg(shard, parsed.index, parsed.count).empty() ||
      !parseCount(range.substr(0, dash), parsed.begin) || !parseCount(range.substr(dash + 1), parsed.end) ||
      !parseCount(total, parsed.total) || (paths != "0" && paths != "1") ||
      fingerprint.size() != static_cast<size_t>(kFingerprintDigits) ||
      fingerprint.find_first_not_of("0123456789abcdef") != std::string::npos)
  {
    return expected;
  }
  parsed.paths = paths == "1";
  parsed.fingerprint = fingerprint;
  if (formatShardHeader(parsed) != line)  // nothing more, no other spacing, no leading zeros
  {
    return expected;
  }
  const RunRange range_of_k = shardRange(parsed.index, parsed.count, parsed.total);
  if (parsed.begin != range_of_k.begin || parsed.end != range_of_k.end)
  {
    return shardName(parsed) + " of " + total + " runs must hold runs " + std::to_string(range_of_k.begin) + "-" +
           std::to_string(range_of_k.end) + ", not " + range;
  }
  header = parsed;
  return "";
}

std::string mergeShards(const std::vector<ShardFile>& shards, MergedSweep& merged)
{
  if (shards.empty())
  {
    return "no shards to merge";
  }
  struct Read
  {
    ShardHeader header;
    std::string rows;
    std::string path_rows;
  };
  std::map<std::size_t, size_t> by_index;  // K -> index into shards / read
  std::vector<Read> read(shards.size());
  for (size_t i = 0; i < shards.size(); ++i)
  {
    const ShardFile& shard = shards[i];
    Read& r = read[i];
    std::string first;
    std::string rest;
    std::string columns;
    std::string error = splitFirstLine(shard.text, first, rest) ? parseShardHeader(first, r.header)
                                                                 : "not a shard file: no first line";
    if (error.empty() && (!splitFirstLine(rest, columns, r.rows) || columns != sweepCsvHeader()))
    {
      error = "its second line is not the sweep CSV header";
    }
    std::size_t lines = 0;
    const std::size_t expected = r.header.end - r.header.begin;
    if (error.empty() && (!wholeLines(r.rows, lines) || lines != expected))
    {
      error = shardName(r.header) + " has " + std::to_string(lines) + " whole rows, its header says " +
              std::to_string(expected) + " (cut short?)";
    }
    if (error.empty() && r.header.paths)
    {
      std::string path_columns;
      if (!splitFirstLine(shard.paths, path_columns, r.path_rows) || path_columns != kSweepPathsHeader ||
          !wholeLines(r.path_rows, lines))
      {
        error = shardName(r.header) + " kept paths, but its _paths.csv is missing, cut short or not a paths file";
      }
    }
    if (!error.empty())
    {
      return shard.source + ": " + error;
    }
    const ShardHeader& first_header = read[0].header;
    const ShardHeader& h = r.header;
    if (h.fingerprint != first_header.fingerprint || h.total != first_header.total)
    {
      return shard.source + " and " + shards[0].source + " are shards of different sweeps (fingerprint " +
             h.fingerprint + " vs " + first_header.fingerprint + "): not merged";
    }
    if (h.count != first_header.count)
    {
      return shard.source + " is " + shardName(h) + ", " + shards[0].source + " " + shardName(first_header) +
             ": one sweep cut into different numbers of shards";
    }
    if (h.paths != first_header.paths)
    {
      return (h.paths ? shard.source : shards[0].source) + " kept paths (--paths), " +
             (h.paths ? shards[0].source : shard.source) + " did not: run every shard with or without --paths";
    }
    const auto inserted = by_index.emplace(h.index, i);
    if (!inserted.second)
    {
      return shardName(h) + " twice: " + shards[inserted.first->second].source + " and " + shard.source;
    }
  }
  const std::size_t count = read[0].header.count;
  std::vector<std::size_t> missing;
  for (std::size_t k = 1; k <= count; ++k)
  {
    if (by_index.count(k) == 0)
    {
      missing.push_back(k);
    }
  }
  if (!missing.empty())
  {
    std::string list;
    for (size_t i = 0; i < missing.size() && i < kMaxListedShards; ++i)
    {
      list += (i == 0 ? "" : ", ") + std::to_string(missing[i]) + "/" + std::to_string(count);
    }
    if (missing.size() > kMaxListedShards)
    {
      list += ", ...";
    }
    return std::string(missing.size() == 1 ? "shard " : "shards ") + list + " missing: " +
           std::to_string(by_index.size()) + " of " + std::to_string(count) + " shards given";
  }
  MergedSweep out;
  out.csv = sweepCsvHeader() + "\n";
  if (read[0].header.paths)
  {
    out.paths = std::string(kSweepPathsHeader) + "\n";
  }
  for (const auto& entry : by_index)
  {
    out.csv += read[entry.second].rows;
    out.paths += read[entry.second].path_rows;
  }
  out.runs = read[0].header.total;
  out.shards = count;
  // The reached column and the distinct gain sets, for the closing line.
  const std::string header = sweepCsvHeader();
  const std::string before = header.substr(0, header.find(",reached,"));
  const auto reached_column = static_cast<size_t>(std::count(before.begin(), before.end(), ',') + 1);
  std::set<std::string> sets;
  std::istringstream rows(out.csv.substr(header.size() + 1));
  for (std::string row; std::getline(rows, row);)
  {
    std::istringstream fields(row);
    std::string field;
    for (size_t c = 0; std::getline(fields, field, ','); ++c)
    {
      if (c == 0)
      {
        sets.insert(field);
      }
      else if (c == reached_column)
      {
        out.reached += field == "1" ? 1 : 0;
        break;
      }
    }
  }
  out.gain_sets = sets.size();
  merged = out;
  return "";
}

}  // namespace diffbot_experiments
