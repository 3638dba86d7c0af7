#include "residuals.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace diffbot_identification
{
namespace
{
// Why an output-error fit and not least squares on finite-difference accelerations: the wheel
// loop's time constant M r / (2 K_in) is about 10 ms for the default robot, one odometry period,
// so a difference quotient of the sampled v is far from v' (the transient is over between two
// samples), and its regressors (the wheel-speed errors, omega^2, omega v) carry the measurement
// noise, which biases least squares towards zero. Replaying the references through the model
// itself (DiffDriveModel, RK4 on the simulator's step) and fitting the replayed v, omega (and
// effort) to the measured ones is exact on noise-free data from our simulator and unbiased with
// white measurement noise. The finite-difference fit is kept as the starting point only.

/// Relative step of the finite-difference Jacobian (log-parameters, scaled others) [-].
constexpr double kJacobianStep = 1.0e-6;
/// Starting measurement-noise guess per channel, a fraction of the channel's peak [-].
constexpr double kInitialNoiseFraction = 0.01;
/// Floor of a channel's noise estimate, a fraction of its peak (noise-free data) [-].
constexpr double kNoiseFloorFraction = 1.0e-12;
/// Wheels' share of the representative robot of paramsFromGroups() [-].
constexpr double kNegligibleFraction = 1.0e-6;

}  // namespace

namespace detail
{
ModelState stateAt(const Measurement& s, double v, double omega)
{
  ModelState state;
  state.x = s.x;
  state.y = s.y;
  state.phi = s.yaw;
  state.v = v;
  state.omega = omega;
  return state;
}

Layout makeLayout(bool saturation, bool effort)
{
  Layout l;
  if (saturation)
  {
    l.ln_s = l.size++;
  }
  if (effort)
  {
    l.ln_k = l.size++;
  }
  return l;
}

Problem::Problem(const RunData& data, double r, double track, const Options& options) :
  data_(data), r_(r), track_(track), options_(options)
{
  for (const Measurement& s : data.samples)
  {
    const BodyVelocity wheels = bodyFromWheelSpeeds(s.wheels, r, track);
    // Odometry and wheel speeds are two measurements of v, omega: their mean has less noise
    // when they are independent and is the same signal when odometry is computed from the
    // wheels, so the residual-based standard errors hold either way.
    v_.push_back(0.5 * (s.v + wheels.v));
    omega_.push_back(0.5 * (s.omega + wheels.omega));
    peak_v_ = std::max(peak_v_, std::abs(v_.back()));
    peak_omega_ = std::max(peak_omega_, std::abs(omega_.back()));
    peak_effort_ = std::max({ peak_effort_, std::abs(s.effort.right), std::abs(s.effort.left) });
  }
}

Groups Problem::groups(const Layout& l, const Eigen::VectorXd& p) const
{
  Groups g;
  g.gain_over_mass = std::exp(p[l.ln_a]);
  g.gain_over_inertia = std::exp(p[l.ln_b]);
  g.com_over_mass = p[l.c];
  g.force_ratio = l.ln_s >= 0 ? std::exp(p[l.ln_s]) : std::numeric_limits<double>::infinity();
  return g;
}

bool Problem::predict(const Layout& l, const Eigen::VectorXd& p, std::vector<Prediction>& out) const
{
  ModelParams params;
  // K_in = 1: the predicted forces are sat_s(e), the effort is r K_in sat_s(e).
  if (!paramsFromGroups(groups(l, p), r_, track_, 1.0, params).empty())
  {
    return false;
  }
  const ModelState initial = stateAt(data_.samples.front(), p[l.v0], p[l.w0]);
  // The fit needs v, omega (and the forces) alone.
  out = replay(params, data_, initial, options_.max_step, false);
  ++replays_;
  return true;
}

bool Problem::residuals(const Layout& l, const Eigen::VectorXd& p, const Channels& sigma, Eigen::VectorXd& out) const
{
  std::vector<Prediction> pred;
  if (!predict(l, p, pred))
  {
    return false;
  }
  out.resize(rows());
  const double gain = l.ln_k >= 0 ? std::exp(p[l.ln_k]) : 1.0;
  const int per = rowsPerSample();
  for (size_t k = 0; k < pred.size(); ++k)
  {
    const int row = per * static_cast<int>(k);
    out[row] = (v_[k] - pred[k].state.v) / sigma.v;
    out[row + 1] = (omega_[k] - pred[k].state.omega) / sigma.omega;
    if (effort())
    {
      const Measurement& s = data_.samples[k];
      out[row + 2] = (s.effort.right - r_ * gain * pred[k].forces.right) / sigma.effort;
      out[row + 3] = (s.effort.left - r_ * gain * pred[k].forces.left) / sigma.effort;
    }
  }
  return out.allFinite();
}

Channels Problem::rms(const Layout& l, const Eigen::VectorXd& p) const
{
  Channels unit;
  Eigen::VectorXd res;
  Channels out{ 0.0, 0.0, 0.0 };
  if (!residuals(l, p, unit, res))
  {
    return out;
  }
  const int per = rowsPerSample();
  const int n = static_cast<int>(v_.size());
  for (int k = 0; k < n; ++k)
  {
    out.v += res[per * k] * res[per * k];
    out.omega += res[per * k + 1] * res[per * k + 1];
    if (effort())
    {
      out.effort += res[per * k + 2] * res[per * k + 2] + res[per * k + 3] * res[per * k + 3];
    }
  }
  out.v = std::sqrt(out.v / n);
  out.omega = std::sqrt(out.omega / n);
  out.effort = effort() ? std::sqrt(out.effort / (2 * n)) : 0.0;
  return out;
}

Channels Problem::initialSigma() const
{
  return { kInitialNoiseFraction * peak_v_, kInitialNoiseFraction * std::max(peak_omega_, kMinPeakTurnRate),
           kInitialNoiseFraction * std::max(peak_effort_, kMinPeakSpeed) };
}

Channels Problem::floor(Channels c) const
{
  c.v = std::max(c.v, kNoiseFloorFraction * peak_v_);
  c.omega = std::max(c.omega, kNoiseFloorFraction * std::max(peak_omega_, kMinPeakTurnRate));
  c.effort = std::max(c.effort, kNoiseFloorFraction * std::max(peak_effort_, kMinPeakSpeed));
  return c;
}

double Problem::jacobianStep(const Layout& l, int i) const
{
  if (i == l.c)
  {
    return kJacobianStep * track_;
  }
  if (i == l.v0)
  {
    return kJacobianStep * std::max(peak_v_, kMinPeakSpeed);
  }
  if (i == l.w0)
  {
    return kJacobianStep * std::max(peak_omega_, kMinPeakTurnRate);
  }
  return kJacobianStep;
}

}  // namespace detail

using detail::kTimeEpsilon;

std::string paramsFromGroups(const Groups& groups, double wheel_radius, double wheel_separation, double gain,
                             ModelParams& params)
{
  const double mass = gain / groups.gain_over_mass;
  const double inertia = gain / groups.gain_over_inertia;
  params.wheel_radius = wheel_radius;
  params.wheel_separation = wheel_separation;
  params.wheel_loop_gain = gain;
  params.max_traction_force = std::isfinite(groups.force_ratio) ? groups.force_ratio * gain
                                                                : std::numeric_limits<double>::max();
  params.wheel_mass = kNegligibleFraction * mass;
  params.wheel_inertia = kNegligibleFraction * mass * wheel_radius * wheel_radius;
  params.wheel_inertia_diameter = kNegligibleFraction * inertia;
  params.chassis_mass =
      mass - 2.0 * params.wheel_mass - 2.0 * params.wheel_inertia / (wheel_radius * wheel_radius);
  params.com_offset = groups.com_over_mass * mass / params.chassis_mass;
  params.chassis_inertia = inertia -
                           wheel_separation * wheel_separation * params.wheel_inertia /
                               (2.0 * wheel_radius * wheel_radius) -
                           params.chassis_mass * params.com_offset * params.com_offset -
                           params.wheel_mass * wheel_separation * wheel_separation / 2.0 -
                           2.0 * params.wheel_inertia_diameter;
  const std::string error = params.validate();
  if (!error.empty())
  {
    std::ostringstream msg;
    msg << "no robot has these groups: " << error << " (I < m_c d^2: the centre of mass is too far from the axle)";
    return msg.str();
  }
  return {};
}

Groups groupsOf(const ModelParams& p)
{
  Groups g;
  g.gain_over_mass = p.wheel_loop_gain / p.effectiveMass();
  g.gain_over_inertia = p.wheel_loop_gain / p.effectiveInertia();
  g.com_over_mass = p.chassis_mass * p.com_offset / p.effectiveMass();
  g.force_ratio = p.max_traction_force / p.wheel_loop_gain;
  return g;
}

std::vector<Prediction> replay(const ModelParams& params, const RunData& data, const ModelState& initial,
                               double max_step, bool pose)
{
  std::vector<Prediction> out;
  if (data.samples.empty())
  {
    return out;
  }
  DiffDriveModel model(params);
  model.setState(initial);
  size_t j = 0;
  const auto& refs = data.references;
  double t = data.samples.front().time;
  // References before the first sample hold at its time.
  WheelSpeeds held;
  while (j < refs.size() && refs[j].time < t - kTimeEpsilon)
  {
    held = refs[j++].speeds;
  }
  model.setWheelReferences(held);
  out.reserve(data.samples.size());
  for (const Measurement& sample : data.samples)
  {
    while (t < sample.time - kTimeEpsilon)
    {
      // A reference stamped now applies from now on.
      while (j < refs.size() && refs[j].time <= t + kTimeEpsilon)
      {
        model.setWheelReferences(refs[j++].speeds);
      }
      const double next = (j < refs.size() && refs[j].time < sample.time) ? refs[j].time : sample.time;
      const double span = next - t;
      const int steps = std::max(1, static_cast<int>(std::ceil(span / max_step - kTimeEpsilon / max_step)));
      const double dt = span / steps;
      for (int i = 0; i < steps; ++i)
      {
        if (pose)
        {
          model.step(dt);
        }
        else
        {
          model.stepVelocities(dt);
        }
      }
      t = next;
    }
    Prediction p;
    p.state = model.state();
    p.forces = model.tractionForces();
    out.push_back(p);
  }
  return out;
}

}  // namespace diffbot_identification
