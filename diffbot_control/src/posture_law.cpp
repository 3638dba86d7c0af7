#include "diffbot_control/posture_law.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace diffbot_control
{

using diffbot_msgs::planar::wrapAngle;

std::string PostureGains::validate() const
{
  const std::pair<const char*, double> gains[] = { { "K1", k1 }, { "K2", k2 }, { "K3", k3 } };
  for (const auto& [name, value] : gains)
  {
    if (!std::isfinite(value) || value <= 0.0)
    {
      std::ostringstream msg;
      msg << "gain '" << name << "' = " << value << " is invalid: it must be a finite number > 0";
      return msg.str();
    }
  }
  return {};
}

PostureErrors postureErrors(const Pose2D& robot, const Pose2D& goal)
{
  const double dx = goal.x - robot.x;
  const double dy = goal.y - robot.y;
  // (dx, dy) rotated into the goal's frame: the paper's case of goal orientation 0.
  const double cos_psi = std::cos(goal.yaw);
  const double sin_psi = std::sin(goal.yaw);
  const double ex = cos_psi * dx + sin_psi * dy;
  const double ey = -sin_psi * dx + cos_psi * dy;

  PostureErrors errors;
  errors.rho = std::hypot(dx, dy);
  errors.delta = wrapAngle(std::atan2(ey, ex));  // atan2(0, 0) = 0 at the goal
  const double phi_in_goal = wrapAngle(robot.yaw - goal.yaw);
  errors.alpha = wrapAngle(errors.delta - phi_in_goal);
  errors.yaw_error = wrapAngle(goal.yaw - robot.yaw);
  return errors;
}

double cosSinOverAlpha(double alpha)
{
  if (std::abs(alpha) < kSmallAlpha)
  {
    // cos a sin a / a = sin(2a) / (2a) = 1 - (2a)^2 / 6 + O(a^4)
    return 1.0 - 2.0 * alpha * alpha / 3.0;
  }
  return std::cos(alpha) * std::sin(alpha) / alpha;
}

PostureLaw::PostureLaw(const PostureGains& gains)
{
  const std::string error = gains.validate();
  if (!error.empty())
  {
    throw std::invalid_argument(error);
  }
  gains_ = gains;
}

std::string PostureLaw::setGains(const PostureGains& gains)
{
  std::string error = gains.validate();
  if (error.empty())
  {
    gains_ = gains;
  }
  return error;
}

BodyVelocity PostureLaw::command(const PostureErrors& errors) const
{
  BodyVelocity body;
  body.v = gains_.k1 * errors.rho * std::cos(errors.alpha);
  body.omega = gains_.k2 * errors.alpha +
               gains_.k1 * cosSinOverAlpha(errors.alpha) * (errors.alpha + gains_.k3 * errors.delta);
  return body;
}

double PostureLaw::lyapunov(const PostureErrors& errors) const
{
  return 0.5 * (errors.rho * errors.rho + errors.alpha * errors.alpha + gains_.k3 * errors.delta * errors.delta);
}

bool goalReached(const Pose2D& robot, const BodyVelocity& velocity, const Pose2D& goal, double xy_tolerance,
                 double yaw_tolerance, double stopping_time)
{
  const auto within = [&](const Pose2D& pose) {
    const PostureErrors e = postureErrors(pose, goal);
    return e.rho < xy_tolerance && std::abs(e.yaw_error) < yaw_tolerance;
  };
  if (!within(robot))
  {
    return false;
  }
  const double v = std::isfinite(velocity.v) ? velocity.v : 0.0;
  const double omega = std::isfinite(velocity.omega) ? velocity.omega : 0.0;
  const double t = std::isfinite(stopping_time) && stopping_time > 0.0 ? stopping_time : 0.0;
  const Pose2D coasted{ robot.x + v * t * std::cos(robot.yaw), robot.y + v * t * std::sin(robot.yaw),
                        robot.yaw + omega * t };
  return within(coasted);
}

WheelCommand limitWheelSpeeds(const BodyVelocity& body, double wheel_radius, double wheel_separation,
                              double max_wheel_speed)
{
  VelocityLimits limits;
  limits.max_wheel_speed = max_wheel_speed;
  return limitVelocity(body, wheel_radius, wheel_separation, limits);
}

WheelCommand limitVelocity(const BodyVelocity& body, double wheel_radius, double wheel_separation,
                           const VelocityLimits& limits)
{
  WheelCommand command;
  const bool inputs_finite = std::isfinite(body.v) && std::isfinite(body.omega) && std::isfinite(wheel_radius) &&
                             std::isfinite(wheel_separation) && std::isfinite(limits.max_wheel_speed);
  const bool limits_valid = limits.max_wheel_speed > 0.0 && limits.max_linear_velocity > 0.0 &&
                            limits.max_angular_velocity > 0.0;  // false for NaN too
  if (!inputs_finite || !limits_valid || wheel_radius <= 0.0 || wheel_separation <= 0.0)
  {
    command.scale = 0.0;
    return command;
  }
  const WheelSpeeds requested = diffbot_msgs::planar::wheelSpeedsFromBody(body, wheel_radius, wheel_separation);
  // Each limit allows a factor limit / |value| (>= 1 when within it); the command takes the smallest.
  const std::pair<double, double> bounds[] = {
    { std::max(std::abs(requested.right), std::abs(requested.left)), limits.max_wheel_speed },
    { std::abs(body.v), limits.max_linear_velocity },
    { std::abs(body.omega), limits.max_angular_velocity },
  };
  command.scale = 1.0;
  for (const auto& [magnitude, limit] : bounds)
  {
    if (magnitude > limit)
    {
      command.scale = std::min(command.scale, limit / magnitude);
    }
  }
  command.wheels.right = command.scale * requested.right;
  command.wheels.left = command.scale * requested.left;
  command.body.v = command.scale * body.v;
  command.body.omega = command.scale * body.omega;
  return command;
}

}  // namespace diffbot_control
