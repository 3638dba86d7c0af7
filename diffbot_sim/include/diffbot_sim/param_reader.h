#pragma once

#include <ros/node_handle.h>

#include <string>
#include <vector>

#include "diffbot_sim/model_params.h"

namespace diffbot_sim
{

/**
 * \brief Reads numeric and boolean parameters with an error that names the key and the value.
 *
 * Every read records the first failure; a node reads all its keys, then checks ok() once and
 * logs error() as its single fatal line. Range checks are left to the ROS-free libraries.
 */
class ParamReader
{
public:
  /// \param nh node handle whose namespace holds the keys (the robot's namespace)
  explicit ParamReader(const ros::NodeHandle& nh) : nh_(nh) {}

  /**
   * \brief Reads a number (YAML int or double) that must be present.
   * \param key name relative to the node handle
   * \param[out] value set only on success
   * \return false when the key is missing, of another type, or not finite
   */
  bool readDouble(const std::string& key, double& value);

  /// \brief Like readDouble, but a missing key keeps the given default.
  bool readDouble(const std::string& key, double& value, double default_value);

  /// \brief Reads a boolean; a missing key keeps the given default.
  bool readBool(const std::string& key, bool& value, bool default_value);

  /// \brief Reads a string; a missing key keeps the given default.
  bool readString(const std::string& key, std::string& value, const std::string& default_value);

  /**
   * \brief Reads a list of exactly `values.size()` finite numbers; a missing key keeps `values`.
   * \param key parameter name
   * \param[in,out] values the defaults in, the list read out
   * \return false (and the error names the key and what it holds) on another type, length or a
   *         non-finite entry
   */
  bool readDoubleList(const std::string& key, std::vector<double>& values);

  /// \brief The fully resolved name of a key, for messages.
  std::string resolveName(const std::string& key) const { return nh_.resolveName(key); }

  /// \brief Records an error found outside the reader (for example a library's validation).
  void fail(const std::string& message);

  /// \brief True while no read failed.
  bool ok() const { return error_.empty(); }

  /// \brief The first failure, one line naming the fully resolved key and its value.
  const std::string& error() const { return error_; }

private:
  bool readNumber(const std::string& key, double& value, const double* default_value);

  ros::NodeHandle nh_;
  std::string error_;
};

/**
 * \brief Reads every physical key of ModelParams and validates the result.
 * \param reader reader on the robot's namespace; failures are recorded in it
 * \param[out] params the physical parameters
 * \return reader.ok() after the reads and ModelParams::validate()
 */
bool readModelParams(ParamReader& reader, ModelParams& params);

/// Largest fleet a node accepts (~robots), a guard against typos [robots].
constexpr int kMaxFleetSize = 10000;

/**
 * \brief Reads the fleet keys of a node's private namespace: `robots` (a whole number; 0, the
 *        default, means one robot in the node's own namespace) and `robot_prefix` (default "robot_").
 * \param private_reader reader on the node's private namespace; failures are recorded in it
 * \return the namespaces of the fleet's robots, relative to the node's namespace:
 *         prefix0 .. prefix(N-1); empty for one robot or on error
 */
std::vector<std::string> readFleet(ParamReader& private_reader);

}  // namespace diffbot_sim
