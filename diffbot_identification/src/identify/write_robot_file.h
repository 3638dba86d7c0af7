#pragma once

// The fitted robot file written with a comment on every key (the robot file is read by
// diffbot_sim/robot_file.h).

#include <diffbot_sim/robot_file.h>

#include <map>
#include <string>
#include <vector>

namespace diffbot_identification
{
using diffbot_sim::ModelParams;
using diffbot_sim::RobotFile;

/// \brief The physical keys of a robot file, in the order diffbot.yaml lists them.
const std::vector<std::string>& physicalKeys();

/// \brief Every key of diffbot_description/config/diffbot.yaml (a file for config:= has them all).
const std::vector<std::string>& robotFileKeys();

/**
 * \brief Writes a robot file: the physical keys of `params`, each commented with `source[key]`,
 *        then every other key of the file `config.path` as it was there (commented "the config").
 * \param header comment lines written first (without '#')
 * \return empty, or one line saying what failed (a key of robotFileKeys() missing in the config,
 *         the file not writable)
 */
std::string writeRobotFile(const std::string& path, const RobotFile& config, const ModelParams& params,
                           const std::map<std::string, std::string>& source, const std::vector<std::string>& header);

}  // namespace diffbot_identification
