// Unit tests of the identification library on runs made in-process by diffbot_sim_core (issue 12):
// three robots that differ from the default, noise-free and with 2 % Gaussian noise, groups only,
// with the effort, and with the mass and wheel inertia; a run that never saturates; bad runs; the
// fitted robot file replayed against the run.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "identification.h"
#include "identification_runs.h"

namespace diffbot_identification
{
namespace
{
using diffbot_identification::Groups;
using diffbot_identification::Options;
using diffbot_identification::Result;
using diffbot_identification::RunData;
using diffbot_testing::RunSpec;
using diffbot_testing::simulateRun;

constexpr double kNoiseFreeTolerance = 0.01;  ///< every determined group within 1 % on noise-free data [-]
constexpr double kNoisyTolerance = 0.05;      ///< ... within 5 % with noise [-]
constexpr double kNoiseFraction = 0.02;       ///< sigma = 2 % of the run's peaks (issue 12) [-]
constexpr double kNoiseFreeDuration = 20.0;   ///< noise-free runs need less data (the test's time) [s]

RunSpec noiseFreeSpec()
{
  RunSpec spec;
  spec.duration = kNoiseFreeDuration;
  return spec;
}

struct Robot
{
  const char* name;
  ModelParams params;
  /// With 2 % noise, m_c d/M has a relative standard error below 10 % (determined) [-].
  bool com_determined_with_noise;
};

std::vector<Robot> robots()
{
  // The stronger motors make m_c d / K_in, the size of the omega^2 and omega v effects on the
  // wheel errors, three times smaller than the other robots': with noise it is not determined.
  return { { "heavier", diffbot_testing::heavierRobot(), true }, { "com_ahead", diffbot_testing::comAheadRobot(), true },
           { "stronger", diffbot_testing::strongerRobot(), false } };
}

Options massOptions(const ModelParams& truth)
{
  Options options;
  options.total_mass = truth.totalMass();
  options.wheel_inertia = truth.wheel_inertia;
  return options;
}

double relativeError(double fitted, double truth)
{
  return std::abs(fitted - truth) / std::abs(truth);
}

double relSe(const Result& result, size_t i)
{
  const double values[] = { result.groups.gain_over_mass, result.groups.gain_over_inertia, result.groups.com_over_mass,
                            result.groups.force_ratio };
  return i < result.group_table.size() ? result.group_table[i].std_error / std::abs(values[i]) : NAN;
}

/// Checks every group against the truth; returns the largest relative error.
double expectGroups(const Result& result, const ModelParams& truth, double tolerance, const std::string& label,
                    bool noisy_com_may_be_undetermined = false)
{
  EXPECT_TRUE(result.error.empty()) << label << ": " << result.error;
  const Groups want = diffbot_identification::groupsOf(truth);
  // m_c d/M is a weak effect (the omega^2 and omega v terms): with noise it may be reported as
  // not determined, but then it must say so, and when determined it must be within the bound.
  EXPECT_TRUE(result.com_determined || noisy_com_may_be_undetermined) << label;
  EXPECT_TRUE(result.saturation_determined) << label;
  const double errors[] = { relativeError(result.groups.gain_over_mass, want.gain_over_mass),
                            relativeError(result.groups.gain_over_inertia, want.gain_over_inertia),
                            relativeError(result.groups.com_over_mass, want.com_over_mass),
                            relativeError(result.groups.force_ratio, want.force_ratio) };
  const char* names[] = { "K_in/M", "K_in/I", "m_c d/M", "F_max/K_in" };
  double worst = 0.0;
  for (int i = 0; i < 4; ++i)
  {
    if (i == 2 && !result.com_determined)
    {
      EXPECT_FALSE(result.group_table[2].determined);
      EXPECT_NE(result.group_table[2].note.find("not determined"), std::string::npos);
      continue;
    }
    EXPECT_LT(errors[i], tolerance) << label << ": " << names[i];
    worst = std::max(worst, errors[i]);
  }
  std::printf("%-24s error (rel. SE): K/M %.1e (%.1e)  K/I %.1e (%.1e)  mcd/M %.1e (%.1e)  Fmax/K %.1e (%.1e); "
              "cond %.0f, %d replays\n",
              label.c_str(), errors[0], relSe(result, 0), errors[1], relSe(result, 1), errors[2], relSe(result, 2),
              errors[3], relSe(result, 3), result.condition_number, result.replays);
  return worst;
}

/// Checks the absolute values against the truth.
void expectAbsolute(const Result& result, const ModelParams& truth, double tolerance, const std::string& label)
{
  ASSERT_EQ(result.absolute_table.size(), 5u) << label;
  const double want[] = { truth.wheel_loop_gain, truth.max_traction_force, truth.effectiveMass(),
                          truth.effectiveInertia(), truth.chassis_mass * truth.com_offset };
  std::printf("%-28s", label.c_str());
  for (int i = 0; i < 5; ++i)
  {
    const auto& e = result.absolute_table[i];
    if (i == 4 && !result.com_determined)
    {
      EXPECT_FALSE(e.determined) << label << ": " << e.name;
      continue;
    }
    EXPECT_TRUE(e.determined) << label << ": " << e.name;
    EXPECT_LT(relativeError(e.value, want[i]), tolerance) << label << ": " << e.name;
    std::printf(" %s %.2e", e.name.c_str(), relativeError(e.value, want[i]));
  }
  std::printf("\n");
}

// Bounds on the largest distance between the run's path and the fitted robot's replay of its
// references (noise-free: 20 s, about 1.5 m of path; noisy: 40 s, about 3 m) [m].
constexpr double kNoiseFreePathBound = 1.0e-3;
constexpr double kNoisyPathBound = 0.03;

/// The fitted groups split into a robot file with the default robot as the config (its masses are
/// kept), replayed against the noise-free run: the largest distance from the path it took.
double pathError(const Result& result, const ModelParams& truth, const RunSpec& clean, const std::string& label)
{
  const diffbot_identification::Split split = diffbot_identification::splitIntoKeys(result, diffbot_testing::defaultParams<ModelParams>(), {});
  EXPECT_TRUE(split.error.empty()) << split.error;
  EXPECT_EQ(split.source.size(), 10u);
  const diffbot_identification::Validation v = diffbot_identification::validate(split.params, simulateRun(truth, clean));
  std::printf("%-24s path %.2f m: largest position error %.1e m, at the end %.1e m and %.1e rad\n", label.c_str(),
              v.path_length, v.max_position_error, v.final_position_error, v.final_yaw_error);
  return v.max_position_error;
}

TEST(Identification, NoiseFreeWithinOnePercent)
{
  for (const Robot& robot : robots())
  {
    const std::string label = std::string(robot.name) + " noise-free";
    const RunData data = simulateRun(robot.params, noiseFreeSpec());
    const ModelParams& p = robot.params;
    // The groups alone: no absolute values.
    const Result groups = diffbot_identification::identify(data, p.wheel_radius, p.wheel_separation, {});
    expectGroups(groups, p, kNoiseFreeTolerance, label);
    for (const auto& e : groups.absolute_table)
    {
      EXPECT_FALSE(e.determined) << e.name;
    }
    // With the true config the split gives the true robot.
    const diffbot_identification::Split split = diffbot_identification::splitIntoKeys(groups, p, {});
    ASSERT_TRUE(split.error.empty()) << split.error;
    EXPECT_NEAR(split.params.chassis_mass, p.chassis_mass, kNoiseFreeTolerance * p.chassis_mass);
    EXPECT_NEAR(split.params.com_offset, p.com_offset, kNoiseFreeTolerance * std::abs(p.com_offset));
    EXPECT_NEAR(split.params.chassis_inertia, p.chassis_inertia, kNoiseFreeTolerance * p.chassis_inertia);
    EXPECT_NEAR(split.params.wheel_loop_gain, p.wheel_loop_gain, kNoiseFreeTolerance * p.wheel_loop_gain);
    EXPECT_NEAR(split.params.max_traction_force, p.max_traction_force, kNoiseFreeTolerance * p.max_traction_force);
    EXPECT_LT(pathError(groups, p, noiseFreeSpec(), label), kNoiseFreePathBound);
    // The mass and the wheel inertia fix the absolute values (the fit is the same).
    const Result mass = diffbot_identification::identify(data, p.wheel_radius, p.wheel_separation, massOptions(p));
    expectAbsolute(mass, p, kNoiseFreeTolerance, label + " mass");
  }
}

TEST(Identification, NoisyWithinFivePercent)
{
  for (const Robot& robot : robots())
  {
    const std::string label = std::string(robot.name) + " noisy";
    RunSpec spec;
    spec.noise_fraction = kNoiseFraction;
    const RunData data = simulateRun(robot.params, spec);
    const ModelParams& p = robot.params;
    const Result result = diffbot_identification::identify(data, p.wheel_radius, p.wheel_separation, massOptions(p));
    expectGroups(result, p, kNoisyTolerance, label, !robot.com_determined_with_noise);
    EXPECT_EQ(result.com_determined, robot.com_determined_with_noise) << label;
    expectAbsolute(result, p, kNoisyTolerance, label + " mass");
    EXPECT_LT(pathError(result, p, RunSpec{}, label), kNoisyPathBound);
  }
}

TEST(Identification, EffortGivesTheAbsoluteValues)
{
  for (const Robot& robot : robots())
  {
    Options options;
    options.use_effort = true;
    for (const double noise : { 0.0, kNoiseFraction })
    {
      RunSpec spec = noise > 0.0 ? RunSpec{} : noiseFreeSpec();
      spec.noise_fraction = noise;
      const RunData data = simulateRun(robot.params, spec);
      const Result result =
          diffbot_identification::identify(data, robot.params.wheel_radius, robot.params.wheel_separation, options);
      const double tolerance = noise > 0.0 ? kNoisyTolerance : kNoiseFreeTolerance;
      const std::string label = std::string(robot.name) + (noise > 0.0 ? " effort noisy" : " effort");
      expectGroups(result, robot.params, tolerance, label, noise > 0.0 && !robot.com_determined_with_noise);
      expectAbsolute(result, robot.params, tolerance, label);
    }
  }
}

TEST(Identification, RunThatNeverSaturatesLeavesFmaxNotDetermined)
{
  const ModelParams truth = diffbot_testing::heavierRobot();
  RunSpec spec;
  spec.saturate = false;
  spec.noise_fraction = kNoiseFraction;
  const RunData data = simulateRun(truth, spec);
  Options options;
  options.use_effort = true;
  const Result result = diffbot_identification::identify(data, truth.wheel_radius, truth.wheel_separation, options);
  ASSERT_TRUE(result.error.empty()) << result.error;
  EXPECT_FALSE(result.saturation_determined);
  ASSERT_EQ(result.group_table.size(), 4u);
  const auto& s = result.group_table[3];
  EXPECT_EQ(s.name, "F_max/K_in");
  EXPECT_FALSE(s.determined);
  EXPECT_FALSE(std::isfinite(s.value));
  EXPECT_NE(s.note.find("never saturated"), std::string::npos) << s.note;
  EXPECT_FALSE(result.absolute_table[1].determined) << "F_max";
  // The lower bound it states is below the truth (the run stayed below saturation).
  EXPECT_LT(result.max_wheel_error, truth.max_traction_force / truth.wheel_loop_gain);
  // The other groups are still determined within the noisy bound.
  const Groups want = diffbot_identification::groupsOf(truth);
  EXPECT_LT(relativeError(result.groups.gain_over_mass, want.gain_over_mass), kNoisyTolerance);
  EXPECT_LT(relativeError(result.groups.gain_over_inertia, want.gain_over_inertia), kNoisyTolerance);
  EXPECT_LT(relativeError(result.absolute_table[0].value, truth.wheel_loop_gain), kNoisyTolerance);
}

TEST(Identification, BadRunsFailWithOneLine)
{
  const ModelParams truth = diffbot_testing::comAheadRobot();
  auto expectError = [&](const RunData& data, double r, double track, const std::string& words) {
    const Result result = diffbot_identification::identify(data, r, track, {});
    EXPECT_NE(result.error.find(words), std::string::npos) << result.error;
    EXPECT_EQ(result.error.find('\n'), std::string::npos) << result.error;
  };
  RunSpec short_spec;
  short_spec.duration = 1.0;
  expectError(simulateRun(truth, short_spec), truth.wheel_radius, truth.wheel_separation, "too short");

  // A robot at rest: references all zero.
  RunData rest = simulateRun(truth, RunSpec{});
  for (auto& ref : rest.references)
  {
    ref.speeds = {};
  }
  for (auto& s : rest.samples)
  {
    s.v = s.omega = 0.0;
    s.wheels = {};
    s.x = s.y = s.yaw = 0.0;
  }
  expectError(rest, truth.wheel_radius, truth.wheel_separation, "too gentle");

  // Wheel speeds and odometry that disagree with the config's r (20 % too large) and L.
  const RunData data = simulateRun(truth, RunSpec{});
  constexpr double kWrongFactor = 1.2;  // [-]
  expectError(data, kWrongFactor * truth.wheel_radius, truth.wheel_separation, "disagree");
  expectError(data, truth.wheel_radius, kWrongFactor * truth.wheel_separation, "disagree");

  // --effort on a run without effort.
  RunData no_effort = data;
  no_effort.has_effort = false;
  Options options;
  options.use_effort = true;
  const Result result = diffbot_identification::identify(no_effort, truth.wheel_radius, truth.wheel_separation, options);
  EXPECT_NE(result.error.find("effort"), std::string::npos) << result.error;
}

TEST(Identification, VelocityOnlyStepsGiveTheSameVelocities)
{
  // The fit replays v, omega alone (DiffDriveModel::stepVelocities): the same numbers as step().
  const ModelParams p = diffbot_testing::comAheadRobot();
  DiffDriveModel full(p);
  DiffDriveModel fast(p);
  constexpr double kStep = 1.0e-3;       // [s]
  constexpr int kSteps = 500;            // [-]
  const WheelSpeeds ref{ 8.0, -3.0 };    // saturating, turning [rad/s]
  full.setWheelReferences(ref);
  fast.setWheelReferences(ref);
  for (int i = 0; i < kSteps; ++i)
  {
    ASSERT_TRUE(full.step(kStep));
    ASSERT_TRUE(fast.stepVelocities(kStep));
  }
  EXPECT_EQ(full.state().v, fast.state().v);
  EXPECT_EQ(full.state().omega, fast.state().omega);
  EXPECT_EQ(fast.state().x, 0.0);
  EXPECT_FALSE(fast.stepVelocities(0.0));
}

}  // namespace
}  // namespace diffbot_identification
