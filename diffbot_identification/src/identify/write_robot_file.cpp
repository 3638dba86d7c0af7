#include "write_robot_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace diffbot_identification
{
namespace
{
/// Significant digits of the numbers written [-].
constexpr int kDigits = 7;

/// A number as rosparam reads it back as a number: YAML 1.1 wants a dot before an exponent
/// ("2e-05" is a string there, "2.0e-05" a float; diffbot_msgs/yaml_params.h).
std::string yamlNumber(double value)
{
  std::ostringstream text;
  text << std::setprecision(kDigits) << value;
  std::string number = text.str();
  const std::size_t exponent = number.find_first_of("eE");
  if (exponent != std::string::npos && number.find('.') == std::string::npos)
  {
    number.insert(exponent, ".0");
  }
  return number;
}

}  // namespace

const std::vector<std::string>& physicalKeys()
{
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const diffbot_sim::ModelParamKey& key : diffbot_sim::modelParamKeys())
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

std::string writeRobotFile(const std::string& path, const RobotFile& config, const ModelParams& params,
                           const std::map<std::string, std::string>& source, const std::vector<std::string>& header)
{
  YAML::Node root;
  try
  {
    root = YAML::LoadFile(config.path);  // its keys in the file's order, as written there
  }
  catch (const YAML::Exception& e)
  {
    return "cannot read config '" + config.path + "': " + e.what();
  }
  for (const std::string& key : robotFileKeys())
  {
    if (!root[key])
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
  for (const auto& [name, member] : diffbot_sim::modelParamKeys())
  {
    const auto it = source.find(name);
    text << "# " << name << ": " << (it == source.end() ? "the config" : it->second) << "\n";
    text << name << ": " << yamlNumber(params.*member) << "\n";
  }
  text << "\n# ---- every other key: from the config " << config.path << " ----\n";
  for (const auto& entry : root)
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

}  // namespace diffbot_identification
