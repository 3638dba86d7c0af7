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
  effective_mass_ = params_.effectiveMass();
  effective_inertia_ = params_.effectiveInertia();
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

Eigen::Vector2d DiffDriveModel::accelerations(double v, double omega) const
{
  const double r = params_.wheel_radius;
  const double track = params_.wheel_separation;
  const WheelSpeeds wheels = wheelSpeedsFromBody({ v, omega }, r, track);
  const double force_r =
      tractionForce(params_.wheel_loop_gain, params_.max_traction_force, reference_.right, wheels.right);
  const double force_l =
      tractionForce(params_.wheel_loop_gain, params_.max_traction_force, reference_.left, wheels.left);
  // tau = r F, so (tau_R + tau_L) / r = F_R + F_L and L / (2r) (tau_R - tau_L) = L / 2 (F_R - F_L).
  const double mc_d = params_.chassis_mass * params_.com_offset;
  return { (force_r + force_l + mc_d * omega * omega) / effective_mass_,                       // eq 14
           (track / 2.0 * (force_r - force_l) - mc_d * omega * v) / effective_inertia_ };     // eq 15
}

DiffDriveModel::Vector DiffDriveModel::derivative(const Vector& s) const
{
  const double v = s[kV];
  const double omega = s[kOmega];
  const WheelSpeeds wheels = wheelSpeedsFromBody({ v, omega }, params_.wheel_radius, params_.wheel_separation);
  const Eigen::Vector2d accel = accelerations(v, omega);

  Vector ds;
  ds[kX] = v * std::cos(s[kPhi]);  // eq 1
  ds[kY] = v * std::sin(s[kPhi]);  // eq 1
  ds[kPhi] = omega;                // eq 1
  ds[kV] = accel[0];
  ds[kOmega] = accel[1];
  ds[kThetaR] = wheels.right;
  ds[kThetaL] = wheels.left;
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
  // rk4Step() over derivative(), written out per component: the same floating-point operations in
  // the same order (so the same bits, see test_diff_drive_model's WrittenOutStepIsTheGenericRk4),
  // without 7-vector temporaries, and with the wheel speeds computed once per stage.
  const double r = params_.wheel_radius;
  const double half_track = params_.wheel_separation / 2.0;
  const double gain = params_.wheel_loop_gain;
  const double max_force = params_.max_traction_force;
  const double mc_d = params_.chassis_mass * params_.com_offset;
  const auto rate = [&](double phi, double v, double omega) {
    const double half_track_rate = omega * params_.wheel_separation / 2.0;  // as wheelSpeedsFromBody()
    const double wheel_r = (v + half_track_rate) / r;
    const double wheel_l = (v - half_track_rate) / r;
    const double force_r = tractionForce(gain, max_force, reference_.right, wheel_r);  // eq 16
    const double force_l = tractionForce(gain, max_force, reference_.left, wheel_l);
    StageRate k;
    k.x = v * std::cos(phi);  // eq 1
    k.y = v * std::sin(phi);
    k.phi = omega;
    k.v = (force_r + force_l + mc_d * omega * omega) / effective_mass_;                  // eq 14
    k.omega = (half_track * (force_r - force_l) - mc_d * omega * v) / effective_inertia_;  // eq 15
    k.theta_r = wheel_r;
    k.theta_l = wheel_l;
    return k;
  };
  const double half_dt = 0.5 * dt;
  const ModelState& s = state_;
  const StageRate k1 = rate(s.phi, s.v, s.omega);
  const StageRate k2 = rate(s.phi + half_dt * k1.phi, s.v + half_dt * k1.v, s.omega + half_dt * k1.omega);
  const StageRate k3 = rate(s.phi + half_dt * k2.phi, s.v + half_dt * k2.v, s.omega + half_dt * k2.omega);
  const StageRate k4 = rate(s.phi + dt * k3.phi, s.v + dt * k3.v, s.omega + dt * k3.omega);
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
