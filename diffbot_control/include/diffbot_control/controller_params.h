#pragma once

#include <cstdint>
#include <string>

#include "diffbot_control/posture_law.h"

namespace diffbot_control
{

/// Time the robot takes to stop after a zero command, used to decide that a goal is reached
/// (see goalReached()): the default robot's wheel loop (10 ms time constant) with its saturated
/// traction (3 m/s^2, ~40 rad/s^2) stops it from its usual final speeds within this [s].
constexpr double kStoppingTime = 0.05;

/**
 * \brief Parameters of the posture controller; the names match the keys of
 *        diffbot_bringup/config/diffbot.yaml.
 */
struct ControllerParams
{
  PostureGains gains;             ///< K1 [1/s], K2 [1/s], K3 [-]
  double control_rate = 50.0;     ///< controller timer [Hz]
  double xy_tolerance = 0.005;    ///< goal reached when rho is below this [m]
  double yaw_tolerance = 0.02;    ///< ... and |goal yaw - yaw| below this [rad]
  double max_wheel_speed = 6.0;   ///< largest commanded wheel speed [rad/s]
  double odom_timeout = 0.5;      ///< command zero when odometry is older than this [s]
  double wheel_radius = 0.033;    ///< r [m]
  double wheel_separation = 0.16; ///< L [m]
  bool lockstep = false;          ///< compute each tick from the odometry stamped at that tick

  /**
   * \brief Checks every value: finite and > 0.
   * \param key_prefix written before each key in the message, e.g. the namespace "/robot1/"
   * \return empty when valid, otherwise one line naming the first bad key and its value
   */
  std::string validate(const std::string& key_prefix = "") const;

  /// \brief The control period 1 / control_rate in whole nanoseconds, at least 1 [ns]: the grid of
  ///        the control ticks, shared by the controllers' timer and their lockstep tick test.
  int64_t controlPeriodNs() const;
};

}  // namespace diffbot_control
