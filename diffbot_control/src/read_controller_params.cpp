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
  reader.readDouble("K1", params.gains.k1);
  reader.readDouble("K2", params.gains.k2);
  reader.readDouble("K3", params.gains.k3);
  reader.readDouble("control_rate", params.control_rate);
  reader.readDouble("xy_tolerance", params.xy_tolerance);
  reader.readDouble("yaw_tolerance", params.yaw_tolerance);
  reader.readDouble("stopping_time", params.stopping_time);
  reader.readDouble("max_wheel_speed", params.limits.max_wheel_speed);
  reader.readDouble("max_linear_velocity", params.limits.max_linear_velocity, kNoLimit);
  reader.readDouble("max_angular_velocity", params.limits.max_angular_velocity, kNoLimit);
  reader.readDouble("odom_timeout", params.odom_timeout);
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
