// The excitation profile (include/diffbot_identification/excitation.h), ROS-free: the robot files load,
// the profile is deterministic, has both signs of every input, stays within the wheel speed limit,
// its linear steps stay linear and its saturating steps saturate the model's wheel loop
// (diffbot_sim_core run over it) for the default robot and the three test robots, and the box
// variant keeps the predicted path inside the box.

#include <gtest/gtest.h>

#include <diffbot_sim/diff_drive_model.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "diffbot_identification/excitation.h"

#ifndef DIFFBOT_CONFIG_DIR
#error "DIFFBOT_CONFIG_DIR must be defined by CMake"
#endif

namespace diffbot_identification
{
namespace
{
/// Physics step of the simulation over the profile, as diffbot.yaml's physics_rate [s].
constexpr double kPhysicsStep = 1.0e-3;
/// A traction force within this of F_max counts as saturated [N].
constexpr double kForceTolerance = 1.0e-9;
/// The simulated saturated time of a step agrees with the formula within this fraction [-].
constexpr double kSaturatedTimeTolerance = 0.15;
/// The linear steps keep the traction force below this fraction of F_max [-].
constexpr double kLinearForceBound = 0.6;
/// Box half-size of the table-sized floor the box tests use [m].
constexpr double kTableBox = 0.25;

const std::string kConfigDir = DIFFBOT_CONFIG_DIR;
const std::vector<std::string> kRobotFiles = { kConfigDir + "/diffbot.yaml", kConfigDir + "/robots/heavy.yaml",
                                               kConfigDir + "/robots/com_ahead.yaml",
                                               kConfigDir + "/robots/strong_motors.yaml" };

RobotFile load(const std::string& path)
{
  RobotFile robot;
  const std::string error = diffbot_sim::loadRobotFile(path, robot);
  EXPECT_EQ("", error);
  return robot;
}

/// What a simulation of the profile saw.
struct SimulatedRun
{
  /// Time both wheels were saturated, per pattern: "++" straight forward, "--" straight back,
  /// "+-" right forward and left back (turning left), "-+" [s].
  std::map<std::string, double> saturated;
  double linear_peak_force = 0.0;  ///< largest |F| during the linear segments [N]
  double max_omega_v = 0.0;        ///< largest omega v [m rad/s^2]
  double min_omega_v = 0.0;        ///< smallest omega v [m rad/s^2]
  double max_omega_squared = 0.0;  ///< [rad^2/s^2]
  double max_abs_x = 0.0;          ///< largest |x| [m]
  double max_abs_y = 0.0;          ///< largest |y| [m]
  double final_speed = 0.0;        ///< |v| + |omega| at the end [m/s + rad/s]
};

/// Runs diffbot_sim_core's model over the profile, the references sampled at every physics step.
SimulatedRun simulate(const RobotFile& robot, const ExcitationProfile& profile)
{
  diffbot_sim::DiffDriveModel model(robot.params);
  const double f_max = robot.params.max_traction_force;
  SimulatedRun run;
  const long steps = std::lround(profile.duration() / kPhysicsStep);
  for (long i = 0; i < steps; ++i)
  {
    const double t = static_cast<double>(i) * kPhysicsStep;
    model.setWheelReferences(profile.at(t));
    const WheelSpeeds force = model.tractionForces();
    const bool right_up = force.right >= f_max - kForceTolerance;
    const bool right_down = force.right <= -f_max + kForceTolerance;
    const bool left_up = force.left >= f_max - kForceTolerance;
    const bool left_down = force.left <= -f_max + kForceTolerance;
    if ((right_up || right_down) && (left_up || left_down))
    {
      run.saturated[std::string(right_up ? "+" : "-") + (left_up ? "+" : "-")] += kPhysicsStep;
    }
    if (profile.segmentAt(t)->phase == Phase::kLinear)
    {
      run.linear_peak_force = std::max({ run.linear_peak_force, std::abs(force.right), std::abs(force.left) });
    }
    model.step(kPhysicsStep);
    const diffbot_sim::ModelState& s = model.state();
    run.max_omega_v = std::max(run.max_omega_v, s.omega * s.v);
    run.min_omega_v = std::min(run.min_omega_v, s.omega * s.v);
    run.max_omega_squared = std::max(run.max_omega_squared, s.omega * s.omega);
    run.max_abs_x = std::max(run.max_abs_x, std::abs(s.x));
    run.max_abs_y = std::max(run.max_abs_y, std::abs(s.y));
  }
  run.final_speed = std::abs(model.state().v) + std::abs(model.state().omega);
  return run;
}

TEST(RobotFiles, EveryTestRobotLoadsAndDiffersFromTheDefault)
{
  const RobotFile base = load(kRobotFiles[0]);
  const RobotFile heavy = load(kConfigDir + "/robots/heavy.yaml");
  const RobotFile ahead = load(kConfigDir + "/robots/com_ahead.yaml");
  const RobotFile strong = load(kConfigDir + "/robots/strong_motors.yaml");
  EXPECT_GT(heavy.params.totalMass(), 2.0 * base.params.totalMass());
  EXPECT_LT(base.params.com_offset, 0.0);
  EXPECT_GT(ahead.params.com_offset, 0.0);
  EXPECT_GT(strong.params.max_traction_force, base.params.max_traction_force);
  EXPECT_GT(strong.params.wheel_loop_gain, base.params.wheel_loop_gain);
}

TEST(RobotFiles, EveryKeyOfTheDefaultIsInEachTestRobot)
{
  // A full robot file: the simulator and the controller read every key of diffbot.yaml.
  std::ifstream base(kRobotFiles[0]);
  std::vector<std::string> keys;
  for (std::string line; std::getline(base, line);)
  {
    const std::size_t colon = line.find(':');
    if (!line.empty() && line[0] != '#' && line[0] != ' ' && colon != std::string::npos)
    {
      keys.push_back(line.substr(0, colon));
    }
  }
  ASSERT_GE(keys.size(), 15u);
  for (std::size_t i = 1; i < kRobotFiles.size(); ++i)
  {
    std::ifstream in(kRobotFiles[i]);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const std::string& key : keys)
    {
      EXPECT_NE(std::string::npos, text.find("\n" + key + ":")) << key << " missing in " << kRobotFiles[i];
    }
  }
}

TEST(RobotFiles, MissingOrBadKeysAreNamed)
{
  const std::string path = ::testing::TempDir() + "/excitation_bad_robot.yaml";
  {
    std::ofstream out(path);
    out << "wheel_radius: 0.033\nwheel_separation: 0.16\n";
  }
  RobotFile robot;
  std::string error = diffbot_sim::loadRobotFile(path, robot);
  EXPECT_NE(std::string::npos, error.find("'chassis_mass' is missing")) << error;
  {
    std::ifstream in(kRobotFiles[0]);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("max_traction_force: 1.5"), 23, "max_traction_force: strong");
    std::ofstream out(path);
    out << text;
  }
  error = diffbot_sim::loadRobotFile(path, robot);
  EXPECT_NE(std::string::npos, error.find("'max_traction_force' = 'strong' has the wrong type: expected a number")) << error;
  error = diffbot_sim::loadRobotFile(path + ".does_not_exist", robot);
  EXPECT_NE(std::string::npos, error.find("cannot read")) << error;
  std::remove(path.c_str());
}

