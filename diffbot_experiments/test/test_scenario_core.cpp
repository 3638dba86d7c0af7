// Unit tests of the ROS-free part of the scenario runner (include/diffbot_experiments/scenario.h).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "diffbot_experiments/scenario.h"

namespace diffbot_experiments
{
namespace
{

/// Tolerance of exact arithmetic results [m], [rad], [m/s].
constexpr double kEps = 1e-12;
/// Columns of goal_<NAME>.csv [-].
constexpr size_t kGoalColumns = 13;

const char* const kValidScenario = R"(
name: demo
start: {x: 0.5, y: -0.25, yaw: 0.1}
goals:
  - {name: A, x: -0.1, y: 0.1, yaw: 0.0, time_limit: 30}
  - {name: far_2, x: 1, y: 2, yaw: -1.5, time_limit: 12.5}
)";

std::string readFile(const std::string& path)
{
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

std::vector<std::string> lines(const std::string& text)
{
  std::vector<std::string> result;
  std::stringstream stream(text);
  std::string line;
  while (std::getline(stream, line))
  {
    result.push_back(line);
  }
  return result;
}

size_t countFields(const std::string& row)
{
  return static_cast<size_t>(std::count(row.begin(), row.end(), ',')) + 1;
}

/// A fresh empty directory under the system temporary directory, removed by the destructor.
class TempDir
{
public:
  TempDir()
  {
    path_ = std::filesystem::temp_directory_path() /
            ("scenario_core_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string str() const { return path_.string(); }

private:
  static inline int counter_ = 0;
  std::filesystem::path path_;
};

Sample sampleAt(double t, double x, double y, double v)
{
  Sample s;
  s.t = t;
  s.x = x;
  s.y = y;
  s.v = v;
  return s;
}

TEST(ParseScenario, readsEveryField)
{
  Scenario scenario;
  ASSERT_EQ(parseScenario(kValidScenario, scenario), "");
  EXPECT_EQ(scenario.name, "demo");
  EXPECT_DOUBLE_EQ(scenario.start.x, 0.5);
  EXPECT_DOUBLE_EQ(scenario.start.y, -0.25);
  EXPECT_DOUBLE_EQ(scenario.start.yaw, 0.1);
  ASSERT_EQ(scenario.goals.size(), 2u);
  EXPECT_EQ(scenario.goals[0].name, "A");
  EXPECT_DOUBLE_EQ(scenario.goals[0].pose.x, -0.1);
  EXPECT_DOUBLE_EQ(scenario.goals[0].pose.y, 0.1);
  EXPECT_DOUBLE_EQ(scenario.goals[0].time_limit, 30.0);
  EXPECT_EQ(scenario.goals[1].name, "far_2");
  EXPECT_DOUBLE_EQ(scenario.goals[1].pose.yaw, -1.5);
  EXPECT_DOUBLE_EQ(scenario.goals[1].time_limit, 12.5);
}

TEST(ParseScenario, nameIsOptional)
{
  Scenario scenario;
  ASSERT_EQ(parseScenario("start: {x: 0, y: 0, yaw: 0}\ngoals: [{name: A, x: 1, y: 0, yaw: 0, time_limit: 1}]",
                          scenario),
            "");
  EXPECT_EQ(scenario.name, "scenario");
}

TEST(ParseScenario, rejectsBadInputWithAMessageNamingTheProblem)
{
  struct Case
  {
    const char* yaml;
    const char* expected;  // substring of the error
  };
  const Case cases[] = {
    { "[1, 2", "invalid YAML" },
    { "- a\n- b", "must be a map" },
    { "goals: [{name: A, x: 1, y: 0, yaw: 0, time_limit: 1}]", "start" },
    { "start: {x: 0, y: 0, yaw: 0}", "goals" },
    { "start: {x: 0, y: 0, yaw: 0}\ngoals: []", "non-empty" },
    { "start: {x: 0, y: 0}\ngoals: [{name: A, x: 1, y: 0, yaw: 0, time_limit: 1}]", "'yaw'" },
    { "start: {x: 0, y: 0, yaw: 0, z: 1}\ngoals: [{name: A, x: 1, y: 0, yaw: 0, time_limit: 1}]", "unknown key 'z'" },
    { "start: {x: 0, y: 0, yaw: 0}\ngoals: [{name: A, x: 1, y: 0, yaw: 0, time_limt: 1}]", "unknown key 'time_limt'" },
    { "start: {x: 0, y: 0, yaw: 0}\ngoals: [{name: A, x: one, y: 0, yaw: 0, time_limit: 1}]", "not a number" },
    { "start: {x: 0, y: 0, yaw: 0}\ngoals: [{name: A, x: .nan, y: 0, yaw: 0, time_limit: 1}]", "not finite" },
    { "start: {x: 0, y: 0, yaw: 0}\ngoals: [{name: A, x: 1, y: 0, yaw: 0, time_limit: 0}]", "must be positive" },
    { "start: {x: 0, y: 0, yaw: 0}\ngoals: [{name: A, x: 1, y: 0, yaw: 0}]", "'time_limit'" },
    { "start: {x: 0, y: 0, yaw: 0}\ngoals: [{name: a/b, x: 1, y: 0, yaw: 0, time_limit: 1}]", "name 'a/b'" },
    { "start: {x: 0, y: 0, yaw: 0}\ngoals: [{x: 1, y: 0, yaw: 0, time_limit: 1}]", "'name'" },
    { "start: {x: 0, y: 0, yaw: 0}\ngoals: [{name: A, x: 1, y: 0, yaw: 0, time_limit: 1}, "
      "{name: A, x: 2, y: 0, yaw: 0, time_limit: 1}]",
      "duplicate name 'A'" },
    { "start: {x: 0, y: 0, yaw: 0}\ngoals: [5]", "must be a map" },
    { "lenght: 1\nstart: {x: 0, y: 0, yaw: 0}\ngoals: [{name: A, x: 1, y: 0, yaw: 0, time_limit: 1}]",
      "unknown key 'lenght'" },
  };
  for (const Case& c : cases)
  {
    Scenario scenario;
    scenario.name = "untouched";
    const std::string error = parseScenario(c.yaml, scenario);
    EXPECT_NE(error.find(c.expected), std::string::npos) << "yaml: " << c.yaml << "\nerror: " << error;
    EXPECT_EQ(scenario.name, "untouched") << "the output must not change on error: " << c.yaml;
  }
}

TEST(LoadScenarioFile, missingFileNamesThePath)
{
  Scenario scenario;
  const std::string error = loadScenarioFile("/nonexistent/dir/s.yaml", scenario);
  EXPECT_NE(error.find("/nonexistent/dir/s.yaml"), std::string::npos) << error;
}

TEST(LoadScenarioFile, shippedFourPointsIsThePaperExperiment)
{
  // Section III.A: start at the origin with phi = 0; A, B, C, D 0.1 m from both axes, final yaw 0.
  Scenario scenario;
  ASSERT_EQ(loadScenarioFile(std::string(DIFFBOT_EXPERIMENTS_CONFIG_DIR) + "/four_points.yaml", scenario), "");
  EXPECT_EQ(scenario.name, "four_points");
  EXPECT_EQ(scenario.start.x, 0.0);
  EXPECT_EQ(scenario.start.y, 0.0);
  EXPECT_EQ(scenario.start.yaw, 0.0);
  ASSERT_EQ(scenario.goals.size(), 4u);
  const char* const names[] = { "A", "B", "C", "D" };
  const double xs[] = { -0.1, 0.1, 0.1, -0.1 };
  const double ys[] = { 0.1, 0.1, -0.1, -0.1 };
  for (size_t i = 0; i < 4; ++i)
  {
    EXPECT_EQ(scenario.goals[i].name, names[i]);
    EXPECT_DOUBLE_EQ(scenario.goals[i].pose.x, xs[i]) << names[i];
    EXPECT_DOUBLE_EQ(scenario.goals[i].pose.y, ys[i]) << names[i];
    EXPECT_EQ(scenario.goals[i].pose.yaw, 0.0) << names[i];
    EXPECT_GT(scenario.goals[i].time_limit, 0.0) << names[i];
  }
}

TEST(Metrics, pathLengthSumsSegments)
{
  EXPECT_EQ(pathLength({}), 0.0);
  EXPECT_EQ(pathLength({ sampleAt(0, 1, 1, 0) }), 0.0);
  // 3-4-5 triangle, then back along x by 2: 5 + 2.
  const std::vector<Sample> samples = { sampleAt(0, 0, 0, 0), sampleAt(1, 3, 4, 0), sampleAt(2, 1, 4, 0) };
  EXPECT_NEAR(pathLength(samples), 7.0, kEps);
}

TEST(Metrics, minLinearVelocityIsTheMostNegative)
{
  EXPECT_TRUE(std::isnan(minLinearVelocity({})));
  EXPECT_EQ(minLinearVelocity({ sampleAt(0, 0, 0, 0.2), sampleAt(1, 0, 0, -0.05), sampleAt(2, 0, 0, -0.01) }), -0.05);
  EXPECT_EQ(minLinearVelocity({ sampleAt(0, 0, 0, 0.3), sampleAt(1, 0, 0, 0.1) }), 0.1);
}

TEST(Metrics, summarizeUsesTheLastSample)
{
  ScenarioGoal goal;
  goal.name = "B";
  goal.pose = { 0.1, 0.1, 0.0 };
  goal.time_limit = 30.0;
  std::vector<Sample> samples = { sampleAt(0, 0, 0, 0), sampleAt(1, 0.1, 0.0, -0.2), sampleAt(2, 0.1, 0.097, 0.0) };
  samples.back().phi = 0.03;
  const GoalSummary reached = summarize(goal, samples, true, 4.5);
  EXPECT_EQ(reached.goal, "B");
  EXPECT_TRUE(reached.reached);
  EXPECT_EQ(reached.time_to_reach, 4.5);
  EXPECT_NEAR(reached.position_error, 0.003, kEps);
  EXPECT_NEAR(reached.yaw_error, -0.03, kEps);  // goal yaw minus final yaw
  EXPECT_NEAR(reached.path_length, 0.1 + 0.097, kEps);
  EXPECT_EQ(reached.min_v, -0.2);

  const GoalSummary missed = summarize(goal, samples, false, 4.5);
  EXPECT_FALSE(missed.reached);
  EXPECT_TRUE(std::isnan(missed.time_to_reach));

  const GoalSummary empty = summarize(goal, {}, false, 1.0);
  EXPECT_TRUE(std::isnan(empty.position_error));
  EXPECT_TRUE(std::isnan(empty.yaw_error));
  EXPECT_TRUE(std::isnan(empty.min_v));
  EXPECT_EQ(empty.path_length, 0.0);
}

TEST(Metrics, yawErrorIsWrapped)
{
  ScenarioGoal goal;
  goal.name = "W";
  goal.pose = { 0.0, 0.0, 3.1 };
  Sample last;
  last.phi = -3.1;
  EXPECT_NEAR(summarize(goal, { last }, true, 1.0).yaw_error, 6.2 - 2.0 * M_PI, kEps);
}

TEST(WheelSpeeds, jointStatesByStampElseInverseOfEq4)
{
  constexpr double r = 0.033;  // [m]
  constexpr double L = 0.16;   // [m]
  std::vector<Sample> samples(2);
  samples[0].v = 0.1;
  samples[0].omega = 0.5;
  samples[1].v = -0.2;
  samples[1].omega = 1.0;
  const std::vector<int64_t> stamps = { 1000, 2000 };
  const std::map<int64_t, MeasuredWheels> joints = { { 1000, { 7.0, -7.0 } }, { 1500, { 1.0, 1.0 } } };
  EXPECT_EQ(fillWheelSpeeds(samples, stamps, joints, r, L), 1u);
  EXPECT_EQ(samples[0].wheel_right, 7.0);
  EXPECT_EQ(samples[0].wheel_left, -7.0);
  // eq 2-3: omega_R = (v + omega L / 2) / r, omega_L = (v - omega L / 2) / r
  EXPECT_NEAR(samples[1].wheel_right, (-0.2 + 1.0 * L / 2.0) / r, kEps);
  EXPECT_NEAR(samples[1].wheel_left, (-0.2 - 1.0 * L / 2.0) / r, kEps);
  // eq 4 gives back v, omega
  EXPECT_NEAR(r * (samples[1].wheel_right + samples[1].wheel_left) / 2.0, -0.2, kEps);
  EXPECT_NEAR(r * (samples[1].wheel_right - samples[1].wheel_left) / L, 1.0, kEps);
}

TEST(Csv, numbersHaveFullPrecision)
{
  EXPECT_EQ(formatNumber(0.1), "0.1");
  EXPECT_EQ(formatNumber(-1.23456789012), "-1.23456789012");
  EXPECT_EQ(formatNumber(0.1 + 0.2), "0.30000000000000004");  // every bit, not 9 digits
  EXPECT_EQ(formatNumber(1e-7), "1e-07");
  EXPECT_EQ(formatNumber(std::nan("")), "nan");
  EXPECT_EQ(formatNumber(-HUGE_VAL), "-inf");
  EXPECT_EQ(std::stod(formatNumber(M_PI)), M_PI);
  EXPECT_EQ(std::stod(formatNumber(std::nextafter(M_PI, 4.0))), std::nextafter(M_PI, 4.0));
}

TEST(Csv, goalFileHasTheDocumentedHeaderAndOneRowPerSample)
{
  TempDir dir;
  Sample s;
  s.t = 0.01;
  s.x = 1;
  s.y = 2;
  s.phi = 3;
  s.v = 4;
  s.omega = 5;
  s.wheel_ref_right = 6;
  s.wheel_ref_left = 7;
  s.wheel_right = 8;
  s.wheel_left = 9;
  s.rho = 10;
  s.alpha = 11;
  s.delta = std::nan("");
  ASSERT_EQ(writeGoalCsv(dir.str(), "A", { s, s, s }), "");
  const std::string path = dir.str() + "/goal_A.csv";
  const std::vector<std::string> rows = lines(readFile(path));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], "t,x,y,phi,v,omega,wheel_ref_right,wheel_ref_left,wheel_right,wheel_left,rho,alpha,delta");
  EXPECT_EQ(countFields(rows[0]), kGoalColumns);
  EXPECT_EQ(rows[1], "0.01,1,2,3,4,5,6,7,8,9,10,11,nan");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(Csv, summaryFileHasTheDocumentedHeader)
{
  TempDir dir;
  GoalSummary a;
  a.goal = "A";
  a.target = { -0.1, 0.1, 0.0 };
  a.reached = true;
  a.time_to_reach = 5.25;
  a.position_error = 0.004;
  a.yaw_error = -0.01;
  a.path_length = 0.31;
  a.min_v = -0.07;
  GoalSummary b = a;
  b.goal = "B";
  b.reached = false;
  b.time_to_reach = std::nan("");
  ASSERT_EQ(writeSummaryCsv(dir.str(), { a, b }), "");
  const std::vector<std::string> rows = lines(readFile(dir.str() + "/summary.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], "goal,goal_x,goal_y,goal_yaw,reached,time_to_reach,position_error,yaw_error,path_length,min_v");
  EXPECT_EQ(rows[1], "A,-0.1,0.1,0,1,5.25,0.004,-0.01,0.31,-0.07");
  EXPECT_EQ(rows[2], "B,-0.1,0.1,0,0,nan,0.004,-0.01,0.31,-0.07");
}

TEST(Csv, unwritableDirectoryIsAnError)
{
  const std::string error = writeSummaryCsv("/nonexistent/dir", {});
  EXPECT_NE(error.find("/nonexistent/dir/summary.csv"), std::string::npos) << error;
}

TEST(Summary, allReachedNeedsAtLeastOneGoal)
{
  GoalSummary yes;
  yes.reached = true;
  GoalSummary no;
  EXPECT_FALSE(allReached({}));
  EXPECT_TRUE(allReached({ yes, yes }));
  EXPECT_FALSE(allReached({ yes, no }));
}

TEST(Summary, describeNamesTheOutcome)
{
  GoalSummary s;
  s.goal = "C";
  s.reached = true;
  s.time_to_reach = 3.5;
  EXPECT_NE(describe(s).find("goal C"), std::string::npos);
  EXPECT_NE(describe(s).find("REACHED in 3.5 s"), std::string::npos);
  s.reached = false;
  EXPECT_NE(describe(s).find("NOT REACHED"), std::string::npos);
}

}  // namespace
}  // namespace diffbot_experiments

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
