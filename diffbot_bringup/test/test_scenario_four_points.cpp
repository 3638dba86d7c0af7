// rostest: four_points.launch in a namespace reaches A, B, C, D (seed, section III.A), and the
// runner's goal_<NAME>.csv and summary.csv have the documented columns and consistent contents.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <visualization_msgs/Marker.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "diffbot_experiments/scenario.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"
#include "scenario_csv.h"

namespace
{

using diffbot_testing::CsvTable;

/// Wall-clock deadline for the whole scenario: startup plus four goals at the launch's realtime factor [s].
constexpr double kScenarioTimeout = 150.0;
/// Final errors may exceed the controller's tolerances by this factor: the robot still coasts for a
/// few milliseconds after the controller declares the goal reached [-].
constexpr double kToleranceMargin = 2.0;
/// The first sample is at most this many odometry periods after the goal was sent [-].
constexpr double kFirstSamplePeriods = 2.0;
/// Rows may miss this fraction of the odometry messages of the goal's duration [-].
constexpr double kMissingRowFraction = 0.05;
/// The robot starts at the start pose within this [m], [rad].
constexpr double kStartTolerance = 1e-3;
/// Wheel speeds must reproduce v, omega by eq 4 to this relative precision (9 printed digits) [-].
constexpr double kEq4Precision = 1e-6;
/// The robot drives (rather than drifts) when |v| exceeds this [m/s]: above the ~2 mm/s transient
/// reverse drift that the centre-of-mass offset causes when a turn starts, below the ~40 mm/s peaks.
constexpr double kMovingSpeed = 0.01;
/// summary.csv's path_length and min_v equal the ones recomputed from the CSV to this [m], [m/s].
constexpr double kSummaryPrecision = 1e-6;
/// time_to_reach of each goal in lockstep (four_points.launch's default) with diffbot.yaml: the
/// controller's verdict falls on a control tick, and lockstep runs are repeatable (lockstep_repeat),
/// so the times are those of summary.csv of a run of four_points.launch and of the same law on the
/// same model without ROS (diffbot_control's test_closed_loop_model) [s, sim]. A and D lie behind
/// the robot (it backs up first), B and C ahead.
constexpr double kLockstepTimeA = 5.56;
constexpr double kLockstepTimeB = 3.30;
constexpr double kLockstepTimeC = 3.30;
constexpr double kLockstepTimeD = 5.56;
/// Each time_to_reach is within this of its lockstep time: 2.5 control periods [s, sim].
constexpr double kTimeToReachTolerance = 0.05;

/// The lockstep time of a goal of four_points.yaml by its name, NaN for another name [s, sim].
double lockstepTimeToReach(const std::string& goal)
{
  if (goal == "A")
  {
    return kLockstepTimeA;
  }
  if (goal == "B")
  {
    return kLockstepTimeB;
  }
  if (goal == "C")
  {
    return kLockstepTimeC;
  }
  if (goal == "D")
  {
    return kLockstepTimeD;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

const char* const kGoalHeader =
    "t,x,y,phi,v,omega,wheel_ref_right,wheel_ref_left,wheel_right,wheel_left,rho,alpha,delta";
const char* const kSummaryHeader =
    "goal,goal_x,goal_y,goal_yaw,reached,time_to_reach,position_error,yaw_error,path_length,min_v";
constexpr size_t kGoalColumns = 13;
constexpr size_t kSummaryColumns = 10;

enum GoalColumn
{
  T, X, Y, PHI, V, OMEGA, REF_R, REF_L, WHEEL_R, WHEEL_L, RHO, ALPHA, DELTA
};
enum SummaryColumn
{
  S_GOAL, S_X, S_Y, S_YAW, S_REACHED, S_TIME, S_POS_ERR, S_YAW_ERR, S_PATH, S_MIN_V
};

class FourPoints : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ros::NodeHandle nh;
    ros::NodeHandle pnh("~");
    ready_ = pnh.getParam("results_dir", results_dir_) && pnh.getParam("scenario", scenario_path_) &&
             nh.getParam("xy_tolerance", xy_tolerance_) && nh.getParam("yaw_tolerance", yaw_tolerance_) &&
             nh.getParam("odom_rate", odom_rate_) && nh.getParam("wheel_radius", wheel_radius_) &&
             nh.getParam("wheel_separation", wheel_separation_);
    nh.param("lockstep", lockstep_, false);
    if (!ready_)
    {
      return;
    }
    scenario_error_ = diffbot_experiments::loadScenarioFile(scenario_path_, scenario_);
    // The runner's caption for rviz, from the start (the first goals pass in a fraction of a second).
    caption_sub_ = nh.subscribe("scenario_caption", kCaptionQueue, &FourPoints::captionCallback);
    const std::string summary = results_dir_ + "/summary.csv";
    summary_written_ = diffbot_testing::waitFor([&] { return std::filesystem::exists(summary); }, kScenarioTimeout);
    summary_ = diffbot_testing::readCsv(summary);
  }

  /// Reads goal_<name>.csv, checking the header, the column count and that every field is a number.
  static std::vector<std::vector<double>> readGoal(const std::string& name)
  {
    const std::string path = results_dir_ + "/goal_" + name + ".csv";
    const CsvTable table = diffbot_testing::readCsv(path);
    EXPECT_TRUE(table.ok) << "missing " << path;
    EXPECT_EQ(table.header_line, kGoalHeader) << path;
    std::vector<std::vector<double>> rows;
    for (size_t i = 0; i < table.rows.size(); ++i)
    {
      EXPECT_EQ(table.rows[i].size(), kGoalColumns) << path << " row " << i + 1;
      std::vector<double> row(kGoalColumns, std::numeric_limits<double>::quiet_NaN());
      for (size_t c = 0; c < std::min(kGoalColumns, table.rows[i].size()); ++c)
      {
        EXPECT_TRUE(diffbot_testing::parseNumber(table.rows[i][c], row[c]))
            << path << " row " << i + 1 << " column " << table.header[c] << ": '" << table.rows[i][c] << "'";
      }
      rows.push_back(row);
    }
    return rows;
  }

  void requireSummary() const
  {
    ASSERT_TRUE(ready_) << "missing parameters (~results_dir, ~scenario, or the robot's YAML in the namespace)";
    ASSERT_EQ(scenario_error_, "");
    ASSERT_TRUE(summary_written_) << "no " << results_dir_ << "/summary.csv within " << kScenarioTimeout << " s";
    ASSERT_TRUE(summary_.ok);
    ASSERT_EQ(summary_.rows.size(), scenario_.goals.size());
  }

  static double number(const std::vector<std::string>& row, int column)
  {
    double value = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(diffbot_testing::parseNumber(row.at(column), value)) << "'" << row.at(column) << "'";
    return value;
  }

  static void captionCallback(const visualization_msgs::Marker::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(caption_mutex_);
    captions_.push_back(*msg);
  }

  static constexpr uint32_t kCaptionQueue = 10000;  ///< [messages]
  static inline ros::Subscriber caption_sub_;
  static inline std::mutex caption_mutex_;
  static inline std::vector<visualization_msgs::Marker> captions_;
  static inline bool ready_ = false;
  static inline bool summary_written_ = false;
  static inline std::string results_dir_;
  static inline std::string scenario_path_;
  static inline std::string scenario_error_;
  static inline diffbot_experiments::Scenario scenario_;
  static inline CsvTable summary_;
  static inline double xy_tolerance_ = 0.0;      // [m]
  static inline double yaw_tolerance_ = 0.0;     // [rad]
  static inline double odom_rate_ = 0.0;         // [Hz]
  static inline double wheel_radius_ = 0.0;      // [m]
  static inline double wheel_separation_ = 0.0;  // [m]
  static inline bool lockstep_ = false;          // the simulator waits for every control tick's command
};

TEST_F(FourPoints, reachesAllFourGoals)
{
  requireSummary();
  EXPECT_EQ(summary_.header_line, kSummaryHeader);
  ASSERT_EQ(scenario_.goals.size(), 4u);
  ASSERT_TRUE(lockstep_) << "the times to reach are checked against lockstep runs: parameter lockstep must be true";
  for (size_t i = 0; i < summary_.rows.size(); ++i)
  {
    const std::vector<std::string>& row = summary_.rows[i];
    const diffbot_experiments::ScenarioGoal& goal = scenario_.goals[i];
    ASSERT_EQ(row.size(), kSummaryColumns) << "summary row " << i + 1;
    EXPECT_EQ(row[S_GOAL], goal.name);
    EXPECT_DOUBLE_EQ(number(row, S_X), goal.pose.x) << goal.name;
    EXPECT_DOUBLE_EQ(number(row, S_Y), goal.pose.y) << goal.name;
    EXPECT_DOUBLE_EQ(number(row, S_YAW), goal.pose.yaw) << goal.name;
    EXPECT_EQ(row[S_REACHED], "1") << goal.name << " not reached";
    const double time = number(row, S_TIME);
    EXPECT_GT(time, 0.0) << goal.name;
    EXPECT_LE(time, goal.time_limit) << goal.name;
    const double lockstep_time = lockstepTimeToReach(goal.name);
    EXPECT_TRUE(std::isfinite(lockstep_time)) << "no lockstep time for goal " << goal.name;
    EXPECT_NEAR(time, lockstep_time, kTimeToReachTolerance) << goal.name << ": time_to_reach";
    EXPECT_LE(number(row, S_POS_ERR), kToleranceMargin * xy_tolerance_) << goal.name;
    EXPECT_LE(std::abs(number(row, S_YAW_ERR)), kToleranceMargin * yaw_tolerance_) << goal.name;
    // No path to the goal is shorter than the straight line.
    const double straight = std::hypot(goal.pose.x - scenario_.start.x, goal.pose.y - scenario_.start.y);
    EXPECT_GE(number(row, S_PATH), straight - kToleranceMargin * xy_tolerance_) << goal.name;
    EXPECT_TRUE(std::isfinite(number(row, S_MIN_V))) << goal.name;
  }
}

TEST_F(FourPoints, goalCsvsHaveTheDocumentedColumnsAndOneRowPerOdom)
{
  requireSummary();
  for (size_t g = 0; g < scenario_.goals.size(); ++g)
  {
    const diffbot_experiments::ScenarioGoal& goal = scenario_.goals[g];
    SCOPED_TRACE("goal " + goal.name);
    const std::vector<std::vector<double>> rows = readGoal(goal.name);
    ASSERT_GE(rows.size(), 2u);
    const double period = 1.0 / odom_rate_;
    // t counts from the goal being sent, one row per odometry message.
    EXPECT_GE(rows.front()[T], 0.0);
    EXPECT_LE(rows.front()[T], kFirstSamplePeriods * period);
    for (size_t i = 1; i < rows.size(); ++i)
    {
      ASSERT_GT(rows[i][T], rows[i - 1][T]) << "row " << i + 1;
    }
    const double expected_rows = (rows.back()[T] - rows.front()[T]) / period + 1.0;
    EXPECT_GE(static_cast<double>(rows.size()), (1.0 - kMissingRowFraction) * expected_rows);
    EXPECT_LE(static_cast<double>(rows.size()), expected_rows + 1.0);
    // Starts at the start pose, ends at the goal.
    EXPECT_NEAR(rows.front()[X], scenario_.start.x, kStartTolerance);
    EXPECT_NEAR(rows.front()[Y], scenario_.start.y, kStartTolerance);
    EXPECT_NEAR(rows.front()[PHI], scenario_.start.yaw, kStartTolerance);
    EXPECT_LE(std::hypot(rows.back()[X] - goal.pose.x, rows.back()[Y] - goal.pose.y), kToleranceMargin * xy_tolerance_);

    double path = 0.0;
    double min_v = rows.front()[V];
    bool commanded = false;
    bool have_errors = false;
    for (size_t i = 0; i < rows.size(); ++i)
    {
      const std::vector<double>& r = rows[i];
      // Actual wheel speeds and v, omega agree through eq 4.
      const double v_tol = kEq4Precision * std::max(1.0, std::abs(r[V])) + kEq4Precision;
      EXPECT_NEAR(wheel_radius_ * (r[WHEEL_R] + r[WHEEL_L]) / 2.0, r[V], v_tol) << "row " << i + 1;
      EXPECT_NEAR(wheel_radius_ * (r[WHEEL_R] - r[WHEEL_L]) / wheel_separation_, r[OMEGA],
                  kEq4Precision * std::max(1.0, std::abs(r[OMEGA])) + kEq4Precision / wheel_separation_)
          << "row " << i + 1;
      commanded = commanded || r[REF_R] != 0.0 || r[REF_L] != 0.0;
      have_errors = have_errors || std::isfinite(r[RHO]);
      if (i > 0)
      {
        path += std::hypot(r[X] - rows[i - 1][X], r[Y] - rows[i - 1][Y]);
      }
      min_v = std::min(min_v, r[V]);
    }
    EXPECT_TRUE(commanded) << "wheel_ref columns are all zero";
    EXPECT_TRUE(have_errors) << "rho is never set";
    EXPECT_LE(rows.back()[RHO], kToleranceMargin * xy_tolerance_);
    EXPECT_TRUE(std::isfinite(rows.back()[ALPHA]));
    EXPECT_TRUE(std::isfinite(rows.back()[DELTA]));
    // summary.csv is computed from the same rows.
    EXPECT_NEAR(number(summary_.rows[g], S_PATH), path, kSummaryPrecision);
    EXPECT_NEAR(number(summary_.rows[g], S_MIN_V), min_v, kSummaryPrecision);
  }
}

TEST_F(FourPoints, reversesFirstForTheGoalsBehind)
{
  // Seed, Fig. 7-8: for A (behind the robot) v is first negative; by eq 23 with alpha(0) = +-3pi/4
  // the same holds for D, while B and C (ahead, alpha(0) = +-pi/4) start forward. Checked on the
  // first command (eq 23 through eq 4 of the wheel references) and on the robot's first drive.
  requireSummary();
  for (size_t g = 0; g < scenario_.goals.size(); ++g)
  {
    const diffbot_experiments::ScenarioGoal& goal = scenario_.goals[g];
    SCOPED_TRACE("goal " + goal.name);
    const std::vector<std::vector<double>> rows = readGoal(goal.name);
    const auto first_command = std::find_if(rows.begin(), rows.end(), [](const std::vector<double>& r) {
      return r[REF_R] != 0.0 || r[REF_L] != 0.0;
    });
    ASSERT_NE(first_command, rows.end()) << "never commanded";
    const double v_ref = wheel_radius_ * ((*first_command)[REF_R] + (*first_command)[REF_L]) / 2.0;
    // By eq 24 the first turn is towards the goal's side (omega > 0 for goals to the left), which
    // also shows that the controller started from the start pose, not from the previous goal.
    const double omega_ref = wheel_radius_ * ((*first_command)[REF_R] - (*first_command)[REF_L]) / wheel_separation_;
    EXPECT_GT(omega_ref * (goal.pose.y - scenario_.start.y), 0.0) << "first command turns the wrong way";
    const auto first_drive =
        std::find_if(rows.begin(), rows.end(), [](const std::vector<double>& r) { return std::abs(r[V]) > kMovingSpeed; });
    ASSERT_NE(first_drive, rows.end()) << "the robot never drove faster than " << kMovingSpeed << " m/s";
    const bool behind = goal.pose.x < scenario_.start.x;
    if (behind)
    {
      EXPECT_LT(v_ref, 0.0) << "first command";
      EXPECT_LT((*first_drive)[V], 0.0) << "at t = " << (*first_drive)[T] << " s";
      EXPECT_LT(number(summary_.rows[g], S_MIN_V), -kMovingSpeed);
    }
    else
    {
      EXPECT_GT(v_ref, 0.0) << "first command";
      EXPECT_GT((*first_drive)[V], 0.0) << "at t = " << (*first_drive)[T] << " s";
    }
  }
}

TEST_F(FourPoints, captionsNameTheGoalBesideItAndTheSimulatedTime)
{
  requireSummary();
  std::lock_guard<std::mutex> lock(caption_mutex_);
  ASSERT_FALSE(captions_.empty()) << "no scenario_caption";
  bool last_goal_seen = false;
  for (const visualization_msgs::Marker& caption : captions_)
  {
    EXPECT_EQ(caption.header.frame_id, "odom");
    EXPECT_EQ(caption.type, visualization_msgs::Marker::TEXT_VIEW_FACING);
    const auto goal = std::find_if(scenario_.goals.begin(), scenario_.goals.end(), [&](const auto& g) {
      return caption.text.find(": goal " + g.name + ", t = ") != std::string::npos;
    });
    ASSERT_NE(goal, scenario_.goals.end()) << "a caption of no goal: " << caption.text;
    EXPECT_DOUBLE_EQ(caption.pose.position.x, goal->pose.x) << caption.text;
    EXPECT_GT(caption.pose.position.y, goal->pose.y) << caption.text << ": beside the goal";
    std::ostringstream time;
    time << std::fixed << std::setprecision(2) << caption.header.stamp.toSec() << " s (sim)";
    EXPECT_NE(caption.text.find(time.str()), std::string::npos) << caption.text << ": its stamp is " << time.str();
    last_goal_seen = last_goal_seen || goal->name == scenario_.goals.back().name;
  }
  EXPECT_TRUE(last_goal_seen) << "no caption of goal " << scenario_.goals.back().name;
}

}  // namespace

int main(int argc, char** argv)
{
  return diffbot_testing::runRostests(argc, argv, "scenario_four_points_test", diffbot_testing::removeResultsDirIfPassed);
}
