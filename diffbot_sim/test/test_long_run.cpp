// 1e5 simulated seconds of constant turning (1e8 RK4 steps): the heading stays wrapped, the
// orientation quaternion built from it stays unit, and the state does not drift from the
// steady state the model predicts.

#include <gtest/gtest.h>

#include <cmath>

#include "diffbot_testing/default_params.h"
#include "diffbot_sim/simulator.h"

namespace
{
using diffbot_sim::ModelParams;
using diffbot_sim::SimSettings;
using diffbot_sim::Simulator;
using diffbot_sim::WheelSpeeds;
using diffbot_sim::wrapAngle;

constexpr double kDuration = 1.0e5;           ///< simulated time [s]
constexpr double kSettleTime = 10.0;          ///< time to reach the steady turn [s]
constexpr double kRightRef = 4.0;             ///< right wheel reference [rad/s]
constexpr double kLeftRef = 1.0;              ///< left wheel reference [rad/s]
constexpr double kQuaternionTolerance = 1e-9; ///< |q| - 1 [-]
constexpr double kSteadyTolerance = 1e-9;     ///< drift of v, omega from the settled values [m/s, rad/s]
constexpr double kHeadingTolerance = 1e-6;    ///< heading vs omega t after 1e5 s [rad]
constexpr double kCircleTolerance = 1e-6;     ///< distance from the steady circle's centre vs its radius [m]

TEST(LongRun, ConstantTurningFor1e5SecondsStaysWrappedUnitAndOnItsCircle)
{
  Simulator sim(diffbot_testing::defaultParams<ModelParams>(), diffbot_testing::defaultSettings<SimSettings>());
  const auto command = [&sim] { ASSERT_TRUE(sim.commandWheels(WheelSpeeds{ kRightRef, kLeftRef })); };
  // Settle, then take the steady state: v, omega, and the circle it implies.
  while (sim.time() < kSettleTime)
  {
    command();
    sim.advancePeriod();
  }
  const double v0 = sim.model().state().v;
  const double w0 = sim.model().state().omega;
  ASSERT_GT(std::abs(w0), 0.0);
  const double radius = v0 / w0;
  const auto& s0 = sim.model().state();
  const double cx = s0.x - radius * std::sin(s0.phi);
  const double cy = s0.y + radius * std::cos(s0.phi);
  const double phi0 = s0.phi;
  const double t0 = sim.time();

  double worst_quaternion = 0.0;
  double worst_circle = 0.0;
  bool wrapped = true;
  while (sim.time() < kDuration)
  {
    command();
    sim.advancePeriod();
    const auto& s = sim.model().state();
    const double qz = std::sin(s.phi / 2.0);
    const double qw = std::cos(s.phi / 2.0);
    worst_quaternion = std::max(worst_quaternion, std::abs(std::sqrt(qz * qz + qw * qw) - 1.0));
    worst_circle = std::max(worst_circle, std::abs(std::hypot(s.x - cx, s.y - cy) - std::abs(radius)));
    wrapped = wrapped && s.phi > -M_PI && s.phi <= M_PI;
  }
  const auto& s = sim.model().state();
  EXPECT_TRUE(wrapped);
  EXPECT_LT(worst_quaternion, kQuaternionTolerance);
  EXPECT_NEAR(s.v, v0, kSteadyTolerance);
  EXPECT_NEAR(s.omega, w0, kSteadyTolerance);
  EXPECT_LT(worst_circle, kCircleTolerance) << "radius " << radius << " m";
  const double expected_phi = wrapAngle(phi0 + w0 * (sim.time() - t0));
  EXPECT_NEAR(wrapAngle(s.phi - expected_phi), 0.0, kHeadingTolerance);
  EXPECT_TRUE(std::isfinite(s.theta_r) && std::isfinite(s.theta_l));
}

}  // namespace
