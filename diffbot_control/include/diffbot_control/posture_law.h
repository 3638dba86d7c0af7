#pragma once

// The posture control law of Cerkala et al. (2015), section III (after Aicardi et al. 1995), for a
// goal of any position and orientation. ROS-free: plain doubles in SI units.

#include <diffbot_msgs/planar.h>

#include <limits>
#include <string>

namespace diffbot_control
{

using diffbot_msgs::planar::BodyVelocity;
using diffbot_msgs::planar::Pose2D;
using diffbot_msgs::planar::WheelSpeeds;

/// Below this |alpha| cos(alpha) sin(alpha) / alpha is taken from its Taylor series [rad].
constexpr double kSmallAlpha = 1.0e-4;

/// \brief The errors of the posture law, expressed in the goal's frame.
struct PostureErrors
{
  double rho = 0.0;        ///< distance to the goal position (eq 17) [m]
  double delta = 0.0;      ///< direction from the robot to the goal in the goal frame (eq 18-21 by atan2), (-pi, pi] [rad]
  double alpha = 0.0;      ///< orientation error delta - (phi - psi) (eq 22), (-pi, pi] [rad]
  double yaw_error = 0.0;  ///< goal yaw minus robot yaw, psi - phi, (-pi, pi] [rad]
};

/// \brief The three gains of eq 23-24; all must be finite and > 0. The defaults are those of
///        config/posture_controller.yaml (test_defaults checks that they agree).
struct PostureGains
{
  double k1 = 2.0;  ///< K1, gain on rho in v = K1 rho cos(alpha) [1/s]
  double k2 = 6.0;  ///< K2, gain on alpha in omega [1/s]
  double k3 = 2.0;  ///< K3, weight of delta in omega [-]

  /**
   * \brief Checks the gains.
   * \return empty when valid, otherwise one line naming the first bad gain ("K1", "K2" or "K3") and its value
   */
  std::string validate() const;
};

/**
 * \brief Errors rho, delta, alpha (eq 17-22) of a robot pose with respect to a goal pose.
 *
 * The robot pose is expressed in the goal's frame, so the paper's formulas (written for a goal
 * orientation of 0) apply to any goal orientation psi: delta = wrap(atan2(dy, dx) - psi) with
 * (dx, dy) = goal - robot, alpha = wrap(delta - wrap(phi - psi)). At rho = 0, delta = 0.
 * \param robot robot pose [m, m, rad]
 * \param goal goal pose [m, m, rad]
 * \return the errors; every angle wrapped to (-pi, pi]
 */
PostureErrors postureErrors(const Pose2D& robot, const Pose2D& goal);

/**
 * \brief cos(alpha) sin(alpha) / alpha, with its limit 1 at alpha = 0.
 * \param alpha orientation error [rad]
 * \return the factor of eq 24 [-]
 */
double cosSinOverAlpha(double alpha);

/**
 * \brief The control law v = K1 rho cos(alpha) (eq 23),
 *        omega = K2 alpha + K1 cos(alpha) sin(alpha) / alpha (alpha + K3 delta) (eq 24).
 */
class PostureLaw
{
public:
  /**
   * \brief Builds the law.
   * \param gains K1, K2, K3, all finite and > 0
   * \throws std::invalid_argument naming the first bad gain
   */
  explicit PostureLaw(const PostureGains& gains);

  /**
   * \brief Replaces the gains when they are valid.
   * \param gains new K1, K2, K3
   * \return empty on success; otherwise the error naming the bad gain (the previous gains stay)
   */
  std::string setGains(const PostureGains& gains);

  /// \brief The gains in use.
  const PostureGains& gains() const { return gains_; }

  /**
   * \brief Body velocity commanded for the given errors (eq 23-24).
   * \param errors rho [m], alpha [rad], delta [rad]
   * \return v [m/s], omega [rad/s]
   */
  BodyVelocity command(const PostureErrors& errors) const;

  /**
   * \brief Lyapunov function V = (rho^2 + alpha^2 + K3 delta^2) / 2 of the closed loop.
   * \param errors rho [m], alpha [rad], delta [rad]
   * \return V [mixed units; non-increasing along the closed loop]
   */
  double lyapunov(const PostureErrors& errors) const;

private:
  PostureGains gains_;
};

/**
 * \brief Whether the goal counts as reached: rho < xy_tolerance and |yaw error| < yaw_tolerance now,
 *        and still after the robot has coasted on for stopping_time with its current velocity.
 *
 * Near the goal the law can still turn the robot fast (delta and alpha are ill-defined as rho goes
 * to 0); a robot that crosses the tolerance band while turning would stop outside it. The second
 * condition waits until it would come to rest inside.
 * \param robot robot pose [m, m, rad]
 * \param velocity measured body velocity v [m/s], omega [rad/s]; non-finite values count as zero
 * \param goal goal pose [m, m, rad]
 * \param xy_tolerance [m]
 * \param yaw_tolerance [rad]
 * \param stopping_time time the robot needs to stop after a zero command [s]
 */
bool goalReached(const Pose2D& robot, const BodyVelocity& velocity, const Pose2D& goal, double xy_tolerance,
                 double yaw_tolerance, double stopping_time);

/// \brief A body velocity turned into wheel speeds, limited in magnitude.
struct WheelCommand
{
  WheelSpeeds wheels;  ///< right and left wheel angular velocity [rad/s]
  BodyVelocity body;   ///< body velocity the limited wheel speeds give [m/s, rad/s]
  double scale = 1.0;  ///< factor applied to the requested v and omega, in (0, 1] [-]
};

/**
 * \brief Wheel angular velocities of a body velocity (eq 2-3), both scaled by the same factor when
 *        one would exceed max_wheel_speed, so the curvature omega / v of the path is kept.
 * \param body requested v [m/s] and omega [rad/s]
 * \param wheel_radius r [m], > 0
 * \param wheel_separation L [m], > 0
 * \param max_wheel_speed largest wheel speed magnitude allowed [rad/s], > 0
 * \return the limited command; zero when an input is not finite or a geometry value not > 0
 */
WheelCommand limitWheelSpeeds(const BodyVelocity& body, double wheel_radius, double wheel_separation,
                              double max_wheel_speed);

/// \brief The velocity limits of a robot; every limit must be > 0, the optional ones may be infinite.
struct VelocityLimits
{
  double max_wheel_speed = 6.0;  ///< largest wheel speed magnitude [rad/s]
  double max_linear_velocity = std::numeric_limits<double>::infinity();   ///< largest |v| [m/s]; inf: none
  double max_angular_velocity = std::numeric_limits<double>::infinity();  ///< largest |omega| [rad/s]; inf: none
};

/**
 * \brief Like limitWheelSpeeds(), with every limit at once: v and omega are scaled by one common
 *        factor, the largest in (0, 1] that keeps both wheels, |v| and |omega| within their limits,
 *        so the curvature omega / v of the path is kept.
 * \param body requested v [m/s] and omega [rad/s]
 * \param wheel_radius r [m], > 0
 * \param wheel_separation L [m], > 0
 * \param limits the limits, each > 0 (the optional ones may be infinite)
 * \return the limited command; zero when an input is not finite or a geometry value or limit not > 0
 */
WheelCommand limitVelocity(const BodyVelocity& body, double wheel_radius, double wheel_separation,
                           const VelocityLimits& limits);

}  // namespace diffbot_control
