#pragma once

// Reading a node's parameters with one error line that names the key and its value, shared by
// every node of diffbot (header-only: this package builds no library). The same rules read the
// keys of YAML files without a parameter server (diffbot_msgs/yaml_params.h): the batch engine,
// the robot-file loader and the tests see a key exactly as a node does.

#include <ros/names.h>
#include <ros/node_handle.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace diffbot_msgs
{

/// \brief A parameter's value as error messages show it: 'text', 3.5, true, or XML-RPC for lists and maps.
inline std::string describeParam(XmlRpc::XmlRpcValue value)
{
  std::ostringstream text;
  switch (value.getType())
  {
    case XmlRpc::XmlRpcValue::TypeString:
      text << "'" << static_cast<std::string>(value) << "'";
      break;
    case XmlRpc::XmlRpcValue::TypeDouble:
      text << static_cast<double>(value);
      break;
    case XmlRpc::XmlRpcValue::TypeInt:
      text << static_cast<int>(value);
      break;
    case XmlRpc::XmlRpcValue::TypeBoolean:
      text << (static_cast<bool>(value) ? "true" : "false");
      break;
    case XmlRpc::XmlRpcValue::TypeInvalid:
      text << "null";
      break;
    default:
      text << value.toXml();
      break;
  }
  return text.str();
}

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
   * \brief Reads keys without a parameter server: a struct of keys as `rosparam load` would set
   *        them in one namespace (diffbot_msgs/yaml_params.h makes it from YAML files).
   * \param keys an XML-RPC struct (anything else holds no keys)
   */
  explicit ParamReader(const XmlRpc::XmlRpcValue& keys) : keys_(keys) {}

  /**
   * \brief Reads a number (YAML int or double) that must be present.
   * \param key name relative to the node handle
   * \param[out] value set only on success
   * \return false when the key is missing, of another type, or not finite
   */
  bool readDouble(const std::string& key, double& value);

  /// \brief Like readDouble, but a missing key keeps the given default.
  bool readDouble(const std::string& key, double& value, double default_value);

  /**
   * \brief Reads an optional limit: a number, or +infinity (YAML `.inf`) for none; a missing key
   *        keeps the given default. A file that sets every limit it knows of, `.inf` included,
   *        resets what an earlier launch on the same master left in the namespace.
   * \return false when the key is of another type, NaN or -infinity
   */
  bool readLimit(const std::string& key, double& value, double default_value);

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

  /// \brief The fully resolved name of a key, for messages (the key itself without a server).
  std::string resolveName(const std::string& key) const { return nh_ ? nh_->resolveName(key) : key; }

  /// \brief Records an error found outside the reader (for example a library's validation).
  void fail(const std::string& message);

  /// \brief True while no read failed.
  bool ok() const { return error_.empty(); }

  /// \brief The first failure, one line naming the fully resolved key and its value.
  const std::string& error() const { return error_; }

private:
  bool readNumber(const std::string& key, double& value, const double* default_value, bool infinity_allowed = false);
  /// The key's value from the server or the struct; false when it has none.
  bool get(const std::string& key, XmlRpc::XmlRpcValue& value) const;

  std::optional<ros::NodeHandle> nh_;  ///< the parameter server's namespace, or none
  XmlRpc::XmlRpcValue keys_;           ///< the keys without a server
  std::string error_;
};

/// Largest fleet a node accepts (~robots), a guard against typos [robots].
constexpr int kMaxFleetSize = 10000;

/**
 * \brief Reads the fleet keys of a node's private namespace: `robots` (a whole number; 0, the
 *        default, means one robot in the node's own namespace) and `robot_prefix` (default "robot_").
 * \param private_reader reader on the node's private namespace; failures are recorded in it
 * \return the namespaces of the fleet's robots, relative to the node's namespace:
 *         prefix0 .. prefix(N-1); empty for one robot or on error
 */
inline std::vector<std::string> readFleet(ParamReader& private_reader);


inline bool ParamReader::readDouble(const std::string& key, double& value)
{
  return readNumber(key, value, nullptr);
}

inline bool ParamReader::readDouble(const std::string& key, double& value, double default_value)
{
  return readNumber(key, value, &default_value);
}

inline bool ParamReader::get(const std::string& key, XmlRpc::XmlRpcValue& value) const
{
  if (nh_)
  {
    return nh_->getParam(key, value);
  }
  if (keys_.getType() != XmlRpc::XmlRpcValue::TypeStruct || !keys_.hasMember(key))
  {
    return false;
  }
  value = const_cast<XmlRpc::XmlRpcValue&>(keys_)[key];  // hasMember: [] inserts nothing
  return true;
}

