#include "diffbot_sim/model_params.h"

#include <cmath>
#include <sstream>
#include <vector>

namespace diffbot_sim
{

const std::vector<ModelParamKey>& modelParamKeys()
{
  static const std::vector<ModelParamKey> keys = {
    { "wheel_radius", &ModelParams::wheel_radius },
    { "wheel_separation", &ModelParams::wheel_separation },
    { "chassis_mass", &ModelParams::chassis_mass },
    { "wheel_mass", &ModelParams::wheel_mass },
    { "chassis_inertia", &ModelParams::chassis_inertia },
    { "wheel_inertia", &ModelParams::wheel_inertia },
    { "wheel_inertia_diameter", &ModelParams::wheel_inertia_diameter },
    { "com_offset", &ModelParams::com_offset },
    { "wheel_loop_gain", &ModelParams::wheel_loop_gain },
    { "max_traction_force", &ModelParams::max_traction_force },
  };
  return keys;
}

std::string ModelParams::validate() const
{
  // Every key but com_offset must be positive; those are checked first, in the table's order.
  for (const ModelParamKey& key : modelParamKeys())
  {
    const double value = this->*key.member;
    if (key.member != &ModelParams::com_offset && (!std::isfinite(value) || value <= 0.0))
    {
      std::ostringstream msg;
      msg << "parameter '" << key.name << "' = " << value << " is invalid: it must be a finite number > 0";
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
