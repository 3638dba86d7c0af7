#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "diffbot_control/controller_params.h"
#include "diffbot_control/posture_law.h"
#include "diffbot_control/progress_monitor.h"

namespace diffbot_control
{

/// A goal's name in the core, chosen by the caller (the node numbers its action goals) [-].
using GoalId = uint64_t;

/// turn_in_place latches once rho is inside this share of xy_tolerance (and releases at the whole
/// tolerance): a robot still coasting from the law's last command stays inside the tolerance [-].
constexpr double kTurnInPlaceLatchFraction = 0.5;

/// A stamp within this of k / control_rate is on the tick grid (stamps are whole ns) [ns].
constexpr int64_t kTickToleranceNs = 1000;

/**
 * \brief The control ticks k / control_rate (k integer) on the clock, in whole nanoseconds: shared by
 *        the controllers' timer and the lockstep tick test, so both see the same instants.
 */
struct TickGrid
{
  int64_t period_ns = 1;  ///< 1 / control_rate, at least 1 [ns]

  /// \brief The tick a clock reading belongs to: the latest tick at or before it [ns].
  int64_t floor(int64_t clock_ns) const { return clock_ns / period_ns * period_ns; }
  /// \brief The first tick after a clock reading [ns].
  int64_t next(int64_t clock_ns) const { return floor(clock_ns) + period_ns; }
  /// \brief True when a stamp lies on a tick, within kTickToleranceNs.
  bool contains(int64_t stamp_ns) const;
};

/// What the controller is doing at a tick (diffbot_msgs/ControllerState's status, without ROS).
enum class ControlStatus
{
  kIdle,        ///< no goal: nothing driven
  kActive,      ///< driving to the goal
  kReached,     ///< the goal is reached: holding
  kOdomTimeout  ///< no odometry, or too old: nothing driven
};

/// How a goal ended.
enum class GoalOutcome
{
  kSucceeded,
  kAborted,
  kCanceled
};

/// Severity of a line the core asks its owner to log.
enum class LogLevel
{
  kInfo,
  kWarn
};

/// A line for the owner's log (ROS_INFO / ROS_WARN in the node).
struct LogLine
{
  LogLevel level = LogLevel::kInfo;
  std::string text;
};

/// One odometry message as it arrived.
struct OdometrySample
{
  int64_t stamp_ns = 0;     ///< its header stamp [ns]
  int64_t received_ns = 0;  ///< the owner's clock at arrival; 0 while that clock has not started [ns]
  Pose2D pose;              ///< the checked planar pose in the odometry frame [m, m, rad]
  BodyVelocity velocity;    ///< measured v [m/s], omega [rad/s]; non-finite values are taken as 0
};

/// What one odometry sample asks of the owner.
struct OdometryUpdate
{
  /// The stamp went back by more than a control period (a simulator reset, a looping bag): the
  /// ticks restart on the new timeline; the owner forgets its transforms.
  bool time_jumped_back = false;
  /// Lockstep: this sample is stamped at a tick not computed yet; the owner runs tick(stamp_ns) now.
  bool tick_due = false;
  std::vector<LogLine> log;  ///< lines to log
};

/// The end of a goal: what its action result reports.
struct GoalEnd
{
  GoalId id = 0;
  GoalOutcome outcome = GoalOutcome::kCanceled;
  std::string text;             ///< why it ended ("reached", "preempted by a new goal", ...)
  bool measured = false;        ///< the errors and elapsed below are known (odometry had arrived)
  double position_error = 0.0;  ///< rho at the end [m]
  double yaw_error = 0.0;       ///< goal yaw - yaw at the end, wrapped [rad]
  double elapsed = 0.0;         ///< from the first tick that drove the goal to the end [s]
};

/// The outcome of one control tick: what the owner publishes.
struct TickResult
{
  int64_t stamp_ns = 0;  ///< the tick [ns]
  ControlStatus status = ControlStatus::kIdle;
  std::string message;   ///< the status in words, for controller_state and the diagnostics

  bool has_goal = false;       ///< a goal is active (driven or held); goal and goal_start_ns are set
  GoalId goal_id = 0;          ///< the active goal
  Pose2D goal;                 ///< the active goal in the odometry frame [m, m, rad]
  int64_t goal_start_ns = 0;   ///< first tick that drove the active goal [ns]

  bool has_errors = false;  ///< errors is set (ACTIVE and REACHED)
  PostureErrors errors;     ///< rho [m], alpha, delta, yaw_error [rad] of this tick

