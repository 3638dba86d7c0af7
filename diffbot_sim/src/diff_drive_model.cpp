#include "diffbot_sim/diff_drive_model.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "diffbot_sim/rk4.h"

namespace diffbot_sim
{
namespace
{
// Indices into the state vector.
constexpr int kX = 0;
constexpr int kY = 1;
constexpr int kPhi = 2;
constexpr int kV = 3;
constexpr int kOmega = 4;
constexpr int kThetaR = 5;
constexpr int kThetaL = 6;
}  // namespace

double tractionForce(double gain, double max_force, double reference, double actual)
{
  const double force = gain * (reference - actual);
  return std::clamp(force, -max_force, max_force);
}

DiffDriveModel::DiffDriveModel(const ModelParams& params) : params_(params)
{
  const std::string error = params.validate();
  if (!error.empty())
  {
    throw std::invalid_argument(error);
  }
  inverse_radius_ = 1.0 / params_.wheel_radius;
  inverse_mass_ = 1.0 / params_.effectiveMass();
  inverse_inertia_ = 1.0 / params_.effectiveInertia();
  half_track_ = params_.wheel_separation / 2.0;
  mc_d_ = params_.chassis_mass * params_.com_offset;
}

bool DiffDriveModel::setWheelReferences(const WheelSpeeds& reference)
{
  if (!std::isfinite(reference.right) || !std::isfinite(reference.left))
  {
    return false;
  }
  reference_ = reference;
  return true;
}

// Inline: the step's four stages call it; private, so every call is in this file.
[[gnu::always_inline]] inline DiffDriveModel::BodyRates DiffDriveModel::bodyRates(double v, double omega) const
{
  // Inverse of eq 4; the divisions by r, m + 2 J_w / r^2 and J + L^2 J_w / (2 r^2) are
  // multiplications by their inverses (computed once): they were the longest latencies in the
  // chain of an RK4 step's four stages.
  const double half_track_rate = omega * half_track_;
  BodyRates rates;
  rates.wheel_right = (v + half_track_rate) * inverse_radius_;
  rates.wheel_left = (v - half_track_rate) * inverse_radius_;
  const double force_r =
      tractionForce(params_.wheel_loop_gain, params_.max_traction_force, reference_.right, rates.wheel_right);
  const double force_l =
      tractionForce(params_.wheel_loop_gain, params_.max_traction_force, reference_.left, rates.wheel_left);
  // tau = r F, so (tau_R + tau_L) / r = F_R + F_L and L / (2r) (tau_R - tau_L) = L / 2 (F_R - F_L).
  rates.dv = (force_r + force_l + mc_d_ * omega * omega) * inverse_mass_;                // eq 14
  rates.domega = (half_track_ * (force_r - force_l) - mc_d_ * omega * v) * inverse_inertia_;  // eq 15
  return rates;
}

Eigen::Vector2d DiffDriveModel::accelerations(double v, double omega) const
{
  const BodyRates rates = bodyRates(v, omega);
  return { rates.dv, rates.domega };
}

DiffDriveModel::Vector DiffDriveModel::derivative(const Vector& s) const
{
  const double v = s[kV];
  const double omega = s[kOmega];
  const BodyRates rates = bodyRates(v, omega);

  Vector ds;
  ds[kX] = v * std::cos(s[kPhi]);  // eq 1
  ds[kY] = v * std::sin(s[kPhi]);  // eq 1
  ds[kPhi] = omega;                // eq 1
  ds[kV] = rates.dv;
  ds[kOmega] = rates.domega;
  ds[kThetaR] = rates.wheel_right;
  ds[kThetaL] = rates.wheel_left;
  return ds;
}

bool DiffDriveModel::stepVelocities(double dt)
{
  if (!std::isfinite(dt) || dt <= 0.0)
  {
    return false;
  }
  const Eigen::Vector2d next = rk4Step([this](const Eigen::Vector2d& s) { return accelerations(s[0], s[1]); },
                                       Eigen::Vector2d(state_.v, state_.omega), dt);
  state_.v = next[0];
  state_.omega = next[1];
  return true;
}

namespace
{
/// Largest heading change between RK4 stages (omega times half a step, or a step) for which
/// turnHeading() takes its series [rad]: the first term it leaves out is below 3e-24 of the result.
constexpr double kSeriesTurn = 1e-2;

/// Cosine and sine of a heading [-].
struct Heading
{
  double cos, sin;
};

/**
 * \brief The heading phi + turn from that of phi, by angle addition, the small turn's cosine and
 *        sine from their Taylor series (to turn^8 and turn^7); a larger turn by libm.
 *
 * An RK4 step evaluates cos and sin of phi at four stages that differ by omega dt / 2 or omega dt:
 * one libm pair a step instead of four (they were the largest cost of the step, see
 * docs/BENCHMARKS.md). The result differs from libm's at phi + turn by rounding only.
 */
inline Heading turnHeading(const Heading& heading, double phi, double turn)
{
  if (std::abs(turn) > kSeriesTurn)
  {
    return { std::cos(phi + turn), std::sin(phi + turn) };
  }
  const double t2 = turn * turn;
  const double cos_turn = 1.0 - t2 / 2.0 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0)));
  const double sin_turn = turn * (1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0)));
  return { heading.cos * cos_turn - heading.sin * sin_turn, heading.sin * cos_turn + heading.cos * sin_turn };
}

/// The derivative of the state at one RK4 stage (eq 1, 14-16); x, y and the wheel angles do not
/// enter it, so a stage needs only phi, v and omega.
struct StageRate
{
  double x, y, phi, v, omega, theta_r, theta_l;
};
}  // namespace

