#pragma once

// The output-error model of the fit (private to identify()): where each parameter sits in the fit
// vector, and the weighted residuals of a replay of the run (identification.h's replay(),
// implemented in residuals.cpp with paramsFromGroups() and groupsOf()) against its measurements.

#include <Eigen/Dense>
#include <vector>

#include "identification.h"

namespace diffbot_identification
{
namespace detail
{
/// The robot counts as not moving below these peaks [m/s], [rad/s].
constexpr double kMinPeakSpeed = 1.0e-3;
constexpr double kMinPeakTurnRate = 1.0e-3;
/// A time within this of another is the same instant [s].
constexpr double kTimeEpsilon = 1.0e-9;

/**
 * \brief The state at a sample: its measured pose with the given velocities.
 * \param s the sample (x, y [m], yaw [rad])
 * \param v linear velocity [m/s]
 * \param omega angular velocity [rad/s]
 */
ModelState stateAt(const Measurement& s, double v, double omega);

/// \brief Where each parameter sits in the fit vector; -1: not fitted.
struct Layout
{
  int ln_a = 0;   ///< ln(K_in / M), K_in / M in [m/(rad s)]
  int ln_b = 1;   ///< ln(K_in / I), K_in / I in [1/(m rad s)]
  int c = 2;      ///< m_c d / M [m]
  int v0 = 3;     ///< v at the first sample [m/s]
  int w0 = 4;     ///< omega at the first sample [rad/s]
  int ln_s = -1;  ///< ln(F_max / K_in), F_max / K_in in [rad/s]
  int ln_k = -1;  ///< ln(K_in), K_in in [N s/rad]
  int size = 5;   ///< parameters [-]
};

/**
 * \brief The layout of a model.
 * \param saturation with s fitted
 * \param effort with K_in fitted (to the effort)
 */
Layout makeLayout(bool saturation, bool effort);

/// \brief One value per measured channel (a noise level, or a residual RMS).
struct Channels
{
  double v = 1.0;       ///< [m/s]
  double omega = 1.0;   ///< [rad/s]
  double effort = 1.0;  ///< [N m]
};

/// \brief The output-error problem: residuals of the replay against the fused measurements.
class Problem
{
public:
  /**
   * \param data the run (kept by reference: it must outlive the problem)
   * \param r wheel radius [m]
   * \param track wheel separation L [m]
   * \param options the fit's options (use_effort, max_step)
   */
  Problem(const RunData& data, double r, double track, const Options& options);

  /// \brief Fused v per sample, the mean of odometry and wheel speeds [m/s].
  const std::vector<double>& v() const { return v_; }
  /// \brief Fused omega per sample [rad/s].
  const std::vector<double>& omega() const { return omega_; }
  /// \brief Largest fused |v| [m/s].
  double peakV() const { return peak_v_; }
  /// \brief Largest fused |omega| [rad/s].
  double peakOmega() const { return peak_omega_; }
  /// \brief Largest measured |effort| [N m].
  double peakEffort() const { return peak_effort_; }
  /// \brief True when the effort is fitted too.
  bool effort() const { return options_.use_effort; }
  /// \brief Residuals per sample: v, omega (and the two efforts) [-].
  int rowsPerSample() const { return effort() ? 4 : 2; }
  /// \brief Residuals in all [-].
  int rows() const { return rowsPerSample() * static_cast<int>(v_.size()); }
  /// \brief Replays of the run so far [-].
  int replays() const { return replays_; }

  /// \brief The groups of a parameter vector.
  Groups groups(const Layout& l, const Eigen::VectorXd& p) const;

  /**
   * \brief Replays with the parameters (v, omega and the forces alone, for K_in = 1).
   * \param[out] out one prediction per sample (forces [N] are sat_s(e))
   * \return false when they describe no physical robot
   */
  bool predict(const Layout& l, const Eigen::VectorXd& p, std::vector<Prediction>& out) const;

  /**
   * \brief Weighted residuals (measured - predicted) / sigma.
   * \param sigma the weight of each channel [m/s, rad/s, N m]
   * \param[out] out rows() residuals [-]
   * \return false when unphysical (or not finite)
   */
  bool residuals(const Layout& l, const Eigen::VectorXd& p, const Channels& sigma, Eigen::VectorXd& out) const;

  /// \brief Residual RMS per channel, unweighted [m/s, rad/s, N m] (zeros when unphysical).
  Channels rms(const Layout& l, const Eigen::VectorXd& p) const;

  /// \brief Starting noise guess per channel, kInitialNoiseFraction of its peak [m/s, rad/s, N m].
  Channels initialSigma() const;

  /// \brief The channels with each at least kNoiseFloorFraction of its peak [m/s, rad/s, N m].
  Channels floor(Channels c) const;

  /// \brief Step of the finite-difference Jacobian for parameter i (in its own unit).
  double jacobianStep(const Layout& l, int i) const;

private:
  const RunData& data_;
  double r_;       ///< [m]
  double track_;   ///< [m]
  Options options_;
  std::vector<double> v_;      ///< [m/s]
  std::vector<double> omega_;  ///< [rad/s]
  double peak_v_ = 0.0;        ///< [m/s]
  double peak_omega_ = 0.0;    ///< [rad/s]
  double peak_effort_ = 0.0;   ///< [N m]
  mutable int replays_ = 0;
};

}  // namespace detail
}  // namespace diffbot_identification
