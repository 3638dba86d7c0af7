// The batch engine (diffbot_experiments/batch_engine.h) with the shipped robot and gains
// (diffbot.yaml after posture_controller.yaml): results independent of the thread count, a start on
// the goal, a start out of reach within the time limit, bad input, and the four paper points.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "diffbot_experiments/batch_engine.h"

namespace diffbot_experiments
{
namespace
{

/// The paper's points (DESIGN.md, seed III.A) from the origin at phi = 0, final orientation 0 [m].
constexpr double kPaperOffset = 0.1;
/// Time allowed for a paper point: four_points.yaml's time_limit [s, sim].
constexpr double kPaperTimeLimit = 30.0;
/// A run the robot cannot finish: 2 m away with 0.5 s allowed [m], [s, sim].
constexpr double kFarDistance = 2.0;
constexpr double kShortTimeLimit = 0.5;
/// The lockstep times of four_points.launch (scenario_four_points_test's kLockstepTime*) [s, sim]
/// and the tolerance there: 2.5 control periods [s].
constexpr double kTimeAD = 5.56;
constexpr double kTimeBC = 3.30;
constexpr double kTimeTolerance = 0.05;
/// A scaled wheel speed may exceed max_wheel_speed by the rounding of the scaling [-].
constexpr double kLimitRounding = 1e-12;
/// The reverse start of A and D is faster than this (scenario_four_points_test's kMovingSpeed) [m/s].
constexpr double kMovingSpeed = 0.01;

const EngineConfig& shippedConfig()
{
  static const EngineConfig config = [] {
    EngineConfig c;
    const std::string error = loadEngineConfig({ DIFFBOT_CONTROLLER_YAML_PATH, DIFFBOT_ROBOT_YAML_PATH }, c);
    if (!error.empty())
    {
      ADD_FAILURE() << error;
    }
    return c;
  }();
  return config;
}

std::vector<BatchRun> paperRuns()
{
  const double d = kPaperOffset;
  return { { "A", {}, { -d, d, 0.0 }, kPaperTimeLimit },
           { "B", {}, { d, d, 0.0 }, kPaperTimeLimit },
           { "C", {}, { d, -d, 0.0 }, kPaperTimeLimit },
           { "D", {}, { -d, -d, 0.0 }, kPaperTimeLimit } };
}

/// True when every field of two results has the same bits (NaN included).
bool sameBits(const BatchResult& a, const BatchResult& b)
{
  const auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  const GoalSummary& s = a.summary;
  const GoalSummary& t = b.summary;
  return a.error == b.error && s.goal == t.goal && s.reached == t.reached && same(s.target.x, t.target.x) &&
         same(s.target.y, t.target.y) && same(s.target.yaw, t.target.yaw) && same(s.time_to_reach, t.time_to_reach) &&
         same(s.position_error, t.position_error) && same(s.yaw_error, t.yaw_error) &&
         same(s.path_length, t.path_length) && same(s.min_v, t.min_v) && same(a.max_wheel_speed, b.max_wheel_speed) &&
         a.limited == b.limited && a.ticks == b.ticks && a.started_in_reverse == b.started_in_reverse &&
         same(a.simulated_time, b.simulated_time);
}

TEST(BatchEngine, readsTheShippedConfig)
{
  const EngineConfig& config = shippedConfig();
  EXPECT_EQ(config.validate(), "");
  EXPECT_DOUBLE_EQ(config.controller.wheel_radius, config.robot.wheel_radius);
  EXPECT_DOUBLE_EQ(config.sim.physics_rate, 1000.0);  // diffbot.yaml's value
}

TEST(BatchEngine, configErrorsNameTheKey)
{
  EngineConfig config;
  EXPECT_NE(parseEngineConfig({ "K1: 2.0" }, config).find("'wheel_radius' is missing"), std::string::npos);
  std::string robot_and_gains = "wheel_radius: 0.033\nwheel_separation: 0.16\nchassis_mass: 0.85\nwheel_mass: 0.075\n"
                                "chassis_inertia: 0.0036\nwheel_inertia: 1.0e-4\nwheel_inertia_diameter: 2.3e-5\n"
                                "com_offset: -0.02\nwheel_loop_gain: 2.0\nmax_traction_force: 1.5\n"
                                "physics_rate: 1000.0\nodom_rate: 100.0\ncommand_timeout: 0.5\nK1: 2.0\nK2: 6.0\n"
                                "K3: 2.0\ncontrol_rate: 50.0\nxy_tolerance: 0.005\nyaw_tolerance: 0.02\n"
                                "stopping_time: 0.05\nmax_wheel_speed: 6.0\nodom_timeout: 0.5\npatience: 5.0\n";
  EXPECT_EQ(parseEngineConfig({ robot_and_gains }, config), "");
  EXPECT_FALSE(config.controller.turn_in_place) << "optional, off by default";
  ASSERT_EQ(parseEngineConfig({ robot_and_gains, "turn_in_place: true" }, config), "");
  EXPECT_TRUE(config.controller.turn_in_place);
  const std::string not_bool = parseEngineConfig({ robot_and_gains, "turn_in_place: 0.5" }, config);
  EXPECT_NE(not_bool.find("'turn_in_place' = 0.5 has the wrong type: expected true/false"), std::string::npos)
      << not_bool;
  // Keys are typed as rosparam types them (YAML 1.1): the node would refuse these, so does the engine.
  const std::string no_dot = parseEngineConfig({ robot_and_gains, "stopping_time: 5e-2" }, config);
  EXPECT_NE(no_dot.find("'stopping_time' = '5e-2' has the wrong type: expected a number"), std::string::npos)
      << no_dot;
  const std::string quoted = parseEngineConfig({ robot_and_gains, "K1: \"2.0\"" }, config);
  EXPECT_NE(quoted.find("'K1' = '2.0' has the wrong type: expected a number"), std::string::npos) << quoted;
  ASSERT_EQ(parseEngineConfig({ robot_and_gains, "turn_in_place: yes" }, config), "");
  EXPECT_TRUE(config.controller.turn_in_place) << "YAML 1.1's yes is true on the parameter server";
  // A later document replaces a key, as a second YAML loaded into the namespace does.
  const std::string error = parseEngineConfig({ robot_and_gains, "K2: fast" }, config);
  EXPECT_NE(error.find("'K2'"), std::string::npos) << error;
  EXPECT_NE(error.find("fast"), std::string::npos) << error;
  // 1000 Hz physics is not a multiple of 300 Hz odometry: the simulator's own check.
  EXPECT_NE(parseEngineConfig({ robot_and_gains, "odom_rate: 300.0" }, config).find("odom_rate"), std::string::npos);
  EXPECT_NE(loadEngineConfig({ "/nonexistent/diffbot.yaml" }, config).find("cannot read"), std::string::npos);
}

TEST(BatchEngine, paperPointsAreReachedAndAReversesFirst)
{
  const std::vector<BatchRun> runs = paperRuns();
  const std::vector<BatchResult> results = runBatch(shippedConfig(), runs, 2);
  ASSERT_EQ(results.size(), runs.size());
  for (size_t i = 0; i < runs.size(); ++i)
  {
    const GoalSummary& s = results[i].summary;
    SCOPED_TRACE("goal " + runs[i].name);
    EXPECT_EQ(results[i].error, "");
    EXPECT_EQ(s.goal, runs[i].name);
    ASSERT_TRUE(s.reached);
    const bool behind = runs[i].goal.x < 0.0;
    EXPECT_NEAR(s.time_to_reach, behind ? kTimeAD : kTimeBC, kTimeTolerance);
    EXPECT_LT(s.position_error, shippedConfig().controller.xy_tolerance);
    EXPECT_LT(std::abs(s.yaw_error), shippedConfig().controller.yaw_tolerance);
    // At least the straight line from the start to the goal.
    EXPECT_GT(s.path_length, std::hypot(runs[i].goal.x, runs[i].goal.y));
    if (behind)
    {
      EXPECT_LT(s.min_v, -kMovingSpeed) << "A and D lie behind the robot: it backs up first";
    }
    EXPECT_GT(results[i].max_wheel_speed, 0.0);
    EXPECT_LE(results[i].max_wheel_speed,
              shippedConfig().controller.limits.max_wheel_speed * (1.0 + kLimitRounding));
    // A whole number of control periods from the first tick, ticks counted from that tick.
    EXPECT_EQ(results[i].ticks - 1,
              static_cast<size_t>(std::lround(s.time_to_reach * shippedConfig().controller.control_rate)));
    // A and D lie behind: the law's first command already backs up; B and C it drives forward.
    EXPECT_EQ(results[i].started_in_reverse, behind);
    // The run's clock ends at the tick that reached the goal (the first tick is at one period).
    EXPECT_NEAR(results[i].simulated_time, s.time_to_reach + 1.0 / shippedConfig().controller.control_rate, 1e-9);
    EXPECT_TRUE(results[i].path.empty()) << "no path kept unless asked";
  }
}

TEST(BatchEngine, aKeptPathIsTheRunnersRows)
{
  BatchRun run = paperRuns().front();
  run.keep_path = true;
  const BatchResult result = runOne(shippedConfig(), run);
  ASSERT_TRUE(result.summary.reached);
  ASSERT_FALSE(result.path.empty());
  const Sample& first = result.path.front();
  const Sample& last = result.path.back();
  EXPECT_EQ(first.t, 0.0);
  EXPECT_NEAR(first.x, 0.0, 1e-3);  // one period after the start, at rest
  EXPECT_DOUBLE_EQ(last.t, result.summary.time_to_reach);
  EXPECT_NEAR(last.x, run.goal.x, shippedConfig().controller.xy_tolerance);
  EXPECT_NEAR(last.y, run.goal.y, shippedConfig().controller.xy_tolerance);
  // One row per odometry period, as the runner records them.
  const double odom_period = 1.0 / shippedConfig().sim.odom_rate;
  EXPECT_EQ(result.path.size(), static_cast<size_t>(std::lround(last.t / odom_period)) + 1);
}

TEST(BatchEngine, progressCountsEveryRunOnce)
{
  const std::vector<BatchRun> runs = paperRuns();
  std::atomic<size_t> calls{ 0 };
  std::atomic<size_t> largest{ 0 };
  runBatch(shippedConfig(), runs, 2, [&](size_t finished) {
    ++calls;
    size_t seen = largest.load();
    while (finished > seen && !largest.compare_exchange_weak(seen, finished))
    {
    }
  });
  EXPECT_EQ(calls.load(), runs.size());
  EXPECT_EQ(largest.load(), runs.size());
}

TEST(BatchEngine, resultsDoNotDependOnTheThreadCount)
{
  std::vector<BatchRun> runs = paperRuns();
  // Starts around B with several headings, one unreachable in time, one on the goal.
  for (int k = 0; k < 6; ++k)
  {
    const double yaw = -M_PI + k * M_PI / 3.0;
    runs.push_back({ "ring" + std::to_string(k), { 0.05 * std::cos(yaw), 0.05 * std::sin(yaw), yaw }, { 0.1, 0.1, 0.0 },
                     kPaperTimeLimit });
  }
  runs.push_back({ "far", {}, { kFarDistance, 0.0, 0.0 }, kShortTimeLimit });
  runs.push_back({ "on_goal", { 0.1, 0.1, 0.0 }, { 0.1, 0.1, 0.0 }, kPaperTimeLimit });

  const std::vector<BatchResult> one = runBatch(shippedConfig(), runs, 1);
  const std::vector<BatchResult> two = runBatch(shippedConfig(), runs, 2);
  ASSERT_EQ(one.size(), runs.size());
  ASSERT_EQ(two.size(), runs.size());
  for (size_t i = 0; i < runs.size(); ++i)
  {
    EXPECT_TRUE(sameBits(one[i], two[i])) << runs[i].name << ":\n"
                                          << formatBatchRow(runs[i], one[i]) << "\n"
                                          << formatBatchRow(runs[i], two[i]);
  }
  EXPECT_EQ(formatBatchCsv(runs, one), formatBatchCsv(runs, two));
  // More threads than runs, and the default count, give the same too.
  EXPECT_EQ(formatBatchCsv(runs, runBatch(shippedConfig(), runs, 64)), formatBatchCsv(runs, one));
  EXPECT_EQ(formatBatchCsv(runs, runBatch(shippedConfig(), runs)), formatBatchCsv(runs, one));
}

TEST(BatchEngine, aStartOnTheGoalIsReachedAtTheFirstTick)
{
  const Pose2D goal{ 0.3, -0.2, 1.0 };
  const BatchResult result = runOne(shippedConfig(), { "on_goal", goal, goal, kPaperTimeLimit });
  EXPECT_EQ(result.error, "");
  EXPECT_TRUE(result.summary.reached);
  EXPECT_EQ(result.summary.time_to_reach, 0.0);
  EXPECT_EQ(result.ticks, 1u);
  EXPECT_EQ(result.summary.position_error, 0.0);
  EXPECT_EQ(result.summary.path_length, 0.0);
  EXPECT_EQ(result.summary.min_v, 0.0);
  EXPECT_EQ(result.max_wheel_speed, 0.0);  // never driven
  EXPECT_FALSE(result.limited);
}

TEST(BatchEngine, aStartOutOfReachWithinTheTimeLimitIsNotReached)
{
  const BatchResult result = runOne(shippedConfig(), { "far", {}, { kFarDistance, 0.0, 0.0 }, kShortTimeLimit });
  EXPECT_EQ(result.error, "");
  EXPECT_FALSE(result.summary.reached);
  EXPECT_TRUE(std::isnan(result.summary.time_to_reach));
  // The rows end at the first tick + time_limit: the robot is still far from the goal.
  EXPECT_GT(result.summary.position_error, kFarDistance / 2.0);
  EXPECT_GT(result.summary.path_length, 0.0);
  const double period = 1.0 / shippedConfig().controller.control_rate;
  EXPECT_EQ(result.ticks, static_cast<size_t>(std::lround(kShortTimeLimit / period)) + 1);
  // 2 m away the law asks for K1 rho = 4 m/s: the wheel-speed limit scales every command.
  EXPECT_TRUE(result.limited);
  EXPECT_DOUBLE_EQ(result.max_wheel_speed, shippedConfig().controller.limits.max_wheel_speed);
}

TEST(BatchEngine, badInputIsReportedNotSimulated)
{
  const double nan = std::nan("");
  const std::vector<BatchResult> results =
      runBatch(shippedConfig(), { { "nan_goal", {}, { nan, 0.0, 0.0 }, 1.0 }, { "no_time", {}, { 0.1, 0.0, 0.0 }, 0.0 } }, 2);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_NE(results[0].error.find("goal.x"), std::string::npos) << results[0].error;
  EXPECT_NE(results[1].error.find("time_limit"), std::string::npos) << results[1].error;
  for (const BatchResult& result : results)
  {
    EXPECT_FALSE(result.summary.reached);
    EXPECT_TRUE(std::isnan(result.summary.position_error));
  }
  EngineConfig broken = shippedConfig();
  broken.controller.gains.k1 = -1.0;
  EXPECT_NE(runOne(broken, paperRuns().front()).error.find("K1"), std::string::npos);
}

}  // namespace
}  // namespace diffbot_experiments

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
