#pragma once

// ROS-free row recorder of the scenario runner: odometry, wheel commands, controller states and
// joint states, each with its stamp, turned into the rows of goal_<NAME>.csv by stamp alone.

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "diffbot_experiments/scenario.h"

namespace diffbot_experiments
{

/// \brief Nanoseconds in one second [ns/s].
constexpr int64_t kNsPerSecond = 1000000000;

/**
 * \brief A duration in seconds, computed as ros::Duration::toSec() does (whole seconds plus 1e-9
 * times the non-negative rest), so that the CSVs hold the same bits as a ROS-side difference.
 * \param duration_ns [ns]
 * \return [s]
 */
double durationToSec(int64_t duration_ns);

/**
 * \brief Seconds to nanoseconds, rounded as ros::Duration(double) does.
 * \param seconds [s], within the 32-bit range of ros::Duration
 * \return [ns]
 */
int64_t secToDurationNs(double seconds);

/// \brief A stamp [ns] as ROS prints a time: seconds, a point, nine digits of nanoseconds.
std::string formatStamp(int64_t stamp_ns);

/// \brief One odometry message (nav_msgs/Odometry, twist in the base frame).
struct OdomSample
{
  int64_t stamp_ns = 0;  ///< header.stamp [ns, sim time]
  double x = 0.0;        ///< [m]
  double y = 0.0;        ///< [m]
  double yaw = 0.0;      ///< heading, any range [rad]
  double v = 0.0;        ///< twist.linear.x [m/s]
  double omega = 0.0;    ///< twist.angular.z [rad/s]
};

/// \brief The controller's status (diffbot_msgs/ControllerState::status).
enum class ControllerStatus
{
  kIdle,
  kActive,
  kReached,
  kOdomTimeout,
  kUnknown,  ///< any other value
};

/// \brief One diffbot_msgs/ControllerState message, the fields the runner uses.
struct StateSample
{
  int64_t stamp_ns = 0;                              ///< header.stamp: the controller tick [ns, sim time]
  ControllerStatus status = ControllerStatus::kIdle;  ///< status
  std::string message;                               ///< human-readable status
  int64_t goal_accepted_ns = 0;  ///< goal.header.stamp: when the controller accepted the goal [ns, sim time]
  Pose2D goal;                   ///< goal.pose [m, m, rad]
  double rho = 0.0;              ///< [m]
  double alpha = 0.0;            ///< [rad]
  double delta = 0.0;            ///< [rad]
  double yaw_error = 0.0;        ///< goal yaw minus robot yaw [rad]
};

/**
 * \brief The messages of the four sampled topics, and the rows of the goal being run.
 *
 * Every row is a function of stamps only (lockstep makes the stamps and the values repeatable):
 * the rows are the odometry messages stamped from the goal's first controller tick (its start) to
 * its end; the row of odom stamp t takes the wheel command and the controller state with the
 * largest stamp <= t and the joint states of stamp t. A row is flushed once a command, a state
 * and joint states with stamp >= t have arrived, or when the goal is closed. Odometry must arrive
 * in stamp order; the other topics may arrive in any order. Between goals only the latest
 * kRecorderHistory messages of each topic are kept, since a goal's first tick can be stamped at or
 * before the time the goal was sent.
 */
class RowRecorder
{
public:
  /// \brief Messages of each topic kept between goals (100 Hz odometry: 1 s) [messages].
  static constexpr size_t kRecorderHistory = 100;

  /// \brief Stores an odometry message (stamps not decreasing).
  void addOdom(const OdomSample& odom);
  /// \brief Stores a wheel command (diffbot_msgs/WheelVelocities) of stamp [ns] [rad/s].
  void addCommand(int64_t stamp_ns, const MeasuredWheels& command);
  /// \brief Stores a controller state.
  void addState(const StateSample& state);
  /// \brief Stores the wheel speeds of a joint_states message of stamp [ns] [rad/s].
  void addJoints(int64_t stamp_ns, const MeasuredWheels& wheels);