  /// A command is to be published: always in lockstep; otherwise while driving and once (a zero)
  /// after a drive ends.
  bool send_command = false;
  WheelCommand command;           ///< limited and finite (zero when not driving)
  bool command_replaced = false;  ///< the law gave a non-finite value: zero was sent instead
  bool drive_started = false;     ///< this tick's command is the first of a drive

  /// The active goal was driven this tick: its action feedback is due (errors, robot).
  bool feedback_due = false;
  Pose2D robot;  ///< the latest odometry pose [m, m, rad]

  std::vector<GoalEnd> ended;  ///< goals that ended at this tick (reached, or aborted)
  std::vector<LogLine> log;    ///< lines to log
};

/// The status of a tick, as the diagnostics report it.
struct TickStatus
{
  ControlStatus status = ControlStatus::kIdle;
  std::string message;  ///< the status in words (TickResult::message)
};

/**
 * \brief The posture controller without ROS: the goal lifecycle, the status decision of each tick,
 *        the lockstep tick grid and jumps of time, over times in nanoseconds.
 *
 * The owner feeds it odometry samples (addOdometry), goals already checked and expressed in the
 * odometry frame (setGoal, cancel) and the ticks of its clock (tick, or lockstepClockTick in
 * lockstep), and publishes what each TickResult says. At each tick the status is, in this order:
 * ODOM_TIMEOUT before the first odometry or while it is older than odom_timeout (a goal being
 * driven is then aborted: it is never resumed by odometry that comes later); IDLE without a goal;
 * REACHED once the goal has been reached (goalReached(), reported once, then held); ACTIVE
 * otherwise, with the law's command limited by limitVelocity() (with turn_in_place, once rho has
 * come inside kTurnInPlaceLatchFraction of xy_tolerance and until it leaves the tolerance: v = 0,
 * omega = K2 (psi - phi), limited the same way), unless the goal has made no
 * progress for patience seconds (ProgressMonitor), which aborts it. A goal offered while the
 * odometry is missing or stale is to be refused (goalRefusal()). Outside lockstep a command is due
 * only while driving and once after (a zero); in lockstep at every tick. In lockstep the odometry
 * stamped at a tick drives that tick, whatever the order in which it and the clock arrive; the clock
 * only reports odometry that is missing or late, without commanding or taking the tick.
 */
class ControllerCore
{
public:
  /**
   * \param params validated parameters (ControllerParams::validate() is empty)
   * \param odom_topic the odometry's topic, named in the messages
   */
  ControllerCore(const ControllerParams& params, std::string odom_topic);

  /// \brief The parameters in use (after any setTuning()).
  const ControllerParams& params() const { return params_; }

  /**
   * \brief Changes the run-time tunable values (dynamic_reconfigure's).
   * \param gains K1 [1/s], K2 [1/s], K3 [-]
   * \param xy_tolerance [m]
   * \param yaw_tolerance [rad]
   * \param max_wheel_speed [rad/s]
   * \return empty when taken; otherwise one line naming the bad value, and nothing changes
   */
  std::string setTuning(const PostureGains& gains, double xy_tolerance, double yaw_tolerance, double max_wheel_speed);

  /**
   * \brief Stores an odometry sample.
   * \param sample the sample; its pose already checked
   * \return whether time jumped back and whether (lockstep) a tick is due at its stamp
   */
  OdometryUpdate addOdometry(const OdometrySample& sample);

  /**
   * \brief Makes a goal the active one; it is driven from the next tick.
   * \param id the goal's name
   * \param goal the goal in the odometry frame [m, m, rad]
   * \param now_ns the owner's clock [ns], the end of a preempted goal's elapsed time
   * \return the goal it preempted, if one was being driven (canceled, "preempted by a new goal")
   */
  std::optional<GoalEnd> setGoal(GoalId id, const Pose2D& goal, int64_t now_ns);

  /**
   * \brief Cancels the active goal if it is `id`; the robot is then idle (one zero command follows).
   * \param id the goal's name
   * \param now_ns the owner's clock [ns], the end of the goal's elapsed time
   * \return the canceled goal's end; none when `id` is not active, or was reached already
   */
  std::optional<GoalEnd> cancel(GoalId id, int64_t now_ns);

  /**
   * \brief Why a goal offered now must be refused: no odometry yet, or odometry older than
   *        odom_timeout. A goal is never kept for a robot that is not there.
   * \param now_ns the owner's clock [ns]
   * \return the reason, naming the odometry topic; none when a goal can be taken
   */
  std::optional<std::string> goalRefusal(int64_t now_ns) const;

