#pragma once

// The batch engine: the simulator core (diffbot_sim_core) and the controller core
// (diffbot_control_core) run in one process, in lockstep as the nodes run them, with no messages:
// one result row per run (the scenario runner's summary.csv row, plus the largest wheel speed
// commanded and whether the velocity limits scaled a command), threads over runs.
//
// What it mirrors of the nodes, per run (diffbot_sim/src/sim_node.cpp, simulator.cpp,
// diffbot_control/src/posture_controller.cpp, diffbot_experiments/src/scenario_runner.cpp):
// - the simulator advances one publication period (physics_rate / odom_rate RK4 steps) at a time
//   and publishes odometry stamped ros::Time(steps / physics_rate); its orientation is the
//   quaternion of tf2's setRPY(0, 0, phi);
// - the goal reaches the controller as the runner sends it: a go_to_pose target with the quaternion
//   of tf2's setRPY(0, 0, yaw), read back by checkPlanarPose(); the summary's yaw_error is
//   taken against the goal yaw as given;
// - the controller takes each odometry sample as its callback does (checkPlanarPose of that
//   quaternion, received at its stamp in lockstep) and ticks at the samples stamped on its grid
//   (ControllerCore::addOdometry's tick_due); the tick's wheel command is applied from that tick on;
// - the runner's rows are the odometry samples from the goal's first tick to the tick that reached
//   it (or to the first tick + time_limit), with phi = tf2::getYaw of the quaternion; the summary is
//   summarize() of diffbot_experiments/scenario.h.
// No ROS communication is used: only ros::Time's and tf2's arithmetic, for the same bits.

#include "diffbot_experiments/scenario.h"
#include <diffbot_control/controller_params.h>
#include <diffbot_sim/model_params.h>
#include <diffbot_sim/simulator.h>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace diffbot_experiments
{

/// \brief Header of a batch CSV: one row per run (see formatBatchRow()); the summary.csv columns
///        of the scenario runner from "reached" to "min_v", with the start pose before them.
constexpr const char* kBatchCsvHeader =
    "run,start_x,start_y,start_yaw,goal_x,goal_y,goal_yaw,reached,time_to_reach,position_error,yaw_error,"
    "path_length,min_v,max_wheel_speed,limited,started_in_reverse,simulated_time";

/**
 * \brief Everything a run needs besides its poses: the robot, the simulator's timing and the
 *        controller, read from the keys the nodes read.
 *
 * The engine always runs in lockstep: the simulator waits at every control period (1 /
 * controller.control_rate) for the command of that tick, and the controller computes each tick from
 * the odometry stamped at it, whatever sim.lockstep and controller.lockstep say.
 */
struct EngineConfig
{
  diffbot_sim::ModelParams robot;                ///< the physical keys of the robot's YAML (diffbot.yaml)
  diffbot_sim::SimSettings sim;                  ///< physics_rate, odom_rate, command_timeout (the rest unused)
  diffbot_control::ControllerParams controller;  ///< the controller's keys (posture_controller.yaml + robot YAML)

  /// \brief The settings as the engine runs them: lockstep, the controller's control_rate.
  diffbot_sim::SimSettings lockstepSim() const;
  /// \brief The controller parameters as the engine runs them: lockstep, wheel_cmd output.
  diffbot_control::ControllerParams lockstepController() const;

  /**
   * \brief Checks the robot, the lockstep settings and the lockstep controller.
   * \return empty when valid, otherwise one line naming the first bad key and its value
   */
  std::string validate() const;
};

/**
 * \brief Reads an EngineConfig from YAML files loaded in order, as a launch file loads them into one
 *        namespace (a later file's key replaces an earlier one's), e.g. posture_controller.yaml,
 *        then diffbot.yaml. The keys the nodes require are required here too.
 * \param paths the files, in load order
 * \param[out] config set only on success
 * \return empty on success, otherwise one line naming the file or key and the problem
 */
std::string loadEngineConfig(const std::vector<std::string>& paths, EngineConfig& config);

/**
 * \brief Like loadEngineConfig(), from YAML documents instead of files.
 * \param documents the YAML texts, in load order
 * \param[out] config set only on success
 * \return empty on success, otherwise one line naming the key and the problem
 */
std::string parseEngineConfig(const std::vector<std::string>& documents, EngineConfig& config);

/// \brief One run of the batch: start and goal in the odom frame, and the time allowed.
struct BatchRun
{
  std::string name;         ///< the run's name in the CSV (the "goal" of a scenario) [-]
  Pose2D start;             ///< where the robot starts, at rest [m, m, rad]
  Pose2D goal;              ///< the goal posture [m, m, rad]
  double time_limit = 0.0;  ///< from the goal's first controller tick, finite and > 0 [s, sim time]
  bool keep_path = false;   ///< keep the runner's rows of the run in BatchResult::path

  /// \brief Empty when the poses are finite and time_limit finite and > 0; otherwise one line naming the field.
  std::string validate() const;
};

/// \brief The outcome of one run.
struct BatchResult
{
  std::string error;    ///< empty when the run was simulated; otherwise why not (summary then not reached, NaN)
  /// The scenario runner's summary.csv row of the run (name, target, reached, time_to_reach,
  /// position_error, yaw_error, path_length, min_v), computed by summarize() of scenario.h.
  GoalSummary summary;
  double max_wheel_speed = 0.0;  ///< largest |wheel speed| commanded while driving the goal [rad/s]
  bool limited = false;          ///< a command was scaled by the velocity limits (WheelCommand::scale < 1)
  std::size_t ticks = 0;         ///< control ticks from the goal's first to its last [-]
  /// The first command that drove the robot asked for v < 0: the law starts the run in reverse.
  bool started_in_reverse = false;
  double simulated_time = 0.0;   ///< simulated time of the run, from the start to its last step [s]
  /// The runner's rows (t, x, y, phi, v, omega; wheel columns zero) when BatchRun::keep_path, else empty.
  std::vector<Sample> path;
};

/**
 * \brief Simulates one run: the robot at rest at run.start, the goal given before the first control
 *        tick, ticks until the goal is reached or time_limit has passed.
 * \param config a valid configuration (config.validate() empty; otherwise the error is returned in the result)
 * \param run the run
 * \return the result; result.error set when the configuration or the run is invalid
 */
BatchResult runOne(const EngineConfig& config, const BatchRun& run);

/// \brief Told after each run with the number of runs finished so far [-]; called from the worker
///        thread that finished it, so it must be thread-safe (e.g. only store in an atomic).
using BatchProgress = std::function<void(std::size_t finished)>;

/**
 * \brief Simulates every run, on `threads` threads; the results are in the order of `runs` and do not
 *        depend on the number of threads (each run is independent and deterministic).
 * \param config the configuration
 * \param runs the runs
 * \param threads worker threads; 0: std::thread::hardware_concurrency()
 * \param progress called after each run (may be empty)
 * \return one result per run, in the order of `runs`
 */
std::vector<BatchResult> runBatch(const EngineConfig& config, const std::vector<BatchRun>& runs,
                                  unsigned threads = 0, const BatchProgress& progress = {});

/// \brief CSV row of a run and its result (see kBatchCsvHeader), without the newline; numbers as formatNumber().
std::string formatBatchRow(const BatchRun& run, const BatchResult& result);

/// \brief The whole CSV text of a batch: the header, then one row per run, each line ending in '\n'.
std::string formatBatchCsv(const std::vector<BatchRun>& runs, const std::vector<BatchResult>& results);

}  // namespace diffbot_experiments