TEST(Excitation, IsDeterministicAndOnTheControlGrid)
{
  const RobotFile robot = load(kRobotFiles[0]);
  const ExcitationProfile first(robot, ExcitationOptions());
  const ExcitationProfile second(robot, ExcitationOptions());
  ASSERT_EQ(first.segments().size(), second.segments().size());
  const double period = ExcitationOptions().control_period;
  for (std::size_t i = 0; i < first.segments().size(); ++i)
  {
    const Segment& a = first.segments()[i];
    const Segment& b = second.segments()[i];
    EXPECT_EQ(a.start, b.start);
    EXPECT_EQ(a.duration, b.duration);
    EXPECT_EQ(a.reference.right, b.reference.right);
    EXPECT_EQ(a.reference.left, b.reference.left);
    EXPECT_NEAR(0.0, std::remainder(a.duration, period), 1.0e-9) << i;
    // The tick that starts a segment (k * period, as the driver computes it) gets that segment.
    const long tick = std::lround(a.start / period);
    EXPECT_EQ(&a, first.segmentAt(static_cast<double>(tick) * period)) << i;
  }
  EXPECT_EQ(0.0, first.at(-period).right);
  EXPECT_EQ(0.0, first.at(first.duration()).right);
  EXPECT_EQ(Phase::kRest, first.segments().front().phase);
  EXPECT_EQ(Phase::kRest, first.segments().back().phase);
}

