#include "diffbot_control/controller_core.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

namespace diffbot_control
{
namespace
{

constexpr int64_t kNsPerSecond = 1000000000;

/// Times in messages, as "%.3f" [s].
std::string secondsText(int64_t ns)
{
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", nsToSeconds(ns));
  return text;
}

}  // namespace

double nsToSeconds(int64_t ns)
{
  int64_t sec = ns / kNsPerSecond;
  int64_t nsec = ns % kNsPerSecond;
  if (nsec < 0)  // ros::Duration keeps 0 <= nsec < 1 s
  {
    nsec += kNsPerSecond;
    --sec;
  }
  return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
}

ControllerCore::ControllerCore(const ControllerParams& params, std::string odom_topic)
  : params_(params)
  , law_(params.gains)
  , odom_topic_(std::move(odom_topic))
  , grid_{ params.controlPeriodNs() }
  , progress_(params.patience)
{
}

std::string ControllerCore::setTuning(const PostureGains& gains, double xy_tolerance, double yaw_tolerance,
                                      double max_wheel_speed)
{
  ControllerParams candidate = params_;
  candidate.gains = gains;
  candidate.xy_tolerance = xy_tolerance;
  candidate.yaw_tolerance = yaw_tolerance;
  candidate.limits.max_wheel_speed = max_wheel_speed;
  std::string error = candidate.validate();
  if (error.empty())
  {
    error = law_.setGains(candidate.gains);  // agrees with validate(); checked again by the law itself
  }
  if (error.empty())
  {
    params_ = candidate;
  }
  return error;
}

OdometryUpdate ControllerCore::addOdometry(const OdometrySample& sample)
{
  OdometryUpdate update;
  robot_ = sample.pose;
  robot_velocity_.v = std::isfinite(sample.velocity.v) ? sample.velocity.v : 0.0;
  robot_velocity_.omega = std::isfinite(sample.velocity.omega) ? sample.velocity.omega : 0.0;
  // Odometry ages from its arrival on the owner's clock, but never from before its own stamp: where
  // the clock lags behind the odometry (a /clock message held up in a TCP retransmission), a
  // lockstep tick computed at the odometry's stamp would otherwise find it already too old.
  odom_received_ns_ = sample.received_ns == 0 ? sample.stamp_ns : std::max(sample.received_ns, sample.stamp_ns);
  if (have_odom_ && sample.stamp_ns + grid_.period_ns < odom_stamp_ns_)
  {
    update.time_jumped_back = true;
    update.log.push_back({ LogLevel::kWarn, "time jumped back from " + secondsText(odom_stamp_ns_) + " s to " +
                                                secondsText(sample.stamp_ns) + " s: restarting the control ticks" });
    last_tick_ns_ = 0;
    progress_.restart();  // the time since the latest progress is measured on the new timeline
  }
  odom_stamp_ns_ = sample.stamp_ns;
  have_odom_ = true;
  update.tick_due = params_.lockstep && grid_.contains(odom_stamp_ns_) && odom_stamp_ns_ > last_tick_ns_;
  return update;
}

std::optional<GoalEnd> ControllerCore::setGoal(GoalId id, const Pose2D& goal, int64_t now_ns)
{
  std::optional<GoalEnd> preempted;
  if (active_ && !active_->reached)
  {
    preempted = endOf(*active_, GoalOutcome::kCanceled, "preempted by a new goal", now_ns);
  }
  active_ = ActiveGoal{ id, goal, -1, false };
  progress_.restart();
  return preempted;
}

std::optional<std::string> ControllerCore::goalRefusal(int64_t now_ns) const
{
  if (!have_odom_)
  {
    return "no odometry on " + odom_topic_ + " yet: a goal is not kept for a robot that is not there (is the base running?)";
  }
  const std::optional<std::string> stale = staleOdometry(now_ns);
  if (stale)
  {
    return *stale + ": a goal is not kept for a robot that is not there";
  }
  return std::nullopt;
}

std::optional<std::string> ControllerCore::staleOdometry(int64_t now_ns) const
{
  const double odom_age = nsToSeconds(now_ns - odom_received_ns_);
  if (!(odom_age > params_.odom_timeout))
  {
    return std::nullopt;
  }
  std::ostringstream text;
  text << "odometry on " << odom_topic_ << " is " << odom_age << " s old (odom_timeout " << params_.odom_timeout
       << " s)";
  return text.str();
}

void ControllerCore::idle(TickResult& result)
{
  result.has_errors = false;
  result.status = ControlStatus::kIdle;
  result.message = "no goal";
  decideCommand(result, {}, false);
}

void ControllerCore::abortActive(TickResult& result, std::string text, int64_t now_ns)
{
  result.ended.push_back(endOf(*active_, GoalOutcome::kAborted, std::move(text), now_ns));
  active_.reset();
  result.has_goal = false;
}

std::optional<GoalEnd> ControllerCore::cancel(GoalId id, int64_t now_ns)
{
  if (!isActive(id))
  {
    return std::nullopt;
  }
  std::optional<GoalEnd> end;
  if (!active_->reached)
  {
    end = endOf(*active_, GoalOutcome::kCanceled, "canceled by the client", now_ns);
  }
  active_.reset();  // IDLE: one zero command at the next tick
  return end;
}

GoalEnd ControllerCore::endOf(const ActiveGoal& goal, GoalOutcome outcome, std::string text, int64_t now_ns) const
{
  GoalEnd end;
  end.id = goal.id;
  end.outcome = outcome;
  end.text = std::move(text);
  if (have_odom_)
  {
    const PostureErrors errors = postureErrors(robot_, goal.pose);
    end.measured = true;
    end.position_error = errors.rho;
    end.yaw_error = errors.yaw_error;
    end.elapsed = goal.start_ns < 0 ? 0.0 : nsToSeconds(now_ns - goal.start_ns);
  }
  return end;
}

bool TickGrid::contains(int64_t stamp_ns) const
{
  const int64_t nearest = floor(stamp_ns + period_ns / 2);
  return std::abs(stamp_ns - nearest) <= kTickToleranceNs;
}

void ControllerCore::decideCommand(TickResult& result, const WheelCommand& command, bool driving)
{
  if (!params_.lockstep && !driving && !driving_)
  {
    return;  // quiet: the zero that ended the last drive has been sent
  }
  result.send_command = true;
  result.drive_started = driving && !driving_;
  driving_ = driving;
  const bool finite = std::isfinite(command.wheels.right) && std::isfinite(command.wheels.left) &&
                      std::isfinite(command.body.v) && std::isfinite(command.body.omega);
  result.command = finite ? command : WheelCommand();
  result.command_replaced = !finite;
}

TickResult ControllerCore::keep(TickResult result)
{
  last_status_ = TickStatus{ result.status, result.message };
  return result;
}

TickResult ControllerCore::tick(int64_t now_ns)
{
  last_tick_ns_ = now_ns;
  TickResult result;
  result.stamp_ns = now_ns;
  result.robot = robot_;
  if (active_ && active_->start_ns < 0)
  {
    // Time is counted from the first tick that drives the goal, not from its arrival between ticks,
    // so elapsed times are whole control periods and repeatable.
    active_->start_ns = now_ns;
  }
  if (active_)
  {
    result.has_goal = true;
    result.goal_id = active_->id;
    result.goal = active_->pose;
    result.goal_start_ns = active_->start_ns;
  }

  const bool driving_goal = active_ && !active_->reached;
  if (!have_odom_)
  {
    result.status = ControlStatus::kOdomTimeout;  // nothing is commanded before the first odometry
    result.message = "waiting for the first odometry on " + odom_topic_;
    if (driving_goal)
    {
      abortActive(result, "no odometry on " + odom_topic_ + " yet", now_ns);  // setGoal() without goalRefusal()
    }
    return keep(std::move(result));
  }

  const std::optional<std::string> stale = staleOdometry(now_ns);
  if (stale)
  {
    const std::string text = *stale + ": commanding zero until it returns";
    if (driving_goal)
    {
      // The goal's end is the one warning: its text says why (the owner logs ends that abort).
      abortActive(result, *stale + ": the goal is not resumed when odometry returns", now_ns);
    }
    else if (!odom_stale_)
    {
      result.log.push_back({ LogLevel::kWarn, text });
    }
    odom_stale_ = true;
    result.status = ControlStatus::kOdomTimeout;
    result.message = text;
    decideCommand(result, {}, false);  // one zero, then quiet until the odometry returns
    return keep(std::move(result));
  }
  if (odom_stale_)
  {
    result.log.push_back({ LogLevel::kInfo, "odometry on " + odom_topic_ + " is back" });
    odom_stale_ = false;
  }

  if (!active_)
  {
    idle(result);
    return keep(std::move(result));
  }

  result.has_errors = true;
  result.errors = postureErrors(robot_, active_->pose);
  if (!active_->reached && goalReached(robot_, robot_velocity_, active_->pose, params_.xy_tolerance,
                                       params_.yaw_tolerance, params_.stopping_time))
  {
    active_->reached = true;
    result.ended.push_back(endOf(*active_, GoalOutcome::kSucceeded, "reached", now_ns));
  }
  if (active_->reached)
  {
    result.status = ControlStatus::kReached;
    result.message = "goal reached: holding";
    decideCommand(result, {}, false);
    return keep(std::move(result));
  }

  // turn_in_place, as DWA's latch_xy_goal_tolerance: latched well inside the tolerance, so that the
  // robot still coasting from the law's last command stays inside it; released (the law drives
  // again) only if the position is lost.
  const bool latch = params_.turn_in_place && !active_->turning &&
                     result.errors.rho < kTurnInPlaceLatchFraction * params_.xy_tolerance;
  const bool release = active_->turning && result.errors.rho >= params_.xy_tolerance;
  if (latch || release)
  {
    active_->turning = latch;
    progress_.restart();  // a new measure of progress: alpha and delta are ill-defined at rho ~ 0
  }
  const PostureErrors& e = result.errors;
  const double progress_value =
      active_->turning ? 0.5 * (e.rho * e.rho + e.yaw_error * e.yaw_error) : law_.lyapunov(e);
  if (!progress_.observe(progress_value, now_ns))
  {
    std::ostringstream text;
    text << "no progress for " << progress_.sinceProgress() << " s (patience " << progress_.patience()
         << " s): rho " << result.errors.rho << " m, yaw error " << result.errors.yaw_error
         << " rad; is the robot blocked, or its base not taking commands?";
    abortActive(result, text.str(), now_ns);
    idle(result);
    return keep(std::move(result));
  }

  result.status = ControlStatus::kActive;
  result.message = active_->turning ? "turning in place to the goal heading" : "driving to the goal";
  const BodyVelocity wanted = active_->turning ? BodyVelocity{ 0.0, law_.gains().k2 * result.errors.yaw_error }
                                               : law_.command(result.errors);
  decideCommand(result, limitVelocity(wanted, params_.wheel_radius, params_.wheel_separation, params_.limits), true);
  result.feedback_due = true;
  return keep(std::move(result));
}

std::optional<TickResult> ControllerCore::lockstepClockTick(int64_t now_ns)
{
  if (!params_.lockstep)
  {
    return std::nullopt;
  }
  // Lockstep ticks are driven by the odometry stamped at them. The simulator waits for this tick's
  // command while the odometry stamped at it is still in flight (or the simulator has stopped): a
  // zero command stamped with the tick would stand in for the real one, and a tick taken here would
  // make the controller skip that odometry when it comes, and the simulator wait for ever.
  std::string text;
  if (!have_odom_)
  {
    text = "no odometry yet on " + odom_topic_ +
           ": lockstep, the first odometry stamped at a tick drives the first tick";
  }
  else if (last_tick_ns_ < now_ns && nsToSeconds(now_ns - odom_stamp_ns_) > params_.odom_timeout)
  {
    std::ostringstream stream;
    stream << "odometry on " << odom_topic_ << " is " << nsToSeconds(now_ns - odom_stamp_ns_)
           << " s behind the clock (odom_timeout " << params_.odom_timeout
           << " s): lockstep, waiting for it without commanding";
    text = stream.str();
  }
  else
  {
    return std::nullopt;
  }
  TickResult result;
  result.stamp_ns = now_ns;
  result.status = ControlStatus::kOdomTimeout;
  result.message = text;
  result.robot = robot_;
  if (active_ && !active_->reached)
  {
    abortActive(result, text + "; the goal is not resumed when it comes", now_ns);  // its end is the one warning
    odom_stale_ = have_odom_;
  }
  else if (!odom_stale_ && have_odom_)
  {
    result.log.push_back({ LogLevel::kWarn, text });
    odom_stale_ = true;
  }
  return keep(std::move(result));
}

int64_t ControllerCore::nextLockstepCheckNs(int64_t clock_ns) const
{
  const int64_t next_tick = grid_.next(clock_ns);
  if (!have_odom_)
  {
    return next_tick;
  }
  // lockstepClockTick compares the age in seconds with odom_timeout: one tick before the first
  // tick past odom_stamp + odom_timeout in nanoseconds, so that rounding can only make it early.
  const int64_t timeout_ns = static_cast<int64_t>(params_.odom_timeout * kNsPerSecond);
  return std::max(next_tick, grid_.next(odom_stamp_ns_ + timeout_ns) - grid_.period_ns);
}

}  // namespace diffbot_control
