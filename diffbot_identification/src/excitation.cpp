#include "diffbot_identification/excitation.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace diffbot_identification
{
namespace
{
/// Every step is held at least this long [s].
constexpr double kMinHold = 0.2;
/// ... and at least this many time constants of the slower of the linear and rotational loops [-].
constexpr double kSettleTimeConstants = 8.0;
/// Hold of an arc or a spin, before a box shrinks it: long enough for a steady state [s].
constexpr double kTurnHold = 0.6;
/// Rest before the first step [s].
constexpr double kLeadIn = 0.2;
/// Rest after the last step: the robot comes to a stop inside the profile [s].
constexpr double kTail = 0.4;
/// Inner wheel of the two-wheel arcs, as a fraction of the outer one [-].
constexpr double kArcInnerFraction = 1.0 / 3.0;
/// The kinematic prediction must stay within this fraction of the box: the real path lags it [-].
constexpr double kBoxMargin = 0.8;
/// Scales tried, in order, to fit a box: holds of the arcs and spins, then the wheel speeds [-].
constexpr double kHoldScales[] = { 1.0, 0.75, 0.5 };
constexpr double kSpeedScales[] = { 1.0, 0.85, 0.7, 0.55, 0.4 };
/// Times closer than this are the same instant (a tick computed as k * period) [s].
constexpr double kTimeEpsilon = 1.0e-9;
/// Below this |omega| an arc is integrated as a straight line [rad/s].
constexpr double kStraightOmega = 1.0e-12;

}  // namespace

const char* phaseName(Phase phase)
{
  switch (phase)
  {
    case Phase::kRest:
      return "rest";
    case Phase::kLinear:
      return "linear";
    case Phase::kSaturating:
      return "saturating";
    case Phase::kTurning:
      return "turning";
  }
  return "unknown";
}

ExcitationProfile::ExcitationProfile(const RobotFile& robot, const ExcitationOptions& options)
  : robot_(robot), options_(options)
{
  std::string error = robot.params.validate();
  if (error.empty() && !(std::isfinite(robot.max_wheel_speed) && robot.max_wheel_speed > 0.0))
  {
    error = "max_wheel_speed must be finite and > 0";
  }
  if (error.empty() && !(std::isfinite(options.control_period) && options.control_period > 0.0))
  {
    error = "the control period must be finite and > 0";
  }
  if (error.empty() && !(std::isfinite(options.speed_fraction) && options.speed_fraction > 0.0 &&
                         options.speed_fraction <= 1.0))
  {
    error = "speed_fraction must be in (0, 1]";
  }
  if (error.empty() && !(std::isfinite(options.box_half_size) && options.box_half_size >= 0.0))
  {
    error = "the box half-size must be finite and >= 0 (0: no box)";
  }
  if (!error.empty())
  {
    throw std::invalid_argument("excitation: " + error);
  }
  if (options.box_half_size == 0.0)
  {
    error = build(1.0, 1.0);
    if (!error.empty())
    {
      throw std::invalid_argument("excitation: " + error);
    }
    return;
  }
  double smallest = -1.0;  // smallest excursion of a profile that could be built [m]
  for (const double speed_scale : kSpeedScales)
  {
    for (const double hold_scale : kHoldScales)
    {
      error = build(hold_scale, speed_scale);
      if (!error.empty())
      {
        break;  // slower steps no longer saturate
      }
      const double reach = kinematicExcursion().halfSize();
      if (reach <= kBoxMargin * options.box_half_size)
      {
        return;
      }
      smallest = smallest < 0.0 ? reach : std::min(smallest, reach);
    }
    if (!error.empty())
    {
      break;
    }
  }
  std::ostringstream text;
  text << "excitation: no profile fits a box of half-size " << options.box_half_size << " m";
  if (smallest >= 0.0)
  {
    text << ": the smallest saturating one reaches " << smallest << " m from the start, which needs a half-size of "
         << smallest / kBoxMargin << " m";
  }
  if (!error.empty())
  {
    text << " (" << error << ")";
  }
  throw std::invalid_argument(text.str());
}

double ExcitationProfile::roundUp(double duration) const
{
  return std::ceil(duration / options_.control_period - kTimeEpsilon) * options_.control_period;
}

void ExcitationProfile::add(Phase phase, double duration, double right, double left)
{
  Segment segment;
  segment.phase = phase;
  segment.start = duration_;
  segment.duration = roundUp(duration);
  segment.reference = { right, left };
  segments_.push_back(segment);
  duration_ += segment.duration;
}

std::string ExcitationProfile::build(double hold_scale, double speed_scale)
{
  segments_.clear();
  duration_ = 0.0;
  const diffbot_sim::ModelParams& p = robot_.params;
  const double r = p.wheel_radius;
  const double track = p.wheel_separation;
  const double mass = p.effectiveMass();
  const double inertia = p.effectiveInertia();
  const double knee = p.max_traction_force / p.wheel_loop_gain;  // wheel speed error at which F = F_max [rad/s]
  const double top = options_.speed_fraction * speed_scale * robot_.max_wheel_speed;  // [rad/s]

  // Wheel speed error decay while saturated: straight 2 F_max / (M r), rotation L^2 F_max / (2 r I) [rad/s^2].
  const double straight_rate = 2.0 * p.max_traction_force / (mass * r);
  const double rotation_rate = track * track * p.max_traction_force / (2.0 * r * inertia);
  linear_step_ = std::min(top, kLinearFraction * knee);
  straight_step_ = std::min(top, knee + straight_rate * kTargetSaturatedTime);
  rotation_step_ = std::min(top, knee + rotation_rate * kTargetSaturatedTime);
  if (straightSaturatedTime(true) < kMinSaturatedTime || rotationSaturatedTime(true) < kMinSaturatedTime)
  {
    std::ostringstream text;
    text << "wheel speeds up to " << top << " rad/s (" << options_.speed_fraction * speed_scale
         << " of max_wheel_speed " << robot_.max_wheel_speed << " rad/s) cannot saturate the wheel loop for "
         << kMinSaturatedTime << " s: the straight reversal saturates for " << straightSaturatedTime(true)
         << " s, the rotational one for " << rotationSaturatedTime(true) << " s (F_max / K_in = " << knee
         << " rad/s)";
    return text.str();
  }

  const double tau = std::max(mass * r / (2.0 * p.wheel_loop_gain),
                              2.0 * r * inertia / (track * track * p.wheel_loop_gain));  // [s]
  const double hold = std::max(kMinHold, kSettleTimeConstants * tau);
  const double saturated_hold =
      std::max(hold, std::max(straightSaturatedTime(true), rotationSaturatedTime(true)) + kSettleTimeConstants * tau);
  const double turn_hold = std::max(saturated_hold, kTurnHold * hold_scale);

  add(Phase::kRest, kLeadIn, 0.0, 0.0);
  // Linear regime: straight and turning steps of both signs, each back to rest.
  const double a = linear_step_;
  const std::pair<double, double> linear_steps[] = { { a, a }, { -a, -a }, { a, -a }, { -a, a } };
  for (const auto& [right, left] : linear_steps)
  {
    add(Phase::kLinear, hold, right, left);
    add(Phase::kRest, hold, 0.0, 0.0);
  }
  // Saturation: a step from rest, its reversal (twice the step), back to rest; then the other sign.
  for (const double s : { straight_step_, -straight_step_ })
  {
    add(Phase::kSaturating, saturated_hold, s, s);
    add(Phase::kSaturating, saturated_hold, -s, -s);
    add(Phase::kRest, saturated_hold, 0.0, 0.0);
  }
  for (const double s : { rotation_step_, -rotation_step_ })
  {
    add(Phase::kSaturating, saturated_hold, s, -s);
    add(Phase::kSaturating, saturated_hold, -s, s);
    add(Phase::kRest, saturated_hold, 0.0, 0.0);
  }
  // Turning while moving: two arcs forward (left then right: omega changes sign at speed), retraced
  // backwards; the same with one wheel still; then spins both ways (omega^2 at v = 0).
  for (const double inner : { kArcInnerFraction * top, 0.0 })
  {
    add(Phase::kTurning, turn_hold, top, inner);
    add(Phase::kTurning, turn_hold, inner, top);
    add(Phase::kTurning, turn_hold, -inner, -top);
    add(Phase::kTurning, turn_hold, -top, -inner);
    add(Phase::kRest, hold, 0.0, 0.0);
  }
  add(Phase::kTurning, turn_hold, top, -top);
  add(Phase::kRest, hold, 0.0, 0.0);
  add(Phase::kTurning, turn_hold, -top, top);
  add(Phase::kRest, kTail, 0.0, 0.0);
  return "";
}

const Segment* ExcitationProfile::segmentAt(double t) const
{
  if (!(t >= -kTimeEpsilon) || t >= duration_ - kTimeEpsilon)
  {
    return nullptr;
  }
  auto next = std::upper_bound(segments_.begin(), segments_.end(), t + kTimeEpsilon,
                               [](double time, const Segment& segment) { return time < segment.start; });
  return next == segments_.begin() ? nullptr : &*(next - 1);
}

WheelSpeeds ExcitationProfile::at(double t) const
{
  const Segment* segment = segmentAt(t);
  return segment != nullptr ? segment->reference : WheelSpeeds{};
}

double ExcitationProfile::peakWheelSpeed() const
{
  double peak = 0.0;
  for (const Segment& segment : segments_)
  {
    peak = std::max({ peak, std::abs(segment.reference.right), std::abs(segment.reference.left) });
  }
  return peak;
}

double ExcitationProfile::straightSaturatedTime(bool reversal) const
{
  const diffbot_sim::ModelParams& p = robot_.params;
  const double step = (reversal ? 2.0 : 1.0) * straight_step_;
  const double knee = p.max_traction_force / p.wheel_loop_gain;
  return std::max(0.0, step - knee) * p.effectiveMass() * p.wheel_radius / (2.0 * p.max_traction_force);
}

double ExcitationProfile::rotationSaturatedTime(bool reversal) const
{
  const diffbot_sim::ModelParams& p = robot_.params;
  const double step = (reversal ? 2.0 : 1.0) * rotation_step_;
  const double knee = p.max_traction_force / p.wheel_loop_gain;
  return std::max(0.0, step - knee) * 2.0 * p.wheel_radius * p.effectiveInertia() /
         (p.wheel_separation * p.wheel_separation * p.max_traction_force);
}

Excursion ExcitationProfile::kinematicExcursion(double step) const
{
  Excursion extent;
  double x = 0.0;
  double y = 0.0;
  double phi = 0.0;
  for (const Segment& segment : segments_)
  {
    const diffbot_msgs::planar::BodyVelocity body = diffbot_msgs::planar::bodyFromWheelSpeeds(
        segment.reference, robot_.params.wheel_radius, robot_.params.wheel_separation);
    const int steps = std::max(1, static_cast<int>(std::ceil(segment.duration / step)));
    const double dt = segment.duration / steps;
    for (int i = 0; i < steps; ++i)
    {
      // Exact integration of eq 1 at constant v, omega.
      if (std::abs(body.omega) < kStraightOmega)
      {
        x += body.v * std::cos(phi) * dt;
        y += body.v * std::sin(phi) * dt;
      }
      else
      {
        const double next = phi + body.omega * dt;
        x += body.v / body.omega * (std::sin(next) - std::sin(phi));
        y -= body.v / body.omega * (std::cos(next) - std::cos(phi));
        phi = next;
      }
      extent.max_abs_x = std::max(extent.max_abs_x, std::abs(x));
      extent.max_abs_y = std::max(extent.max_abs_y, std::abs(y));
    }
  }
  return extent;
}

}  // namespace diffbot_identification
