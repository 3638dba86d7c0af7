#pragma once

// Identification of the model's parameter groups from a recorded run (issue 12), ROS-free.
//
// From wheel references, measured wheel speeds, body velocities (and optionally wheel effort)
// eq 14-16 as DiffDriveModel integrates them determine only these groups, with
// M = m + 2 J_w / r^2 and I = J + L^2 J_w / (2 r^2):
//   a = K_in / M, b = K_in / I, c = m_c d / M, s = F_max / K_in,
// since with e = omega_ref - omega_wheel the model reads
//   v' = a (sat_s(e_R) + sat_s(e_L)) + c omega^2
//   omega' = b L/2 (sat_s(e_R) - sat_s(e_L)) - (c b / a) omega v.
// Multiplying M, I, m_c d, K_in and F_max by one factor gives the same motion; measured effort
// (tau = r K_in sat_s(e)) or the total mass with the wheel inertia fix that factor.

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "diffbot_sim/diff_drive_model.h"
#include "diffbot_sim/model_params.h"

namespace diffbot_identification
{
// The model the fit is of (diffbot_sim's core), by its own names.
using diffbot_sim::DiffDriveModel;
using diffbot_sim::ModelParams;
using diffbot_sim::ModelState;
using diffbot_sim::BodyVelocity;
using diffbot_sim::wheelSpeedsFromBody;
using diffbot_sim::WheelSpeeds;
using diffbot_sim::wrapAngle;

/// \brief A wheel reference that holds from `time` until the next one.
struct Reference
{
  double time = 0.0;    ///< [s]
  WheelSpeeds speeds;   ///< omega_Rref, omega_Lref [rad/s]
};

/// \brief One measurement instant: odometry and the wheel joints at the same time.
struct Measurement
{
  double time = 0.0;    ///< [s]
  double v = 0.0;       ///< odometry linear velocity, base frame [m/s]
  double omega = 0.0;   ///< odometry angular velocity [rad/s]
  WheelSpeeds wheels;   ///< measured wheel speeds [rad/s]
  WheelSpeeds effort;   ///< measured wheel torques [N m] (used only when RunData::has_effort)
  double x = 0.0;       ///< odometry position [m]
  double y = 0.0;       ///< odometry position [m]
  double yaw = 0.0;     ///< odometry heading [rad]
};

/// \brief A recorded run: references sorted by time, samples sorted by time.
struct RunData
{
  std::vector<Reference> references;
  std::vector<Measurement> samples;
  bool has_effort = false;  ///< true when every sample's effort is a measurement
};

/// \brief The identifiable groups (SI units).
struct Groups
{
  double gain_over_mass = 0.0;     ///< a = K_in / M [m/(rad s)]
  double gain_over_inertia = 0.0;  ///< b = K_in / I [1/(m rad s)]
  double com_over_mass = 0.0;      ///< c = m_c d / M [m]
  /// s = F_max / K_in [rad/s]; infinity: a motor that never saturates
  double force_ratio = std::numeric_limits<double>::infinity();
};

/// Physics step of the model replays: that of diffbot_sim_node at its default physics_rate [s].
constexpr double kDefaultMaxStep = 1.0e-3;

/**
 * \brief A robot with these groups: the motion of DiffDriveModel(paramsFromGroups(...)) depends on
 *        the groups alone (the wheels' own mass and inertia are made negligible, m_c = M).
 * \param groups the groups
 * \param wheel_radius r [m]
 * \param wheel_separation L [m]
 * \param gain K_in of the representative robot [N s/rad] (any positive value: the scale)
 * \param[out] params the robot
 * \return empty, or why no physical robot has these groups (J < m_c d^2)
 */
std::string paramsFromGroups(const Groups& groups, double wheel_radius, double wheel_separation, double gain,
                             ModelParams& params);

/// \brief Groups of a robot.
Groups groupsOf(const ModelParams& params);

/// \brief What a replay of the references through the model predicts at one sample.
struct Prediction
{
  ModelState state;    ///< pose and velocities [m, rad, m/s, rad/s]
  WheelSpeeds forces;  ///< traction forces with the reference held just before the sample [N]
};

/**
 * \brief Replays the run's references through the model from a state at the first sample.
 *
 * A reference stamped t applies from t on; a sample at t sees the reference held just before t
 * (as the simulator publishes before it takes the command of the same tick). The model is
 * stepped with RK4 on the grid of reference and sample times, each interval cut into equal
 * steps of at most max_step.
 * \param params the robot
 * \param data the run (references before the first sample set the initial reference)
 * \param initial state at the first sample's time
 * \param max_step largest integration step [s]
 * \param pose false: integrate v, omega alone (the same values; pose and wheel angles stay at `initial`)
 * \return one prediction per sample
 */
std::vector<Prediction> replay(const ModelParams& params, const RunData& data, const ModelState& initial,
                               double max_step = kDefaultMaxStep, bool pose = true);

/// \brief How the absolute scale is fixed.
enum class Scale
{
  kNone,    ///< groups only
  kEffort,  ///< the measured effort gives K_in
  kMass,    ///< the total mass and the wheel inertia give M
};

/// \brief Options of identify().
struct Options
{
  bool use_effort = false;        ///< fit the effort too (RunData::has_effort must be true)
  double total_mass = 0.0;        ///< m = m_c + 2 m_w [kg]; 0: not given
  double wheel_inertia = 0.0;     ///< J_w [kg m^2]; 0: not given (given together with total_mass)
  double max_step = kDefaultMaxStep;  ///< replay step [s]
};

/// \brief One fitted quantity as the table prints it.
struct Estimate
{
  std::string name;       ///< e.g. "K_in/M"
  std::string unit;       ///< e.g. "m/(rad s)"
  double value = std::numeric_limits<double>::quiet_NaN();
  double std_error = std::numeric_limits<double>::quiet_NaN();  ///< one standard error (same unit)
  bool determined = false;
  std::string note;       ///< why not determined, or where the value came from
};

/// \brief Result of identify().
struct Result
{
  std::string error;              ///< non-empty: the fit failed; one line saying why
  Groups groups;                  ///< best fit (force_ratio infinite when not determined)
  bool com_determined = false;    ///< c determined (the run turned while moving)
  bool saturation_determined = false;  ///< s determined (the run saturated)
  double max_wheel_error = 0.0;   ///< largest |omega_ref - omega| of the fitted replay [rad/s]
  Scale scale = Scale::kNone;
  double gain = std::numeric_limits<double>::quiet_NaN();  ///< K_in when the scale is fixed [N s/rad]
  double effective_mass = std::numeric_limits<double>::quiet_NaN();  ///< M when the scale is fixed [kg]
  std::vector<Estimate> group_table;     ///< a, b, c, s
  std::vector<Estimate> absolute_table;  ///< K_in, F_max, M, I, m_c d (determined only with a scale)
  int samples = 0;                ///< samples fitted
  double duration = 0.0;          ///< fitted time span [s]
  double rms_v = 0.0;             ///< residual RMS of v [m/s]
  double rms_omega = 0.0;         ///< residual RMS of omega [rad/s]
  double rms_effort = 0.0;        ///< residual RMS of the effort [N m] (0 without)
  double condition_number = 0.0;  ///< of the scaled Jacobian of the groups [-]
  int replays = 0;                ///< replays of the run the fit took [-]
  ModelState initial;             ///< fitted state at the first sample
};

/// Fewest samples a fit accepts [-].
constexpr int kMinSamples = 200;
/// Shortest run a fit accepts [s].
constexpr double kMinDuration = 2.0;
/// Largest condition number of the scaled Jacobian of the groups before the run counts as too gentle [-].
constexpr double kMaxConditionNumber = 1.0e4;
/// A group counts as determined when its relative standard error is at most this; K_in/M and
/// K_in/I must be, or the run is too gentle [-].
constexpr double kMaxRelativeError = 0.1;
/// Odometry and wheel speeds disagree when the fitted ratio of the two differs from 1 by more [-].
constexpr double kGeometryTolerance = 0.05;

/**
 * \brief Empty, or why the scale options do not go together (--effort with --mass; --mass
 *        without --wheel-inertia or the other way round), as identify's command line names them.
 */
std::string checkScaleOptions(const Options& options);

/**
 * \brief Fits the groups (and, with effort or mass, the absolute values) to a run.
 * \param data the run
 * \param wheel_radius r [m], taken as known
 * \param wheel_separation L [m], taken as known
 * \param options scale and replay options
 * \return the fit, or Result::error
 */
Result identify(const RunData& data, double wheel_radius, double wheel_separation, const Options& options);

/// \brief A robot file's physical values with where each came from.
struct Split
{
  std::string error;  ///< non-empty: no valid robot (names the key and value)
  ModelParams params;
  std::map<std::string, std::string> source;  ///< key -> where its value came from (one line)
};

/**
 * \brief Splits fitted groups into the individual keys of a robot file.
 *
 * Convention: M is fixed by the fit's scale (effort: K_in / a; --mass: m + 2 J_w / r^2) or,
 * without one, kept from the config; J_w is --wheel-inertia or the config's; m_w and J_m are the
 * config's. Then m = M - 2 J_w / r^2, m_c = m - 2 m_w, K_in = a M (or the fitted one),
 * d = c M / m_c, J_c = I - L^2 J_w / (2 r^2) - m_c d^2 - m_w L^2 / 2 - 2 J_m with I = K_in / b,
 * F_max = s K_in. An undetermined c keeps the config's m_c d / M; an undetermined s keeps the
 * config's F_max unless that is below the largest force the run reached without saturating
 * (then that force times kUnsaturatedMargin).
 * \param result a successful identify() result
 * \param config the robot file the run was made with (r, L and the keys the fit does not fix)
 * \param options the options of the fit
 */
Split splitIntoKeys(const Result& result, const ModelParams& config, const Options& options);

/// F_max of an unsaturated run in the fitted robot file: this times the largest force it reached [-].
constexpr double kUnsaturatedMargin = 1.1;

/// \brief Prediction error of a replay against the run.
struct Validation
{
  std::vector<Prediction> predicted;  ///< one per sample
  double rms_v = 0.0;                 ///< [m/s]
  double rms_omega = 0.0;             ///< [rad/s]
  double max_position_error = 0.0;    ///< largest distance between measured and predicted position [m]
  double final_position_error = 0.0;  ///< [m]
  double final_yaw_error = 0.0;       ///< |wrapped difference| at the end [rad]
  double path_length = 0.0;           ///< measured distance travelled [m]
  double peak_v = 0.0;                ///< largest measured |v| [m/s]
  double peak_omega = 0.0;            ///< largest measured |omega| [rad/s]
};

/**
 * \brief Replays the references through a robot from the first sample's measured state and
 *        compares the prediction with the measured odometry.
 */
Validation validate(const ModelParams& params, const RunData& data, double max_step = kDefaultMaxStep);

}  // namespace diffbot_identification