bool DiffDriveModel::step(double dt)
{
  if (!std::isfinite(dt) || dt <= 0.0)
  {
    return false;
  }
  // rk4Step() over derivative(), written out per component, without 7-vector temporaries: the same
  // operations in the same order but for the heading's cos and sin at the stages 2-4, which come
  // from the stage-1 values and the stage's turn (turnHeading()). test_diff_drive_model's
  // WrittenOutStep... compares it with rk4Step() over derivative() and with the textbook step.
  const auto rate = [this](const Heading& heading, double v, double omega) {
    const BodyRates body = bodyRates(v, omega);
    StageRate k;
    k.x = v * heading.cos;  // eq 1
    k.y = v * heading.sin;
    k.phi = omega;
    k.v = body.dv;
    k.omega = body.domega;
    k.theta_r = body.wheel_right;
    k.theta_l = body.wheel_left;
    return k;
  };
  const double half_dt = 0.5 * dt;
  const ModelState& s = state_;
  const Heading heading{ std::cos(s.phi), std::sin(s.phi) };
  const StageRate k1 = rate(heading, s.v, s.omega);
  const StageRate k2 =
      rate(turnHeading(heading, s.phi, half_dt * k1.phi), s.v + half_dt * k1.v, s.omega + half_dt * k1.omega);
  const StageRate k3 =
      rate(turnHeading(heading, s.phi, half_dt * k2.phi), s.v + half_dt * k2.v, s.omega + half_dt * k2.omega);
  const StageRate k4 = rate(turnHeading(heading, s.phi, dt * k3.phi), s.v + dt * k3.v, s.omega + dt * k3.omega);
  const double sixth_dt = dt / 6.0;
  const auto advance = [&](double value, double StageRate::*component) {
    return value + sixth_dt * (k1.*component + 2.0 * k2.*component + 2.0 * k3.*component + k4.*component);
  };
  ModelState next;
  next.x = advance(s.x, &StageRate::x);
  next.y = advance(s.y, &StageRate::y);
  next.phi = wrapAngle(advance(s.phi, &StageRate::phi));
  next.v = advance(s.v, &StageRate::v);
  next.omega = advance(s.omega, &StageRate::omega);
  next.theta_r = advance(s.theta_r, &StageRate::theta_r);
  next.theta_l = advance(s.theta_l, &StageRate::theta_l);
  state_ = next;
  return true;
}

bool DiffDriveModel::setPose(double x, double y, double phi)
{
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(phi))
  {
    return false;
  }
  state_.x = x;
  state_.y = y;
  state_.phi = wrapAngle(phi);
  state_.v = 0.0;
  state_.omega = 0.0;
  reference_ = {};
  return true;
}

bool DiffDriveModel::setState(const ModelState& s)
{
  if (!toVector(s).allFinite())
  {
    return false;
  }
  state_ = s;
  state_.phi = wrapAngle(s.phi);
  return true;
}

void DiffDriveModel::reset()
{
  state_ = {};
  reference_ = {};
}

WheelSpeeds DiffDriveModel::wheelSpeeds() const
{
  return wheelSpeedsFromBody({ state_.v, state_.omega }, params_.wheel_radius, params_.wheel_separation);
}

WheelSpeeds DiffDriveModel::tractionForces() const
{
  const WheelSpeeds wheels = wheelSpeeds();
  return { tractionForce(params_.wheel_loop_gain, params_.max_traction_force, reference_.right, wheels.right),
           tractionForce(params_.wheel_loop_gain, params_.max_traction_force, reference_.left, wheels.left) };
}

DiffDriveModel::Vector DiffDriveModel::toVector(const ModelState& s)
{
  Vector out;
  out << s.x, s.y, s.phi, s.v, s.omega, s.theta_r, s.theta_l;
  return out;
}

ModelState DiffDriveModel::fromVector(const Vector& s)
{
  ModelState out;
  out.x = s[kX];
  out.y = s[kY];
  out.phi = s[kPhi];
  out.v = s[kV];
  out.omega = s[kOmega];
  out.theta_r = s[kThetaR];
  out.theta_l = s[kThetaL];
  return out;
}

Eigen::Vector2d wheelAccelerationsMatrixForm(const ModelParams& params, const Eigen::Vector2d& wheel_speeds,
                                             const Eigen::Vector2d& torques)
{
  const double r = params.wheel_radius;
  const double track = params.wheel_separation;
  const double m = params.totalMass();
  const double inertia = params.totalInertia();
  const double k = r * r / (track * track);
  const double diagonal = params.wheel_inertia + k * (m * track * track / 4.0 + inertia);
  const double off_diagonal = k * (m * track * track / 4.0 - inertia);
  Eigen::Matrix2d mass_matrix;  // eq 6
  mass_matrix << diagonal, off_diagonal, off_diagonal, diagonal;
  const double omega = r * (wheel_speeds[0] - wheel_speeds[1]) / track;
  const double coriolis = r * r / track * params.chassis_mass * params.com_offset * omega;
  Eigen::Matrix2d coriolis_matrix;  // eq 7
  coriolis_matrix << 0.0, coriolis, -coriolis, 0.0;
  const Eigen::Matrix2d input_matrix = Eigen::Matrix2d::Identity();  // eq 8
  return mass_matrix.ldlt().solve(input_matrix * torques - coriolis_matrix * wheel_speeds);  // eq 5
}

}  // namespace diffbot_sim
