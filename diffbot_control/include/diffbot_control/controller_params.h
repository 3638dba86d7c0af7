#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "diffbot_control/posture_law.h"

namespace diffbot_control
{

/// An unset optional velocity limit: no such limit [m/s] or [rad/s].
constexpr double kNoLimit = std::numeric_limits<double>::infinity();

/// \brief What the controller publishes.
enum class OutputType
{
  kWheelCmd,  ///< diffbot_msgs/WheelVelocities on wheel_cmd (stamped; required by lockstep)
  kCmdVel     ///< geometry_msgs/Twist on cmd_vel (any diff-drive base)
};

/**
 * \brief Parameters of the posture controller; the names match the keys of
 *        diffbot_control/config/posture_controller.yaml (gains, tolerances, timing) and of the robot's
 *        own YAML (wheel geometry, velocity limits). The defaults are those files' values for the
 *        default robot (test_defaults checks that they agree); the node requires every key.
 */
struct ControllerParams
{
  PostureGains gains;                        ///< K1 [1/s], K2 [1/s], K3 [-]
  double control_rate = 50.0;                ///< controller timer [Hz]
  double xy_tolerance = 0.005;               ///< goal reached when rho is below this [m]
  double yaw_tolerance = 0.02;               ///< ... and |goal yaw - yaw| below this [rad]
  /// ... and still within both after coasting on for this long with the measured velocity: the
  /// time the robot takes to stop after a zero command [s] (see goalReached()).
  double stopping_time = 0.05;
  double odom_timeout = 0.5;                 ///< abort the goal, command zero: odometry older than this [s]
  /// abort a goal that has made no progress (ProgressMonitor: the law's Lyapunov function) for this
  /// long, as move_base's controller_patience [s]
  double patience = 5.0;
  double wheel_radius = 0.033;               ///< r [m]
  double wheel_separation = 0.16;            ///< L [m]
  VelocityLimits limits;                     ///< max_wheel_speed, max_linear_velocity, max_angular_velocity
  /// once rho is inside half of xy_tolerance, hold the position and turn to the goal heading with
  /// omega = K2 (psi - phi) (DWA's latch_xy_goal_tolerance); false: the paper's law to the end
  bool turn_in_place = false;
  bool lockstep = false;                     ///< compute each tick from the odometry stamped at that tick
  OutputType output = OutputType::kWheelCmd;  ///< ~output
  bool serve_move_base = true;               ///< ~serve_move_base: serve the move_base action

  /**
   * \brief Checks every value: finite and > 0 (the optional velocity limits may be kNoLimit), and
   *        that lockstep is not combined with the cmd_vel output.
   * \param key_prefix written before each key in the message, e.g. the namespace "/robot1/"
   * \return empty when valid, otherwise one line naming the first bad key and its value
   */
  std::string validate(const std::string& key_prefix = "") const;

  /// \brief The control period 1 / control_rate in whole nanoseconds, at least 1 [ns]: the grid of
  ///        the control ticks, shared by the controllers' timer and their lockstep tick test.
  int64_t controlPeriodNs() const;
};

/**
 * \brief Reads the controller's own keys into their fields, in one order: the one list of them
 *        (gains, control_rate, tolerances, stopping_time, the velocity limits, odom_timeout, patience,
 *        turn_in_place; not the
 *        robot's wheel geometry, nor the node's lockstep and ~output). The optional
 *        max_linear_velocity and max_angular_velocity default to kNoLimit.
 * \tparam Reader has readDouble(key, double& value) for a required key and
 *         readDouble(key, double& value, double default_value) for an optional one and
 *         readBool(key, bool& value, bool default_value), e.g.
 *         diffbot_msgs::ParamReader
 */
template <class Reader>
void readControllerKeys(Reader& reader, ControllerParams& params)
{
  reader.readDouble("K1", params.gains.k1);
  reader.readDouble("K2", params.gains.k2);
  reader.readDouble("K3", params.gains.k3);
  reader.readDouble("control_rate", params.control_rate);
  reader.readDouble("xy_tolerance", params.xy_tolerance);
  reader.readDouble("yaw_tolerance", params.yaw_tolerance);
  reader.readDouble("stopping_time", params.stopping_time);
  reader.readDouble("max_wheel_speed", params.limits.max_wheel_speed);
  reader.readLimit("max_linear_velocity", params.limits.max_linear_velocity, kNoLimit);
  reader.readLimit("max_angular_velocity", params.limits.max_angular_velocity, kNoLimit);
  reader.readDouble("odom_timeout", params.odom_timeout);
  reader.readDouble("patience", params.patience);
  reader.readBool("turn_in_place", params.turn_in_place, false);
}

/**
 * \brief The ~output parameter's value as an OutputType.
 * \param text "wheel_cmd" or "cmd_vel"
 * \param[out] output set on success
 * \return false for any other text
 */
bool parseOutputType(const std::string& text, OutputType& output);

/// \brief The ~output value of an OutputType ("wheel_cmd" or "cmd_vel").
const char* outputTypeName(OutputType output);

}  // namespace diffbot_control
