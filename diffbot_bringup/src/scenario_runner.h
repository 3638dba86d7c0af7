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

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "diffbot_bringup/scenario.h"

namespace diffbot_bringup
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
 * For each goal: set_pose to the start, wait until odometry shows the start pose at rest and the
 * controller's state shows it acting on that pose (not on the previous goal's end), send the goal, wait for the result or the goal's time limit
 * (sim time from the goal's first controller tick; cancel on timeout), write results_dir/goal_<NAME>.csv,
 * log one line. The rows and time_to_reach are functions of message stamps only, so with the
 * simulator in lockstep two runs give byte-identical files: t counts from the stamp of the
 * controller's first tick on the goal (the robot is at rest at the start pose until then), rows end
 * at the first tick that reports the goal reached (or at the time limit), and time_to_reach is the
 * difference of those two tick stamps. At the end it
 * writes results_dir/summary.csv (atomically: once the file exists it is complete).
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
  /// Latest values of the topics the reset and the goal bookkeeping look at.
  struct Latest
  {
    nav_msgs::Odometry::ConstPtr odom;           ///< latest odometry (nullptr before the first)
    size_t odom_count = 0;                       ///< odometry messages received
    diffbot_msgs::ControllerState::ConstPtr state;  ///< latest controller_state (nullptr before the first)
    ros::Time accepted;  ///< largest goal.header.stamp (goal acceptance) of any controller_state [sim time]
  };

  /**
   * \brief The messages and rows of the goal being run.
   *
   * Every row is a function of stamps only (lockstep makes the stamps and the values repeatable):
   * the rows are the odometry messages stamped from `start` (the first controller tick of this goal)
   * to `end`; the row of odom stamp t takes the wheel_cmd and the controller_state with the largest
   * stamp <= t and the joint_states of stamp t. A row is written (flushed) once a wheel_cmd, a
   * controller_state and a joint_states with stamp >= t have arrived, or when the goal is closed.
   */
  struct Recording
  {
    bool active = false;                    ///< a goal runs; otherwise the callbacks keep only a short history
    ros::Time sent;                         ///< runner's clock when the goal was sent [sim time]
    ros::Time previous_accepted;            ///< Latest::accepted when the goal was sent [sim time]
    Pose2D target;                          ///< the goal being run [odom frame]
    double time_limit = 0.0;                ///< no row later than this after start [s, sim time]
    ros::Time start;                        ///< stamp of the goal's first controller tick; zero until seen [sim time]
    ros::Time reached;                      ///< stamp of its first REACHED tick; zero until seen [sim time]
    ros::Time end;                          ///< last row's odom stamp; zero while the goal runs [sim time]
    std::deque<nav_msgs::Odometry::ConstPtr> odom;  ///< odometry not yet turned into rows, by stamp
    std::map<int64_t, MeasuredWheels> commands;     ///< wheel_cmd by stamp [ns, sim time] (pruned)
    std::map<int64_t, diffbot_msgs::ControllerState::ConstPtr> states;  ///< controller_state by stamp [ns] (pruned)
    std::vector<Sample> samples;            ///< the flushed rows
    std::vector<int64_t> stamps_ns;         ///< odom stamp of each sample [ns, sim time]
    std::map<int64_t, MeasuredWheels> joints;  ///< joint_states velocities by stamp [ns, sim time]
  };

  bool readParameters();
  bool prepareResultsDir();
  bool loadScenario();
  bool waitForInterfaces();
  bool resetToStart(std::string& error);
  GoalSummary runGoal(const ScenarioGoal& goal);
  bool atStartAtRest(const nav_msgs::Odometry& odom) const;
  /// True when a controller_state shows the controller acting on the start pose (see resetToStart()).
  bool controllerSeesStart(const diffbot_msgs::ControllerState& state) const;

  /// True when a controller_state is about the goal being run (its target, accepted after it was sent).
  bool stateOfGoal(const diffbot_msgs::ControllerState& state) const;
  /// Finds the goal's first tick and its first REACHED tick in the stored controller states.
  void updateGoalTicks();
  /**
   * \brief Turns stored odometry into rows (see Recording).
   * \param closing write every row up to Recording::end with what has arrived, ready or not
   */
  void flushRows(bool closing);
  /// True when every row up to Recording::end is ready (the messages with stamps >= end arrived).
  bool rowsCompleteUpToEnd() const;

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
  ros::ServiceClient set_pose_client_;
  std::unique_ptr<actionlib::SimpleActionClient<diffbot_msgs::GoToPoseAction>> action_;

  Latest latest_;
  Recording recording_;
};

}  // namespace diffbot_bringup
