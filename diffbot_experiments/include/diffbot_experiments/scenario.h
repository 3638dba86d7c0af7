#pragma once

// ROS-free parts of the scenario runner: the scenario description (YAML), the per-goal samples and
// their CSV file, and the per-goal summary metrics and summary.csv.

#include <diffbot_msgs/planar.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace diffbot_experiments
{

/// \brief Header of results_dir/goal_<NAME>.csv, one row per odom message (read by the plot script).
constexpr const char* kGoalCsvHeader =
    "t,x,y,phi,v,omega,wheel_ref_right,wheel_ref_left,wheel_right,wheel_left,rho,alpha,delta";
/// \brief Header of results_dir/summary.csv, one row per goal (read by the plot script and the demo).
constexpr const char* kSummaryCsvHeader =
    "goal,goal_x,goal_y,goal_yaw,reached,time_to_reach,position_error,yaw_error,path_length,min_v";
/// \brief File name of the summary inside results_dir.
constexpr const char* kSummaryFileName = "summary.csv";

/// \brief A planar pose in the odom frame [m, m, rad].
using diffbot_msgs::planar::Pose2D;

/// \brief One goal of a scenario.
struct ScenarioGoal
{
  std::string name;         ///< letters, digits, '_' or '-'; names the CSV file goal_<name>.csv
  Pose2D pose;              ///< target posture in the odom frame
  double time_limit = 0.0;  ///< time allowed from the goal's first controller tick to its result [s, sim time]
};

/**
 * \brief A scenario: every goal starts from the same start pose.
 *
 * YAML layout (every key required, no other keys allowed, so a typo is an error):
 * \code
 * name: four_points            # optional, default "scenario"; used in the log
 * start: {x: 0.0, y: 0.0, yaw: 0.0}
 * goals:
 *   - {name: A, x: -0.1, y: 0.1, yaw: 0.0, time_limit: 30.0}
 * \endcode
 */
struct Scenario
{
  std::string name = "scenario";   ///< scenario name [-]
  Pose2D start;                    ///< pose the simulator is reset to before each goal
  std::vector<ScenarioGoal> goals; ///< in the order they are run
};

/**
 * \brief Parses a scenario from YAML text and validates it.
 * \param yaml_text the document
 * \param[out] scenario set only on success
 * \return empty on success, otherwise one line naming the bad key or value
 */
std::string parseScenario(const std::string& yaml_text, Scenario& scenario);

/**
 * \brief Reads and parses a scenario file.
 * \param path file path
 * \param[out] scenario set only on success
 * \return empty on success, otherwise one line naming the file and the problem
 */
std::string loadScenarioFile(const std::string& path, Scenario& scenario);

/// \brief One row of goal_<NAME>.csv (see kGoalCsvHeader).
struct Sample
{
  double t = 0.0;                ///< odom stamp minus the stamp of the goal's first controller tick [s, sim time]
  double x = 0.0;                ///< [m]
  double y = 0.0;                ///< [m]
  double phi = 0.0;              ///< yaw [rad]
  double v = 0.0;                ///< linear velocity from odom twist [m/s]
  double omega = 0.0;            ///< angular velocity from odom twist [rad/s]
  double wheel_ref_right = 0.0;  ///< right wheel speed of the wheel_cmd with the largest stamp <= t [rad/s]
  double wheel_ref_left = 0.0;   ///< left wheel speed of the wheel_cmd with the largest stamp <= t [rad/s]
  double wheel_right = 0.0;      ///< actual right wheel speed [rad/s]
  double wheel_left = 0.0;       ///< actual left wheel speed [rad/s]
  double rho = 0.0;              ///< distance to the goal from controller_state [m]
  double alpha = 0.0;            ///< orientation error from controller_state [rad]
  double delta = 0.0;            ///< heading angle error from controller_state [rad]
};

/// \brief Wheel speeds measured at one instant (joint_states velocity) [rad/s].
struct MeasuredWheels
{
  double right = 0.0;  ///< [rad/s]
  double left = 0.0;   ///< [rad/s]
};

/**
 * \brief Fills wheel_right/wheel_left of every sample.
 *
 * A sample whose odom stamp has a joint_states message with the same stamp takes its velocities;
 * any other sample takes the inverse of eq 4 (eq 2-3) applied to its v, omega.
 * \param[in,out] samples the rows, with stamps_ns[i] the odom stamp of samples[i]
 * \param stamps_ns odom stamps [ns, sim time], same size as samples
 * \param joints joint_states velocities by stamp [ns, sim time]
 * \param wheel_radius r [m]
 * \param wheel_separation L [m]
 * \return number of samples that took joint_states
 */
size_t fillWheelSpeeds(std::vector<Sample>& samples, const std::vector<int64_t>& stamps_ns,
                       const std::map<int64_t, MeasuredWheels>& joints, double wheel_radius,
                       double wheel_separation);

/// \brief Sum of the distances between consecutive sample positions [m] (0 for fewer than 2).
double pathLength(const std::vector<Sample>& samples);

/// \brief Most negative (smallest) linear velocity of the samples [m/s]; NaN when there are none.
double minLinearVelocity(const std::vector<Sample>& samples);

/// \brief One row of summary.csv (see kSummaryCsvHeader).
struct GoalSummary
{
  std::string goal;                ///< goal name
  Pose2D target;                   ///< goal posture [m, m, rad]
  bool reached = false;            ///< the controller reported the goal reached
  double time_to_reach = 0.0;      ///< from the goal's first controller tick to the tick that reached it [s, sim time]; NaN when not reached
  double position_error = 0.0;     ///< distance from the final odom position to the goal [m]; NaN without samples
  double yaw_error = 0.0;          ///< goal yaw minus final yaw, wrapped to (-pi, pi] [rad]; NaN without samples
  double path_length = 0.0;        ///< see pathLength() [m]
  double min_v = 0.0;              ///< see minLinearVelocity() [m/s]
};

/**
 * \brief Computes a goal's summary from its samples (final pose = last sample).
 * \param goal the goal
 * \param samples the goal's rows
 * \param reached whether the controller reported the goal reached
 * \param time_to_reach time from the first controller tick to reaching [s, sim time], ignored (NaN) when not reached
 */
GoalSummary summarize(const ScenarioGoal& goal, const std::vector<Sample>& samples, bool reached,
                      double time_to_reach);

/// \brief Formats a number as the shortest text that reads back as the same double ("nan", "inf" for non-finite values).
std::string formatNumber(double value);

/// \brief CSV row of a sample, without the newline.
std::string formatSampleRow(const Sample& sample);

/// \brief CSV row of a summary, without the newline.
std::string formatSummaryRow(const GoalSummary& summary);

/// \brief One human-readable log line of a summary.
std::string describe(const GoalSummary& summary);

/// \brief File name of a goal's CSV: goal_<name>.csv.
std::string goalCsvFileName(const std::string& goal_name);

/**
 * \brief Writes header and rows to a file atomically (to path.tmp, then renamed), so a reader that
 * sees the file sees it complete.
 * \return empty on success, otherwise one line naming the file and the error
 */
std::string writeCsvFile(const std::string& path, const std::string& header, const std::vector<std::string>& rows);

/// \brief Writes goal_<name>.csv of the samples into a directory (see writeCsvFile()).
std::string writeGoalCsv(const std::string& directory, const std::string& goal_name, const std::vector<Sample>& samples);

/// \brief Writes summary.csv of the summaries into a directory (see writeCsvFile()).
std::string writeSummaryCsv(const std::string& directory, const std::vector<GoalSummary>& summaries);

/// \brief True when every summary is reached and there is at least one.
bool allReached(const std::vector<GoalSummary>& summaries);

}  // namespace diffbot_experiments