TEST(Excitation, HasBothSignsOfEveryInputWithinTheSpeedLimit)
{
  for (const std::string& path : kRobotFiles)
  {
    const RobotFile robot = load(path);
    const ExcitationProfile profile(robot, ExcitationOptions());
    EXPECT_LE(profile.peakWheelSpeed(), ExcitationOptions().speed_fraction * robot.max_wheel_speed + 1e-12) << path;
    std::map<std::string, int> seen;  // phase + straight/rotation + sign
    for (const Segment& s : profile.segments())
    {
      const double straight = s.reference.right + s.reference.left;
      const double rotation = s.reference.right - s.reference.left;
      const std::string phase = phaseName(s.phase);
      if (straight != 0.0)
      {
        ++seen[phase + (straight > 0 ? " v+" : " v-")];
      }
      if (rotation != 0.0)
      {
        ++seen[phase + (rotation > 0 ? " w+" : " w-")];
      }
    }
    for (const char* phase : { "linear", "saturating", "turning" })
    {
      for (const char* input : { " v+", " v-", " w+", " w-" })
      {
        EXPECT_GT(seen[std::string(phase) + input], 0) << path << ": no " << phase << input;
      }
    }
  }
}

TEST(Excitation, SaturatesTheWheelLoopOfEveryRobotAndKeepsTheLinearStepsLinear)
{
  for (const std::string& path : kRobotFiles)
  {
    const RobotFile robot = load(path);
    const ExcitationProfile profile(robot, ExcitationOptions());
    SimulatedRun run = simulate(robot, profile);
    for (const char* pattern : { "++", "--", "+-", "-+" })
    {
      EXPECT_GE(run.saturated[pattern],
                2.0 * ExcitationProfile::kMinSaturatedTime)
          << path << ": both wheels saturated " << pattern;
    }
    // The straight reversal alone: the formula's saturated time is what the model does.
    EXPECT_GE(profile.straightSaturatedTime(true), ExcitationProfile::kMinSaturatedTime) << path;
    EXPECT_GE(profile.rotationSaturatedTime(true), ExcitationProfile::kMinSaturatedTime) << path;
    // Half of F_max, plus what m_c d omega^2 of a turning step adds (a fraction of a per cent).
    EXPECT_LT(run.linear_peak_force, kLinearForceBound * robot.params.max_traction_force) << path;
    EXPECT_GT(run.linear_peak_force, 0.9 * ExcitationProfile::kLinearFraction * robot.params.max_traction_force)
        << path;
    // Turning while moving, both signs of omega v, and spinning.
    EXPECT_GT(run.max_omega_v, 0.05) << path;
    EXPECT_LT(run.min_omega_v, -0.05) << path;
    EXPECT_GT(run.max_omega_squared, 1.0) << path;
    EXPECT_LT(run.final_speed, 1.0e-6) << path << ": the profile ends at rest";
    std::printf("%s: %.2f s, steps linear %.3f, straight %.3f, rotation %.3f rad/s; saturated ++ %.3f -- %.3f "
                "+- %.3f -+ %.3f s; reach %.3f m\n",
                path.c_str(), profile.duration(), profile.linearStep(), profile.straightStep(),
                profile.rotationStep(), run.saturated["++"], run.saturated["--"], run.saturated["+-"],
                run.saturated["-+"], std::max(run.max_abs_x, run.max_abs_y));
  }
}

