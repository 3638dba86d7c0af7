#pragma once

// Planar geometry shared by the simulator, the controller and the tools: poses, body and wheel
// velocities (eq 2-4 of Cerkala et al. 2015), angle wrapping, and the check that a pose message
// holds a usable planar pose. ROS-free and header-only, so the ROS-free cores of every package
// can use it; ROS code converts quaternions with tf2 (tf2::getYaw, tf2::Quaternion::setRPY) and
// only hands the fields of a geometry_msgs/Pose to checkPlanarPose().
//
// tf2's utils.h is not used here because it pulls in the message headers; quaternionYaw() is the
// one small copy of its getYaw() that the cores keep.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

namespace diffbot_msgs
{
namespace planar
{

/// A quaternion whose length differs from 1 by at most this fraction is normalised (with a warning) [-].
constexpr double kQuaternionNormTolerance = 0.01;
/// Below this difference of the length from 1 the quaternion counts as unit, without a warning [-].
constexpr double kQuaternionUnitEpsilon = 1.0e-6;
/// A quaternion shorter than this counts as of zero length [-].
constexpr double kQuaternionZeroLength = 1.0e-9;
/// Largest angle between a pose's z axis and the plane's normal for a planar pose [rad] (0.57 deg).
constexpr double kMaxTilt = 0.01;

/// \brief A planar pose: position and heading about +z.
struct Pose2D
{
  double x = 0.0;    ///< position [m]
  double y = 0.0;    ///< position [m]
  double yaw = 0.0;  ///< heading about +z [rad]
};

/// \brief Angular velocities of the two wheels [rad/s].
struct WheelSpeeds
{
  double right = 0.0;  ///< omega_R [rad/s]
  double left = 0.0;   ///< omega_L [rad/s]
};

/// \brief Body velocities of the robot in its base frame [m/s], [rad/s].
struct BodyVelocity
{
  double v = 0.0;      ///< linear velocity along +x [m/s]
  double omega = 0.0;  ///< angular velocity about +z [rad/s]
};

/**
 * \brief Wheel angular velocities of a body velocity (eq 2-3).
 * \param body linear [m/s] and angular [rad/s] velocity
 * \param wheel_radius r [m]
 * \param wheel_separation L [m]
 * \return right and left wheel angular velocity [rad/s]
 */
inline WheelSpeeds wheelSpeedsFromBody(const BodyVelocity& body, double wheel_radius, double wheel_separation)
{
  const double half_track_rate = body.omega * wheel_separation / 2.0;
  return { (body.v + half_track_rate) / wheel_radius, (body.v - half_track_rate) / wheel_radius };
}

/**
 * \brief Body velocity of the wheel angular velocities (eq 4).
 * \param wheels right and left wheel angular velocity [rad/s]
 * \param wheel_radius r [m]
 * \param wheel_separation L [m]
 * \return v [m/s], omega [rad/s]
 */
inline BodyVelocity bodyFromWheelSpeeds(const WheelSpeeds& wheels, double wheel_radius, double wheel_separation)
{
  return { wheel_radius * (wheels.right + wheels.left) / 2.0,
           wheel_radius * (wheels.right - wheels.left) / wheel_separation };
}

/**
 * \brief Wraps an angle to (-pi, pi]; a non-finite angle is returned as it is.
 * \param angle [rad]
 * \return the same direction in (-pi, pi] [rad]
 */
inline double wrapAngle(double angle)
{
  if (angle > -M_PI && angle <= M_PI)
  {
    return angle;  // already wrapped: remainder() would return it unchanged, at a libm call's cost
  }
  if (!std::isfinite(angle))
  {
    return angle;
  }
  // remainder() gives [-pi, pi]; move -pi to +pi so the range is (-pi, pi].
  double wrapped = std::remainder(angle, 2.0 * M_PI);
  if (wrapped <= -M_PI)
  {
    wrapped += 2.0 * M_PI;
  }
  return wrapped;
}

/**
 * \brief Yaw of a unit quaternion (the rotation about z of the heading), as tf2::getYaw gives it.
 * \param qx, qy, qz, qw a unit quaternion [-]
 * \return yaw in (-pi, pi] [rad]
 */
inline double quaternionYaw(double qx, double qy, double qz, double qw)
{
  return wrapAngle(std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)));
}