  /// \brief The latest odometry, or nullptr before the first.
  const OdomSample* latestOdom() const { return latest_odom_ ? &*latest_odom_ : nullptr; }
  /// \brief Odometry messages received [messages].
  size_t odomCount() const { return odom_count_; }
  /// \brief The latest controller state, or nullptr before the first.
  const StateSample* latestState() const { return latest_state_ ? &*latest_state_ : nullptr; }

  /**
   * \brief Starts the rows of a goal; the messages kept so far stay, the rows of the last goal go.
   * \param target the goal's position (its states are told by it) [m]
   * \param time_limit no row later than this after the goal's first tick [s, sim time]
   */
  void beginGoal(const Pose2D& target, double time_limit);
  /// \brief True when a state is about the goal being run: its target, accepted after beginGoal().
  bool stateOfGoal(const StateSample& state) const;
  /// \brief Finds the goal's first tick and its first REACHED tick among the stored states.
  void updateGoalTicks();
  /// \brief Stamp of the goal's first controller tick, once seen [ns, sim time].
  const std::optional<int64_t>& start() const { return start_ns_; }
  /// \brief Stamp of the goal's first REACHED tick, once seen [ns, sim time].
  const std::optional<int64_t>& reached() const { return reached_ns_; }
  /// \brief Sets the last row's odom stamp [ns, sim time]: the goal is ending.
  void setEnd(int64_t end_ns) { end_ns_ = end_ns; }
  /// \brief The last row's odom stamp, once set [ns, sim time].
  const std::optional<int64_t>& end() const { return end_ns_; }
  /**
   * \brief Turns stored odometry into rows (see the class).
   * \param closing write every row up to end() with what has arrived, ready or not
   */
  void flushRows(bool closing);
  /// \brief Rows flushed so far for the goal being run [rows].
  size_t rowCount() const { return samples_.size(); }
  /// \brief True when every row up to end() is ready (messages with stamps >= end arrived).
  bool rowsCompleteUpToEnd() const;
  /**
   * \brief Closes the goal (only the short history is kept from now on) and gives its rows.
   * \param wheel_radius r [m], for rows without joint states (fillWheelSpeeds())
   * \param wheel_separation L [m]
   * \param[out] from_joints rows whose wheel speeds came from joint states
   */
  std::vector<Sample> finishGoal(double wheel_radius, double wheel_separation, size_t& from_joints);

private:
  std::optional<OdomSample> latest_odom_;
  size_t odom_count_ = 0;
  std::optional<StateSample> latest_state_;
  int64_t latest_accepted_ns_ = 0;  ///< largest goal_accepted_ns of any state [ns]

  bool active_ = false;                 ///< a goal runs; otherwise only a short history is kept
  int64_t previous_accepted_ns_ = 0;    ///< latest_accepted_ns_ when the goal began [ns]
  Pose2D target_;                       ///< the goal being run
  double time_limit_ = 0.0;             ///< [s, sim time]
  std::optional<int64_t> start_ns_;     ///< first tick of the goal [ns]
  std::optional<int64_t> reached_ns_;   ///< first REACHED tick [ns]
  std::optional<int64_t> end_ns_;       ///< last row's odom stamp [ns]
  std::deque<OdomSample> odom_;                   ///< odometry not yet turned into rows, by stamp
  std::map<int64_t, MeasuredWheels> commands_;    ///< wheel commands by stamp [ns] (pruned)
  std::map<int64_t, StateSample> states_;         ///< controller states by stamp [ns] (pruned)
  std::map<int64_t, MeasuredWheels> joints_;      ///< joint states by stamp [ns]
  std::vector<Sample> samples_;                   ///< the flushed rows
  std::vector<int64_t> stamps_ns_;                ///< odom stamp of each row [ns]
};

}  // namespace diffbot_experiments
