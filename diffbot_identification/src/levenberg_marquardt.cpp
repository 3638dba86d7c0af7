#include "levenberg_marquardt.h"

#include <algorithm>
#include <cmath>

namespace diffbot_identification
{
namespace detail
{
namespace
{
/// Eigenvalues of J^T J below this fraction of the largest count as no information [-].
constexpr double kRankTolerance = 1.0e-14;
/// Levenberg-Marquardt: iterations at most, damping start and factors [-].
constexpr int kMaxIterations = 60;
constexpr double kInitialDamping = 1.0e-3;
constexpr double kDampingUp = 10.0;
constexpr double kDampingDown = 0.3;
constexpr double kMaxDamping = 1.0e12;
/// Converged when the cost decreases by less than this fraction [-].
constexpr double kCostTolerance = 1.0e-9;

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

}  // namespace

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

double standardError(const Eigen::MatrixXd& cov, const Eigen::VectorXd& gradient)
{
  return std::sqrt(std::max(0.0, gradient.dot(cov * gradient)));
}

}  // namespace detail
}  // namespace diffbot_identification
