#include "identification.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace diffbot_sim
{
namespace identification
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

/// Eigenvalues of J^T J below this fraction of the largest count as no information [-].
constexpr double kRankTolerance = 1.0e-14;
/// Relative step of the finite-difference Jacobian (log-parameters, scaled others) [-].
constexpr double kJacobianStep = 1.0e-6;
/// Levenberg-Marquardt: iterations at most, damping start and factors [-].
constexpr int kMaxIterations = 60;
constexpr double kInitialDamping = 1.0e-3;
constexpr double kDampingUp = 10.0;
constexpr double kDampingDown = 0.3;
constexpr double kMaxDamping = 1.0e12;
/// Converged when the cost decreases by less than this fraction [-].
constexpr double kCostTolerance = 1.0e-9;
/// Candidates of s (fractions of the largest measured wheel error) for the starting point [-].
constexpr int kSaturationCandidates = 24;
constexpr double kSmallestSaturationFraction = 0.05;
/// Saturation counts as determined only when at least this many samples of the fitted replay
/// are saturated [-].
constexpr int kMinSaturatedSamples = 10;
/// Starting measurement-noise guess per channel, a fraction of the channel's peak [-].
constexpr double kInitialNoiseFraction = 0.01;
/// Floor of a channel's noise estimate, a fraction of its peak (noise-free data) [-].
constexpr double kNoiseFloorFraction = 1.0e-12;
/// The robot counts as not moving below these peaks [m/s], [rad/s].
constexpr double kMinPeakSpeed = 1.0e-3;
constexpr double kMinPeakTurnRate = 1.0e-3;
/// A time within this of another is the same instant [s].
constexpr double kTimeEpsilon = 1.0e-9;
/// Wheels' share of the representative robot of paramsFromGroups() [-].
constexpr double kNegligibleFraction = 1.0e-6;

/// The state at a sample: its measured pose with the given velocities.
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

/// Where each parameter sits in the fit vector; -1: not fitted.
struct Layout
{
  int ln_a = 0;
  int ln_b = 1;
  int c = 2;
  int v0 = 3;
  int w0 = 4;
  int ln_s = -1;
  int ln_k = -1;
  int size = 5;
};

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

struct Channels
{
  double v = 1.0;
  double omega = 1.0;
  double effort = 1.0;
};

/// The output-error problem: residuals of the replay against the fused measurements.
class Problem
{
public:
  Problem(const RunData& data, double r, double track, const Options& options) :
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

  const std::vector<double>& v() const { return v_; }
  const std::vector<double>& omega() const { return omega_; }
  double peakV() const { return peak_v_; }
  double peakOmega() const { return peak_omega_; }
  double peakEffort() const { return peak_effort_; }
  bool effort() const { return options_.use_effort; }
  int rowsPerSample() const { return effort() ? 4 : 2; }
  int rows() const { return rowsPerSample() * static_cast<int>(v_.size()); }

  Groups groups(const Layout& l, const Eigen::VectorXd& p) const
  {
    Groups g;
    g.gain_over_mass = std::exp(p[l.ln_a]);
    g.gain_over_inertia = std::exp(p[l.ln_b]);
    g.com_over_mass = p[l.c];
    g.force_ratio = l.ln_s >= 0 ? std::exp(p[l.ln_s]) : std::numeric_limits<double>::infinity();
    return g;
  }

  /// Replays with the parameters; false when they describe no physical robot.
  bool predict(const Layout& l, const Eigen::VectorXd& p, std::vector<Prediction>& out) const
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

  /// Weighted residuals (measured - predicted) / sigma; false when unphysical.
  bool residuals(const Layout& l, const Eigen::VectorXd& p, const Channels& sigma, Eigen::VectorXd& out) const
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

  /// Residual RMS per channel, unweighted.
  Channels rms(const Layout& l, const Eigen::VectorXd& p) const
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

  Channels initialSigma() const
  {
    return { kInitialNoiseFraction * peak_v_, kInitialNoiseFraction * std::max(peak_omega_, kMinPeakTurnRate),
             kInitialNoiseFraction * std::max(peak_effort_, kMinPeakSpeed) };
  }

  Channels floor(Channels c) const
  {
    c.v = std::max(c.v, kNoiseFloorFraction * peak_v_);
    c.omega = std::max(c.omega, kNoiseFloorFraction * std::max(peak_omega_, kMinPeakTurnRate));
    c.effort = std::max(c.effort, kNoiseFloorFraction * std::max(peak_effort_, kMinPeakSpeed));
    return c;
  }

  /// Step of the finite-difference Jacobian for parameter i.
  double jacobianStep(const Layout& l, int i) const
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

private:
  const RunData& data_;
  double r_;
  double track_;
  Options options_;
  std::vector<double> v_;
  std::vector<double> omega_;
  double peak_v_ = 0.0;
  double peak_omega_ = 0.0;
  double peak_effort_ = 0.0;
  mutable int replays_ = 0;

public:
  int replays() const { return replays_; }
};

struct Fit
{
  bool ok = false;
  Eigen::VectorXd p;
  Eigen::VectorXd residuals;
  Eigen::MatrixXd jacobian;
  double cost = 0.0;  ///< sum of squared weighted residuals
};

bool jacobian(const Problem& problem, const Layout& l, const Eigen::VectorXd& p, const Channels& sigma,
              const Eigen::VectorXd& r0, Eigen::MatrixXd& jac)
{
  jac.resize(r0.size(), p.size());
  for (int i = 0; i < p.size(); ++i)
  {
    const double h = problem.jacobianStep(l, i);
    Eigen::VectorXd q = p;
    q[i] += h;
    Eigen::VectorXd r1;
    if (!problem.residuals(l, q, sigma, r1))
    {
      // The forward point is unphysical: differentiate backwards.
      q[i] = p[i] - h;
      if (!problem.residuals(l, q, sigma, r1))
      {
        return false;
      }
      jac.col(i) = (r0 - r1) / h;
      continue;
    }
    jac.col(i) = (r1 - r0) / h;
  }
  return true;
}

/// Levenberg-Marquardt on the weighted residuals.
Fit levenbergMarquardt(const Problem& problem, const Layout& l, const Eigen::VectorXd& start, const Channels& sigma)
{
  Fit fit;
  fit.p = start;
  if (!problem.residuals(l, fit.p, sigma, fit.residuals))
  {
    return fit;
  }
  fit.cost = fit.residuals.squaredNorm();
  double damping = kInitialDamping;
  for (int it = 0; it < kMaxIterations; ++it)
  {
    if (!jacobian(problem, l, fit.p, sigma, fit.residuals, fit.jacobian))
    {
      return fit;
    }
    const Eigen::MatrixXd jtj = fit.jacobian.transpose() * fit.jacobian;
    const Eigen::VectorXd jtr = fit.jacobian.transpose() * fit.residuals;
    // A parameter the data do not touch (a column of zeros) gets a unit diagonal, so the damped
    // system stays solvable and the step leaves that parameter alone.
    Eigen::VectorXd diag = jtj.diagonal();
    const double largest = diag.maxCoeff();
    for (int i = 0; i < diag.size(); ++i)
    {
      diag[i] = std::max(diag[i], largest * 1e-15 + 1e-300);
    }
    bool improved = false;
    while (damping < kMaxDamping)
    {
      Eigen::MatrixXd a = jtj;
      a.diagonal() += damping * diag;
      const Eigen::VectorXd step = a.ldlt().solve(-jtr);
      Eigen::VectorXd trial_res;
      const Eigen::VectorXd trial = fit.p + step;
      if (step.allFinite() && problem.residuals(l, trial, sigma, trial_res) && trial_res.squaredNorm() < fit.cost)
      {
        const double new_cost = trial_res.squaredNorm();
        const double decrease = (fit.cost - new_cost) / std::max(fit.cost, 1e-300);
        fit.p = trial;
        fit.residuals = trial_res;
        fit.cost = new_cost;
        damping = std::max(damping * kDampingDown, 1e-12);
        improved = decrease > kCostTolerance;
        break;
      }
      damping *= kDampingUp;
    }
    if (!improved)
    {
      break;
    }
  }
  fit.ok = jacobian(problem, l, fit.p, sigma, fit.residuals, fit.jacobian);
  return fit;
}

/// Starting point: least squares on finite-difference accelerations for candidates of s.
struct Start
{
  bool ok = false;
  Groups unsaturated;  ///< best with s infinite
  Groups saturated;    ///< best with a finite s
};

Start equationErrorStart(const RunData& data, const Problem& problem, double r, double track)
{
  Start start;
  const auto& t = data.samples;
  const auto& v = problem.v();
  const auto& w = problem.omega();
  const size_t n = t.size();
  std::vector<double> dv, dw, er, el, w2, wv;
  size_t j = 0;
  WheelSpeeds ref;
  double max_error = 0.0;
  for (size_t k = 1; k + 1 < n; ++k)
  {
    while (j < data.references.size() && data.references[j].time <= t[k].time + kTimeEpsilon)
    {
      ref = data.references[j++].speeds;
    }
    const double span = t[k + 1].time - t[k - 1].time;
    if (span <= 0.0)
    {
      continue;
    }
    const WheelSpeeds wheels = wheelSpeedsFromBody({ v[k], w[k] }, r, track);
    dv.push_back((v[k + 1] - v[k - 1]) / span);
    dw.push_back((w[k + 1] - w[k - 1]) / span);
    er.push_back(ref.right - wheels.right);
    el.push_back(ref.left - wheels.left);
    w2.push_back(w[k] * w[k]);
    wv.push_back(w[k] * v[k]);
    max_error = std::max({ max_error, std::abs(er.back()), std::abs(el.back()) });
  }
  const int m = static_cast<int>(dv.size());
  if (m < 3 || max_error <= 0.0)
  {
    return start;
  }
  Eigen::Map<const Eigen::VectorXd> ydv(dv.data(), m);
  Eigen::Map<const Eigen::VectorXd> ydw(dw.data(), m);
  const double var_v = std::max((ydv.array() - ydv.mean()).square().sum(), 1e-300);
  const double var_w = std::max((ydw.array() - ydw.mean()).square().sum(), 1e-300);
  double best_finite = std::numeric_limits<double>::infinity();
  for (int c = 0; c <= kSaturationCandidates; ++c)
  {
    // c == kSaturationCandidates: no saturation.
    const bool finite = c < kSaturationCandidates;
    const double fraction =
        kSmallestSaturationFraction * std::pow(1.0 / kSmallestSaturationFraction, c / (kSaturationCandidates - 1.0));
    const double s = finite ? fraction * max_error : std::numeric_limits<double>::infinity();
    Eigen::MatrixXd xv(m, 2), xw(m, 2);
    for (int k = 0; k < m; ++k)
    {
      const double ur = std::clamp(er[k], -s, s);
      const double ul = std::clamp(el[k], -s, s);
      xv(k, 0) = ur + ul;
      xv(k, 1) = w2[k];
      xw(k, 0) = 0.5 * track * (ur - ul);
      xw(k, 1) = -wv[k];
    }
    // Two unknowns each: the normal equations are well enough conditioned for a starting point.
    const Eigen::Vector2d pv = (xv.transpose() * xv).ldlt().solve(xv.transpose() * ydv);
    const Eigen::Vector2d pw = (xw.transpose() * xw).ldlt().solve(xw.transpose() * ydw);
    if (!(pv[0] > 0.0) || !(pw[0] > 0.0))
    {
      continue;
    }
    const double score = (ydv - xv * pv).squaredNorm() / var_v + (ydw - xw * pw).squaredNorm() / var_w;
    Groups g;
    g.gain_over_mass = pv[0];
    g.gain_over_inertia = pw[0];
    g.com_over_mass = pv[1];
    g.force_ratio = s;
    if (finite && score < best_finite)
    {
      best_finite = score;
      start.saturated = g;
      start.ok = true;
    }
    if (!finite)
    {
      start.unsaturated = g;
    }
  }
  if (!start.ok)
  {
    return start;
  }
  if (!(start.unsaturated.gain_over_mass > 0.0))
  {
    start.unsaturated = start.saturated;
    start.unsaturated.force_ratio = std::numeric_limits<double>::infinity();
  }
  return start;
}

Eigen::VectorXd startVector(const Layout& l, const Groups& g, const Measurement& first, double gain)
{
  Eigen::VectorXd p(l.size);
  p[l.ln_a] = std::log(g.gain_over_mass);
  p[l.ln_b] = std::log(g.gain_over_inertia);
  // A start of c beyond what a physical robot allows (J >= m_c d^2) is pulled back.
  const double c_limit = 0.5 * std::sqrt(g.gain_over_mass / g.gain_over_inertia);
  p[l.c] = std::clamp(g.com_over_mass, -c_limit, c_limit);
  p[l.v0] = first.v;
  p[l.w0] = first.omega;
  if (l.ln_s >= 0)
  {
    p[l.ln_s] = std::log(g.force_ratio);
  }
  if (l.ln_k >= 0)
  {
    p[l.ln_k] = std::log(gain);
  }
  return p;
}

/// Gain start from the effort: K_in = sum(tau u) / sum(u^2) with u = r sat_s(e) of the replay.
double effortGainStart(const Problem& problem, const Layout& l, const Eigen::VectorXd& p, const RunData& data,
                       double r)
{
  std::vector<Prediction> pred;
  if (!problem.predict(l, p, pred))
  {
    return 1.0;
  }
  double num = 0.0;
  double den = 0.0;
  for (size_t k = 0; k < pred.size(); ++k)
  {
    num += data.samples[k].effort.right * r * pred[k].forces.right + data.samples[k].effort.left * r * pred[k].forces.left;
    den += std::pow(r * pred[k].forces.right, 2) + std::pow(r * pred[k].forces.left, 2);
  }
  return (num > 0.0 && den > 0.0) ? num / den : 1.0;
}

/// Covariance of the parameters: (J^T J)^-1 scaled by the residual variance per degree of freedom.
Eigen::MatrixXd covariance(const Fit& fit)
{
  const Eigen::MatrixXd jtj = fit.jacobian.transpose() * fit.jacobian;
  const double dof = std::max<double>(1.0, static_cast<double>(fit.residuals.size() - fit.p.size()));
  // Pseudo-inverse through the eigen-decomposition: a direction the data do not touch (an
  // eigenvalue below kRankTolerance of the largest) gets no information, i.e. no variance here,
  // and its group is reported as not determined by its own criterion.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jtj);
  const Eigen::VectorXd values = eig.eigenvalues();
  Eigen::VectorXd inverse_values = Eigen::VectorXd::Zero(values.size());
  const double largest = values.maxCoeff();
  for (int i = 0; i < values.size(); ++i)
  {
    if (values[i] > kRankTolerance * largest)
    {
      inverse_values[i] = 1.0 / values[i];
    }
  }
  const Eigen::MatrixXd inverse = eig.eigenvectors() * inverse_values.asDiagonal() * eig.eigenvectors().transpose();
  return inverse * (fit.cost / dof);
}

/// Value and standard error of f(p) from its gradient.
double standardError(const Eigen::MatrixXd& cov, const Eigen::VectorXd& gradient)
{
  return std::sqrt(std::max(0.0, gradient.dot(cov * gradient)));
}

int saturatedSamples(const std::vector<Prediction>& pred, const RunData& data, double s, double r, double track,
                     double& max_error)
{
  int count = 0;
  max_error = 0.0;
  size_t j = 0;
  WheelSpeeds ref;
  for (size_t k = 0; k < pred.size(); ++k)
  {
    // The reference held just before the sample (as replay() computes the forces).
    while (j < data.references.size() && data.references[j].time < data.samples[k].time - kTimeEpsilon)
    {
      ref = data.references[j++].speeds;
    }
    const WheelSpeeds wheels = wheelSpeedsFromBody({ pred[k].state.v, pred[k].state.omega }, r, track);
    const double e = std::max(std::abs(ref.right - wheels.right), std::abs(ref.left - wheels.left));
    max_error = std::max(max_error, e);
    if (e > s)
    {
      ++count;
    }
  }
  return count;
}

std::string checkRun(const RunData& data, double r, double track, const Problem& problem)
{
  std::ostringstream msg;
  if (data.samples.size() < static_cast<size_t>(kMinSamples))
  {
    msg << "run too short: " << data.samples.size() << " odometry samples, at least " << kMinSamples << " needed";
    return msg.str();
  }
  const double duration = data.samples.back().time - data.samples.front().time;
  if (duration < kMinDuration)
  {
    msg << "run too short: " << duration << " s of odometry, at least " << kMinDuration << " s needed";
    return msg.str();
  }
  if (data.references.empty())
  {
    return "the run has no wheel references";
  }
  if (problem.peakV() < kMinPeakSpeed)
  {
    msg << "run too gentle: the robot never moved (peak |v| " << problem.peakV() << " m/s)";
    return msg.str();
  }
  // Odometry against the wheel speeds through r and L: the least-squares ratio of the two.
  double sv = 0.0, svw = 0.0, sw = 0.0, sww = 0.0;
  for (const Measurement& s : data.samples)
  {
    const BodyVelocity wheels = bodyFromWheelSpeeds(s.wheels, r, track);
    sv += wheels.v * wheels.v;
    svw += wheels.v * s.v;
    sw += wheels.omega * wheels.omega;
    sww += wheels.omega * s.omega;
  }
  const double ratio_v = sv > 0.0 ? svw / sv : 0.0;
  const double ratio_w = sw > 0.0 ? sww / sw : 1.0;
  const bool turned = problem.peakOmega() >= kMinPeakTurnRate;
  if (std::abs(ratio_v - 1.0) > kGeometryTolerance || (turned && std::abs(ratio_w - 1.0) > kGeometryTolerance))
  {
    msg << "wheel speeds and odometry disagree with the config's r = " << r << " m and L = " << track
        << " m: odometry v = " << ratio_v << " x r (w_R + w_L) / 2";
    if (turned)
    {
      msg << ", odometry omega = " << ratio_w << " x r (w_R - w_L) / L";
    }
    msg << " (more than " << kGeometryTolerance * 100.0 << " % from 1): is the config this robot's?";
    return msg.str();
  }
  return {};
}

Estimate estimate(const std::string& name, const std::string& unit, double value, double se, bool determined,
                  const std::string& note = {})
{
  Estimate e;
  e.name = name;
  e.unit = unit;
  e.value = value;
  e.std_error = se;
  e.determined = determined;
  e.note = note;
  return e;
}

}  // namespace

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

