#include "start_estimate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace diffbot_identification
{
namespace detail
{
namespace
{
/// Candidates of s (fractions of the largest measured wheel error) for the starting point [-].
constexpr int kSaturationCandidates = 24;
constexpr double kSmallestSaturationFraction = 0.05;

/// The equation error's data, one entry per inner sample.
struct Regression
{
  std::vector<double> dv;  ///< central difference of v [m/s^2]
  std::vector<double> dw;  ///< central difference of omega [rad/s^2]
  std::vector<double> er;  ///< right wheel's reference minus its speed [rad/s]
  std::vector<double> el;  ///< left wheel's reference minus its speed [rad/s]
  std::vector<double> w2;  ///< omega^2 [rad^2/s^2]
  std::vector<double> wv;  ///< omega v [m rad/s^2]
  double max_error = 0.0;  ///< largest |er|, |el| [rad/s]
};

/// The accelerations and regressors of the fused v, omega with the reference held at each sample.
Regression regression(const RunData& data, const Problem& problem, double r, double track)
{
  Regression reg;
  const auto& t = data.samples;
  const auto& v = problem.v();
  const auto& w = problem.omega();
  const size_t n = t.size();
  size_t j = 0;
  WheelSpeeds ref;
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
    reg.dv.push_back((v[k + 1] - v[k - 1]) / span);
    reg.dw.push_back((w[k + 1] - w[k - 1]) / span);
    reg.er.push_back(ref.right - wheels.right);
    reg.el.push_back(ref.left - wheels.left);
    reg.w2.push_back(w[k] * w[k]);
    reg.wv.push_back(w[k] * v[k]);
    reg.max_error = std::max({ reg.max_error, std::abs(reg.er.back()), std::abs(reg.el.back()) });
  }
  return reg;
}

/**
 * \brief Least squares of v' and omega' for one candidate s.
 * \param ydv, ydw the accelerations (reg.dv, reg.dw) [m/s^2], [rad/s^2]
 * \param s the candidate [rad/s] (infinity: no saturation)
 * \param var_v, var_w the spread of ydv, ydw that scales the score
 * \param[out] g the groups (force_ratio = s)
 * \param[out] score the residuals relative to the spreads [-]
 * \return false when K_in / M or K_in / I is not positive
 */
bool fitCandidate(const Regression& reg, const Eigen::Map<const Eigen::VectorXd>& ydv,
                  const Eigen::Map<const Eigen::VectorXd>& ydw, double s, double track, double var_v, double var_w,
                  Groups& g, double& score)
{
  const int m = static_cast<int>(reg.dv.size());
  Eigen::MatrixXd xv(m, 2), xw(m, 2);
  for (int k = 0; k < m; ++k)
  {
    const double ur = std::clamp(reg.er[k], -s, s);
    const double ul = std::clamp(reg.el[k], -s, s);
    xv(k, 0) = ur + ul;
    xv(k, 1) = reg.w2[k];
    xw(k, 0) = 0.5 * track * (ur - ul);
    xw(k, 1) = -reg.wv[k];
  }
  // Two unknowns each: the normal equations are well enough conditioned for a starting point.
  const Eigen::Vector2d pv = (xv.transpose() * xv).ldlt().solve(xv.transpose() * ydv);
  const Eigen::Vector2d pw = (xw.transpose() * xw).ldlt().solve(xw.transpose() * ydw);
  if (!(pv[0] > 0.0) || !(pw[0] > 0.0))
  {
    return false;
  }
  score = (ydv - xv * pv).squaredNorm() / var_v + (ydw - xw * pw).squaredNorm() / var_w;
  g.gain_over_mass = pv[0];
  g.gain_over_inertia = pw[0];
  g.com_over_mass = pv[1];
  g.force_ratio = s;
  return true;
}

}  // namespace

Start equationErrorStart(const RunData& data, const Problem& problem, double r, double track)
{
  Start start;
  const Regression reg = regression(data, problem, r, track);
  const int m = static_cast<int>(reg.dv.size());
  if (m < 3 || reg.max_error <= 0.0)
  {
    return start;
  }
  Eigen::Map<const Eigen::VectorXd> ydv(reg.dv.data(), m);
  Eigen::Map<const Eigen::VectorXd> ydw(reg.dw.data(), m);
  const double var_v = std::max((ydv.array() - ydv.mean()).square().sum(), 1e-300);
  const double var_w = std::max((ydw.array() - ydw.mean()).square().sum(), 1e-300);
  double best_finite = std::numeric_limits<double>::infinity();
  for (int c = 0; c <= kSaturationCandidates; ++c)
  {
    // c == kSaturationCandidates: no saturation.
    const bool finite = c < kSaturationCandidates;
    const double fraction =
        kSmallestSaturationFraction * std::pow(1.0 / kSmallestSaturationFraction, c / (kSaturationCandidates - 1.0));
    const double s = finite ? fraction * reg.max_error : std::numeric_limits<double>::infinity();
    Groups g;
    double score = 0.0;
    if (!fitCandidate(reg, ydv, ydw, s, track, var_v, var_w, g, score))
    {
      continue;
    }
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

}  // namespace detail
}  // namespace diffbot_identification
