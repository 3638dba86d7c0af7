#include "identification.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "levenberg_marquardt.h"
#include "residuals.h"
#include "run_checks.h"
#include "start_estimate.h"

namespace diffbot_identification
{
namespace
{
using detail::Channels;
using detail::Fit;
using detail::Layout;
using detail::Problem;
using detail::Start;
using detail::covariance;
using detail::levenbergMarquardt;
using detail::makeLayout;
using detail::saturatedSamples;
using detail::standardError;
using detail::startVector;
using detail::stateAt;

/// Saturation counts as determined only when at least this many samples of the fitted replay
/// are saturated [-].
constexpr int kMinSaturatedSamples = 10;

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

/// \brief The model identify() settled on, fitted with each channel weighted by its residual RMS.
struct FittedModel
{
  Layout layout;
  Fit fit;
  bool saturated = false;      ///< the model with s fitted (the run determines s)
  Eigen::MatrixXd covariance;  ///< of fit.p
};

/// \brief Standard errors of the groups.
struct GroupErrors
{
  double a = 0.0;  ///< of K_in / M [m/(rad s)]
  double b = 0.0;  ///< of K_in / I [1/(m rad s)]
  double c = 0.0;  ///< of m_c d / M [m]
};

/// \brief The gradient of parameter i itself in a fit vector of `size` parameters.
Eigen::VectorXd unitVector(int size, int i)
{
  Eigen::VectorXd e = Eigen::VectorXd::Zero(size);
  e[i] = 1.0;
  return e;
}

/// \brief Empty, or why the options do not go together or with the run.
std::string checkOptions(const RunData& data, const Options& options)
{
  const std::string error = checkScaleOptions(options);
  if (!error.empty())
  {
    return error;
  }
  if (options.use_effort && !data.has_effort)
  {
    return "--effort: the run has no wheel effort (joint_states effort is empty)";
  }
  return {};
}

/**
 * \brief Fits the model with s and, unless the run determines s, the one without, both with the
 *        starting weights (step 1 of identify()).
 * \param r wheel radius [m]
 * \param track wheel separation L [m]
 * \param[out] model its layout, fit and whether saturated (the covariance is left to refit())
 * \param[out] error why no model could be fitted
 * \return false on error
 */
bool chooseModel(const Problem& problem, const RunData& data, const Start& start, double r, double track,
                 const Options& options, FittedModel& model, std::string& error)
{
  // 1. Both models with the starting weights: without saturation, and with s fitted.
  const Channels sigma0 = problem.initialSigma();
  const Layout lay_free = makeLayout(false, options.use_effort);
  const Layout lay_sat = makeLayout(true, options.use_effort);
  Eigen::VectorXd p_free = startVector(lay_free, start.unsaturated, data.samples.front(), 1.0);
  Eigen::VectorXd p_sat = startVector(lay_sat, start.saturated, data.samples.front(), 1.0);
  if (options.use_effort)
  {
    p_free[lay_free.ln_k] = std::log(detail::effortGainStart(problem, lay_free, p_free, data, r));
    p_sat[lay_sat.ln_k] = std::log(detail::effortGainStart(problem, lay_sat, p_sat, data, r));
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
      error = "the fit failed: the model could not be replayed with any parameters tried";
      return false;
    }
  }
  model.layout = use_sat ? lay_sat : lay_free;
  model.fit = use_sat ? sat : free;
  model.saturated = use_sat;
  return true;
}

/**
 * \brief Refits the chosen model with each channel weighted by its residual RMS, for the standard
 *        errors, and takes its covariance.
 * \param[out] error why the refit failed
 * \return false on error
 */
bool refit(const Problem& problem, FittedModel& model, std::string& error)
{
  // 3. Refit with each channel weighted by its residual RMS, for the standard errors.
  const Channels sigma = problem.floor(problem.rms(model.layout, model.fit.p));
  model.fit = levenbergMarquardt(problem, model.layout, model.fit.p, sigma);
  if (!model.fit.ok)
  {
    error = "the fit failed: the model could not be replayed with the fitted parameters";
    return false;
  }
  model.covariance = covariance(model.fit);
  return true;
}

/// \brief The fitted model's residuals, replays, groups, initial state and largest wheel error in the result.
void recordFit(const Problem& problem, const RunData& data, const FittedModel& model, double r, double track,
               Result& result)
{
  const Layout& lay = model.layout;
  const Fit& best = model.fit;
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
}

/// \brief The groups' standard errors; sets Result::com_determined and Result::saturation_determined.
GroupErrors groupErrors(const FittedModel& model, Result& result)
{
  const Groups& g = result.groups;
  const Layout& lay = model.layout;
  const int n = lay.size;
  GroupErrors se;
  se.a = g.gain_over_mass * standardError(model.covariance, unitVector(n, lay.ln_a));
  se.b = g.gain_over_inertia * standardError(model.covariance, unitVector(n, lay.ln_b));
  se.c = standardError(model.covariance, unitVector(n, lay.c));
  result.com_determined = se.c <= kMaxRelativeError * std::abs(g.com_over_mass);
  result.saturation_determined = model.saturated;
  return se;
}

/**
 * \brief Condition number of the Jacobian columns of the determined groups [-].
 * \param track wheel separation L [m]
 */
double conditionNumber(const FittedModel& model, bool com_determined, double track)
{
  const Layout& lay = model.layout;
  // Conditioning: the Jacobian columns of the determined groups, each per relative change
  // (c per a change of L / 2).
  std::vector<int> cols = { lay.ln_a, lay.ln_b };
  if (com_determined)
  {
    cols.push_back(lay.c);
  }
  if (model.saturated)
  {
    cols.push_back(lay.ln_s);
  }
  if (lay.ln_k >= 0)
  {
    cols.push_back(lay.ln_k);
  }
  const Eigen::MatrixXd& jacobian = model.fit.jacobian;
  Eigen::MatrixXd scaled(jacobian.rows(), static_cast<int>(cols.size()));
  for (size_t i = 0; i < cols.size(); ++i)
  {
    scaled.col(static_cast<int>(i)) = jacobian.col(cols[i]) * (cols[i] == lay.c ? track / 2.0 : 1.0);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled.transpose() * scaled, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd ev = eig.eigenvalues();  // ascending
  return ev[0] > 0.0 ? std::sqrt(ev[ev.size() - 1] / ev[0]) : std::numeric_limits<double>::infinity();
}

/// \brief Empty, or why the run was too gentle (ill-conditioned, or K_in/M, K_in/I not determined).
std::string checkDetermined(const Result& result, const GroupErrors& se)
{
  const Groups& g = result.groups;
  std::ostringstream msg;
  if (!(result.condition_number <= kMaxConditionNumber))
  {
    msg << "run too gentle: the fit is ill-conditioned (condition number " << result.condition_number << " > "
        << kMaxConditionNumber << "): it needs small steps, saturating steps and turning while moving";
    return msg.str();
  }
  if (!(se.a <= kMaxRelativeError * g.gain_over_mass) || !(se.b <= kMaxRelativeError * g.gain_over_inertia))
  {
    msg << "run too gentle: K_in/M and K_in/I are known only to " << 100.0 * se.a / g.gain_over_mass << " % and "
        << 100.0 * se.b / g.gain_over_inertia << " % (more than " << 100.0 * kMaxRelativeError
        << " %): it needs more steps of the wheel references";
    return msg.str();
  }
  return {};
}

/// \brief The note of an undetermined F_max/K_in (and F_max).
std::string unsaturatedNote(const Result& result)
{
  std::ostringstream unsat_note;
  unsat_note << "not determined: the run never saturated (F_max/K_in >= " << result.max_wheel_error << " rad/s)";
  return unsat_note.str();
}

/// \brief Result::group_table: a, b, c, s.
void fillGroupTable(const FittedModel& model, const GroupErrors& se, Result& result)
{
  const Groups& g = result.groups;
  const Layout& lay = model.layout;
  result.group_table.push_back(estimate("K_in/M", "m/(rad s)", g.gain_over_mass, se.a, true));
  result.group_table.push_back(estimate("K_in/I", "1/(m rad s)", g.gain_over_inertia, se.b, true));
  result.group_table.push_back(
      result.com_determined
          ? estimate("m_c d/M", "m", g.com_over_mass, se.c, true)
          : estimate("m_c d/M", "m", std::numeric_limits<double>::quiet_NaN(), se.c, false,
                     "not determined: the run did not turn while moving enough"));
  if (model.saturated)
  {
    const double se_s = g.force_ratio * standardError(model.covariance, unitVector(lay.size, lay.ln_s));
    result.group_table.push_back(estimate("F_max/K_in", "rad/s", g.force_ratio, se_s, true));
  }
  else
  {
    result.group_table.push_back(estimate("F_max/K_in", "rad/s", std::numeric_limits<double>::quiet_NaN(),
                                          std::numeric_limits<double>::quiet_NaN(), false, unsaturatedNote(result)));
  }
}

/**
 * \brief Result::scale, Result::gain and Result::effective_mass from the effort or the given mass.
 * \param r wheel radius [m]
 */
void setScale(const FittedModel& model, const Options& options, double r, Result& result)
{
  const Groups& g = result.groups;
  if (options.use_effort)
  {
    result.scale = Scale::kEffort;
    result.gain = std::exp(model.fit.p[model.layout.ln_k]);
    result.effective_mass = result.gain / g.gain_over_mass;
  }
  else if (options.total_mass > 0.0)
  {
    result.scale = Scale::kMass;
    result.effective_mass = options.total_mass + 2.0 * options.wheel_inertia / (r * r);
    result.gain = g.gain_over_mass * result.effective_mass;
  }
}

/// \brief Result::absolute_table: K_in, F_max, M, I, m_c d (determined only with a scale).
void fillAbsoluteTable(const FittedModel& model, const Options& options, Result& result)
{
  // Absolute values: each a function of the log-parameters; gradients give the errors.
  const Groups& g = result.groups;
  const Layout& lay = model.layout;
  const Eigen::MatrixXd& cov = model.covariance;
  const int n = lay.size;
  auto unit = [n](int i) { return unitVector(n, i); };
  const double nan = std::numeric_limits<double>::quiet_NaN();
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
    return;
  }
  // d ln K / d p: effort: the ln K parameter; mass: K = a M with M exact.
  const Eigen::VectorXd dln_k = options.use_effort ? unit(lay.ln_k) : unit(lay.ln_a);
  const double gain = result.gain;
  const double mass = result.effective_mass;
  const Eigen::VectorXd dln_m = dln_k - unit(lay.ln_a);  // M = K / a (zero for --mass)
  const std::string from = options.use_effort ? "from the effort" : "from --mass and --wheel-inertia";
  result.absolute_table.push_back(estimate("K_in", "N s/rad", gain, gain * standardError(cov, dln_k), true, from));
  if (model.saturated)
  {
    const double fmax = g.force_ratio * gain;
    result.absolute_table.push_back(
        estimate("F_max", "N", fmax, fmax * standardError(cov, Eigen::VectorXd(dln_k + unit(lay.ln_s))), true, from));
  }
  else
  {
    result.absolute_table.push_back(estimate("F_max", "N", nan, nan, false, unsaturatedNote(result)));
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
}

/// \brief F_max of the fitted robot file (p.wheel_loop_gain set) and where it came from.
std::string splitMaxTractionForce(const Result& result, const ModelParams& config, ModelParams& p)
{
  if (result.saturation_determined)
  {
    p.max_traction_force = result.groups.force_ratio * p.wheel_loop_gain;
    return "F_max = (F_max/K_in) K_in, fitted";
  }
  const double reached = kUnsaturatedMargin * result.max_wheel_error * p.wheel_loop_gain;
  if (config.max_traction_force >= reached)
  {
    p.max_traction_force = config.max_traction_force;
    return "the config (not determined: the run never saturated)";
  }
  p.max_traction_force = reached;
  std::ostringstream s;
  s << "not determined: the run never saturated; the config's " << config.max_traction_force
    << " N is below the force the run reached, so " << kUnsaturatedMargin << " x that force";
  return s.str();
}

}  // namespace

std::string checkScaleOptions(const Options& options)
{
  if (options.use_effort && options.total_mass > 0.0)
  {
    return "--effort and --mass fix the same scale: give one";
  }
  if ((options.total_mass > 0.0) != (options.wheel_inertia > 0.0))
  {
    return "--mass and --wheel-inertia go together (M = m + 2 J_w / r^2 needs both)";
  }
  return {};
}

Result identify(const RunData& data, double r, double track, const Options& options)
{
  Result result;
  result.error = checkOptions(data, options);
  if (!result.error.empty())
  {
    return result;
  }
  const Problem problem(data, r, track, options);
  result.error = detail::checkRun(data, r, track, problem);
  if (!result.error.empty())
  {
    return result;
  }
  result.samples = static_cast<int>(data.samples.size());
  result.duration = data.samples.back().time - data.samples.front().time;

  const Start start = detail::equationErrorStart(data, problem, r, track);
  if (!start.ok)
  {
    result.error = "run too gentle: the wheel speeds never differed from their references (no acceleration to fit)";
    return result;
  }
  FittedModel model;
  if (!chooseModel(problem, data, start, r, track, options, model, result.error) ||
      !refit(problem, model, result.error))
  {
    return result;
  }
  recordFit(problem, data, model, r, track, result);
  const GroupErrors se = groupErrors(model, result);
  result.condition_number = conditionNumber(model, result.com_determined, track);
  result.error = checkDetermined(result, se);
  if (!result.error.empty())
  {
    return result;
  }
  fillGroupTable(model, se, result);
  setScale(model, options, r, result);
  fillAbsoluteTable(model, options, result);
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
  say("max_traction_force", splitMaxTractionForce(result, config, p));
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

}  // namespace diffbot_identification
