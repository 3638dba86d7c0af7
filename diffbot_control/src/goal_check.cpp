#include "diffbot_control/goal_check.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace diffbot_control
{

double quaternionTilt(double qx, double qy, double /*qz*/, double /*qw*/)
{
  // z axis of the rotation: its z component is 1 - 2 (qx^2 + qy^2) = cos(tilt).
  const double sin_half = std::min(1.0, std::sqrt(qx * qx + qy * qy));
  return 2.0 * std::asin(sin_half);
}

double quaternionYaw(double qx, double qy, double qz, double qw)
{
  return diffbot_sim::wrapAngle(std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)));
}

GoalCheck checkPlanarGoal(const PoseInput& pose, const std::string& field_prefix)
{
  GoalCheck check;
  const std::pair<const char*, double> fields[] = {
    { "position.x", pose.px },    { "position.y", pose.py },    { "position.z", pose.pz },
    { "orientation.x", pose.qx }, { "orientation.y", pose.qy }, { "orientation.z", pose.qz },
    { "orientation.w", pose.qw },
  };
  for (const auto& [name, value] : fields)
  {
    if (!std::isfinite(value))
    {
      std::ostringstream msg;
      msg << field_prefix << "." << name << " = " << value << " is not finite";
      check.error = msg.str();
      return check;
    }
  }

  const double norm = std::sqrt(pose.qx * pose.qx + pose.qy * pose.qy + pose.qz * pose.qz + pose.qw * pose.qw);
  if (norm < kQuaternionZeroLength)
  {
    check.error = field_prefix + ".orientation is a quaternion of zero length (all of x, y, z, w are 0)";
    return check;
  }
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance)
  {
    std::ostringstream msg;
    msg << field_prefix << ".orientation has length " << norm << ", more than " << kQuaternionNormTolerance * 100.0
        << "% from 1: not a rotation";
    check.error = msg.str();
    return check;
  }
  if (std::abs(norm - 1.0) > kQuaternionUnitEpsilon)
  {
    std::ostringstream msg;
    msg << field_prefix << ".orientation has length " << norm << ": normalised";
    check.warning = msg.str();
  }
  const double qx = pose.qx / norm;
  const double qy = pose.qy / norm;
  const double qz = pose.qz / norm;
  const double qw = pose.qw / norm;

  const double tilt = quaternionTilt(qx, qy, qz, qw);
  if (tilt > kMaxGoalTilt)
  {
    std::ostringstream msg;
    msg << field_prefix << ".orientation (x " << qx << ", y " << qy << ", z " << qz << ", w " << qw
        << ") tilts the robot out of the plane by " << tilt << " rad (more than " << kMaxGoalTilt
        << "): only rotations about z are accepted";
    check.error = msg.str();
    check.warning.clear();
    return check;
  }

  check.valid = true;
  check.pose.x = pose.px;
  check.pose.y = pose.py;
  check.pose.yaw = quaternionYaw(qx, qy, qz, qw);
  return check;
}

}  // namespace diffbot_control
