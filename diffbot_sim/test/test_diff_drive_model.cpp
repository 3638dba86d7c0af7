// Unit tests of DiffDriveModel: the internal wheel loop (eq 16), the dynamics (eq 14-15) against the
// matrix form (eq 5-9), symmetry, steady states, the RK4 order and the pose accuracy at the node's step.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "diffbot_testing/default_params.h"
#include "diffbot_sim/diff_drive_model.h"
#include "diffbot_sim/rk4.h"
#include "generic_step.h"

namespace diffbot_sim
{
namespace
{
using diffbot_testing::defaultParams;

constexpr double kNodeStep = 1e-3;  ///< physics step of diffbot_sim_node (physics_rate 1000 Hz) [s]
const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Steps the model for a duration with a fixed step; the duration must be a multiple of the step.
void run(DiffDriveModel& model, double duration, double dt)
{
  const long steps = std::lround(duration / dt);
  for (long i = 0; i < steps; ++i)
  {
    ASSERT_TRUE(model.step(dt));
  }
}

/// Largest absolute component of a - b.
double maxAbsDiff(const DiffDriveModel::Vector& a, const DiffDriveModel::Vector& b)
{
  return (a - b).cwiseAbs().maxCoeff();
}

// ---- internal loop, eq 16 ----------------------------------------------------------------------

TEST(TractionForce, UnsaturatedIsGainTimesError)
{
  constexpr double kGain = 2.0;       // K_in [N s/rad]
  constexpr double kMaxForce = 1.5;   // F_max [N]
  constexpr double kReference = 0.5;  // [rad/s]
  constexpr double kActual = 0.2;     // [rad/s]
  constexpr double kTol = 1e-15;      // [N]
  EXPECT_NEAR(tractionForce(kGain, kMaxForce, kReference, kActual), kGain * (kReference - kActual), kTol);
  EXPECT_NEAR(tractionForce(kGain, kMaxForce, kActual, kReference), -kGain * (kReference - kActual), kTol);
  EXPECT_EQ(tractionForce(kGain, kMaxForce, kReference, kReference), 0.0);
}

TEST(TractionForce, SaturatesAtMaxForceWithTheErrorSign)
{
  constexpr double kGain = 2.0;      // [N s/rad]
  constexpr double kMaxForce = 1.5;  // [N]
  constexpr double kLargeError = 100.0;  // [rad/s], K_in * error >> F_max
  EXPECT_EQ(tractionForce(kGain, kMaxForce, kLargeError, 0.0), kMaxForce);
  EXPECT_EQ(tractionForce(kGain, kMaxForce, -kLargeError, 0.0), -kMaxForce);
  // Exactly at the limit |K_in e| = F_max both branches of eq 16 agree.
  EXPECT_EQ(tractionForce(kGain, kMaxForce, kMaxForce / kGain, 0.0), kMaxForce);
}

TEST(DiffDriveModel, LargeStepSaturatesAndAcceleratesAt2FmaxOverEffectiveMass)
{
  const ModelParams p = defaultParams<ModelParams>();
  DiffDriveModel model(p);
  constexpr double kLargeReference = 100.0;  // [rad/s], K_in * 100 = 200 N >> F_max
  constexpr double kRelTol = 1e-12;           // [-]
  const double accel = 2.0 * p.max_traction_force / p.effectiveMass();  // [m/s^2]

  ASSERT_TRUE(model.setWheelReferences({ kLargeReference, kLargeReference }));
  EXPECT_EQ(model.tractionForces().right, p.max_traction_force);
  EXPECT_EQ(model.tractionForces().left, p.max_traction_force);

  // dv/dt from two states, at rest and moving (both saturated, omega = 0): the same 2 F_max / m_eff.
  constexpr double kMovingSpeed = 0.1;  // [m/s]
  DiffDriveModel::Vector rest = DiffDriveModel::toVector(model.state());
  DiffDriveModel::Vector moving = rest;
  moving[3] = kMovingSpeed;
  EXPECT_NEAR(model.derivative(rest)[3], accel, kRelTol * accel);
  EXPECT_NEAR(model.derivative(moving)[3], accel, kRelTol * accel);
  EXPECT_EQ(model.derivative(rest)[4], 0.0);  // no turning

  // Over one step the force stays saturated, so v grows exactly linearly.
  ASSERT_TRUE(model.step(kNodeStep));
  EXPECT_NEAR(model.state().v / kNodeStep, accel, kRelTol * accel);
  // The real initial acceleration is below the documented bound 2 F_max / m (wheel inertia).
  EXPECT_LT(accel, p.maxLinearAcceleration());

  // Backwards: -F_max on both wheels.
  model.reset();
  ASSERT_TRUE(model.setWheelReferences({ -kLargeReference, -kLargeReference }));
  EXPECT_EQ(model.tractionForces().right, -p.max_traction_force);
  EXPECT_EQ(model.tractionForces().left, -p.max_traction_force);
  EXPECT_NEAR(model.derivative(DiffDriveModel::toVector(model.state()))[3], -accel, kRelTol * accel);

  // Opposite: +-F_max, omega' = L F_max / J_eff from rest (eq 15).
  model.reset();
  ASSERT_TRUE(model.setWheelReferences({ kLargeReference, -kLargeReference }));
  EXPECT_EQ(model.tractionForces().right, p.max_traction_force);
  EXPECT_EQ(model.tractionForces().left, -p.max_traction_force);
  const double angular_accel = p.wheel_separation * p.max_traction_force / p.effectiveInertia();
  const DiffDriveModel::Vector d = model.derivative(DiffDriveModel::toVector(model.state()));
  EXPECT_NEAR(d[4], angular_accel, kRelTol * angular_accel);
  EXPECT_EQ(d[3], 0.0);  // omega = 0 at rest: no m_c d omega^2 term yet
}

TEST(DiffDriveModel, UnsaturatedForceIsGainTimesWheelSpeedError)
{
  const ModelParams p = defaultParams<ModelParams>();
  DiffDriveModel model(p);
  constexpr double kRight = 0.4;  // [rad/s], K_in * 0.4 = 0.8 N < F_max
  constexpr double kLeft = -0.3;  // [rad/s]
  constexpr double kTol = 1e-15;  // [N]
  ASSERT_TRUE(model.setWheelReferences({ kRight, kLeft }));
  EXPECT_NEAR(model.tractionForces().right, p.wheel_loop_gain * kRight, kTol);
  EXPECT_NEAR(model.tractionForces().left, p.wheel_loop_gain * kLeft, kTol);
}

// ---- inputs and guards ---------------------------------------------------------------------------

TEST(DiffDriveModel, RefusesNonFiniteReferencesAndSteps)
{
  DiffDriveModel model(defaultParams<ModelParams>());
  constexpr double kRight = 1.0;  // [rad/s]
  constexpr double kLeft = 2.0;   // [rad/s]
  ASSERT_TRUE(model.setWheelReferences({ kRight, kLeft }));
  EXPECT_FALSE(model.setWheelReferences({ kNaN, 0.0 }));
  EXPECT_FALSE(model.setWheelReferences({ 0.0, std::numeric_limits<double>::infinity() }));
  EXPECT_EQ(model.wheelReferences().right, kRight);
  EXPECT_EQ(model.wheelReferences().left, kLeft);

  const DiffDriveModel::Vector before = DiffDriveModel::toVector(model.state());
  EXPECT_FALSE(model.step(0.0));
  EXPECT_FALSE(model.step(-kNodeStep));
  EXPECT_FALSE(model.step(kNaN));
  EXPECT_EQ(DiffDriveModel::toVector(model.state()), before);
  EXPECT_FALSE(model.setPose(kNaN, 0.0, 0.0));
  EXPECT_EQ(model.wheelReferences().right, kRight);  // a refused pose changes nothing
}

TEST(DiffDriveModel, SetPoseStopsTheRobotAndKeepsWheelAngles)
{
  DiffDriveModel model(defaultParams<ModelParams>());
  constexpr double kRef = 3.0;       // [rad/s]
  constexpr double kDuration = 0.2;  // [s]
  ASSERT_TRUE(model.setWheelReferences({ kRef, kRef / 2.0 }));
  run(model, kDuration, kNodeStep);
  const double theta_r = model.state().theta_r;
  ASSERT_GT(theta_r, 0.0);
  constexpr double kX = 1.0, kY = -2.0, kPhi = 4.0;  // [m], [m], [rad] (outside (-pi, pi])
  ASSERT_TRUE(model.setPose(kX, kY, kPhi));
  EXPECT_EQ(model.state().x, kX);
  EXPECT_EQ(model.state().y, kY);
  EXPECT_EQ(model.state().phi, wrapAngle(kPhi));
  EXPECT_EQ(model.state().v, 0.0);
  EXPECT_EQ(model.state().omega, 0.0);
  EXPECT_EQ(model.state().theta_r, theta_r);
  EXPECT_EQ(model.wheelReferences().right, 0.0);
  EXPECT_EQ(model.wheelReferences().left, 0.0);
  // At rest with zero references nothing moves.
  run(model, kDuration, kNodeStep);
  EXPECT_EQ(model.state().x, kX);
  EXPECT_EQ(model.state().y, kY);

  model.reset();
  EXPECT_EQ(DiffDriveModel::toVector(model.state()), DiffDriveModel::Vector::Zero());
}

// ---- steady states --------------------------------------------------------------------------------

TEST(DiffDriveModel, EqualReferencesDriveStraightAtRTimesOmegaRef)
{
  const ModelParams p = defaultParams<ModelParams>();
  DiffDriveModel model(p);
  constexpr double kRef = 3.0;  // [rad/s], saturates at first (K_in * 3 = 6 N > F_max)
  // Linear time constant ~10 ms (diffbot.yaml): 1 s is ~100 of them, converged to rounding.
  constexpr double kDuration = 1.0;   // [s]
  constexpr double kSpeedTol = 1e-12;  // [m/s]
  constexpr double kWheelTol = 1e-10;  // [rad/s]
  ASSERT_TRUE(model.setWheelReferences({ kRef, kRef }));
  run(model, kDuration, kNodeStep);
  const ModelState& s = model.state();
  EXPECT_NEAR(s.v, p.wheel_radius * kRef, kSpeedTol);
  // Equal forces and omega = 0 make omega' exactly 0 (eq 15): no rotation at all, not merely small.
  EXPECT_EQ(s.omega, 0.0);
  EXPECT_EQ(s.phi, 0.0);
  EXPECT_EQ(s.y, 0.0);
  EXPECT_GT(s.x, 0.0);
  EXPECT_NEAR(model.wheelSpeeds().right, kRef, kWheelTol);
  EXPECT_NEAR(model.wheelSpeeds().left, kRef, kWheelTol);
  EXPECT_EQ(s.theta_r, s.theta_l);
}

TEST(DiffDriveModel, OppositeReferencesTurnInPlace)
{
  // Eq 14 with opposite forces: (m + 2J_w/r^2) v' = F_R + F_L + m_c d omega^2. The loop gives
  // F_R + F_L = -2 K_in v / r (the references cancel), so v does not return to zero: it settles at
  //   v_ss = m_c d r omega^2 / (2 K_in)   (negative for d < 0: the centrifugal pull on the CoM
  // behind the axle is balanced by a steady wheel-speed error of the proportional loop).
  // The axle midpoint P therefore runs on a small circle of radius |v_ss / omega| (~0.1 mm here),
  // and stays within its diameter of the start. With d = 0 it stays exactly at the origin.
  const ModelParams p = defaultParams<ModelParams>();
  DiffDriveModel model(p);
  constexpr double kRef = 2.0;          // [rad/s], saturates at first (K_in * 2 = 4 N > F_max)
  constexpr double kDuration = 10.0;    // [s], more than a full turn (2 pi / 0.825 rad/s = 7.6 s)
  constexpr double kSettle = 1.0;       // [s], ~100 time constants
  constexpr double kRateTol = 1e-5;     // [rad/s], eq 15's m_c d omega v term shifts omega by ~2e-6
  constexpr double kSpeedRelTol = 1e-9; // [-]
  constexpr double kCircleMargin = 1.1; // transient allowance on the circle's diameter [-]
  ASSERT_TRUE(model.setWheelReferences({ kRef, -kRef }));

  const double omega_expected = 2.0 * p.wheel_radius * kRef / p.wheel_separation;  // eq 4
  const double mc_d = p.chassis_mass * p.com_offset;
  const double v_ss = mc_d * p.wheel_radius * omega_expected * omega_expected / (2.0 * p.wheel_loop_gain);
  const double circle_radius = std::abs(v_ss / omega_expected);

  const long steps = std::lround(kDuration / kNodeStep);
  const long settle_steps = std::lround(kSettle / kNodeStep);
  double max_distance = 0.0;
  for (long i = 0; i < steps; ++i)
  {
    ASSERT_TRUE(model.step(kNodeStep));
    const ModelState& s = model.state();
    max_distance = std::max(max_distance, std::hypot(s.x, s.y));
    if (i >= settle_steps)
    {
      ASSERT_NEAR(s.omega, omega_expected, kRateTol) << "t = " << (i + 1) * kNodeStep;
      // The exact balance of eq 14 with the loop, using the model's own omega.
      const double v_balance = mc_d * p.wheel_radius * s.omega * s.omega / (2.0 * p.wheel_loop_gain);
      ASSERT_NEAR(s.v, v_balance, kSpeedRelTol * std::abs(v_balance)) << "t = " << (i + 1) * kNodeStep;
    }
  }
  std::printf("[ INFO     ] turn in place: omega %.9f rad/s (2 r w / L = %.9f), v %.3e m/s, "
              "circle radius %.3e m, max |P| %.3e m\n",
              model.state().omega, omega_expected, model.state().v, circle_radius, max_distance);
  EXPECT_LT(model.state().v, 0.0);  // d < 0: P drifts backwards
  EXPECT_LE(max_distance, kCircleMargin * 2.0 * circle_radius);
  EXPECT_GE(max_distance, circle_radius);  // the coupling is really there

  // Without the CoM offset the forces cancel exactly and P never moves.
  ModelParams centred = p;
  centred.com_offset = 0.0;
  DiffDriveModel centred_model(centred);
  ASSERT_TRUE(centred_model.setWheelReferences({ kRef, -kRef }));
  run(centred_model, kSettle, kNodeStep);
  EXPECT_EQ(centred_model.state().x, 0.0);
  EXPECT_EQ(centred_model.state().y, 0.0);
  EXPECT_EQ(centred_model.state().v, 0.0);
  EXPECT_NEAR(centred_model.state().omega, omega_expected, kSpeedRelTol * omega_expected);
}

// ---- symmetry ------------------------------------------------------------------------------------

TEST(DiffDriveModel, MirroredCommandGivesMirroredTrajectory)
{
  DiffDriveModel model(defaultParams<ModelParams>());
  DiffDriveModel mirror(defaultParams<ModelParams>());
  constexpr double kTol = 1e-12;  // [m], [rad], [m/s], [rad/s]
  struct Segment
  {
    long steps;    // [steps of kNodeStep]
    double right;  // [rad/s]
    double left;   // [rad/s]
  };
  const std::vector<Segment> profile = { { 300, 5.0, 2.0 }, { 400, -1.0, 4.0 }, { 300, 0.3, 0.1 }, { 500, 6.0, -6.0 } };
  for (const Segment& seg : profile)
  {
    ASSERT_TRUE(model.setWheelReferences({ seg.right, seg.left }));
    ASSERT_TRUE(mirror.setWheelReferences({ seg.left, seg.right }));
    for (long i = 0; i < seg.steps; ++i)
    {
      ASSERT_TRUE(model.step(kNodeStep));
      ASSERT_TRUE(mirror.step(kNodeStep));
      const ModelState& a = model.state();
      const ModelState& b = mirror.state();
      ASSERT_NEAR(b.x, a.x, kTol);
      ASSERT_NEAR(b.y, -a.y, kTol);
      ASSERT_NEAR(wrapAngle(b.phi + a.phi), 0.0, kTol);  // phi -> -phi on the circle
      ASSERT_NEAR(b.v, a.v, kTol);
      ASSERT_NEAR(b.omega, -a.omega, kTol);
      ASSERT_NEAR(b.theta_r, a.theta_l, kTol);
      ASSERT_NEAR(b.theta_l, a.theta_r, kTol);
    }
  }
  EXPECT_GT(std::abs(model.state().y), 0.0);  // the profile really turned
}

// ---- eq 5-9 against eq 14-15 ----------------------------------------------------------------------

TEST(DiffDriveModel, MatrixFormMatchesEq14And15)
{
  constexpr int kSamples = 1000;
  constexpr unsigned kSeed = 20150101;  // fixed: the test is deterministic
  constexpr double kRelTol = 1e-9;      // [-]
  constexpr double kMaxBodySpeed = 0.5;     // [m/s]
  constexpr double kMaxBodyRate = 5.0;      // [rad/s]
  constexpr double kMaxReference = 10.0;    // [rad/s], both saturated and unsaturated forces
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> speed(-kMaxBodySpeed, kMaxBodySpeed);
  std::uniform_real_distribution<double> rate(-kMaxBodyRate, kMaxBodyRate);
  std::uniform_real_distribution<double> reference(-kMaxReference, kMaxReference);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);

