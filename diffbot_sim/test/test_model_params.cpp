// Unit tests of ModelParams (validation, eq 10-11, the effective mass and inertia of eq 14-15),
// the wheel/body conversions (eq 2-4) and wrapAngle.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "diffbot_testing/default_params.h"
#include "diffbot_sim/diff_drive_model.h"
#include "diffbot_sim/model_params.h"

namespace diffbot_sim
{
namespace
{
using diffbot_testing::defaultParams;

/// Hand-computed quantities are compared to this relative tolerance (a few ulps of rounding) [-].
constexpr double kRelTol = 1e-12;
/// A bad value that is negative [unit of the key].
constexpr double kNegative = -0.5;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

bool contains(const std::string& text, const std::string& part)
{
  return text.find(part) != std::string::npos;
}

TEST(ModelParams, TheKeyTableNamesEveryFieldOnce)
{
  const std::vector<ModelParamKey>& keys = modelParamKeys();
  // ModelParams holds only its doubles: one key per double, no field twice.
  EXPECT_EQ(keys.size() * sizeof(double), sizeof(ModelParams));
  std::set<std::string> names;
  ModelParams marked;
  for (size_t i = 0; i < keys.size(); ++i)
  {
    names.insert(keys[i].name);
    marked.*keys[i].member = static_cast<double>(i + 1);
  }
  EXPECT_EQ(names.size(), keys.size());
  for (size_t i = 0; i < keys.size(); ++i)
  {
    EXPECT_EQ(marked.*keys[i].member, static_cast<double>(i + 1)) << keys[i].name << " shares its field";
  }
  EXPECT_STREQ(keys.front().name, "wheel_radius");
  EXPECT_EQ(keys.front().member, &ModelParams::wheel_radius);
}

TEST(ModelParams, DefaultsAreValid)
{
  EXPECT_EQ(defaultParams<ModelParams>().validate(), "");
  EXPECT_NO_THROW(DiffDriveModel{ defaultParams<ModelParams>() });
}

TEST(ModelParams, DefaultConstructedIsInvalid)
{
  // All zero: the first key is reported.
  EXPECT_TRUE(contains(ModelParams{}.validate(), "'wheel_radius'"));
}

TEST(ModelParams, EachPositiveKeyRefusesZeroNegativeAndNonFinite)
{
  struct Bad
  {
    double value;
    const char* printed;  // how the message must show the value
  };
  const std::vector<Bad> bad_values = { { 0.0, "= 0 " }, { kNegative, "= -0.5 " }, { kNaN, "nan" }, { kInf, "inf" } };
  for (const ModelParamKey& key : modelParamKeys())
  {
    if (key.member == &ModelParams::com_offset)
    {
      continue;  // any finite value: ComOffsetMustBeFiniteButMayBeNegativeOrZero
    }
    for (const Bad& bad : bad_values)
    {
      ModelParams p = defaultParams<ModelParams>();
      p.*key.member = bad.value;
      const std::string error = p.validate();
      SCOPED_TRACE(std::string(key.name) + " = " + bad.printed + ": \"" + error + "\"");
      // Quoted, so that 'wheel_inertia' does not match 'wheel_inertia_diameter'.
      EXPECT_TRUE(contains(error, std::string("'") + key.name + "'"));
      EXPECT_TRUE(contains(error, bad.printed));
      EXPECT_THROW(DiffDriveModel{ p }, std::invalid_argument);
    }
  }
}

TEST(ModelParams, ComOffsetMustBeFiniteButMayBeNegativeOrZero)
{
  ModelParams p = defaultParams<ModelParams>();
  p.com_offset = kNaN;
  EXPECT_TRUE(contains(p.validate(), "'com_offset'"));
  EXPECT_TRUE(contains(p.validate(), "nan"));
  EXPECT_THROW(DiffDriveModel{ p }, std::invalid_argument);
  p.com_offset = -kInf;
  EXPECT_TRUE(contains(p.validate(), "'com_offset'"));
  p.com_offset = kNegative;  // CoM behind the axle: legal
  EXPECT_EQ(p.validate(), "");
  p.com_offset = 0.0;
  EXPECT_EQ(p.validate(), "");
}

TEST(ModelParams, ConstructorErrorNamesTheKey)
{
  ModelParams p = defaultParams<ModelParams>();
  p.wheel_separation = 0.0;
  try
  {
    DiffDriveModel model(p);
    FAIL() << "no exception for wheel_separation = 0";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_TRUE(contains(e.what(), "'wheel_separation'")) << e.what();
  }
}

TEST(ModelParams, MassAndInertiaOfTheDefaultsByHand)
{
  const ModelParams p = defaultParams<ModelParams>();
  // eq 10: m = m_c + 2 m_w = 0.85 + 2 * 0.075
  constexpr double kMass = 1.0;  // [kg]
  // eq 11: J = m_c d^2 + m_w L^2 / 2 + J_c + 2 J_m
  //          = 0.85 * 0.02^2 + 0.075 * 0.16^2 / 2 + 0.003593 + 2 * 2.31e-5
  //          = 3.4e-4 + 9.6e-4 + 3.593e-3 + 4.62e-5
  constexpr double kInertia = 0.0049392;  // [kg m^2]
  // eq 14: m + 2 J_w / r^2 = 1 + 2e-4 / 0.033^2 = 1 + 2e-4 / 1.089e-3
  constexpr double kEffectiveMass = 1.0 + 2.0e-4 / 1.089e-3;  // [kg] (1.18365...)
  // eq 15: J + L^2 J_w / (2 r^2) = 0.0049392 + 0.0256 * 1e-4 / 2.178e-3
  constexpr double kEffectiveInertia = 0.0049392 + 2.56e-6 / 2.178e-3;  // [kg m^2] (6.1146e-3)
  // 2 F_max / m = 2 * 1.5 / 1.0, the figure quoted in diffbot.yaml
  constexpr double kMaxAcceleration = 3.0;  // [m/s^2]

  EXPECT_NEAR(p.totalMass(), kMass, kRelTol * kMass);
  EXPECT_NEAR(p.totalInertia(), kInertia, kRelTol * kInertia);
  EXPECT_NEAR(p.effectiveMass(), kEffectiveMass, kRelTol * kEffectiveMass);
  EXPECT_NEAR(p.effectiveInertia(), kEffectiveInertia, kRelTol * kEffectiveInertia);
  EXPECT_NEAR(p.maxLinearAcceleration(), kMaxAcceleration, kRelTol * kMaxAcceleration);
}

TEST(ModelParams, FormulasFollowTheParameters)
{
  // Non-default values, so that each term of eq 10-11 is seen with its own weight.
  ModelParams p = defaultParams<ModelParams>();
  p.chassis_mass = 2.0;
  p.wheel_mass = 0.3;
  p.com_offset = 0.1;
  p.wheel_separation = 0.5;
  p.chassis_inertia = 0.07;
  p.wheel_inertia_diameter = 0.002;
  p.wheel_inertia = 0.004;
  p.wheel_radius = 0.1;
  p.max_traction_force = 5.0;
  constexpr double kMass = 2.0 + 2.0 * 0.3;                                         // [kg]
  constexpr double kInertia = 2.0 * 0.01 + 0.3 * 0.25 / 2.0 + 0.07 + 2.0 * 0.002;  // [kg m^2]
  constexpr double kEffectiveMass = kMass + 2.0 * 0.004 / 0.01;                     // [kg]
  constexpr double kEffectiveInertia = kInertia + 0.25 * 0.004 / (2.0 * 0.01);     // [kg m^2]
  constexpr double kMaxAcceleration = 2.0 * 5.0 / kMass;                            // [m/s^2]
  EXPECT_NEAR(p.totalMass(), kMass, kRelTol * kMass);
  EXPECT_NEAR(p.totalInertia(), kInertia, kRelTol * kInertia);
  EXPECT_NEAR(p.effectiveMass(), kEffectiveMass, kRelTol * kEffectiveMass);
  EXPECT_NEAR(p.effectiveInertia(), kEffectiveInertia, kRelTol * kEffectiveInertia);
  EXPECT_NEAR(p.maxLinearAcceleration(), kMaxAcceleration, kRelTol * kMaxAcceleration);
}

TEST(WheelConversions, Eq2To4AreInverses)
{
  const ModelParams p = defaultParams<ModelParams>();
  constexpr double kV = 0.12;      // [m/s]
  constexpr double kOmega = -0.7;  // [rad/s]
  const WheelSpeeds w = wheelSpeedsFromBody({ kV, kOmega }, p.wheel_radius, p.wheel_separation);
  // eq 2-3 by hand: omega_R/L = (v +- omega L / 2) / r
  EXPECT_NEAR(w.right, (kV + kOmega * p.wheel_separation / 2.0) / p.wheel_radius, kRelTol * std::abs(w.right));
  EXPECT_NEAR(w.left, (kV - kOmega * p.wheel_separation / 2.0) / p.wheel_radius, kRelTol * std::abs(w.left));
  const BodyVelocity b = bodyFromWheelSpeeds(w, p.wheel_radius, p.wheel_separation);
  EXPECT_NEAR(b.v, kV, kRelTol * std::abs(kV));
  EXPECT_NEAR(b.omega, kOmega, kRelTol * std::abs(kOmega));
}

TEST(WrapAngle, MinusPiMapsToPi)
{
  EXPECT_EQ(wrapAngle(-M_PI), M_PI);
  EXPECT_EQ(wrapAngle(M_PI), M_PI);
  EXPECT_EQ(wrapAngle(3.0 * M_PI), M_PI);
  EXPECT_EQ(wrapAngle(-3.0 * M_PI), M_PI);
  EXPECT_EQ(wrapAngle(0.0), 0.0);
  // Just inside the open end stays where it is.
  const double just_above_minus_pi = std::nextafter(-M_PI, 0.0);
  EXPECT_EQ(wrapAngle(just_above_minus_pi), just_above_minus_pi);
}

TEST(WrapAngle, SmallMultiplesAreExact)
{
  constexpr double kAngle = 1.0;  // [rad]
  // remainder() is exact, so k 2pi + a comes back to a up to the rounding of k 2pi + a itself.
  constexpr double kExactTol = 1e-14;  // [rad]
  for (int k = -5; k <= 5; ++k)
  {
    EXPECT_NEAR(wrapAngle(kAngle + 2.0 * M_PI * k), kAngle, kExactTol) << "k = " << k;
  }
  EXPECT_NEAR(wrapAngle(1.5 * M_PI), -0.5 * M_PI, kExactTol);
  EXPECT_NEAR(wrapAngle(-1.5 * M_PI), 0.5 * M_PI, kExactTol);
}

TEST(WrapAngle, LargeValuesLandInRangeOnTheSameDirection)
{
  // For |a| ~ 1e6 the double 2pi differs from 2pi by 2.4e-16 per turn, ~1.6e5 turns: ~4e-11 rad.
  constexpr double kLargeTol = 1e-9;  // [rad]
  const std::vector<double> angles = { 1e3, -1e3, 1e6, -1e6, 12345.678, 1e6 + M_PI };
  for (double a : angles)
  {
    const double w = wrapAngle(a);
    EXPECT_GT(w, -M_PI) << a;
    EXPECT_LE(w, M_PI) << a;
    EXPECT_NEAR(std::cos(w), std::cos(a), kLargeTol) << a;
    EXPECT_NEAR(std::sin(w), std::sin(a), kLargeTol) << a;
  }
  // Very large: only the range can be promised.
  for (double a : { 1e15, -1e15, 1e300 })
  {
    const double w = wrapAngle(a);
    EXPECT_GT(w, -M_PI) << a;
    EXPECT_LE(w, M_PI) << a;
  }
}

TEST(WrapAngle, RangeIsExactlyHalfOpen)
{
  // A dense sweep over several turns, including the exact boundaries of every turn.
  constexpr int kSamples = 20001;
  constexpr double kSweep = 20.0 * M_PI;  // [rad]
  for (int i = 0; i < kSamples; ++i)
  {
    const double a = -kSweep / 2.0 + kSweep * i / (kSamples - 1);
    const double w = wrapAngle(a);
    ASSERT_GT(w, -M_PI) << a;
    ASSERT_LE(w, M_PI) << a;
  }
  for (int k = -10; k <= 10; ++k)
  {
    const double boundary = M_PI + 2.0 * M_PI * k;
    const double w = wrapAngle(boundary);
    ASSERT_GT(w, -M_PI) << boundary;
    ASSERT_LE(w, M_PI) << boundary;
  }
}

TEST(WrapAngle, NonFinitePassesThrough)
{
  EXPECT_TRUE(std::isnan(wrapAngle(kNaN)));
  EXPECT_EQ(wrapAngle(kInf), kInf);
}

}  // namespace
}  // namespace diffbot_sim
