#pragma once

// Reading the fields of the bringup's YAML files (scenarios, sweep grids) with one error style:
// "<where>: <what>", naming the key and its value. ROS-free (yaml-cpp).

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

#include "diffbot_experiments/scenario.h"

namespace diffbot_experiments
{
namespace yaml_fields
{

/// \brief Reads a node that must be a finite number; `what` names it in the error ("<what> = '<text>' is not ...").
std::string readScalarNumber(const YAML::Node& node, const std::string& what, double& value);

/// \brief Reads the required finite number `key` of a map node; returns an error line or empty.
std::string readNumber(const YAML::Node& map, const std::string& key, const std::string& where, double& value);

/// \brief Rejects the keys of a map node that are not in `allowed` (catches typos); returns an error line or empty.
std::string checkKeys(const YAML::Node& map, const std::set<std::string>& allowed, const std::string& where);

/// \brief Reads the keys x, y, yaw of a map node [m, m, rad]; returns an error line or empty.
std::string readPose(const YAML::Node& map, const std::string& where, Pose2D& pose);

/// \brief True for a non-empty name of letters, digits, '_' or '-' (it names files).
bool isValidGoalName(const std::string& name);

/**
 * \brief Parses a YAML document that must be a map.
 * \param text the document
 * \param[out] root the map
 * \param not_a_map the error when the document is not a map
 * \return "invalid YAML: ..." or not_a_map, or empty
 */
std::string parseYamlMap(const std::string& text, YAML::Node& root, const std::string& not_a_map);

/// \brief Reads a whole file; returns "cannot read '<path>': <reason>" or empty.
std::string readTextFile(const std::string& path, std::string& text);

}  // namespace yaml_fields
}  // namespace diffbot_experiments
