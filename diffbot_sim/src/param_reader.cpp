#include "param_reader.h"

namespace diffbot_sim
{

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

}  // namespace diffbot_sim
