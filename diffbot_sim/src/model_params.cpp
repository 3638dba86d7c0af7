#include "diffbot_sim/model_params.h"

#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

namespace diffbot_sim
{

std::string ModelParams::validate() const
{
  const std::vector<std::pair<const char*, double>> must_be_positive = {
    { "wheel_radius", wheel_radius },
    { "wheel_separation", wheel_separation },
    { "chassis_mass", chassis_mass },
    { "wheel_mass", wheel_mass },
    { "chassis_inertia", chassis_inertia },
    { "wheel_inertia", wheel_inertia },
    { "wheel_inertia_diameter", wheel_inertia_diameter },
    { "wheel_loop_gain", wheel_loop_gain },
    { "max_traction_force", max_traction_force },
  };
  for (const auto& [key, value] : must_be_positive)
  {
    if (!std::isfinite(value) || value <= 0.0)
    {
      std::ostringstream msg;
      msg << "parameter '" << key << "' = " << value << " is invalid: it must be a finite number > 0";
      return msg.str();
    }
  }
  if (!std::isfinite(com_offset))
  {
    std::ostringstream msg;
    msg << "parameter 'com_offset' = " << com_offset << " is invalid: it must be finite";
    return msg.str();
  }
  return {};
}

double ModelParams::totalMass() const
{
  return chassis_mass + 2.0 * wheel_mass;
}

double ModelParams::totalInertia() const
{
  return chassis_mass * com_offset * com_offset + wheel_mass * wheel_separation * wheel_separation / 2.0 +
         chassis_inertia + 2.0 * wheel_inertia_diameter;
}

double ModelParams::effectiveMass() const
{
  return totalMass() + 2.0 * wheel_inertia / (wheel_radius * wheel_radius);
}

double ModelParams::effectiveInertia() const
{
  return totalInertia() +
         wheel_separation * wheel_separation * wheel_inertia / (2.0 * wheel_radius * wheel_radius);
}

double ModelParams::maxLinearAcceleration() const
{
  return 2.0 * max_traction_force / totalMass();
}

}  // namespace diffbot_sim