Result identify(const RunData& data, double r, double track, const Options& options)
{
  Result result;
  if (options.use_effort && !data.has_effort)
  {
    result.error = "--effort: the run has no wheel effort (joint_states effort is empty)";
    return result;
  }
  if ((options.total_mass > 0.0) != (options.wheel_inertia > 0.0))
  {
    result.error = "--mass and --wheel-inertia go together (M = m + 2 J_w / r^2 needs both)";
    return result;
  }
  const Problem problem(data, r, track, options);
  result.error = checkRun(data, r, track, problem);
  if (!result.error.empty())
  {
    return result;
  }
  result.samples = static_cast<int>(data.samples.size());
  result.duration = data.samples.back().time - data.samples.front().time;

  const Start start = equationErrorStart(data, problem, r, track);
  if (!start.ok)
  {
    result.error = "run too gentle: the wheel speeds never differed from their references (no acceleration to fit)";
    return result;
  }

  // 1. Both models with the starting weights: without saturation, and with s fitted.
  const Channels sigma0 = problem.initialSigma();
  const Layout lay_free = makeLayout(false, options.use_effort);
  const Layout lay_sat = makeLayout(true, options.use_effort);
  Eigen::VectorXd p_free = startVector(lay_free, start.unsaturated, data.samples.front(), 1.0);
  Eigen::VectorXd p_sat = startVector(lay_sat, start.saturated, data.samples.front(), 1.0);
  if (options.use_effort)
  {
    p_free[lay_free.ln_k] = std::log(effortGainStart(problem, lay_free, p_free, data, r));
    p_sat[lay_sat.ln_k] = std::log(effortGainStart(problem, lay_sat, p_sat, data, r));
  }
  // The saturated model first (from the best finite s of the start). Saturation counts as
  // determined when the fitted replay saturates in at least kMinSaturatedSamples samples and s
  // has a relative standard error of at most kMaxRelativeError; otherwise the model without
  // saturation is fitted, from the start.
  Fit sat = levenbergMarquardt(problem, lay_sat, p_sat, sigma0);
  bool use_sat = false;
  if (sat.ok)
  {
    std::vector<Prediction> pred;
    problem.predict(lay_sat, sat.p, pred);
    double max_error = 0.0;
    const int saturated = saturatedSamples(pred, data, std::exp(sat.p[lay_sat.ln_s]), r, track, max_error);
    const double se_ln_s = std::sqrt(std::max(0.0, covariance(sat)(lay_sat.ln_s, lay_sat.ln_s)));
    use_sat = saturated >= kMinSaturatedSamples && se_ln_s <= kMaxRelativeError;
  }
  Fit free;
  if (!use_sat)
  {
    free = levenbergMarquardt(problem, lay_free, p_free, sigma0);
    if (!free.ok)
    {
      result.error = "the fit failed: the model could not be replayed with any parameters tried";
      return result;
    }
  }
  const Layout lay = use_sat ? lay_sat : lay_free;
  Fit best = use_sat ? sat : free;

  // 3. Refit with each channel weighted by its residual RMS, for the standard errors.
  const Channels sigma = problem.floor(problem.rms(lay, best.p));
  best = levenbergMarquardt(problem, lay, best.p, sigma);
  if (!best.ok)
  {
    result.error = "the fit failed: the model could not be replayed with the fitted parameters";
    return result;
  }
  const Eigen::MatrixXd cov = covariance(best);
  const Channels rms = problem.rms(lay, best.p);
  result.rms_v = rms.v;
  result.rms_omega = rms.omega;
  result.rms_effort = rms.effort;
  result.replays = problem.replays();
  result.groups = problem.groups(lay, best.p);
  result.initial = stateAt(data.samples.front(), best.p[lay.v0], best.p[lay.w0]);
  std::vector<Prediction> pred;
  problem.predict(lay, best.p, pred);
  saturatedSamples(pred, data, std::numeric_limits<double>::infinity(), r, track, result.max_wheel_error);

  const Groups& g = result.groups;
  const int n = lay.size;
  auto unit = [n](int i) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e[i] = 1.0;
    return e;
  };
  const double se_a = g.gain_over_mass * standardError(cov, unit(lay.ln_a));
  const double se_b = g.gain_over_inertia * standardError(cov, unit(lay.ln_b));
  const double se_c = standardError(cov, unit(lay.c));
  result.com_determined = se_c <= kMaxRelativeError * std::abs(g.com_over_mass);
  result.saturation_determined = use_sat;

  // Conditioning: the Jacobian columns of the determined groups, each per relative change
  // (c per a change of L / 2).
  std::vector<int> cols = { lay.ln_a, lay.ln_b };
  if (result.com_determined)
  {
    cols.push_back(lay.c);
  }
  if (use_sat)
  {
    cols.push_back(lay.ln_s);
  }
  if (lay.ln_k >= 0)
  {
    cols.push_back(lay.ln_k);
  }
  Eigen::MatrixXd scaled(best.jacobian.rows(), static_cast<int>(cols.size()));
  for (size_t i = 0; i < cols.size(); ++i)
  {
    scaled.col(static_cast<int>(i)) = best.jacobian.col(cols[i]) * (cols[i] == lay.c ? track / 2.0 : 1.0);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled.transpose() * scaled, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd ev = eig.eigenvalues();  // ascending
  result.condition_number =
      ev[0] > 0.0 ? std::sqrt(ev[ev.size() - 1] / ev[0]) : std::numeric_limits<double>::infinity();
  std::ostringstream msg;
  if (!(result.condition_number <= kMaxConditionNumber))
  {
    msg << "run too gentle: the fit is ill-conditioned (condition number " << result.condition_number << " > "
        << kMaxConditionNumber << "): it needs small steps, saturating steps and turning while moving";
    result.error = msg.str();
    return result;
  }
  if (!(se_a <= kMaxRelativeError * g.gain_over_mass) || !(se_b <= kMaxRelativeError * g.gain_over_inertia))
  {
    msg << "run too gentle: K_in/M and K_in/I are known only to " << 100.0 * se_a / g.gain_over_mass << " % and "
        << 100.0 * se_b / g.gain_over_inertia << " % (more than " << 100.0 * kMaxRelativeError
        << " %): it needs more steps of the wheel references";
    result.error = msg.str();
    return result;
  }

  std::ostringstream unsat_note;
  unsat_note << "not determined: the run never saturated (F_max/K_in >= " << result.max_wheel_error << " rad/s)";
  result.group_table.push_back(estimate("K_in/M", "m/(rad s)", g.gain_over_mass, se_a, true));
  result.group_table.push_back(estimate("K_in/I", "1/(m rad s)", g.gain_over_inertia, se_b, true));
  result.group_table.push_back(
      result.com_determined
          ? estimate("m_c d/M", "m", g.com_over_mass, se_c, true)
          : estimate("m_c d/M", "m", std::numeric_limits<double>::quiet_NaN(), se_c, false,
                     "not determined: the run did not turn while moving enough"));
  if (use_sat)
  {
    result.group_table.push_back(
        estimate("F_max/K_in", "rad/s", g.force_ratio, g.force_ratio * standardError(cov, unit(lay.ln_s)), true));
  }
  else
  {
    result.group_table.push_back(estimate("F_max/K_in", "rad/s", std::numeric_limits<double>::quiet_NaN(),
                                          std::numeric_limits<double>::quiet_NaN(), false, unsat_note.str()));
  }

  // Absolute values: each a function of the log-parameters; gradients give the errors.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (options.use_effort)
  {
    result.scale = Scale::kEffort;
    result.gain = std::exp(best.p[lay.ln_k]);
    result.effective_mass = result.gain / g.gain_over_mass;
  }
  else if (options.total_mass > 0.0)
  {
    result.scale = Scale::kMass;
    result.effective_mass = options.total_mass + 2.0 * options.wheel_inertia / (r * r);
    result.gain = g.gain_over_mass * result.effective_mass;
  }
  const std::string no_scale = "not determined: needs --effort or --mass with --wheel-inertia";
  if (result.scale == Scale::kNone)
  {
    for (const char* name : { "K_in", "F_max", "M", "I", "m_c d" })
    {
      result.absolute_table.push_back(estimate(name, "", nan, nan, false, no_scale));
    }
    result.absolute_table[0].unit = "N s/rad";
    result.absolute_table[1].unit = "N";
    result.absolute_table[2].unit = "kg";
    result.absolute_table[3].unit = "kg m^2";
    result.absolute_table[4].unit = "kg m";
    return result;
  }
  // d ln K / d p: effort: the ln K parameter; mass: K = a M with M exact.
  const Eigen::VectorXd dln_k = options.use_effort ? unit(lay.ln_k) : unit(lay.ln_a);
  const double gain = result.gain;
  const double mass = result.effective_mass;
  const Eigen::VectorXd dln_m = dln_k - unit(lay.ln_a);  // M = K / a (zero for --mass)
  const std::string from = options.use_effort ? "from the effort" : "from --mass and --wheel-inertia";
  result.absolute_table.push_back(estimate("K_in", "N s/rad", gain, gain * standardError(cov, dln_k), true, from));
  if (use_sat)
  {
    const double fmax = g.force_ratio * gain;
    result.absolute_table.push_back(
        estimate("F_max", "N", fmax, fmax * standardError(cov, Eigen::VectorXd(dln_k + unit(lay.ln_s))), true, from));
  }
  else
  {
    result.absolute_table.push_back(estimate("F_max", "N", nan, nan, false, unsat_note.str()));
  }
  result.absolute_table.push_back(
      estimate("M", "kg", mass, mass * standardError(cov, dln_m), true, options.use_effort ? from : "given"));
  const double inertia = gain / g.gain_over_inertia;
  result.absolute_table.push_back(estimate("I", "kg m^2", inertia,
                                           inertia * standardError(cov, Eigen::VectorXd(dln_k - unit(lay.ln_b))),
                                           true, from));
  if (result.com_determined)
  {
    const double mcd = g.com_over_mass * mass;
    const Eigen::VectorXd grad = mcd * dln_m + mass * unit(lay.c);
    result.absolute_table.push_back(estimate("m_c d", "kg m", mcd, standardError(cov, grad), true, from));
  }
  else
  {
    result.absolute_table.push_back(
        estimate("m_c d", "kg m", nan, nan, false, "not determined: the run did not turn while moving enough"));
  }
  return result;
}

