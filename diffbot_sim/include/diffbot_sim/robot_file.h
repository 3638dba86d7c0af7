#pragma once

// The robot's keys (diffbot_description/config/diffbot.yaml, or a copy of it for config:=), read
// one way wherever they are read: by the simulator node from the parameter server, and from the
// file itself by the excitation, identify, validate, the batch engine and the tests, with the same
// diffbot_msgs::ParamReader rules (diffbot_msgs/yaml_params.h reads the file as rosparam would).

#include <diffbot_msgs/param_reader.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <string>

#include "diffbot_sim/model_params.h"

namespace diffbot_sim
{

/**
 * \brief Reads every physical key of ModelParams and validates the result.
 * \param reader reader on the robot's keys (a namespace of the server, or a file's keys); failures
 *        are recorded in it
 * \param[out] params the physical parameters
 * \return reader.ok() after the reads and ModelParams::validate()
 */
bool readModelParams(diffbot_msgs::ParamReader& reader, ModelParams& params);

/// \brief A robot file as read.
struct RobotFile
{
  std::string path;              ///< the file
  XmlRpc::XmlRpcValue keys;      ///< every key of the file, as `rosparam load` would set them
  ModelParams params;            ///< its physical keys (paper section II)
  double max_wheel_speed = 0.0;  ///< largest wheel speed the robot may be commanded [rad/s]
};

/**
 * \brief Reads a robot file: every physical key (readModelParams) and max_wheel_speed (finite, > 0).
 * \param path the YAML file
 * \param[out] robot set only on success
 * \return empty on success, otherwise one line naming the file, the key and its value
 */
std::string loadRobotFile(const std::string& path, RobotFile& robot);

}  // namespace diffbot_sim