inline bool ParamReader::readLimit(const std::string& key, double& value, double default_value)
{
  return readNumber(key, value, &default_value, true);
}

inline bool ParamReader::readNumber(const std::string& key, double& value, const double* default_value,
                                    bool infinity_allowed)
{
  const std::string resolved = resolveName(key);
  XmlRpc::XmlRpcValue raw;
  if (!get(key, raw))
  {
    if (default_value != nullptr)
    {
      value = *default_value;
      return true;
    }
    fail("parameter '" + resolved + "' is missing" +
         (nh_ ? " (load the robot's YAML file into this namespace)" : ""));
    return false;
  }
  double number = 0.0;
  if (raw.getType() == XmlRpc::XmlRpcValue::TypeDouble)
  {
    number = static_cast<double>(raw);
  }
  else if (raw.getType() == XmlRpc::XmlRpcValue::TypeInt)
  {
    number = static_cast<int>(raw);
  }
  else
  {
    fail("parameter '" + resolved + "' = " + describeParam(raw) + " has the wrong type: expected a number");
    return false;
  }
  if (!std::isfinite(number) && !(infinity_allowed && number > 0.0))
  {
    std::ostringstream msg;
    msg << "parameter '" << resolved << "' = " << number
        << (infinity_allowed ? " is neither a finite number nor .inf (no limit)" : " is not finite");
    fail(msg.str());
    return false;
  }
  value = number;
  return true;
}

inline bool ParamReader::readBool(const std::string& key, bool& value, bool default_value)
{
  XmlRpc::XmlRpcValue raw;
  if (!get(key, raw))
  {
    value = default_value;
    return true;
  }
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
  {
    fail("parameter '" + resolveName(key) + "' = " + describeParam(raw) + " has the wrong type: expected true/false");
    return false;
  }
  value = static_cast<bool>(raw);
  return true;
}

inline bool ParamReader::readString(const std::string& key, std::string& value, const std::string& default_value)
{
  XmlRpc::XmlRpcValue raw;
  if (!get(key, raw))
  {
    value = default_value;
    return true;
  }
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeString)
  {
    fail("parameter '" + resolveName(key) + "' = " + describeParam(raw) + " has the wrong type: expected a string");
    return false;
  }
  value = static_cast<std::string>(raw);
  return true;
}

inline bool ParamReader::readDoubleList(const std::string& key, std::vector<double>& values)
{
  XmlRpc::XmlRpcValue raw;
  if (!get(key, raw))
  {
    return true;
  }
  const std::string problem = "parameter '" + resolveName(key) + "' = " + describeParam(raw) + " must be a list of " +
                              std::to_string(values.size()) + " finite numbers";
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeArray || static_cast<size_t>(raw.size()) != values.size())
  {
    fail(problem);
    return false;
  }
  std::vector<double> read(values.size());
  for (int i = 0; i < raw.size(); ++i)
  {
    if (raw[i].getType() == XmlRpc::XmlRpcValue::TypeDouble)
    {
      read[i] = static_cast<double>(raw[i]);
    }
    else if (raw[i].getType() == XmlRpc::XmlRpcValue::TypeInt)
    {
      read[i] = static_cast<int>(raw[i]);
    }
    else
    {
      fail(problem);
      return false;
    }
    if (!std::isfinite(read[i]))
    {
      fail(problem);
      return false;
    }
  }
  values = read;
  return true;
}

inline void ParamReader::fail(const std::string& message)
{
  if (error_.empty() && !message.empty())
  {
    error_ = message;
  }
}

inline std::vector<std::string> readFleet(ParamReader& private_reader)
{
  double robots = 0.0;
  std::string prefix;
  private_reader.readDouble("robots", robots, 0.0);
  private_reader.readString("robot_prefix", prefix, "robot_");
  if (!private_reader.ok())
  {
    return {};
  }
  if (robots < 0.0 || robots > kMaxFleetSize || robots != std::floor(robots))
  {
    std::ostringstream text;
    text << "parameter '" << private_reader.resolveName("robots") << "' = " << robots
         << " must be a whole number from 0 (one robot in the node's namespace) to " << kMaxFleetSize;
    private_reader.fail(text.str());
    return {};
  }
  std::string name_error;
  if (robots > 0.0 && !ros::names::validate(prefix + "0", name_error))
  {
    private_reader.fail("parameter '" + private_reader.resolveName("robot_prefix") + "' = '" + prefix +
                        "' does not make valid namespaces: " + name_error);
    return {};
  }
  std::vector<std::string> names;
  for (int i = 0; i < static_cast<int>(robots); ++i)
  {
    names.push_back(prefix + std::to_string(i));
  }
  return names;
}

}  // namespace diffbot_msgs