Split splitIntoKeys(const Result& result, const ModelParams& config, const Options& options)
{
  Split split;
  ModelParams& p = split.params;
  p = config;
  const double r = config.wheel_radius;
  const double track = config.wheel_separation;
  const Groups& g = result.groups;
  std::ostringstream text;
  auto say = [&split](const std::string& key, const std::string& source) { split.source[key] = source; };
  say("wheel_radius", "the config (taken as known by the fit)");
  say("wheel_separation", "the config (taken as known by the fit)");

  double mass = config.effectiveMass();
  std::string mass_source = "the config's M = m + 2 J_w / r^2 (the run fixes no scale: the motion is the same for any)";
  if (result.scale == Scale::kEffort)
  {
    mass = result.effective_mass;
    mass_source = "M = K_in / (K_in/M) with K_in from the effort";
  }
  else if (result.scale == Scale::kMass)
  {
    mass = result.effective_mass;
    mass_source = "M = m + 2 J_w / r^2 of --mass and --wheel-inertia";
  }
  p.wheel_inertia = options.wheel_inertia > 0.0 ? options.wheel_inertia : config.wheel_inertia;
  say("wheel_inertia", options.wheel_inertia > 0.0 ? "--wheel-inertia" : "the config (not determined by the run)");
  say("wheel_mass", "the config (not determined by the run)");
  say("wheel_inertia_diameter", "the config (not determined by the run)");
  const double total = mass - 2.0 * p.wheel_inertia / (r * r);
  p.chassis_mass = total - 2.0 * p.wheel_mass;
  say("chassis_mass", "m - 2 m_w with m = M - 2 J_w / r^2, " + mass_source);

  p.wheel_loop_gain = result.scale == Scale::kEffort ? result.gain : g.gain_over_mass * mass;
  say("wheel_loop_gain", result.scale == Scale::kEffort ? "fitted to the effort"
                                                         : "K_in = (K_in/M) M, " + mass_source);
  const double mcd = result.com_determined ? g.com_over_mass * mass
                                           : config.chassis_mass * config.com_offset / config.effectiveMass() * mass;
  p.com_offset = mcd / p.chassis_mass;
  say("com_offset", result.com_determined ? "d = (m_c d/M) M / m_c, fitted"
                                          : "the config's m_c d / M (not determined by the run), d = that M / m_c");
  const double inertia = p.wheel_loop_gain / g.gain_over_inertia;
  p.chassis_inertia = inertia - track * track * p.wheel_inertia / (2.0 * r * r) - p.chassis_mass * p.com_offset * p.com_offset -
                      p.wheel_mass * track * track / 2.0 - 2.0 * p.wheel_inertia_diameter;
  say("chassis_inertia", "J_c = I - L^2 J_w / (2 r^2) - m_c d^2 - m_w L^2 / 2 - 2 J_m with I = K_in / (K_in/I), fitted");
  if (result.saturation_determined)
  {
    p.max_traction_force = g.force_ratio * p.wheel_loop_gain;
    say("max_traction_force", "F_max = (F_max/K_in) K_in, fitted");
  }
  else
  {
    const double reached = kUnsaturatedMargin * result.max_wheel_error * p.wheel_loop_gain;
    if (config.max_traction_force >= reached)
    {
      p.max_traction_force = config.max_traction_force;
      say("max_traction_force", "the config (not determined: the run never saturated)");
    }
    else
    {
      p.max_traction_force = reached;
      std::ostringstream s;
      s << "not determined: the run never saturated; the config's " << config.max_traction_force
        << " N is below the force the run reached, so " << kUnsaturatedMargin << " x that force";
      say("max_traction_force", s.str());
    }
  }
  const std::string error = p.validate();
  if (!error.empty())
  {
    text << "the fitted groups do not split into a robot with the config's m_w, J_w and J_m: " << error
         << " (give --mass and --wheel-inertia, or a config with other wheel values)";
    split.error = text.str();
  }
  return split;
}