  // The defaults, and a robot with a large CoM offset so the Coriolis terms (eq 7) weigh more.
  ModelParams offset = defaultParams<ModelParams>();
  offset.com_offset = 0.08;  // [m]
  for (const ModelParams& p : { defaultParams<ModelParams>(), offset })
  {
    DiffDriveModel model(p);
    const double r = p.wheel_radius;
    const double track = p.wheel_separation;
    double worst = 0.0;
    for (int i = 0; i < kSamples; ++i)
    {
      ASSERT_TRUE(model.setWheelReferences({ reference(rng), reference(rng) }));
      DiffDriveModel::Vector s;
      s << speed(rng), speed(rng), angle(rng), speed(rng), rate(rng), angle(rng), angle(rng);
      const DiffDriveModel::Vector ds = model.derivative(s);
      // eq 2-3 turn (v', omega') into wheel accelerations.
      const Eigen::Vector2d from_body((ds[3] + track / 2.0 * ds[4]) / r, (ds[3] - track / 2.0 * ds[4]) / r);

      const WheelSpeeds w = wheelSpeedsFromBody({ s[3], s[4] }, r, track);
      const Eigen::Vector2d forces(
          tractionForce(p.wheel_loop_gain, p.max_traction_force, model.wheelReferences().right, w.right),
          tractionForce(p.wheel_loop_gain, p.max_traction_force, model.wheelReferences().left, w.left));
      const Eigen::Vector2d torques = r * forces;  // tau = r F
      const Eigen::Vector2d matrix = wheelAccelerationsMatrixForm(p, Eigen::Vector2d(w.right, w.left), torques);

      const double scale = std::max(matrix.norm(), from_body.norm());
      ASSERT_GT(scale, 0.0);
      const double rel = (matrix - from_body).norm() / scale;
      worst = std::max(worst, rel);
      ASSERT_LT(rel, kRelTol) << "sample " << i << ": matrix form " << matrix.transpose() << ", eq 14-15 "
                              << from_body.transpose();
    }
    std::printf("[ INFO     ] eq 5-9 vs eq 14-15 (d = %.3f m): worst relative difference %.2e\n", p.com_offset,
                worst);
  }
}

// ---- the written-out step ------------------------------------------------------------------------

TEST(DiffDriveModelStep, WrittenOutStepIsTheGenericRk4AndTheTextbookStepToRounding)
{
  // step() is rk4Step() over derivative() written out per component, the stages' headings by angle
  // addition; from the same state it must give the same step as that generic RK4 and as the
  // textbook form it replaced (divisions instead of multiplications by inverses), to rounding, step
  // after step, through saturation, reversals, spins that wrap phi, with d > 0 and d < 0, and at a
  // long step whose stage turns take libm rather than the series.
  constexpr double kRoundingPerStep = 1e-14;  // relative, or absolute below 1 [-]
  constexpr double kLongStep = 0.02;          // physics at 50 Hz: a spin turns 0.05 rad a step [s]
  struct Segment
  {
    WheelSpeeds reference;  // [rad/s]
    double duration;        // [s]
  };
  const Segment kProfile[] = {
    { { 6.0, 6.0 }, 0.8 },     // saturated start, straight
    { { 5.0, 2.0 }, 1.5 },     // arc
    { { -6.0, -6.0 }, 1.2 },   // reversal, saturated
    { { 6.0, -6.0 }, 3.0 },    // spin: phi wraps several times
    { { -1.0, 4.0 }, 2.0 },    // reverse arc the other way
    { { 0.0, 0.0 }, 1.5 },     // coast to rest
  };
  constexpr double kComOffsets[] = { -0.02, 0.03 };  // d behind and ahead of the axle [m]
  for (const double dt : { kNodeStep, kLongStep })
  {
    for (const double com_offset : kComOffsets)
    {
      ModelParams params = defaultParams<ModelParams>();
      params.com_offset = com_offset;
      DiffDriveModel model(params);
      ASSERT_TRUE(model.setPose(0.3, -0.2, 3.0));
      long compared = 0;
      for (const Segment& segment : kProfile)
      {
        ASSERT_TRUE(model.setWheelReferences(segment.reference));
        for (long i = 0; i < std::lround(segment.duration / dt); ++i, ++compared)
        {
          const DiffDriveModel::Vector generic = DiffDriveModel::toVector(diffbot_testing::genericRk4Step(model, dt));
          const DiffDriveModel::Vector textbook = DiffDriveModel::toVector(diffbot_testing::previousStep(model, dt));
          ASSERT_TRUE(model.step(dt));
          const DiffDriveModel::Vector got = DiffDriveModel::toVector(model.state());
          for (int k = 0; k < got.size(); ++k)
          {
            const double bound = kRoundingPerStep * std::max(1.0, std::abs(textbook[k]));
            // phi near +-pi may wrap on either side of the cut.
            const double wrap = k == 2 ? 2.0 * M_PI * std::round((got[k] - textbook[k]) / (2.0 * M_PI)) : 0.0;
            ASSERT_NEAR(got[k] - wrap, textbook[k], bound) << "component " << k << ", dt " << dt << ", step " << compared;
            ASSERT_NEAR(got[k] - wrap, generic[k], bound) << "component " << k << ", dt " << dt << ", step " << compared;
          }
        }
      }
      EXPECT_GT(std::abs(model.state().theta_r - model.state().theta_l), 2.0 * M_PI) << "the spin did not wrap phi";
    }
  }
}

// ---- integrator order -----------------------------------------------------------------------------

TEST(DiffDriveModel, Rk4IsFourthOrderInTheUnsaturatedRegime)
{
  // Small references keep |K_in (omega_ref - omega)| < F_max (checked below), so the right-hand side
  // is smooth and RK4 shows its order: error(h) / error(h / 10) ~ 10^4.
  const ModelParams p = defaultParams<ModelParams>();
  constexpr double kRight = 0.5;  // [rad/s], K_in * 0.5 = 1.0 N < F_max
  constexpr double kLeft = 0.2;   // [rad/s]
  constexpr double kDuration = 0.2;    // [s], ~20 time constants: the whole transient
  constexpr double kCoarse = 4e-3;     // h [s]
  constexpr double kRefinement = 10.0; // h / h_fine [-]
  constexpr double kReferenceDivisor = 1000.0;  // h / h_reference [-]
  constexpr double kMinOrder = 3.5;
  constexpr double kMaxOrder = 4.5;

  auto solve = [&](double dt, double* max_force) {
    DiffDriveModel model(p);
    EXPECT_TRUE(model.setWheelReferences({ kRight, kLeft }));
    const long steps = std::lround(kDuration / dt);
    for (long i = 0; i < steps; ++i)
    {
      if (max_force != nullptr)
      {
        const WheelSpeeds f = model.tractionForces();
        *max_force = std::max({ *max_force, std::abs(f.right), std::abs(f.left) });
      }
      model.step(dt);
    }
    return DiffDriveModel::toVector(model.state());
  };
  double max_force = 0.0;
  const DiffDriveModel::Vector reference = solve(kCoarse / kReferenceDivisor, &max_force);
  ASSERT_LT(max_force, p.max_traction_force) << "not in the unsaturated regime";
  const double coarse_error = maxAbsDiff(solve(kCoarse, nullptr), reference);
  const double fine_error = maxAbsDiff(solve(kCoarse / kRefinement, nullptr), reference);
  const double order = std::log10(coarse_error / fine_error) / std::log10(kRefinement);
  std::printf("[ INFO     ] RK4 order: error(h = %g s) = %.3e, error(h/10) = %.3e, ratio %.3e, order %.3f\n",
              kCoarse, coarse_error, fine_error, coarse_error / fine_error, order);
  EXPECT_GT(order, kMinOrder);
  EXPECT_LT(order, kMaxOrder);
}

TEST(Rk4Step, IsExactForACubic)
{
  // x' = 3 t^2 written autonomously as [x, t]' = [3 t^2, 1]: RK4 (Simpson) integrates cubics exactly.
  using Vec2 = Eigen::Vector2d;
  const auto f = [](const Vec2& s) { return Vec2(3.0 * s[1] * s[1], 1.0); };
  constexpr double kStart = 0.5;  // [s]
  constexpr double kStep = 0.25;  // [s]
  constexpr double kTol = 1e-15;  // [-]
  const Vec2 end = rk4Step(f, Vec2(std::pow(kStart, 3), kStart), kStep);
  EXPECT_NEAR(end[0], std::pow(kStart + kStep, 3), kTol);
  EXPECT_NEAR(end[1], kStart + kStep, kTol);
}

// ---- pose accuracy at the node's step -----------------------------------------------------------

TEST(DiffDriveModel, PoseAccuracyOverA10sProfileAtTheNodeStep)
{
  // Piecewise-constant references switching at whole milliseconds, so that the switch times fall on
  // step boundaries both at 1 ms and at the fine reference steps. Saturating and gentle segments.
  struct Segment
  {
    long end_ms;   // segment end [ms]
    double right;  // [rad/s]
    double left;   // [rad/s]
  };
  const std::vector<Segment> profile = {
    { 1500, 6.0, 6.0 },    // full-speed start, saturated
    { 3000, 6.0, 3.0 },    // curve left, left wheel saturated braking
    { 4000, -4.0, 4.0 },   // turn in place clockwise, saturated
    { 6000, 0.5, 0.8 },    // gentle, unsaturated after the transient
    { 7500, -6.0, -5.0 },  // reverse, saturated
    { 9000, 3.0, -1.0 },   // arc while spinning
    { 10000, 0.0, 0.0 },   // brake to rest
  };
  constexpr double kMs = 1e-3;                // [s]
  constexpr int kReferenceSubsteps = 100;     // 10 us steps
  constexpr int kCheckSubsteps = 50;          // 20 us steps, to show the reference converged
  constexpr double kPositionTol = 1e-4;       // 0.1 mm [m]
  constexpr double kHeadingTol = 1e-4;        // [rad], 0.1 mm at a 1 m lever arm
  constexpr double kReferenceConvergedTol = 1e-9;  // [m], the reference's own error must be negligible

  auto simulate = [&](int substeps) {
    DiffDriveModel model(defaultParams<ModelParams>());
    const double dt = kMs / substeps;
    long ms = 0;
    for (const Segment& seg : profile)
    {
      EXPECT_TRUE(model.setWheelReferences({ seg.right, seg.left }));
      for (; ms < seg.end_ms; ++ms)
      {
        for (int k = 0; k < substeps; ++k)
        {
          model.step(dt);
        }
      }
    }
    return model.state();
  };
  const ModelState node = simulate(1);
  const ModelState reference = simulate(kReferenceSubsteps);
  const ModelState check = simulate(kCheckSubsteps);

  const double position_error = std::hypot(node.x - reference.x, node.y - reference.y);
  const double heading_error = std::abs(wrapAngle(node.phi - reference.phi));
  const double reference_spread = std::hypot(check.x - reference.x, check.y - reference.y);
  std::printf("[ INFO     ] 10 s profile, 1 ms vs 10 us: position error %.3e m, heading error %.3e rad "
              "(10 us vs 20 us: %.3e m); final pose (%.4f m, %.4f m, %.4f rad)\n",
              position_error, heading_error, reference_spread, reference.x, reference.y, reference.phi);
  EXPECT_LT(reference_spread, kReferenceConvergedTol);
  EXPECT_LT(position_error, kPositionTol);
  EXPECT_LT(heading_error, kHeadingTol);
  EXPECT_GT(std::hypot(reference.x, reference.y), 0.1);  // the profile really went somewhere [m]
}

}  // namespace
}  // namespace diffbot_sim
