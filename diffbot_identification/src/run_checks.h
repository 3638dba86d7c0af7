#pragma once

// The checks of a run: whether it can be fitted at all (length, references, motion, the config's
// geometry against odometry and wheel speeds), and how far a replay of it saturated.

#include <string>
#include <vector>

#include "residuals.h"

namespace diffbot_identification
{
namespace detail
{
/**
 * \brief Checks that a run can be fitted: at least kMinSamples samples over kMinDuration, wheel
 *        references, motion, and odometry agreeing with the wheel speeds through r and L.
 * \param r wheel radius [m]
 * \param track wheel separation L [m]
 * \param problem the run's fused v, omega
 * \return empty, or one line saying what is wrong with the run
 */
std::string checkRun(const RunData& data, double r, double track, const Problem& problem);

/**
 * \brief Counts the samples of a replay whose larger wheel-speed error exceeds s.
 * \param pred the replay, one prediction per sample
 * \param s F_max / K_in [rad/s]
 * \param r wheel radius [m]
 * \param track wheel separation L [m]
 * \param[out] max_error largest |omega_ref - omega| of the replay [rad/s]
 * \return saturated samples [-]
 */
int saturatedSamples(const std::vector<Prediction>& pred, const RunData& data, double s, double r, double track,
                     double& max_error);

}  // namespace detail
}  // namespace diffbot_identification
