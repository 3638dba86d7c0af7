#include "diffbot_control/controller_params.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace diffbot_control
{

std::string ControllerParams::validate(const std::string& key_prefix) const
{
  const std::pair<const char*, double> must_be_positive[] = {
    { "K1", gains.k1 },
    { "K2", gains.k2 },
    { "K3", gains.k3 },
    { "control_rate", control_rate },
    { "xy_tolerance", xy_tolerance },
    { "yaw_tolerance", yaw_tolerance },
    { "stopping_time", stopping_time },
    { "max_wheel_speed", limits.max_wheel_speed },
    { "odom_timeout", odom_timeout },
    { "patience", patience },
    { "wheel_radius", wheel_radius },
    { "wheel_separation", wheel_separation },
  };
  for (const auto& [key, value] : must_be_positive)
  {
    if (!std::isfinite(value) || value <= 0.0)
    {
      std::ostringstream msg;
      msg << "parameter '" << key_prefix << key << "' = " << value << " is invalid: it must be a finite number > 0";
      return msg.str();
    }
  }
  const std::pair<const char*, double> optional_limits[] = {
    { "max_linear_velocity", limits.max_linear_velocity },
    { "max_angular_velocity", limits.max_angular_velocity },
  };
  for (const auto& [key, value] : optional_limits)
  {
    if (std::isnan(value) || value <= 0.0 || (std::isinf(value) && value != kNoLimit))
    {
      std::ostringstream msg;
      msg << "parameter '" << key_prefix << key << "' = " << value
          << " is invalid: it must be a finite number > 0 (or unset: no limit)";
      return msg.str();
    }
  }
  if (lockstep && output == OutputType::kCmdVel)
  {
    return "parameter '~output' = 'cmd_vel' cannot be used with '" + key_prefix +
           "lockstep' = true: lockstep needs the stamped wheel_cmd (a Twist has no stamp); use output "
           "wheel_cmd or lockstep false";
  }
  return {};
}

int64_t ControllerParams::controlPeriodNs() const
{
  return std::max<int64_t>(1, std::llround(1.0e9 / control_rate));
}

bool parseOutputType(const std::string& text, OutputType& output)
{
  if (text == outputTypeName(OutputType::kWheelCmd))
  {
    output = OutputType::kWheelCmd;
    return true;
  }
  if (text == outputTypeName(OutputType::kCmdVel))
  {
    output = OutputType::kCmdVel;
    return true;
  }
  return false;
}

const char* outputTypeName(OutputType output)
{
  return output == OutputType::kCmdVel ? "cmd_vel" : "wheel_cmd";
}

}  // namespace diffbot_control
