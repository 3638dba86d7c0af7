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
    { "max_wheel_speed", max_wheel_speed },
    { "odom_timeout", odom_timeout },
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
  return {};
}

int64_t ControllerParams::controlPeriodNs() const
{
  return std::max<int64_t>(1, std::llround(1.0e9 / control_rate));
}

}  // namespace diffbot_control
