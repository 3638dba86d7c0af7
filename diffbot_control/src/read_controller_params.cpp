#include <diffbot_msgs/param_reader.h>

#include <stdexcept>
#include <string>

#include "posture_controller.h"

namespace diffbot_control
{

ControllerParams readControllerParams(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
{
  diffbot_msgs::ParamReader reader(nh);
  ControllerParams params;
  readControllerKeys(reader, params);
  reader.readDouble("wheel_radius", params.wheel_radius);
  reader.readDouble("wheel_separation", params.wheel_separation);
  reader.readBool("lockstep", params.lockstep, false);

  diffbot_msgs::ParamReader private_reader(private_nh);
  std::string output;
  if (private_reader.readString("output", output, outputTypeName(OutputType::kWheelCmd)) &&
      !parseOutputType(output, params.output))
  {
    private_reader.fail("parameter '" + private_reader.resolveName("output") + "' = '" + output +
                        "' is invalid: it must be 'wheel_cmd' or 'cmd_vel'");
  }
  private_reader.readBool("serve_move_base", params.serve_move_base, true);
  reader.fail(private_reader.error());
  if (reader.ok())
  {
    const std::string ns = nh.getNamespace();
    reader.fail(params.validate(ns == "/" ? ns : ns + "/"));
  }
  if (!reader.ok())
  {
    throw std::invalid_argument(reader.error());
  }
  return params;
}

}  // namespace diffbot_control
