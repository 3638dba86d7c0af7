#pragma once

// ROS-free goal sequencing of the scenario runner: for one goal, the reset to the start pose, the
// goal, the wait for its result or its time limit, and its rows and summary, as a state machine
// fed with the clocks and the controller's answers that returns what the node must do.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "diffbot_experiments/scenario.h"
#include "scenario_recorder.h"

namespace diffbot_experiments
{

/// \brief Wall-clock deadline for the odometry, and then the controller, to show the start pose after set_pose [s].
constexpr double kResetTimeout = 10.0;
/// \brief Wait between two attempts of a failed set_pose call [s, wall].
constexpr double kServiceRetryPeriod = 0.1;
/// \brief Wall-clock deadline for the controller to confirm a cancelled goal [s].
constexpr double kCancelTimeout = 5.0;
/// \brief The wall-clock guard of a goal is kWallGuardFactor * time_limit / realtime_factor plus this [s].
constexpr double kWallGuardMargin = 10.0;
/// \brief Safety factor of the wall-clock guard over the goal's time limit at the realtime factor [-].
constexpr double kWallGuardFactor = 2.0;
/// \brief A goal is abandoned when the simulated clock has not moved for this long [s, wall].
constexpr double kClockStallTimeout = 5.0;
/// \brief Wall-clock deadline for the messages that complete the last rows of a goal [s].
constexpr double kFlushTimeout = 5.0;
/// \brief Odometry matches the start pose when the position is this close [m] ...
constexpr double kStartPositionTolerance = 1e-4;
/// \brief ... the yaw this close [rad] ...
constexpr double kStartYawTolerance = 1e-3;
/// \brief ... and the body velocities below this [m/s] and [rad/s].
constexpr double kRestVelocityTolerance = 1e-3;
/// \brief The controller's rho [m] and yaw_error [rad] must match the start pose to this after a reset.
constexpr double kControllerStartTolerance = 1e-3;

/// \brief True when odometry shows the start pose at rest (kStart*Tolerance, kRestVelocityTolerance).
bool atStartAtRest(const OdomSample& odom, const Pose2D& start);

/**
 * \brief True when a controller state shows the controller acting on the start pose (not on the
 * previous goal's end): its rho and yaw_error match the start (IDLE carries no pose and counts).
 */
bool controllerSeesStart(const StateSample& state, const Pose2D& start);

/// \brief What the node reads from its clocks at one poll.
struct SequencerClock
{
  int64_t now_ns = 0;    ///< ROS time (simulated) [ns]
  double wall = 0.0;     ///< wall-clock time [s]
  bool ros_ok = true;    ///< false once ROS shuts down: every wait ends at once
};

/// \brief The answer of one set_pose call.
struct ResetCallOutcome
{
  bool called = false;   ///< the call went through (false: no connection, retried)
  bool success = false;  ///< the simulator's response.success
  std::string message;   ///< its response.message
};

/// \brief The end of the goal as the action client reports it (once its state is done).
struct GoalOutcome
{
  bool succeeded = false;    ///< the state is SUCCEEDED
  bool has_result = false;   ///< a result came with it
  bool reached = false;      ///< result.reached
  double elapsed = 0.0;      ///< result.elapsed [s, sim time]
  std::string state_text;    ///< the state's name (e.g. "ABORTED")
  std::string message;       ///< result.message
};

/// \brief Severity of a log line.
enum class LogLevel
{
  kDebug,
  kInfo,
  kWarn,
  kError,
};

/// \brief One thing the node must do, in the order returned.
struct SequencerAction
{
  enum class Kind
  {
    kCallSetPose,  ///< call set_pose with `pose`, then report with GoalSequencer::onResetCall()
    kSendGoal,     ///< send the go_to_pose goal `pose`, header stamped `stamp_ns`, in the odom frame
    kCancelGoal,   ///< cancel the goal
    kWriteCsv,     ///< write goal_<NAME>.csv of GoalSequencer::samples()
    kLog,          ///< log `text` at `level`
  };
  Kind kind = Kind::kLog;
  Pose2D pose;                       ///< kCallSetPose, kSendGoal
  int64_t stamp_ns = 0;              ///< kSendGoal [ns, sim time]
  LogLevel level = LogLevel::kInfo;  ///< kLog
  std::string text;                  ///< kLog, without the "scenario_runner: " prefix
};

/// \brief Fixed inputs of the sequencing of every goal.
struct SequencerConfig
{
  Pose2D start;                   ///< pose of every goal's reset [m, m, rad]
  double realtime_factor = 1.0;   ///< simulated s per wall s (0: as fast as possible) [-]
  double wheel_radius = 0.0;      ///< r [m]
  double wheel_separation = 0.0;  ///< L [m]
  std::string set_pose_service = "set_pose";  ///< its name, for the log
};

/**
 * \brief Runs one goal of a scenario.
 *
 * The node polls: it processes the messages that came (into the RowRecorder) and calls tick() with
 * the clocks and, once the action client's state of the sent goal is done, its outcome; it does the
 * returned actions in order. Steps, each with a wall-clock deadline:
 * 1. set_pose to the start (a failed call is retried every kServiceRetryPeriod for kResetTimeout);
 *    odometry newer than the call shows the start at rest; then a controller state newer than that
 *    odometry shows the controller on the start pose. A failure ends the goal not reached, without
 *    a CSV.
 * 2. The goal is sent; the rows start at its first controller tick. It ends with the controller's
 *    result, or when the data (the older of the clock and the latest odometry) pass the time limit
 *    from the first tick (from the send until it is seen), the clock stops for kClockStallTimeout,
 *    or the wall-clock guard (kWallGuardFactor * limit / realtime_factor + kWallGuardMargin) passes.
 * 3. Reached: its REACHED tick is waited for (kFlushTimeout); the rows end there and time_to_reach
 *    is that tick minus the first one (the result's elapsed without the tick). Ended otherwise by
 *    the controller: rows end at the latest odometry. Timed out and the other failures: the goal is
 *    cancelled (confirmation waited for kCancelTimeout); a timed-out goal's rows end at the limit.
 * 4. The messages completing the last rows are waited for (kFlushTimeout), the CSV is written and
 *    the summary logged.
 */
class GoalSequencer
{
public:
  /**
   * \param goal the goal (copied)
   * \param config the fixed inputs (copied)
   * \param recorder the messages; must outlive the sequencer
   */
  GoalSequencer(const ScenarioGoal& goal, const SequencerConfig& config, RowRecorder& recorder);