/**
 * \brief Tilt of a rotation: the angle between the rotated z axis and z.
 * \param qx, qy a unit quaternion's x and y [-] (z and w do not tilt)
 * \return the tilt in [0, pi] [rad]
 */
inline double quaternionTilt(double qx, double qy)
{
  // z axis of the rotation: its z component is 1 - 2 (qx^2 + qy^2) = cos(tilt).
  const double sin_half = std::min(1.0, std::sqrt(qx * qx + qy * qy));
  return 2.0 * std::asin(sin_half);
}

/// \brief The fields of a geometry_msgs/Pose.
struct PoseInput
{
  double px = 0.0;  ///< position.x [m]
  double py = 0.0;  ///< position.y [m]
  double pz = 0.0;  ///< position.z [m] (must be finite; otherwise ignored: the robot is planar)
  double qx = 0.0;  ///< orientation.x [-]
  double qy = 0.0;  ///< orientation.y [-]
  double qz = 0.0;  ///< orientation.z [-]
  double qw = 1.0;  ///< orientation.w [-]
};

/// \brief Which quaternion lengths checkPlanarPose() normalises.
enum class QuaternionLength
{
  kNearUnit,   ///< within kQuaternionNormTolerance of 1 (odometry, pose estimates); refused beyond
  kAnyNonZero  ///< any finite, non-zero length, as move_base takes goals (with a warning)
};

/// \brief Outcome of checkPlanarPose().
struct PoseCheck
{
  bool valid = false;   ///< true when the pose can be used
  std::string error;    ///< why it was refused, naming the field (empty when valid)
  std::string warning;  ///< something corrected, e.g. a normalised quaternion (may be set when valid)
  Pose2D pose;          ///< the planar pose (x, y, yaw) when valid [m, m, rad]
};

/**
 * \brief Checks that a pose is a usable planar pose and extracts x, y, yaw.
 *
 * Refused: any non-finite field; a quaternion of zero length; with QuaternionLength::kNearUnit one
 * whose length differs from 1 by more than kQuaternionNormTolerance; one that tilts the z axis by
 * more than kMaxTilt. Any other length is normalised and reported in PoseCheck::warning.
 * \param pose the pose fields
 * \param field_prefix name of the pose in the messages, e.g. "target_pose.pose"
 * \param lengths which lengths are normalised rather than refused
 * \return the result; error names the field, e.g. "target_pose.pose.position.x"
 */
inline PoseCheck checkPlanarPose(const PoseInput& pose, const std::string& field_prefix = "pose",
                                 QuaternionLength lengths = QuaternionLength::kNearUnit)
{
  PoseCheck check;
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
  if (lengths == QuaternionLength::kNearUnit && std::abs(norm - 1.0) > kQuaternionNormTolerance)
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

  const double tilt = quaternionTilt(qx, qy);
  if (tilt > kMaxTilt)
  {
    std::ostringstream msg;
    msg << field_prefix << ".orientation (x " << qx << ", y " << qy << ", z " << qz << ", w " << qw
        << ") tilts the robot out of the plane by " << tilt << " rad (more than " << kMaxTilt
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

/**
 * \brief A frame name without its leading slash (tf2 names have none).
 * \param frame a frame id, e.g. "/odom"
 * \return e.g. "odom"
 */
inline std::string stripSlash(const std::string& frame)
{
  return (!frame.empty() && frame.front() == '/') ? frame.substr(1) : frame;
}

}  // namespace planar
}  // namespace diffbot_msgs
