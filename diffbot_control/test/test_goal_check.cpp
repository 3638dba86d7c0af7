// Unit tests of the goal validation (finite fields, quaternion length, planarity).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "diffbot_control/goal_check.h"

namespace diffbot_control
{
namespace
{

constexpr double kExact = 1.0e-12;  // [rad], [m]

PoseInput yawPose(double x, double y, double yaw, double length = 1.0)
{
  PoseInput p;
  p.px = x;
  p.py = y;
  p.qz = length * std::sin(yaw / 2.0);
  p.qw = length * std::cos(yaw / 2.0);
  return p;
}

bool mentions(const std::string& text, const std::string& word)
{
  return text.find(word) != std::string::npos;
}

TEST(GoalCheck, PlanarGoalGivesPositionAndYaw)
{
  for (double yaw : { -3.0, -1.0, 0.0, 0.5, 2.0, M_PI })
  {
    const GoalCheck c = checkPlanarGoal(yawPose(0.1, -0.2, yaw));
    ASSERT_TRUE(c.valid) << c.error;
    EXPECT_TRUE(c.warning.empty());
    EXPECT_EQ(c.pose.x, 0.1);
    EXPECT_EQ(c.pose.y, -0.2);
    EXPECT_NEAR(std::remainder(c.pose.yaw - yaw, 2.0 * M_PI), 0.0, kExact);
  }
  // -q is the same rotation.
  PoseInput negated = yawPose(0.0, 0.0, 1.0);
  negated.qz = -negated.qz;
  negated.qw = -negated.qw;
  EXPECT_NEAR(checkPlanarGoal(negated).pose.yaw, 1.0, kExact);
}

TEST(GoalCheck, NonFiniteFieldsAreRefusedNamingTheField)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case
  {
    double PoseInput::*field;
    const char* name;
  };
  const Case cases[] = {
    { &PoseInput::px, "position.x" },    { &PoseInput::py, "position.y" },    { &PoseInput::pz, "position.z" },
    { &PoseInput::qx, "orientation.x" }, { &PoseInput::qy, "orientation.y" }, { &PoseInput::qz, "orientation.z" },
    { &PoseInput::qw, "orientation.w" },
  };
  for (const Case& c : cases)
  {
    for (double bad : { nan, inf, -inf })
    {
      PoseInput p = yawPose(0.1, 0.1, 0.0);
      p.*c.field = bad;
      const GoalCheck check = checkPlanarGoal(p, "target_pose.pose");
      EXPECT_FALSE(check.valid);
      EXPECT_TRUE(mentions(check.error, std::string("target_pose.pose.") + c.name)) << check.error;
      EXPECT_TRUE(mentions(check.error, "not finite")) << check.error;
    }
  }
}

TEST(GoalCheck, ZeroQuaternionIsRefused)
{
  PoseInput p = yawPose(0.1, 0.1, 0.0);
  p.qw = 0.0;
  const GoalCheck c = checkPlanarGoal(p);
  EXPECT_FALSE(c.valid);
  EXPECT_TRUE(mentions(c.error, "pose.orientation")) << c.error;
  EXPECT_TRUE(mentions(c.error, "zero length")) << c.error;
}

TEST(GoalCheck, NearlyUnitQuaternionIsNormalisedWithWarning)
{
  for (double length : { 0.995, 1.0099 })
  {
    const GoalCheck c = checkPlanarGoal(yawPose(0.0, 0.0, 0.8, length));
    ASSERT_TRUE(c.valid) << c.error;
    EXPECT_TRUE(mentions(c.warning, "normalised")) << c.warning;
    EXPECT_TRUE(mentions(c.warning, "orientation")) << c.warning;
    EXPECT_NEAR(c.pose.yaw, 0.8, kExact);
  }
  // Rounding-level deviations pass silently.
  const GoalCheck exact = checkPlanarGoal(yawPose(0.0, 0.0, 0.8, 1.0 + 1e-9));
  EXPECT_TRUE(exact.valid);
  EXPECT_TRUE(exact.warning.empty());
}

TEST(GoalCheck, QuaternionFarFromUnitIsRefused)
{
  for (double length : { 0.5, 0.98, 1.02, 2.0 })
  {
    const GoalCheck c = checkPlanarGoal(yawPose(0.0, 0.0, 0.8, length));
    EXPECT_FALSE(c.valid) << length;
    EXPECT_TRUE(mentions(c.error, "orientation has length")) << c.error;
  }
}

TEST(GoalCheck, TiltedQuaternionIsRefused)
{
  // Rotation of 0.2 rad about x: the robot would lie on its side.
  PoseInput p;
  p.qx = std::sin(0.1);
  p.qw = std::cos(0.1);
  const GoalCheck c = checkPlanarGoal(p);
  EXPECT_FALSE(c.valid);
  EXPECT_TRUE(mentions(c.error, "tilts")) << c.error;
  EXPECT_NEAR(quaternionTilt(p.qx, p.qy, p.qz, p.qw), 0.2, kExact);
  // Upside down: rotation of pi about y.
  PoseInput flipped;
  flipped.qy = 1.0;
  flipped.qw = 0.0;
  EXPECT_FALSE(checkPlanarGoal(flipped).valid);
  // A tilt below kMaxGoalTilt is accepted.
  PoseInput slight;
  slight.qx = std::sin(0.25 * kMaxGoalTilt);
  slight.qw = std::cos(0.25 * kMaxGoalTilt);
  EXPECT_TRUE(checkPlanarGoal(slight).valid);
}

}  // namespace
}  // namespace diffbot_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
