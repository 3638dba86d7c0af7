// Unit tests of SimSettings and Simulator: validation, the simulated clock, command handling, the
// command watchdog, teleporting, and heading wrapping over a long run.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "diffbot_testing/default_params.h"
#include "diffbot_sim/simulator.h"

namespace diffbot_sim
{
namespace
{
using diffbot_testing::defaultParams;
using diffbot_testing::defaultSettings;

const double kNaN = std::numeric_limits<double>::quiet_NaN();

bool contains(const std::string& text, const std::string& part)
{
  return text.find(part) != std::string::npos;
}

/// Advances a whole number of publication periods.
void advance(Simulator& sim, long periods)
{
  for (long i = 0; i < periods; ++i)
  {
    sim.advancePeriod();
  }
}

// ---- settings -------------------------------------------------------------------------------------

TEST(SimSettings, DefaultsAreValid)
{
  EXPECT_EQ(defaultSettings<SimSettings>().validate(), "");
  EXPECT_EQ(SimSettings{}.validate(), "");
  EXPECT_EQ(defaultSettings<SimSettings>().stepsPerPeriod(), 10);  // 1000 Hz / 100 Hz
}

TEST(SimSettings, ErrorsNameTheKeyAndValue)
{
  struct Case
  {
    const char* what;
    void (*mutate)(SimSettings&);
    const char* key;
    const char* value;
  };
  const Case cases[] = {
    { "zero physics_rate", [](SimSettings& s) { s.physics_rate = 0.0; }, "'physics_rate'", "= 0 " },
    { "negative physics_rate", [](SimSettings& s) { s.physics_rate = -1000.0; }, "'physics_rate'", "= -1000 " },
    { "NaN physics_rate", [](SimSettings& s) { s.physics_rate = std::nan(""); }, "'physics_rate'", "nan" },
    { "zero odom_rate", [](SimSettings& s) { s.odom_rate = 0.0; }, "'odom_rate'", "= 0 " },
    { "non-multiple odom_rate", [](SimSettings& s) { s.odom_rate = 300.0; }, "'odom_rate'", "= 300 " },
    { "odom_rate above physics_rate", [](SimSettings& s) { s.odom_rate = 2000.0; }, "'odom_rate'", "= 2000 " },
    { "zero command_timeout", [](SimSettings& s) { s.command_timeout = 0.0; }, "'command_timeout'", "= 0 " },
    { "negative command_timeout", [](SimSettings& s) { s.command_timeout = -0.5; }, "'command_timeout'", "= -0.5 " },
    { "infinite command_timeout",
      [](SimSettings& s) { s.command_timeout = std::numeric_limits<double>::infinity(); }, "'command_timeout'",
      "inf" },
    { "negative realtime_factor", [](SimSettings& s) { s.realtime_factor = -1.0; }, "'realtime_factor'", "= -1 " },
    { "NaN realtime_factor", [](SimSettings& s) { s.realtime_factor = std::nan(""); }, "'realtime_factor'", "nan" },
  };
  for (const Case& c : cases)
  {
    SimSettings s = defaultSettings<SimSettings>();
    c.mutate(s);
    const std::string error = s.validate();
    SCOPED_TRACE(std::string(c.what) + ": \"" + error + "\"");
    EXPECT_TRUE(contains(error, c.key));
    EXPECT_TRUE(contains(error, c.value));
    EXPECT_THROW((Simulator{ defaultParams<ModelParams>(), s }), std::invalid_argument);
  }
  // As fast as possible is allowed; so is odom_rate == physics_rate.
  SimSettings fast = defaultSettings<SimSettings>();
  fast.realtime_factor = 0.0;
  EXPECT_EQ(fast.validate(), "");
  fast.odom_rate = fast.physics_rate;
  EXPECT_EQ(fast.validate(), "");
  EXPECT_EQ(fast.stepsPerPeriod(), 1);
}

TEST(Simulator, BadModelParamsThrow)
{
  ModelParams p = defaultParams<ModelParams>();
  p.max_traction_force = -1.0;
  EXPECT_THROW((Simulator{ p, defaultSettings<SimSettings>() }), std::invalid_argument);
}

// ---- the clock ------------------------------------------------------------------------------------

TEST(Simulator, TimeAdvancesExactlyOnePeriodPerCall)
{
  SimSettings settings = defaultSettings<SimSettings>();
  settings.physics_rate = 2000.0;  // [Hz]
  settings.odom_rate = 50.0;       // [Hz] -> 40 steps per period
  Simulator sim(defaultParams<ModelParams>(), settings);
  ASSERT_EQ(settings.stepsPerPeriod(), 40);
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_EQ(sim.dt(), 1.0 / settings.physics_rate);
  constexpr long kPeriods = 1000;
  for (long n = 1; n <= kPeriods; ++n)
  {
    sim.advancePeriod();
    const double steps = static_cast<double>(n * settings.stepsPerPeriod());
    // Time is a step count times dt: no accumulated drift, at most the rounding of one product.
    ASSERT_EQ(sim.time(), steps * sim.dt()) << "period " << n;
    ASSERT_DOUBLE_EQ(sim.time(), steps / settings.physics_rate) << "period " << n;
  }
  EXPECT_DOUBLE_EQ(sim.time(), kPeriods / settings.odom_rate);
}

// ---- commands -------------------------------------------------------------------------------------

TEST(Simulator, NonFiniteCommandIsRefusedAndThePreviousKept)
{
  Simulator sim(defaultParams<ModelParams>(), defaultSettings<SimSettings>());
  EXPECT_TRUE(sim.watchdogActive());  // no command yet
  EXPECT_LT(sim.commandAge(), 0.0);
  constexpr double kRight = 2.0;  // [rad/s]
  constexpr double kLeft = 1.0;   // [rad/s]
  ASSERT_TRUE(sim.commandWheels({ kRight, kLeft }));
  EXPECT_FALSE(sim.watchdogActive());
  sim.advancePeriod();
  const double age = sim.commandAge();
  EXPECT_DOUBLE_EQ(age, 1.0 / defaultSettings<SimSettings>().odom_rate);

  EXPECT_FALSE(sim.commandWheels({ kNaN, 0.0 }));
  EXPECT_FALSE(sim.commandWheels({ 0.0, -std::numeric_limits<double>::infinity() }));
  EXPECT_FALSE(sim.commandBody({ kNaN, 0.0 }));
  EXPECT_FALSE(sim.commandBody({ 0.0, kNaN }));
  EXPECT_EQ(sim.model().wheelReferences().right, kRight);
  EXPECT_EQ(sim.model().wheelReferences().left, kLeft);
  // A refused command is no sign of life for the watchdog either.
  EXPECT_EQ(sim.commandAge(), age);
}

TEST(Simulator, BodyCommandUsesEq2And3)
{
  const ModelParams p = defaultParams<ModelParams>();
  Simulator sim(p, defaultSettings<SimSettings>());
  constexpr double kV = 0.1;       // [m/s]
  constexpr double kOmega = 0.5;   // [rad/s]
  constexpr double kTol = 1e-12;   // [rad/s]
  ASSERT_TRUE(sim.commandBody({ kV, kOmega }));
  EXPECT_NEAR(sim.model().wheelReferences().right, (kV + kOmega * p.wheel_separation / 2.0) / p.wheel_radius, kTol);
  EXPECT_NEAR(sim.model().wheelReferences().left, (kV - kOmega * p.wheel_separation / 2.0) / p.wheel_radius, kTol);
}

TEST(Simulator, WatchdogZeroesTheReferencesAndTheRobotBrakesToRest)
{
  const ModelParams p = defaultParams<ModelParams>();
  const SimSettings settings = defaultSettings<SimSettings>();
  Simulator sim(p, settings);
  constexpr double kRef = 4.0;       // [rad/s]
  constexpr double kSpeedTol = 1e-9;  // [m/s], [rad/s]
  const long timeout_periods = std::lround(settings.command_timeout * settings.odom_rate);  // 50
  ASSERT_TRUE(sim.commandWheels({ kRef, kRef }));

  // One period before the timeout the command still holds and the robot cruises at r omega_ref.
  advance(sim, timeout_periods - 1);
  EXPECT_FALSE(sim.watchdogActive());
  EXPECT_EQ(sim.model().wheelReferences().right, kRef);
  EXPECT_NEAR(sim.model().state().v, p.wheel_radius * kRef, kSpeedTol);

  // Exactly at the timeout (age == command_timeout: 50 periods of 10 steps of 1 ms, 500 * 1e-3 is 0.5
  // exactly in binary floating point) the watchdog fires: a command is fresh while its age is
  // below command_timeout (simulator.h, diffbot_sim/README.md: "no command for this long -> references zero").
  // The references drop at the end of that period, so the period itself still ran on the command
  // and the robot is still cruising.
  advance(sim, 1);
  ASSERT_EQ(sim.commandAge(), settings.command_timeout);
  EXPECT_TRUE(sim.watchdogActive()) << "no watchdog at age == command_timeout";
  EXPECT_EQ(sim.model().wheelReferences().right, 0.0);
  EXPECT_EQ(sim.model().wheelReferences().left, 0.0);
  EXPECT_NEAR(sim.model().state().v, p.wheel_radius * kRef, kSpeedTol);

  // One period after it the watchdog still holds and the robot brakes.
  advance(sim, 1);
  EXPECT_TRUE(sim.watchdogActive());
  EXPECT_EQ(sim.model().wheelReferences().right, 0.0);
  EXPECT_EQ(sim.model().wheelReferences().left, 0.0);
  EXPECT_LT(sim.model().state().v, p.wheel_radius * kRef);  // already braking

  // Saturated braking takes r omega_ref / (2 F_max / m_eff) ~ 50 ms, then the 10 ms loop: 1 s is plenty.
  constexpr long kBrakePeriods = 100;  // 1 s
  advance(sim, kBrakePeriods);
  EXPECT_NEAR(sim.model().state().v, 0.0, kSpeedTol);
  EXPECT_NEAR(sim.model().state().omega, 0.0, kSpeedTol);
  const double x_at_rest = sim.model().state().x;
  advance(sim, kBrakePeriods);
  EXPECT_NEAR(sim.model().state().x, x_at_rest, kSpeedTol);  // stays put

  // A fresh command clears the watchdog at once and drives again.
  ASSERT_TRUE(sim.commandWheels({ kRef, kRef }));
  EXPECT_FALSE(sim.watchdogActive());
  EXPECT_EQ(sim.model().wheelReferences().right, kRef);
  EXPECT_EQ(sim.commandAge(), 0.0);
  advance(sim, timeout_periods - 1);
  EXPECT_FALSE(sim.watchdogActive());
  EXPECT_NEAR(sim.model().state().v, p.wheel_radius * kRef, kSpeedTol);
}

TEST(Simulator, WatchdogActsAtTheTimeoutWhateverTheTimeOfTheCommand)
{
  // The age is counted in steps: as a difference of two times in seconds, a command taken at
  // 7.52 s or 15.54 s (about one period boundary in a hundred below 30 s) was 0.4999999999999989 s
  // old after 50 periods, and the watchdog acted one period late. Every period boundary of the
  // first 30 s gets a command: simulator `phase` takes one at phase, phase + 51, phase + 102, ...
  const SimSettings settings = defaultSettings<SimSettings>();
  const long timeout_periods = std::lround(settings.command_timeout * settings.odom_rate);  // 50
  const long cycle = timeout_periods + 1;  // command, 50 periods, one more
  constexpr long kCommandPeriods = 3000;   // 30 s
  for (long phase = 0; phase < cycle; ++phase)
  {
    Simulator sim(defaultParams<ModelParams>(), settings);
    advance(sim, phase);
    for (long period = phase; period < kCommandPeriods; period += cycle)
    {
      ASSERT_TRUE(sim.commandWheels({ 1.0, 1.0 }));
      advance(sim, timeout_periods - 1);
      ASSERT_FALSE(sim.watchdogActive()) << "command at period " << period << ": watchdog one period early";
      advance(sim, 1);
      ASSERT_TRUE(sim.watchdogActive()) << "command at period " << period << " (" << period / settings.odom_rate
                                        << " s): no watchdog after command_timeout (age " << sim.commandAge() << " s)";
      advance(sim, 1);
    }
  }
}

TEST(Simulator, RepeatedCommandsKeepTheWatchdogQuiet)
{
  const SimSettings settings = defaultSettings<SimSettings>();
  Simulator sim(defaultParams<ModelParams>(), settings);
  constexpr double kRef = 1.0;    // [rad/s]
  constexpr long kPeriods = 300;  // 3 s, six timeouts
  for (long i = 0; i < kPeriods; ++i)
  {
    ASSERT_TRUE(sim.commandWheels({ kRef, -kRef }));
    sim.advancePeriod();
    ASSERT_FALSE(sim.watchdogActive()) << "period " << i;
  }
}

TEST(Simulator, ClearCommandZeroesTheReferences)
{
  Simulator sim(defaultParams<ModelParams>(), defaultSettings<SimSettings>());
  ASSERT_TRUE(sim.commandWheels({ 1.0, 1.0 }));
  sim.clearCommand();
  EXPECT_TRUE(sim.watchdogActive());
  EXPECT_LT(sim.commandAge(), 0.0);
  EXPECT_EQ(sim.model().wheelReferences().right, 0.0);
  EXPECT_EQ(sim.model().wheelReferences().left, 0.0);
}

// ---- teleporting ----------------------------------------------------------------------------------

TEST(Simulator, SetPoseAndResetStopTheRobotAndClearTheCommand)
{
  Simulator sim(defaultParams<ModelParams>(), defaultSettings<SimSettings>());
  constexpr double kRight = 5.0;     // [rad/s]
  constexpr double kLeft = 3.0;      // [rad/s]
  constexpr long kPeriods = 20;      // 0.2 s
  ASSERT_TRUE(sim.commandWheels({ kRight, kLeft }));
  advance(sim, kPeriods);
  ASSERT_GT(sim.model().state().v, 0.0);
  const double theta_l = sim.model().state().theta_l;

  constexpr double kX = -0.5, kY = 0.25, kPhi = -3.5;  // [m], [m], [rad] (outside (-pi, pi])
  ASSERT_TRUE(sim.setPose(kX, kY, kPhi));
  const ModelState& s = sim.model().state();
  EXPECT_EQ(s.x, kX);
  EXPECT_EQ(s.y, kY);
  EXPECT_EQ(s.phi, wrapAngle(kPhi));
  EXPECT_EQ(s.v, 0.0);
  EXPECT_EQ(s.omega, 0.0);
  EXPECT_EQ(s.theta_l, theta_l);  // wheel angles are kept
  EXPECT_TRUE(sim.watchdogActive());
  EXPECT_LT(sim.commandAge(), 0.0);
  EXPECT_EQ(sim.model().wheelReferences().right, 0.0);
  // The old command does not come back: the robot stays where it was put.
  advance(sim, kPeriods);
  EXPECT_EQ(sim.model().state().x, kX);
  EXPECT_EQ(sim.model().state().y, kY);
  EXPECT_EQ(sim.model().state().v, 0.0);

  EXPECT_FALSE(sim.setPose(kNaN, 0.0, 0.0));
  EXPECT_EQ(sim.model().state().x, kX);  // refused: unchanged

  ASSERT_TRUE(sim.commandWheels({ kRight, kLeft }));
  advance(sim, kPeriods);
  const double time_before_reset = sim.time();
  sim.reset();
  EXPECT_EQ(DiffDriveModel::toVector(sim.model().state()), DiffDriveModel::Vector::Zero());
  EXPECT_TRUE(sim.watchdogActive());
  EXPECT_LT(sim.commandAge(), 0.0);
  EXPECT_EQ(sim.time(), time_before_reset);  // the clock keeps running
  advance(sim, kPeriods);
  EXPECT_EQ(DiffDriveModel::toVector(sim.model().state()), DiffDriveModel::Vector::Zero());
}

// ---- lockstep settings -----------------------------------------------------------------------------

TEST(SimSettings, LockstepNeedsOdomRateAMultipleOfControlRate)
{
  constexpr double kNonDivisor = 30.0;  // [Hz], 100 / 30 is not an integer
  SimSettings s = defaultSettings<SimSettings>();
  s.control_rate = kNonDivisor;
  EXPECT_EQ(s.validate(), "");  // without lockstep the controller's rate does not matter
  EXPECT_EQ(s.periodsPerControlPeriod(), 1);
  s.lockstep = true;
  const std::string error = s.validate();
  EXPECT_TRUE(contains(error, "'control_rate'")) << error;
  EXPECT_TRUE(contains(error, "= 30 ")) << error;

  s.control_rate = defaultSettings<SimSettings>().control_rate;  // 50 Hz: two odom periods per control period
  EXPECT_EQ(s.validate(), "");
  EXPECT_EQ(s.periodsPerControlPeriod(), 2);

  s.lockstep_timeout = 0.0;
  EXPECT_TRUE(contains(s.validate(), "'lockstep_timeout'")) << s.validate();
  s = defaultSettings<SimSettings>();
  s.control_rate = 0.0;
  EXPECT_TRUE(contains(s.validate(), "'control_rate'")) << s.validate();
}

TEST(Simulator, ControlTicksEveryControlPeriodInLockstep)
{
  SimSettings settings = defaultSettings<SimSettings>();
  settings.lockstep = true;  // 100 Hz odom, 50 Hz control
  Simulator sim(defaultParams<ModelParams>(), settings);
  constexpr int kPeriods = 10;
  for (int n = 1; n <= kPeriods; ++n)
  {
    sim.advancePeriod();
    EXPECT_EQ(sim.atControlTick(), n % settings.periodsPerControlPeriod() == 0) << "period " << n;
  }
  Simulator free_running(defaultParams<ModelParams>(), defaultSettings<SimSettings>());
  free_running.advancePeriod();
  EXPECT_TRUE(free_running.atControlTick());  // every period without lockstep
}

// ---- single commander ---------------------------------------------------------------------------------

TEST(Simulator, TwoCommandSourcesConflictUntilOneFallsSilent)
{
  const SimSettings settings = defaultSettings<SimSettings>();
  Simulator sim(defaultParams<ModelParams>(), settings);
  const WheelSpeeds controller_cmd{ 4.0, 4.0 };  // [rad/s]
  const WheelSpeeds teleop_cmd{ -2.0, 2.0 };     // [rad/s]
  const std::string controller = "/posture_controller";
  const std::string teleop = "/teleop";
  constexpr long kWarmupPeriods = 30;  // [periods], 0.3 s of driving

  for (long i = 0; i < kWarmupPeriods; ++i)
  {
    ASSERT_EQ(sim.commandWheels(controller_cmd, controller), CommandResult::kAccepted);
    sim.advancePeriod();
  }
  EXPECT_EQ(sim.recentSources(), controller);
  EXPECT_FALSE(sim.conflict());
  const double v_before = sim.model().state().v;
  ASSERT_GT(v_before, 0.0);

  // A non-finite command is refused before its source is registered.
  EXPECT_EQ(sim.commandWheels({ kNaN, 0.0 }, teleop), CommandResult::kNonFinite);
  EXPECT_EQ(sim.recentSources(), controller);

  // A second source: both are refused and the robot brakes.
  EXPECT_EQ(sim.commandWheels(teleop_cmd, teleop), CommandResult::kConflict);
  const double teleop_time = sim.time();
  EXPECT_TRUE(sim.conflict());
  EXPECT_EQ(sim.recentSources(), controller + ", " + teleop);
  EXPECT_EQ(sim.model().wheelReferences().right, 0.0);
  EXPECT_EQ(sim.model().wheelReferences().left, 0.0);
  EXPECT_TRUE(sim.watchdogActive());

  // The controller keeps publishing; it is accepted again once teleop has been silent for the timeout.
  const double period = 1.0 / settings.odom_rate;  // [s]
  constexpr double kTimeTol = 1e-12;  // rounding of step count * dt [s]
  double accepted_time = -1.0;
  const long max_periods = std::lround(2.0 * settings.command_timeout * settings.odom_rate);
  for (long i = 0; i < max_periods && accepted_time < 0.0; ++i)
  {
    sim.advancePeriod();
    const CommandResult result = sim.commandWheels(controller_cmd, controller);
    if (result == CommandResult::kAccepted)
    {
      accepted_time = sim.time();
    }
    else
    {
      ASSERT_EQ(result, CommandResult::kConflict) << "t = " << sim.time();
      ASSERT_EQ(sim.model().wheelReferences().right, 0.0) << "t = " << sim.time();
    }
  }
  ASSERT_GE(accepted_time, 0.0) << "the controller was never accepted again";
  const double silence = accepted_time - teleop_time;
  EXPECT_GE(silence, settings.command_timeout - kTimeTol);
  EXPECT_LE(silence, settings.command_timeout + period + kTimeTol);
  EXPECT_LT(sim.model().state().v, v_before);  // it braked meanwhile
  EXPECT_FALSE(sim.conflict());
  EXPECT_EQ(sim.recentSources(), controller);
  EXPECT_EQ(sim.model().wheelReferences().right, controller_cmd.right);

  // reset() forgets the sources.
  EXPECT_EQ(sim.commandWheels(teleop_cmd, teleop), CommandResult::kConflict);
  sim.reset();
  EXPECT_EQ(sim.recentSources(), "");
  EXPECT_EQ(sim.commandWheels(teleop_cmd, teleop), CommandResult::kAccepted);
}

// ---- long run -------------------------------------------------------------------------------------

TEST(Simulator, HeadingStaysWrappedDuringALongTurn)
{
  // 1e3 simulated seconds of turning in place (1e6 RK4 steps); 1e5 s would be too slow for a unit test.
  const ModelParams p = defaultParams<ModelParams>();
  const SimSettings settings = defaultSettings<SimSettings>();
  Simulator sim(p, settings);
  constexpr double kRef = 3.0;           // [rad/s] -> omega = 2 r kRef / L = 1.24 rad/s, ~200 turns
  constexpr double kDuration = 1000.0;   // [s]
  constexpr double kMaxDrift = 1e-3;     // [m], the CoM-offset circle has a radius of ~0.2 mm
  constexpr double kHeadingTol = 1e-6;   // [rad], rounding accumulated over 1e6 steps
  constexpr double kMinTurns = 100.0;    // [-]
  const long periods = std::lround(kDuration * settings.odom_rate);
  long wraps = 0;
  double previous_phi = 0.0;
  for (long i = 0; i < periods; ++i)
  {
    ASSERT_TRUE(sim.commandWheels({ kRef, -kRef }));  // keeps the watchdog fed
    sim.advancePeriod();
    const ModelState& s = sim.model().state();
    ASSERT_TRUE(std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.v) && std::isfinite(s.omega) &&
                std::isfinite(s.theta_r) && std::isfinite(s.theta_l))
        << "period " << i;
    ASSERT_GT(s.phi, -M_PI) << "period " << i;
    ASSERT_LE(s.phi, M_PI) << "period " << i;
    ASSERT_LT(std::hypot(s.x, s.y), kMaxDrift) << "period " << i;
    if (s.phi < previous_phi - M_PI)
    {
      ++wraps;
    }
    previous_phi = s.phi;
  }
  const ModelState& s = sim.model().state();
  EXPECT_DOUBLE_EQ(sim.time(), kDuration);
  // phi' = omega = r (theta_R' - theta_L') / L: the wheel angles hold the unwrapped heading.
  const double unwrapped = p.wheel_radius * (s.theta_r - s.theta_l) / p.wheel_separation;
  EXPECT_NEAR(wrapAngle(unwrapped - s.phi), 0.0, kHeadingTol);
  const double turns = unwrapped / (2.0 * M_PI);
  EXPECT_GT(turns, kMinTurns);
  // Every full turn crossed +pi once.
  EXPECT_EQ(wraps, std::lround(std::floor((unwrapped + M_PI) / (2.0 * M_PI))));
}

}  // namespace
}  // namespace diffbot_sim
