#pragma once

#include <diffbot_msgs/planar.h>

#include <string>
#include <vector>

namespace diffbot_sim
{

/**
 * \brief Physical parameters of the differential-drive robot (paper section II, SI units).
 *
 * The names match the keys of diffbot_description/config/diffbot.yaml.
 */
struct ModelParams
{
  double wheel_radius = 0.0;            ///< r, wheel radius [m]
  double wheel_separation = 0.0;        ///< L, distance between the wheels [m]
  double chassis_mass = 0.0;            ///< m_c, chassis mass [kg]
  double wheel_mass = 0.0;              ///< m_w, mass of one wheel with its motor [kg]
  double chassis_inertia = 0.0;         ///< J_c, chassis about the vertical axis through its CoM [kg m^2]
  double wheel_inertia = 0.0;           ///< J_w, wheel with motor about the wheel axis [kg m^2]
  double wheel_inertia_diameter = 0.0;  ///< J_m, wheel with motor about a wheel diameter [kg m^2]
  double com_offset = 0.0;              ///< d, CoM ahead of the axle midpoint along +x [m]
  double wheel_loop_gain = 0.0;         ///< K_in, internal wheel loop gain (eq 16) [N s/rad]
  double max_traction_force = 0.0;      ///< F_max, traction force limit of one wheel [N]

  /**
   * \brief Checks every value: finite, and strictly positive except com_offset (any finite value).
   * \return empty string when valid, otherwise one line naming the first bad key and its value.
   */
  std::string validate() const;

  /// \brief Total mass m = m_c + 2 m_w (eq 10) [kg].
  double totalMass() const;

  /// \brief Total moment of inertia J = m_c d^2 + m_w L^2 / 2 + J_c + 2 J_m (eq 11) [kg m^2].
  double totalInertia() const;

  /// \brief Mass seen by the linear dynamics, m + 2 J_w / r^2 (eq 14) [kg].
  double effectiveMass() const;

  /// \brief Inertia seen by the rotational dynamics, J + L^2 J_w / (2 r^2) (eq 15) [kg m^2].
  double effectiveInertia() const;

  /**
   * \brief Acceleration bound of the saturated motors, 2 F_max / m [m/s^2].
   *
   * It ignores the wheels' own inertia; the model's real acceleration from rest is
   * 2 F_max / effectiveMass() (eq 14), a little lower.
   */
  double maxLinearAcceleration() const;
};

/// \brief One physical key of a robot file and the field of ModelParams it fills.
struct ModelParamKey
{
  const char* name;             ///< the key, e.g. "wheel_radius"
  double ModelParams::*member;  ///< its field
};

/// \brief The physical keys, in the order diffbot.yaml lists them: the one table every reader and
///        writer of a robot file's physical keys goes through.
const std::vector<ModelParamKey>& modelParamKeys();

// The planar types and conversions shared with the controller (eq 2-4, angle wrapping).
using diffbot_msgs::planar::BodyVelocity;
using diffbot_msgs::planar::bodyFromWheelSpeeds;
using diffbot_msgs::planar::WheelSpeeds;
using diffbot_msgs::planar::wheelSpeedsFromBody;
using diffbot_msgs::planar::wrapAngle;

}  // namespace diffbot_sim
