#include "diffbot_sim/param_reader.h"

#include <ros/names.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <cmath>
#include <sstream>

namespace diffbot_sim
{

bool ParamReader::readDouble(const std::string& key, double& value)
{
  return readNumber(key, value, nullptr);
}

bool ParamReader::readDouble(const std::string& key, double& value, double default_value)
{
  return readNumber(key, value, &default_value);
}

bool ParamReader::readNumber(const std::string& key, double& value, const double* default_value)
{
  const std::string resolved = nh_.resolveName(key);
  XmlRpc::XmlRpcValue raw;
  if (!nh_.getParam(key, raw))
  {
    if (default_value != nullptr)
    {
      value = *default_value;
      return true;
    }
    fail("parameter '" + resolved + "' is missing (load diffbot_bringup/config/diffbot.yaml into this namespace)");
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
    fail("parameter '" + resolved + "' = " + raw.toXml() + " has the wrong type: expected a number");
    return false;
  }
  if (!std::isfinite(number))
  {
    std::ostringstream msg;
    msg << "parameter '" << resolved << "' = " << number << " is not finite";
    fail(msg.str());
    return false;
  }
  value = number;
  return true;
}

bool ParamReader::readBool(const std::string& key, bool& value, bool default_value)
{
  XmlRpc::XmlRpcValue raw;
  if (!nh_.getParam(key, raw))
  {
    value = default_value;
    return true;
  }
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
  {
    fail("parameter '" + nh_.resolveName(key) + "' = " + raw.toXml() + " has the wrong type: expected true/false");
    return false;
  }
  value = static_cast<bool>(raw);
  return true;
}

bool ParamReader::readString(const std::string& key, std::string& value, const std::string& default_value)
{
  XmlRpc::XmlRpcValue raw;
  if (!nh_.getParam(key, raw))
  {
    value = default_value;
    return true;
  }
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeString)
  {
    fail("parameter '" + nh_.resolveName(key) + "' = " + raw.toXml() + " has the wrong type: expected a string");
    return false;
  }
  value = static_cast<std::string>(raw);
  return true;
}

bool ParamReader::readDoubleList(const std::string& key, std::vector<double>& values)
{
  XmlRpc::XmlRpcValue raw;
  if (!nh_.getParam(key, raw))
  {
    return true;
  }
  const std::string problem = "parameter '" + nh_.resolveName(key) + "' = " + raw.toXml() + " must be a list of " +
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

void ParamReader::fail(const std::string& message)
{
  if (error_.empty() && !message.empty())
  {
    error_ = message;
  }
}

bool readModelParams(ParamReader& reader, ModelParams& params)
{
  reader.readDouble("wheel_radius", params.wheel_radius);
  reader.readDouble("wheel_separation", params.wheel_separation);
  reader.readDouble("chassis_mass", params.chassis_mass);
  reader.readDouble("wheel_mass", params.wheel_mass);
  reader.readDouble("chassis_inertia", params.chassis_inertia);
  reader.readDouble("wheel_inertia", params.wheel_inertia);
  reader.readDouble("wheel_inertia_diameter", params.wheel_inertia_diameter);
  reader.readDouble("com_offset", params.com_offset);
  reader.readDouble("wheel_loop_gain", params.wheel_loop_gain);
  reader.readDouble("max_traction_force", params.max_traction_force);
  if (reader.ok())
  {
    reader.fail(params.validate());
  }
  return reader.ok();
}

std::vector<std::string> readFleet(ParamReader& private_reader)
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

}  // namespace diffbot_sim
