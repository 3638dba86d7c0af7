#pragma once

// ROS interface of the scenario runner: runs every goal of a scenario through the posture
// controller's go_to_pose action, from the same start pose, and writes the results.

#include <actionlib/client/simple_action_client.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "diffbot_experiments/scenario.h"
#include "scenario_recorder.h"
#include "scenario_sequencer.h"

namespace diffbot_experiments
{

/// \brief Exit code: every goal was reached.
constexpr int kExitAllReached = 0;
/// \brief Exit code: the scenario ran, at least one goal was not reached.
constexpr int kExitGoalMissed = 1;
/// \brief Exit code: bad parameters or scenario, results_dir not writable, or the simulator or
/// controller did not come up; no summary.csv is written.
constexpr int kExitSetupError = 2;
/// \brief Exit code: ROS shut down (Ctrl-C) before the last goal; summary.csv holds the goals run.
constexpr int kExitInterrupted = 3;

/**
 * \brief The scenario runner node (one instance per robot namespace).
 *
 * Parameters: private `~scenario` (scenario YAML file, required), `~results_dir` (default
 * "results", relative to the working directory); from the robot's namespace `wheel_radius`,
 * `wheel_separation` (wheel speeds from the odom twist by eq 2-3 for a row without a joint_states
 * message of the same stamp) and `realtime_factor`
 * (wall-clock guard). Recording is the launch file's job: four_points.launch record:=true passes
 * record to diffbot.launch, whose rosbag record writes results_dir/diffbot.bag.
 *
 * Interfaces (relative to the namespace): subscribes odom, wheel_cmd, controller_state,
 * joint_states; calls set_pose; action client of go_to_pose.
 *
 * For each goal, GoalSequencer (diffbot_experiments/scenario_sequencer.h) decides what to do and
 * RowRecorder (scenario_recorder.h) turns the messages into rows by their stamps alone, so with the
 * simulator in lockstep two runs give byte-identical results_dir/goal_<NAME>.csv; this class maps
 * the messages, the clocks, set_pose and the action onto them. At the end it writes
 * results_dir/summary.csv (atomically: once the file exists it is complete).
 */
class ScenarioRunner
{
public:
  /**
   * \param nh node handle in the robot's namespace
   * \param private_nh private node handle (~)
   */
  ScenarioRunner(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);

  /**
   * \brief Runs the whole scenario.
   * \return kExitAllReached, kExitGoalMissed, kExitSetupError or kExitInterrupted
   */
  int run();

private:
  bool readParameters();
  bool prepareResultsDir();
  bool loadScenario();
  bool waitForInterfaces();
  GoalSummary runGoal(const ScenarioGoal& goal);
  /// The clocks for the goal sequencing.
  SequencerClock clock() const;
  /// Does the actions of the goal sequencing in order (a set_pose call reports back at once).
  void execute(GoalSequencer& sequencer, const ScenarioGoal& goal, const std::vector<SequencerAction>& actions);
  /// Publishes the caption of `goal` (a text marker beside it) when kCaptionPeriod of simulated time has passed.
  void publishCaption(const ScenarioGoal& goal);

  /// Processes callbacks until the condition holds, ROS shuts down or the wall deadline [s] passes.
  bool spinUntil(const std::function<bool()>& condition, double wall_timeout);

  void odomCallback(const nav_msgs::Odometry::ConstPtr& msg);
  void wheelCmdCallback(const diffbot_msgs::WheelVelocities::ConstPtr& msg);
  void controllerStateCallback(const diffbot_msgs::ControllerState::ConstPtr& msg);
  void jointStatesCallback(const sensor_msgs::JointState::ConstPtr& msg);
  /// Lockstep: notes whether the simulator reports this robot in step with its commander.
  void diagnosticsCallback(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;

  std::string scenario_path_;
  std::string results_dir_;
  double wheel_radius_ = 0.0;      ///< r [m]
  double wheel_separation_ = 0.0;  ///< L [m]
  double realtime_factor_ = 1.0;   ///< simulated s per wall s [-]
  bool lockstep_ = false;          ///< the simulator waits for the controller at every tick
  /// Lockstep: the simulator's "lockstep" diagnostic for this robot's wheel_cmd was last OK.
  bool in_step_ = false;
  std::string lockstep_status_;    ///< the last such diagnostic's message, for errors
  Scenario scenario_;

  ros::Subscriber odom_sub_;
  ros::Subscriber wheel_cmd_sub_;
  ros::Subscriber state_sub_;
  ros::Subscriber joint_sub_;
  ros::Subscriber diagnostics_sub_;
  ros::Publisher caption_pub_;  ///< scenario_caption: the goal's name and the simulated time, for rviz
  int64_t caption_ns_ = -1;     ///< stamp of the last caption [ns, sim time]
  ros::ServiceClient set_pose_client_;
  std::unique_ptr<actionlib::SimpleActionClient<diffbot_msgs::GoToPoseAction>> action_;

  bool goal_sent_ = false;  ///< the goal being run was sent: the action client's state is its own
  RowRecorder recorder_;  ///< every message of the sampled topics, and the rows of the goal being run
};

}  // namespace diffbot_experiments
