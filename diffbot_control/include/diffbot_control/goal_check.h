#pragma once

// Validation of a goal pose before it reaches the posture law. ROS-free: the node copies the
// fields of geometry_msgs/Pose into a PoseInput.

#include <string>

#include "diffbot_control/posture_law.h"

namespace diffbot_control
{

/// A quaternion whose length differs from 1 by at most this fraction is normalised (with a warning) [-].
constexpr double kQuaternionNormTolerance = 0.01;
/// Below this difference of the length from 1 the quaternion counts as unit, without a warning [-].
constexpr double kQuaternionUnitEpsilon = 1.0e-6;
/// A quaternion shorter than this counts as of zero length [-].
constexpr double kQuaternionZeroLength = 1.0e-9;
/// Largest angle between the goal's z axis and the plane's normal for a planar goal [rad] (0.57 deg).
constexpr double kMaxGoalTilt = 0.01;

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

/// \brief Outcome of checkPlanarGoal().
struct GoalCheck
{
  bool valid = false;   ///< true when the pose can be used
  std::string error;    ///< why it was refused, naming the field (empty when valid)
  std::string warning;  ///< something corrected, e.g. a normalised quaternion (may be set when valid)
  Pose2D pose;          ///< the planar pose (x, y, yaw) when valid [m, m, rad]
};

/**
 * \brief Checks that a pose is a usable planar goal and extracts x, y, yaw.
 *
 * Refused: any non-finite field; a quaternion of zero length; one whose length differs from 1 by
 * more than kQuaternionNormTolerance; one that tilts the z axis by more than kMaxGoalTilt. A length
 * within the tolerance is normalised and reported in GoalCheck::warning.
 * \param pose the pose fields
 * \param field_prefix name of the pose in the messages, e.g. "target_pose.pose"
 * \return the result; error names the field, e.g. "target_pose.pose.position.x"
 */
GoalCheck checkPlanarGoal(const PoseInput& pose, const std::string& field_prefix = "pose");

/**
 * \brief Tilt of a rotation: the angle between the rotated z axis and z.
 * \param qx, qy, qz, qw a unit quaternion [-]
 * \return the tilt in [0, pi] [rad]
 */
double quaternionTilt(double qx, double qy, double qz, double qw);

/**
 * \brief Yaw of a rotation (rotation about z of the heading), for a unit quaternion.
 * \return yaw in (-pi, pi] [rad]
 */
double quaternionYaw(double qx, double qy, double qz, double qw);

}  // namespace diffbot_control