Validation validate(const ModelParams& params, const RunData& data, double max_step)
{
  Validation out;
  if (data.samples.empty())
  {
    return out;
  }
  const Measurement& first = data.samples.front();
  out.predicted = replay(params, data, stateAt(first, first.v, first.omega), max_step);
  double sv = 0.0;
  double sw = 0.0;
  for (size_t k = 0; k < data.samples.size(); ++k)
  {
    const Measurement& s = data.samples[k];
    const ModelState& p = out.predicted[k].state;
    sv += std::pow(s.v - p.v, 2);
    sw += std::pow(s.omega - p.omega, 2);
    const double dist = std::hypot(s.x - p.x, s.y - p.y);
    out.max_position_error = std::max(out.max_position_error, dist);
    out.peak_v = std::max(out.peak_v, std::abs(s.v));
    out.peak_omega = std::max(out.peak_omega, std::abs(s.omega));
    if (k > 0)
    {
      out.path_length += std::hypot(s.x - data.samples[k - 1].x, s.y - data.samples[k - 1].y);
    }
  }
  const double n = static_cast<double>(data.samples.size());
  out.rms_v = std::sqrt(sv / n);
  out.rms_omega = std::sqrt(sw / n);
  const Measurement& last = data.samples.back();
  const ModelState& lp = out.predicted.back().state;
  out.final_position_error = std::hypot(last.x - lp.x, last.y - lp.y);
  out.final_yaw_error = std::abs(wrapAngle(last.yaw - lp.phi));
  return out;
}

}  // namespace identification
}  // namespace diffbot_sim
