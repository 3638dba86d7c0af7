#pragma once

// The starting point of the fit: least squares on finite-difference accelerations (the
// equation error) for candidates of s, and the parameter vector and effort gain built from it.

#include <Eigen/Dense>

#include "residuals.h"

namespace diffbot_identification
{
namespace detail
{
/// \brief Starting point: least squares on finite-difference accelerations for candidates of s.
struct Start
{
  bool ok = false;     ///< a finite s gave positive K_in / M and K_in / I
  Groups unsaturated;  ///< best with s infinite
  Groups saturated;    ///< best with a finite s
};

/**
 * \brief The equation-error start.
 * \param data the run
 * \param problem its fused v, omega
 * \param r wheel radius [m]
 * \param track wheel separation L [m]
 */
Start equationErrorStart(const RunData& data, const Problem& problem, double r, double track);

/**
 * \brief The parameter vector of a start.
 * \param l the layout
 * \param g the groups (c pulled back within what a physical robot allows)
 * \param first the first sample (its v [m/s] and omega [rad/s] start v0, w0)
 * \param gain K_in when the layout fits it [N s/rad]
 */
Eigen::VectorXd startVector(const Layout& l, const Groups& g, const Measurement& first, double gain);

/**
 * \brief Gain start from the effort: K_in = sum(tau u) / sum(u^2) with u = r sat_s(e) of the replay.
 * \param r wheel radius [m]
 * \return K_in [N s/rad]; 1 when the replay fails or the effort does not fix it
 */
double effortGainStart(const Problem& problem, const Layout& l, const Eigen::VectorXd& p, const RunData& data,
                       double r);

}  // namespace detail
}  // namespace diffbot_identification