TEST(Excitation, SaturatedTimeOfAStepFromRestIsTheFormulas)
{
  // One straight step from rest, simulated alone: the time both wheels stay at F_max.
  for (const std::string& path : kRobotFiles)
  {
    const RobotFile robot = load(path);
    const ExcitationProfile profile(robot, ExcitationOptions());
    diffbot_sim::DiffDriveModel model(robot.params);
    model.setWheelReferences({ profile.straightStep(), profile.straightStep() });
    double saturated = 0.0;
    while (model.tractionForces().right >= robot.params.max_traction_force - kForceTolerance)
    {
      model.step(kPhysicsStep);
      saturated += kPhysicsStep;
    }
    // eq 14's m_c d omega^2 is zero here: the formula is exact up to the step.
    EXPECT_NEAR(profile.straightSaturatedTime(false), saturated,
                kSaturatedTimeTolerance * saturated + kPhysicsStep) << path;
  }
}

TEST(Excitation, ARobotThatCannotSaturateIsRefusedNamingTheSpeedLimit)
{
  RobotFile robot = load(kRobotFiles[0]);
  robot.max_wheel_speed = 0.5;  // below F_max / K_in = 0.75 rad/s
  try
  {
    ExcitationProfile profile(robot, ExcitationOptions());
    FAIL() << "built a profile that cannot saturate";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string::npos, std::string(e.what()).find("max_wheel_speed 0.5")) << e.what();
  }
  ExcitationOptions bad;
  bad.control_period = 0.0;
  EXPECT_THROW(ExcitationProfile(load(kRobotFiles[0]), bad), std::invalid_argument);
}

TEST(Excitation, BoxVariantStaysInTheBox)
{
  for (const std::string& path : kRobotFiles)
  {
    const RobotFile robot = load(path);
    ExcitationOptions options;
    options.box_half_size = kTableBox;
    const ExcitationProfile profile(robot, options);
    EXPECT_LE(profile.kinematicExcursion().halfSize(), kTableBox) << path;
    // The model's path (wheel loop, inertia, m_c d) stays inside too.
    SimulatedRun run = simulate(robot, profile);
    EXPECT_LE(std::max(run.max_abs_x, run.max_abs_y), kTableBox) << path;
    EXPECT_GE(run.saturated["++"], ExcitationProfile::kMinSaturatedTime) << path;
  }
}

TEST(Excitation, ASmallBoxShrinksTheProfileAndATinyOneIsRefused)
{
  const RobotFile robot = load(kRobotFiles[0]);
  const ExcitationProfile unbounded(robot, ExcitationOptions());
  const double reach = unbounded.kinematicExcursion().halfSize();
  ExcitationOptions options;
  options.box_half_size = 0.9 * reach;  // the unbounded profile would leave it
  const ExcitationProfile boxed(robot, options);
  EXPECT_LE(boxed.kinematicExcursion().halfSize(), options.box_half_size);
  EXPECT_LT(boxed.kinematicExcursion().halfSize(), reach);
  EXPECT_GE(boxed.straightSaturatedTime(true), ExcitationProfile::kMinSaturatedTime);

  options.box_half_size = 0.005;
  try
  {
    ExcitationProfile tiny(robot, options);
    FAIL() << "built a profile for a 5 mm box";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string::npos, std::string(e.what()).find("half-size 0.005 m")) << e.what();
  }
}

}  // namespace
}  // namespace diffbot_identification

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
