#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "diffbot_sim/diff_drive_model.h"

namespace diffbot_sim
{

/// \brief Timing and safety settings of the simulator (YAML keys of the same names).
struct SimSettings
{
  double physics_rate = 1000.0;   ///< RK4 steps per simulated second [Hz]
  double odom_rate = 100.0;       ///< publication rate of odom, TF, joint_states, /clock [Hz]
  double command_timeout = 0.5;   ///< watchdog: references drop to zero after this [s, sim time]
  double realtime_factor = 1.0;   ///< simulated seconds per wall second; 0 = as fast as possible [-]
  bool lockstep = false;          ///< wait for the controller's command at every control period
  double control_rate = 50.0;     ///< controller rate; the lockstep period is 1 / control_rate [Hz]
  double lockstep_timeout = 1.0;  ///< a lockstep wait longer than this is reported, and goes on [s, wall]

  /**
   * \brief Checks the settings: rates finite and > 0, physics_rate an integer multiple of odom_rate,
   *        command_timeout finite and > 0, realtime_factor finite and >= 0; in lockstep also
   *        odom_rate an integer multiple of control_rate and lockstep_timeout finite and > 0.
   * \return empty when valid, otherwise one line naming the key and the value
   */
  std::string validate() const;

  /// \brief Physics steps per publication period (physics_rate / odom_rate) [-].
  int stepsPerPeriod() const;

  /// \brief Publication periods per control period (odom_rate / control_rate) [-].
  int periodsPerControlPeriod() const;
};

/// \brief What became of a command handed to the simulator.
enum class CommandResult
{
  kAccepted,   ///< stored; the references follow it
  kNonFinite,  ///< refused: a value was NaN or infinite; the previous command is kept
  kConflict,   ///< refused: a second source commanded within command_timeout; the robot brakes
};

/**
 * \brief The ROS-free simulation loop: the model, the latest wheel command, the command watchdog and
 *        the simulated clock. The node calls advancePeriod() and publishes what it reads back.
 *
 * Simulated time is the step count divided by physics_rate, so it never drifts.
 */
class Simulator
{
public:
  /**
   * \param params physical parameters
   * \param settings timing settings
   * \throws std::invalid_argument when either fails validation
   */
  Simulator(const ModelParams& params, const SimSettings& settings);

  /**
   * \brief Stores a wheel command received now.
   * \param reference omega_Rref, omega_Lref [rad/s]
   * \return false when a value is not finite: the command is refused and the previous one kept
   */
  bool commandWheels(const WheelSpeeds& reference);

  /**
   * \brief Stores a wheel command from a named source (the publishing node), applying the
   *        single-commander policy: when two sources have commanded within command_timeout of each
   *        other, every command is refused and the references drop to zero until only one source
   *        has been heard for command_timeout.
   * \param reference omega_Rref, omega_Lref [rad/s]
   * \param source name of the commanding node
   */
  CommandResult commandWheels(const WheelSpeeds& reference, const std::string& source);

  /// \brief Names of the sources heard within command_timeout, comma separated.
  std::string recentSources() const;

  /// \brief True while commands are refused because two sources command at once.
  bool conflict() const;

  /**
   * \brief Stores a body-velocity command (teleop), turned into wheel references by eq 2-3.
   * \param body v [m/s], omega [rad/s]
   * \return false when a value is not finite (refused, previous command kept)
   */
  bool commandBody(const BodyVelocity& body);

  /**
   * \brief Body-velocity command from a named source, under the same single-commander policy as
   *        commandWheels(reference, source): a teleop node and a controller are two commanders.
   */
  CommandResult commandBody(const BodyVelocity& body, const std::string& source);

  /// \brief Forgets the command: references zero until the next command.
  void clearCommand();

  /// \brief Advances one publication period (stepsPerPeriod() RK4 steps), applying the watchdog.
  void advancePeriod();

  /// \brief True when the period just simulated ended on a control period boundary (lockstep wait point).
  bool atControlTick() const { return periods_ % settings_.periodsPerControlPeriod() == 0; }

  /// \brief Simulated time since start [s].
  double time() const { return static_cast<double>(steps_) * dt_; }

  /// \brief True while the watchdog holds the references at zero (no command for command_timeout).
  bool watchdogActive() const { return watchdog_active_; }

  /// \brief Age of the last accepted command [s], or a negative value when there is none.
  double commandAge() const { return has_command_ ? static_cast<double>(steps_ - command_step_) * dt_ : -1.0; }

  /// \brief Teleports the robot (at rest, command cleared). \return false when a value is not finite.
  bool setPose(double x, double y, double phi);

  /// \brief Robot back to the origin at rest, wheel angles zero, command cleared. Time keeps running.
  void reset();

  /// \brief The model, for reading its state.
  const DiffDriveModel& model() const { return model_; }

  /// \brief The settings in use.
  const SimSettings& settings() const { return settings_; }

  /// \brief Physics step [s].
  double dt() const { return dt_; }

private:
  void applyWatchdog();
  void forgetOldSources();
  /// True while a command given at `step` is younger than command_timeout. Ages are counted in
  /// whole steps: a difference of two times in seconds can round below the timeout for one period.
  bool fresh(std::uint64_t step) const { return steps_ - step < timeout_steps_; }

  DiffDriveModel model_;
  SimSettings settings_;
  double dt_;
  int steps_per_period_;
  std::uint64_t steps_ = 0;
  std::uint64_t periods_ = 0;
  std::uint64_t timeout_steps_ = 0;  ///< command_timeout in whole physics steps, rounded up [steps]
  bool has_command_ = false;
  std::uint64_t command_step_ = 0;   ///< step at which the last command was accepted [steps]
  WheelSpeeds command_;
  bool watchdog_active_ = true;
  std::map<std::string, std::uint64_t> source_steps_;  // step of the last command per source [steps]
};

}  // namespace diffbot_sim
