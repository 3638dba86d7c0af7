#include "robot_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace diffbot_sim
{
namespace identification
{
namespace
{
/// Significant digits of the numbers written [-].
constexpr int kDigits = 7;

}  // namespace

const std::vector<std::string>& physicalKeys()
{
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const ModelParamKey& key : modelParamKeys())
    {
      k.push_back(key.name);
    }
    return k;
  }();
  return keys;
}

const std::vector<std::string>& robotFileKeys()
{
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = physicalKeys();
    for (const char* other : { "max_wheel_speed", "physics_rate", "odom_rate", "command_timeout", "realtime_factor" })
    {
      k.push_back(other);
    }
    return k;
  }();
  return keys;
}

std::string loadRobotFile(const std::string& path, RobotFile& out)
{
  out.path = path;
  try
  {
    out.root = YAML::LoadFile(path);
  }
  catch (const YAML::Exception& e)
  {
    return "cannot read config '" + path + "': " + e.what();
  }
  if (!out.root.IsMap())
  {
    return "config '" + path + "' is not a YAML map of keys";
  }
  for (const auto& [name, member] : modelParamKeys())
  {
    const YAML::Node node = out.root[name];
    if (!node)
    {
      return "config '" + path + "' has no key '" + name + "'";
    }
    double value = 0.0;
    try
    {
      value = node.as<double>();
    }
    catch (const YAML::Exception&)
    {
      return "config '" + path + "': '" + name + "' = " + YAML::Dump(node) + " is not a number";
    }
    out.params.*member = value;
  }
  const std::string error = out.params.validate();
  return error.empty() ? error : "config '" + path + "': " + error;
}

std::string writeRobotFile(const std::string& path, const RobotFile& config, const ModelParams& params,
                           const std::map<std::string, std::string>& source, const std::vector<std::string>& header)
{
  for (const std::string& key : robotFileKeys())
  {
    if (!config.root[key])
    {
      return "config '" + config.path + "' has no key '" + key +
             "' (a robot file for config:= has every key of diffbot_description/config/diffbot.yaml)";
    }
  }
  std::ostringstream text;
  for (const std::string& line : header)
  {
    text << "# " << line << "\n";
  }
  text << "\n# ---- physical model (paper section II) ----\n";
  for (const auto& [name, member] : modelParamKeys())
  {
    const auto it = source.find(name);
    text << "# " << name << ": " << (it == source.end() ? "the config" : it->second) << "\n";
    text << name << ": " << std::setprecision(kDigits) << params.*member << "\n";
  }
  text << "\n# ---- every other key: from the config " << config.path << " ----\n";
  for (const auto& entry : config.root)
  {
    const std::string key = entry.first.as<std::string>();
    if (source.count(key) > 0 || std::find(physicalKeys().begin(), physicalKeys().end(), key) != physicalKeys().end())
    {
      continue;
    }
    YAML::Emitter value;
    value << YAML::Flow << entry.second;
    text << key << ": " << value.c_str() << "  # the config\n";
  }
  std::ofstream file(path);
  file << text.str();
  file.close();
  if (!file)
  {
    return "cannot write '" + path + "'";
  }
  return {};
}

}  // namespace identification
}  // namespace diffbot_sim
