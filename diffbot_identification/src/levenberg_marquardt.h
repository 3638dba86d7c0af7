#pragma once

// Levenberg-Marquardt on the weighted residuals of a Problem (residuals.h), with the covariance
// of the fitted parameters and the standard error of a function of them.

#include <Eigen/Dense>

#include "residuals.h"

namespace diffbot_identification
{
namespace detail
{
/// \brief A fit of the parameters.
struct Fit
{
  bool ok = false;            ///< the Jacobian at p could be computed
  Eigen::VectorXd p;          ///< parameters (layout of the problem)
  Eigen::VectorXd residuals;  ///< weighted residuals at p [-]
  Eigen::MatrixXd jacobian;   ///< of the residuals at p
  double cost = 0.0;          ///< sum of squared weighted residuals [-]
};

/**
 * \brief Levenberg-Marquardt on the weighted residuals.
 * \param problem the residuals
 * \param l the layout of the parameters
 * \param start parameters to start from
 * \param sigma the weight of each channel [m/s, rad/s, N m]
 * \return the fit (Fit::ok false when no Jacobian could be computed)
 */
Fit levenbergMarquardt(const Problem& problem, const Layout& l, const Eigen::VectorXd& start, const Channels& sigma);

/// \brief Covariance of the parameters: (J^T J)^-1 scaled by the residual variance per degree of freedom.
Eigen::MatrixXd covariance(const Fit& fit);

/**
 * \brief Standard error of f(p) from its gradient.
 * \param cov covariance of the parameters
 * \param gradient d f / d p
 * \return one standard error (the unit of f)
 */
double standardError(const Eigen::MatrixXd& cov, const Eigen::VectorXd& gradient);

}  // namespace detail
}  // namespace diffbot_identification
