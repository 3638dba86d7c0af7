// ROS-free parts of the scenario runner: scenario YAML, CSV files, summary metrics.

#include "diffbot_experiments/scenario.h"

#include "yaml_fields.h"

#include <diffbot_msgs/planar.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace diffbot_experiments
{
namespace yaml_fields
{

std::string readScalarNumber(const YAML::Node& node, const std::string& what, double& value)
{
  if (!node.IsScalar())
  {
    return what + " must be a number";
  }
  try
  {
    value = node.as<double>();
  }
  catch (const YAML::Exception&)
  {
    return what + " = '" + node.Scalar() + "' is not a number";
  }
  if (!std::isfinite(value))
  {
    return what + " = '" + node.Scalar() + "' is not finite";
  }
  return "";
}

std::string readNumber(const YAML::Node& map, const std::string& key, const std::string& where, double& value)
{
  const YAML::Node node = map[key];
  if (!node)
  {
    return where + ": missing key '" + key + "'";
  }
  return readScalarNumber(node, where + ": '" + key + "'", value);
}

std::string checkKeys(const YAML::Node& map, const std::set<std::string>& allowed, const std::string& where)
{
  for (const auto& entry : map)
  {
    const std::string key = entry.first.as<std::string>();
    if (allowed.count(key) == 0)
    {
      std::string list;
      for (const auto& name : allowed)
      {
        list += (list.empty() ? "" : ", ") + name;
      }
      return where + ": unknown key '" + key + "' (allowed: " + list + ")";
    }
  }
  return "";
}

std::string readPose(const YAML::Node& map, const std::string& where, Pose2D& pose)
{
  std::string error = readNumber(map, "x", where, pose.x);
  if (error.empty())
  {
    error = readNumber(map, "y", where, pose.y);
  }
  if (error.empty())
  {
    error = readNumber(map, "yaw", where, pose.yaw);
  }
  return error;
}

bool isValidGoalName(const std::string& name)
{
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

std::string parseYamlMap(const std::string& text, YAML::Node& root, const std::string& not_a_map)
{
  try
  {
    root = YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    return std::string("invalid YAML: ") + e.what();
  }
  return root.IsMap() ? "" : not_a_map;
}

std::string readTextFile(const std::string& path, std::string& text)
{
  std::ifstream file(path);
  if (!file)
  {
    return std::string("cannot read '") + path + "': " + std::strerror(errno);
  }
  std::stringstream content;
  content << file.rdbuf();
  text = content.str();
  return "";
}

}  // namespace yaml_fields

namespace
{
using yaml_fields::checkKeys;
using yaml_fields::isValidGoalName;
using yaml_fields::readNumber;
using yaml_fields::readPose;


constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Longest shortest-round-trip text of a double, sign and exponent included, with room [chars].
constexpr size_t kNumberBufferSize = 32;

std::string parseGoal(const YAML::Node& node, size_t index, ScenarioGoal& goal)
{
  std::string where = "goals[" + std::to_string(index) + "]";
  if (!node.IsMap())
  {
    return where + ": must be a map {name, x, y, yaw, time_limit}";
  }
  std::string error = checkKeys(node, {"name", "x", "y", "yaw", "time_limit"}, where);
  if (!error.empty())
  {
    return error;
  }
  if (!node["name"] || !node["name"].IsScalar())
  {
    return where + ": missing key 'name'";
  }
  goal.name = node["name"].Scalar();
  if (!isValidGoalName(goal.name))
  {
    return where + ": name '" + goal.name + "' must be non-empty letters, digits, '_' or '-'";
  }
  where += " (" + goal.name + ")";
  error = readPose(node, where, goal.pose);
  if (error.empty())
  {
    error = readNumber(node, "time_limit", where, goal.time_limit);
  }
  if (error.empty() && goal.time_limit <= 0.0)
  {
    error = where + ": time_limit = " + formatNumber(goal.time_limit) + " must be positive [s]";
  }
  return error;
}

}  // namespace

std::string parseScenario(const std::string& yaml_text, Scenario& scenario)
{
  YAML::Node root;
  std::string error =
      yaml_fields::parseYamlMap(yaml_text, root, "the scenario must be a map with keys start and goals");
  if (error.empty())
  {
    error = checkKeys(root, {"name", "start", "goals"}, "scenario");
  }
  if (!error.empty())
  {
    return error;
  }
  Scenario parsed;
  if (root["name"])
  {
    if (!root["name"].IsScalar() || !isValidGoalName(root["name"].Scalar()))
    {
      return "scenario: name must be non-empty letters, digits, '_' or '-'";
    }
    parsed.name = root["name"].Scalar();
  }
  const YAML::Node start = root["start"];
  if (!start || !start.IsMap())
  {
    return "scenario: missing map 'start' {x, y, yaw}";
  }
  error = checkKeys(start, {"x", "y", "yaw"}, "start");
  if (error.empty())
  {
    error = readPose(start, "start", parsed.start);
  }
  if (!error.empty())
  {
    return error;
  }
  const YAML::Node goals = root["goals"];
  if (!goals || !goals.IsSequence() || goals.size() == 0)
  {
    return "scenario: 'goals' must be a non-empty list";
  }
  std::set<std::string> names;
  for (size_t i = 0; i < goals.size(); ++i)
  {
    ScenarioGoal goal;
    error = parseGoal(goals[i], i, goal);
    if (!error.empty())
    {
      return error;
    }
    if (!names.insert(goal.name).second)
    {
      return "goals[" + std::to_string(i) + "]: duplicate name '" + goal.name + "'";
    }
    parsed.goals.push_back(goal);
  }
  scenario = parsed;
  return "";
}

std::string loadScenarioFile(const std::string& path, Scenario& scenario)
{
  std::string text;
  const std::string read_error = yaml_fields::readTextFile(path, text);
  if (!read_error.empty())
  {
    return "scenario file: " + read_error;
  }
  const std::string error = parseScenario(text, scenario);
  return error.empty() ? "" : "scenario file '" + path + "': " + error;
}

size_t fillWheelSpeeds(std::vector<Sample>& samples, const std::vector<int64_t>& stamps_ns,
                       const std::map<int64_t, MeasuredWheels>& joints, double wheel_radius,
                       double wheel_separation)
{
  size_t from_joints = 0;
  for (size_t i = 0; i < samples.size(); ++i)
  {
    Sample& sample = samples[i];
    const auto joint = i < stamps_ns.size() ? joints.find(stamps_ns[i]) : joints.end();
    if (joint != joints.end())
    {
      sample.wheel_right = joint->second.right;
      sample.wheel_left = joint->second.left;
      ++from_joints;
    }
    else
    {
      const diffbot_msgs::planar::WheelSpeeds wheels =
          diffbot_msgs::planar::wheelSpeedsFromBody({sample.v, sample.omega}, wheel_radius, wheel_separation);
      sample.wheel_right = wheels.right;
      sample.wheel_left = wheels.left;
    }
  }
  return from_joints;
}

double pathLength(const std::vector<Sample>& samples)
{
  double length = 0.0;
  for (size_t i = 1; i < samples.size(); ++i)
  {
    length += std::hypot(samples[i].x - samples[i - 1].x, samples[i].y - samples[i - 1].y);
  }
  return length;
}

double minLinearVelocity(const std::vector<Sample>& samples)
{
  if (samples.empty())
  {
    return kNaN;
  }
  double min_v = samples.front().v;
  for (const Sample& sample : samples)
  {
    min_v = std::min(min_v, sample.v);
  }
  return min_v;
}

GoalSummary summarize(const ScenarioGoal& goal, const std::vector<Sample>& samples, bool reached,
                      double time_to_reach)
{
  GoalSummary summary;
  summary.goal = goal.name;
  summary.target = goal.pose;
  summary.reached = reached;
  summary.time_to_reach = reached ? time_to_reach : kNaN;
  if (samples.empty())
  {
    summary.position_error = kNaN;
    summary.yaw_error = kNaN;
  }
  else
  {
    const Sample& last = samples.back();
    summary.position_error = std::hypot(goal.pose.x - last.x, goal.pose.y - last.y);
    summary.yaw_error = diffbot_msgs::planar::wrapAngle(goal.pose.yaw - last.phi);
  }
  summary.path_length = pathLength(samples);
  summary.min_v = minLinearVelocity(samples);
  return summary;
}

std::string formatNumber(double value)
{
  if (std::isnan(value))
  {
    return "nan";
  }
  if (std::isinf(value))
  {
    return value > 0.0 ? "inf" : "-inf";
  }
  // The shortest text that reads back as the same double: CSVs of two runs are byte-identical
  // exactly when their numbers are bit-identical.
  char buffer[kNumberBufferSize];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string formatSampleRow(const Sample& s)
{
  const double values[] = {s.t,     s.x,      s.y,     s.phi,          s.v,           s.omega, s.wheel_ref_right,
                           s.wheel_ref_left, s.wheel_right, s.wheel_left, s.rho, s.alpha, s.delta};
  std::string row;
  for (const double value : values)
  {
    if (!row.empty())
    {
      row += ',';
    }
    row += formatNumber(value);
  }
  return row;
}

std::string formatSummaryRow(const GoalSummary& s)
{
  return s.goal + "," + formatNumber(s.target.x) + "," + formatNumber(s.target.y) + "," +
         formatNumber(s.target.yaw) + "," + (s.reached ? "1" : "0") + "," + formatNumber(s.time_to_reach) + "," +
         formatNumber(s.position_error) + "," + formatNumber(s.yaw_error) + "," + formatNumber(s.path_length) +
         "," + formatNumber(s.min_v);
}

std::string describe(const GoalSummary& s)
{
  std::ostringstream line;
  line << "goal " << s.goal << " (" << s.target.x << ", " << s.target.y << ", " << s.target.yaw << "): "
       << (s.reached ? "REACHED" : "NOT REACHED");
  if (s.reached)
  {
    line << " in " << s.time_to_reach << " s";
  }
  line << ", position error " << s.position_error << " m, yaw error " << s.yaw_error << " rad, path "
       << s.path_length << " m, min v " << s.min_v << " m/s";
  return line.str();
}

std::string goalCsvFileName(const std::string& goal_name)
{
  return "goal_" + goal_name + ".csv";
}

std::string writeCsvFile(const std::string& path, const std::string& header, const std::vector<std::string>& rows)
{
  const std::string tmp = path + ".tmp";
  {
    std::ofstream file(tmp, std::ios::trunc);
    if (!file)
    {
      return "cannot write '" + tmp + "': " + std::strerror(errno);
    }
    file << header << '\n';
    for (const std::string& row : rows)
    {
      file << row << '\n';
    }
    file.flush();
    if (!file)
    {
      return "error writing '" + tmp + "'";
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
  {
    return "cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(errno);
  }
  return "";
}

std::string writeGoalCsv(const std::string& directory, const std::string& goal_name, const std::vector<Sample>& samples)
{
  std::vector<std::string> rows;
  rows.reserve(samples.size());
  for (const Sample& sample : samples)
  {
    rows.push_back(formatSampleRow(sample));
  }
  return writeCsvFile(directory + "/" + goalCsvFileName(goal_name), kGoalCsvHeader, rows);
}

std::string writeSummaryCsv(const std::string& directory, const std::vector<GoalSummary>& summaries)
{
  std::vector<std::string> rows;
  rows.reserve(summaries.size());
  for (const GoalSummary& summary : summaries)
  {
    rows.push_back(formatSummaryRow(summary));
  }
  return writeCsvFile(directory + "/" + kSummaryFileName, kSummaryCsvHeader, rows);
}

bool allReached(const std::vector<GoalSummary>& summaries)
{
  return !summaries.empty() &&
         std::all_of(summaries.begin(), summaries.end(), [](const GoalSummary& s) { return s.reached; });
}

}  // namespace diffbot_experiments
