#include "diffbot_sim/simulator.h"

#include <cmath>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace diffbot_sim
{
namespace
{
/// Largest relative mismatch accepted for physics_rate / odom_rate being an integer [-].
constexpr double kRateRatioTolerance = 1e-9;
/// command_timeout within this many steps of a whole number of steps is that number [steps].
constexpr double kStepRounding = 1e-6;

/// True when numerator / denominator is an integer >= 1 (both > 0).
bool isIntegerMultiple(double numerator, double denominator)
{
  const double ratio = numerator / denominator;
  return ratio >= 1.0 - kRateRatioTolerance && std::abs(ratio - std::round(ratio)) <= kRateRatioTolerance * ratio;
}

std::string invalid(const char* key, double value, const char* rule)
{
  std::ostringstream msg;
  msg << "parameter '" << key << "' = " << value << " is invalid: " << rule;
  return msg.str();
}
}  // namespace

std::string SimSettings::validate() const
{
  if (!std::isfinite(physics_rate) || physics_rate <= 0.0)
  {
    return invalid("physics_rate", physics_rate, "it must be a finite number > 0");
  }
  if (!std::isfinite(odom_rate) || odom_rate <= 0.0)
  {
    return invalid("odom_rate", odom_rate, "it must be a finite number > 0");
  }
  if (!isIntegerMultiple(physics_rate, odom_rate))
  {
    return invalid("odom_rate", odom_rate, "physics_rate must be an integer multiple of it");
  }
  if (!std::isfinite(command_timeout) || command_timeout <= 0.0)
  {
    return invalid("command_timeout", command_timeout, "it must be a finite number > 0");
  }
  if (!std::isfinite(realtime_factor) || realtime_factor < 0.0)
  {
    return invalid("realtime_factor", realtime_factor, "it must be a finite number >= 0 (0: as fast as possible)");
  }
  if (!std::isfinite(control_rate) || control_rate <= 0.0)
  {
    return invalid("control_rate", control_rate, "it must be a finite number > 0");
  }
  if (lockstep && !isIntegerMultiple(odom_rate, control_rate))
  {
    return invalid("control_rate", control_rate, "in lockstep, odom_rate must be an integer multiple of it");
  }
  if (!std::isfinite(lockstep_timeout) || lockstep_timeout <= 0.0)
  {
    return invalid("lockstep_timeout", lockstep_timeout, "it must be a finite number > 0");
  }
  return {};
}

int SimSettings::stepsPerPeriod() const
{
  return static_cast<int>(std::lround(physics_rate / odom_rate));
}

int SimSettings::periodsPerControlPeriod() const
{
  return lockstep ? static_cast<int>(std::lround(odom_rate / control_rate)) : 1;
}

Simulator::Simulator(const ModelParams& params, const SimSettings& settings) : model_(params), settings_(settings)
{
  const std::string error = settings.validate();
  if (!error.empty())
  {
    throw std::invalid_argument(error);
  }
  dt_ = 1.0 / settings_.physics_rate;
  steps_per_period_ = settings_.stepsPerPeriod();
  // A timeout that is a whole number of steps (to rounding) is that number, not one more.
  timeout_steps_ = static_cast<std::uint64_t>(std::ceil(settings_.command_timeout * settings_.physics_rate - kStepRounding));
}

bool Simulator::commandWheels(const WheelSpeeds& reference)
{
  if (!std::isfinite(reference.right) || !std::isfinite(reference.left))
  {
    return false;
  }
  command_ = reference;
  command_step_ = steps_;
  has_command_ = true;
  applyWatchdog();
  return true;
}

CommandResult Simulator::commandWheels(const WheelSpeeds& reference, const std::string& source)
{
  if (!std::isfinite(reference.right) || !std::isfinite(reference.left))
  {
    return CommandResult::kNonFinite;
  }
  forgetOldSources();
  source_steps_[source] = steps_;
  if (conflict())
  {
    clearCommand();
    return CommandResult::kConflict;
  }
  commandWheels(reference);
  return CommandResult::kAccepted;
}

void Simulator::forgetOldSources()
{
  for (auto it = source_steps_.begin(); it != source_steps_.end();)
  {
    it = fresh(it->second) ? std::next(it) : source_steps_.erase(it);
  }
}

bool Simulator::conflict() const
{
  size_t recent = 0;
  for (const auto& entry : source_steps_)
  {
    recent += fresh(entry.second) ? 1 : 0;
  }
  return recent > 1;
}

std::string Simulator::recentSources() const
{
  std::string names;
  for (const auto& entry : source_steps_)
  {
    if (fresh(entry.second))
    {
      names += (names.empty() ? "" : ", ") + entry.first;
    }
  }
  return names;
}

CommandResult Simulator::commandBody(const BodyVelocity& body, const std::string& source)
{
  const ModelParams& p = model_.params();
  return commandWheels(wheelSpeedsFromBody(body, p.wheel_radius, p.wheel_separation), source);
}

bool Simulator::commandBody(const BodyVelocity& body)
{
  if (!std::isfinite(body.v) || !std::isfinite(body.omega))
  {
    return false;
  }
  const ModelParams& p = model_.params();
  return commandWheels(wheelSpeedsFromBody(body, p.wheel_radius, p.wheel_separation));
}

void Simulator::clearCommand()
{
  has_command_ = false;
  command_ = {};
  applyWatchdog();
}

void Simulator::applyWatchdog()
{
  const bool commanded = has_command_ && fresh(command_step_);
  watchdog_active_ = !commanded;
  model_.setWheelReferences(commanded ? command_ : WheelSpeeds{});
}

void Simulator::advancePeriod()
{
  for (int i = 0; i < steps_per_period_; ++i)
  {
    applyWatchdog();
    model_.step(dt_);
    ++steps_;
  }
  ++periods_;
  applyWatchdog();
}

bool Simulator::setPose(double x, double y, double phi)
{
  if (!model_.setPose(x, y, phi))
  {
    return false;
  }
  clearCommand();
  return true;
}

void Simulator::reset()
{
  model_.reset();
  clearCommand();
  source_steps_.clear();
}

}  // namespace diffbot_sim
