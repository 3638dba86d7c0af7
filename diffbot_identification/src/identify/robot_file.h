#pragma once

// A robot file (diffbot_description/config/diffbot.yaml or a copy for config:=) read without a
// parameter server, and the fitted robot file written with a comment on every key.

#include <yaml-cpp/yaml.h>

#include <map>
#include <string>
#include <vector>

#include "diffbot_sim/model_params.h"

namespace diffbot_sim
{
namespace identification
{

/// \brief The physical keys of a robot file, in the order diffbot.yaml lists them.
const std::vector<std::string>& physicalKeys();

/// \brief Every key of diffbot_description/config/diffbot.yaml (a file for config:= has them all).
const std::vector<std::string>& robotFileKeys();

/// \brief A robot file as read.
struct RobotFile
{
  std::string path;
  YAML::Node root;      ///< the whole file (a map)
  ModelParams params;   ///< its physical keys
};

/**
 * \brief Reads a robot file: a YAML map with every physical key a finite number, valid as ModelParams.
 * \return empty, or one line naming the file, the key and its value
 */
std::string loadRobotFile(const std::string& path, RobotFile& out);

/**
 * \brief Writes a robot file: the physical keys of `params`, each commented with `source[key]`,
 *        then every other key of `config` as it was (commented "the config").
 * \param header comment lines written first (without '#')
 * \return empty, or one line saying what failed (a key of robotFileKeys() missing in the config,
 *         the file not writable)
 */
std::string writeRobotFile(const std::string& path, const RobotFile& config, const ModelParams& params,
                           const std::map<std::string, std::string>& source, const std::vector<std::string>& header);

}  // namespace identification
}  // namespace diffbot_sim