  /// \brief True when `id` is the active goal (driven or held).
  bool isActive(GoalId id) const { return active_ && active_->id == id; }
  /// \brief The active goal in the odometry frame, if any [m, m, rad].
  std::optional<Pose2D> activeGoal() const
  {
    return active_ ? std::optional<Pose2D>(active_->pose) : std::nullopt;
  }

  /**
   * \brief One control tick: the status, the command and the goal's end, if reached.
   * \param now_ns the tick, on the grid k / control_rate [ns]
   */
  TickResult tick(int64_t now_ns);

  /**
   * \brief Lockstep only: the clock at a tick. Reports odometry that never came or is more than
   *        odom_timeout behind the clock (ODOM_TIMEOUT, no command, the tick not taken); a goal
   *        being driven is then aborted.
   * \param now_ns the clock's tick [ns]
   * \return the report, when one is due
   */
  std::optional<TickResult> lockstepClockTick(int64_t now_ns);

  /**
   * \brief Lockstep only: the earliest tick after `clock_ns` at which lockstepClockTick() could
   *        report, as things stand: the next tick before the first odometry or while it is stale,
   *        else a tick before the latest odometry turns odom_timeout old. Until then the clock's
   *        ticks need not be taken (the odometry stamped at them drives the controller); a later
   *        odometry only moves the answer on, so a check taken at it is at worst early, never late.
   * \param clock_ns the clock [ns]
   * \return a tick on the grid, after `clock_ns` [ns]
   */
  int64_t nextLockstepCheckNs(int64_t clock_ns) const;

  /// \brief The control ticks.
  const TickGrid& grid() const { return grid_; }

  /// \brief True once an odometry sample has been stored.
  bool haveOdometry() const { return have_odom_; }
  /// \brief When the latest odometry arrived, for its age: the owner's clock, never before its stamp [ns].
  int64_t odometryReceivedNs() const { return odom_received_ns_; }
  /// \brief True while commands are due at every tick (lockstep, or driving a goal).
  bool commandsDue() const { return params_.lockstep || driving_; }
  /// \brief The latest tick's status and message, if any (for the diagnostics).
  const std::optional<TickStatus>& lastStatus() const { return last_status_; }

private:
  struct ActiveGoal
  {
    GoalId id = 0;
    Pose2D pose;            ///< in the odometry frame [m, m, rad]
    int64_t start_ns = -1;  ///< first tick that drove it; -1 before [ns]
    bool reached = false;   ///< reached and reported: held
    bool turning = false;   ///< turn_in_place: rho came inside xy_tolerance; the heading is turned to
  };

  /// The end of the active goal at `now_ns`, with the errors at the latest odometry.
  GoalEnd endOf(const ActiveGoal& goal, GoalOutcome outcome, std::string text, int64_t now_ns) const;
  /// Ends the active goal, not yet reached, as aborted at `now_ns` into `result` (no goal after it).
  void abortActive(TickResult& result, std::string text, int64_t now_ns);
  /// "odometry on <topic> is <age> s old (odom_timeout <t> s)" when the latest odometry arrived
  /// more than odom_timeout before `now_ns`, otherwise none.
  std::optional<std::string> staleOdometry(int64_t now_ns) const;
  /// Makes `result` an IDLE tick: no goal, no errors, a zero command (once).
  void idle(TickResult& result);
  /// Fills the command fields of `result` and keeps driving_.
  void decideCommand(TickResult& result, const WheelCommand& command, bool driving);
  /// Keeps the status and message of `result` as the latest and returns it.
  TickResult keep(TickResult result);

  ControllerParams params_;
  PostureLaw law_;
  std::string odom_topic_;
  TickGrid grid_;

  bool have_odom_ = false;
  Pose2D robot_;
  BodyVelocity robot_velocity_;
  int64_t odom_stamp_ns_ = 0;     ///< header stamp of the latest odometry [ns]
  int64_t odom_received_ns_ = 0;  ///< see odometryReceivedNs() [ns]
  int64_t last_tick_ns_ = 0;      ///< the latest tick computed (0: none on this timeline) [ns]
  bool odom_stale_ = false;       ///< a warning about missing or old odometry is out
  bool driving_ = false;          ///< the latest command sent drove to a goal

  std::optional<ActiveGoal> active_;
  ProgressMonitor progress_;  ///< of the active goal, from its first driven tick
  std::optional<TickStatus> last_status_;
};

/**
 * \brief A time difference in seconds, computed as ros::Duration::toSec() does (whole seconds plus
 *        nanoseconds), so results match the ROS arithmetic bit for bit.
 * \param ns the difference [ns]
 * \return the difference [s]
 */
double nsToSeconds(int64_t ns);

}  // namespace diffbot_control