  /// \brief The first actions (the set_pose call).
  std::vector<SequencerAction> begin(const SequencerClock& clock);
  /**
   * \brief Reports the set_pose call asked for by kCallSetPose.
   * \param clock the clocks after the call
   */
  std::vector<SequencerAction> onResetCall(const ResetCallOutcome& outcome, const SequencerClock& clock);
  /**
   * \brief One poll, after the messages that came were given to the recorder.
   * \param outcome the goal's end once the action client reports it done (only after kSendGoal)
   */
  std::vector<SequencerAction> tick(const SequencerClock& clock, const std::optional<GoalOutcome>& outcome);

  /// \brief True when the goal is over (summary() and samples() are final).
  bool done() const { return phase_ == Phase::kDone; }
  /// \brief The goal's summary row (valid once done()).
  const GoalSummary& summary() const { return summary_; }
  /// \brief The goal's rows (valid once done()).
  const std::vector<Sample>& samples() const { return samples_; }
  /// \brief Why the goal was not reached (empty when it was).
  const std::string& whyNot() const { return why_not_; }

private:
  enum class Phase
  {
    kCallReset,          ///< waiting for the answer of a set_pose call
    kRetryWait,          ///< waiting to retry a failed set_pose call
    kWaitStartOdom,      ///< odometry at the start pose at rest
    kWaitControllerStart,  ///< the controller acting on the start pose
    kRunning,            ///< the goal runs
    kWaitReachedTick,    ///< reached: the REACHED tick's controller state
    kWaitCancel,         ///< the controller's confirmation of the cancel
    kWaitRows,           ///< the messages completing the last rows
    kDone,
  };

  /// Ends the goal before it was sent (reset failed): logs, no CSV.
  std::vector<SequencerAction> failReset(const std::string& error);
  /// Decides the end of a goal the controller ended (outcome) or that must be cancelled.
  std::vector<SequencerAction> judge(const SequencerClock& clock, const std::optional<GoalOutcome>& outcome);
  /// Sets the last row's stamp and starts waiting for the messages completing the rows.
  void closeRows(const SequencerClock& clock);
  /// Writes the rows and the summary.
  std::vector<SequencerAction> finish();
  /// A kLog action.
  static SequencerAction log(LogLevel level, const std::string& text);
  /// A warning about this goal for a wait that ran out; none once ROS shuts down.
  std::vector<SequencerAction> warning(const SequencerClock& clock, const std::string& text) const;
  /// Enters a phase whose wait ends at wall + timeout [s].
  void enter(Phase phase, const SequencerClock& clock, double timeout);

  ScenarioGoal goal_;
  SequencerConfig config_;
  RowRecorder& recorder_;

  Phase phase_ = Phase::kCallReset;
  double deadline_ = 0.0;            ///< wall-clock end of the current wait [s]
  double call_deadline_ = 0.0;       ///< wall-clock end of the set_pose retries [s]
  size_t odom_count_at_call_ = 0;    ///< odometry received when set_pose returned [messages]
  int64_t at_start_ns_ = 0;          ///< stamp of the odometry at the start pose [ns]
  int64_t sent_ns_ = 0;              ///< ROS time when the goal was sent [ns]
  int64_t last_clock_ns_ = 0;        ///< ROS time last seen while the goal runs [ns]
  double last_clock_change_ = 0.0;   ///< wall-clock time it last changed [s]
  double wall_guard_ = 0.0;          ///< the goal's wall-clock guard [s]
  bool timed_out_ = false;           ///< the data passed the time limit
  bool reached_ = false;             ///< the controller reported the goal reached
  double time_to_reach_ = 0.0;       ///< [s, sim time]
  std::string why_not_;
  GoalSummary summary_;
  std::vector<Sample> samples_;
};

}  // namespace diffbot_experiments
