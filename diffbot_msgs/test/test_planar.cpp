// Unit tests of the shared planar helpers: the pose check of goals, odometry and initial poses
// (finite fields, quaternion length, planarity), the quaternion yaw, angle wrapping.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "diffbot_msgs/planar.h"

namespace diffbot_msgs
{
namespace planar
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

TEST(PlanarPose, PlanarGoalGivesPositionAndYaw)
{
  for (double yaw : { -3.0, -1.0, 0.0, 0.5, 2.0, M_PI })
  {
    const PoseCheck c = checkPlanarPose(yawPose(0.1, -0.2, yaw));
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
  EXPECT_NEAR(checkPlanarPose(negated).pose.yaw, 1.0, kExact);
}

TEST(PlanarPose, NonFiniteFieldsAreRefusedNamingTheField)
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
      const PoseCheck check = checkPlanarPose(p, "target_pose.pose");
      EXPECT_FALSE(check.valid);
      EXPECT_TRUE(mentions(check.error, std::string("target_pose.pose.") + c.name)) << check.error;
      EXPECT_TRUE(mentions(check.error, "not finite")) << check.error;
    }
  }
}

TEST(PlanarPose, ZeroQuaternionIsRefused)
{
  PoseInput p = yawPose(0.1, 0.1, 0.0);
  p.qw = 0.0;
  const PoseCheck c = checkPlanarPose(p);
  EXPECT_FALSE(c.valid);
  EXPECT_TRUE(mentions(c.error, "pose.orientation")) << c.error;
  EXPECT_TRUE(mentions(c.error, "zero length")) << c.error;
}

TEST(PlanarPose, NearlyUnitQuaternionIsNormalisedWithWarning)
{
  for (double length : { 0.995, 1.0099 })
  {
    const PoseCheck c = checkPlanarPose(yawPose(0.0, 0.0, 0.8, length));
    ASSERT_TRUE(c.valid) << c.error;
    EXPECT_TRUE(mentions(c.warning, "normalised")) << c.warning;
    EXPECT_TRUE(mentions(c.warning, "orientation")) << c.warning;
    EXPECT_NEAR(c.pose.yaw, 0.8, kExact);
  }
  // Rounding-level deviations pass silently.
  const PoseCheck exact = checkPlanarPose(yawPose(0.0, 0.0, 0.8, 1.0 + 1e-9));
  EXPECT_TRUE(exact.valid);
  EXPECT_TRUE(exact.warning.empty());
}

TEST(PlanarPose, QuaternionFarFromUnitIsRefused)
{
  for (double length : { 0.5, 0.98, 1.02, 2.0 })
  {
    const PoseCheck c = checkPlanarPose(yawPose(0.0, 0.0, 0.8, length));
    EXPECT_FALSE(c.valid) << length;
    EXPECT_TRUE(mentions(c.error, "orientation has length")) << c.error;
  }
}

TEST(PlanarPose, AnyNonZeroLengthIsNormalisedWithAWarningForGoals)
{
  // move_base takes {z: 0.5, w: 1} (length 1.118): so do goals.
  PoseInput p;
  p.qz = 0.5;
  p.qw = 1.0;
  const PoseCheck c = checkPlanarPose(p, "target_pose.pose", QuaternionLength::kAnyNonZero);
  ASSERT_TRUE(c.valid) << c.error;
  EXPECT_TRUE(mentions(c.warning, "target_pose.pose.orientation has length 1.118")) << c.warning;
  EXPECT_TRUE(mentions(c.warning, "normalised")) << c.warning;
  EXPECT_NEAR(c.pose.yaw, 2.0 * std::atan2(0.5, 1.0), kExact);
  for (double length : { 0.01, 0.5, 2.0, 1000.0 })
  {
    const PoseCheck scaled = checkPlanarPose(yawPose(0.0, 0.0, 0.8, length), "pose", QuaternionLength::kAnyNonZero);
    ASSERT_TRUE(scaled.valid) << length << ": " << scaled.error;
    EXPECT_NEAR(scaled.pose.yaw, 0.8, kExact) << length;
    EXPECT_FALSE(scaled.warning.empty()) << length;
  }
  // Still refused: zero length, NaN, a tilt.
  PoseInput zero;
  zero.qw = 0.0;
  EXPECT_FALSE(checkPlanarPose(zero, "pose", QuaternionLength::kAnyNonZero).valid);
  PoseInput nan = p;
  nan.qz = std::nan("");
  EXPECT_FALSE(checkPlanarPose(nan, "pose", QuaternionLength::kAnyNonZero).valid);
  PoseInput tilted;
  tilted.qx = 2.0 * std::sin(0.1);
  tilted.qw = 2.0 * std::cos(0.1);
  const PoseCheck t = checkPlanarPose(tilted, "pose", QuaternionLength::kAnyNonZero);
  EXPECT_FALSE(t.valid);
  EXPECT_TRUE(mentions(t.error, "tilts")) << t.error;
}

TEST(PlanarPose, TiltedQuaternionIsRefused)
{
  // Rotation of 0.2 rad about x: the robot would lie on its side.
  PoseInput p;
  p.qx = std::sin(0.1);
  p.qw = std::cos(0.1);
  const PoseCheck c = checkPlanarPose(p);
  EXPECT_FALSE(c.valid);
  EXPECT_TRUE(mentions(c.error, "tilts")) << c.error;
  EXPECT_NEAR(quaternionTilt(p.qx, p.qy), 0.2, kExact);
  // Upside down: rotation of pi about y.
  PoseInput flipped;
  flipped.qy = 1.0;
  flipped.qw = 0.0;
  EXPECT_FALSE(checkPlanarPose(flipped).valid);
  // A tilt below kMaxTilt is accepted.
  PoseInput slight;
  slight.qx = std::sin(0.25 * kMaxTilt);
  slight.qw = std::cos(0.25 * kMaxTilt);
  EXPECT_TRUE(checkPlanarPose(slight).valid);
}

TEST(PlanarPose, QuaternionYawOfBothSignsAndPi)
{
  for (const double yaw : { 0.0, 0.5, -1.2, 3.0, -3.0 })
  {
    EXPECT_NEAR(quaternionYaw(0.0, 0.0, std::sin(yaw / 2.0), std::cos(yaw / 2.0)), yaw, kExact) << yaw;
  }
  // q and -q are the same rotation; pi maps to +pi (range (-pi, pi]).
  EXPECT_NEAR(quaternionYaw(0.0, 0.0, -std::sin(0.5), -std::cos(0.5)), 1.0, kExact);
  EXPECT_NEAR(quaternionYaw(0.0, 0.0, 1.0, 0.0), M_PI, kExact);
}

TEST(PlanarPose, StripSlashRemovesOnlyALeadingSlash)
{
  EXPECT_EQ(stripSlash("/odom"), "odom");
  EXPECT_EQ(stripSlash("odom"), "odom");
  EXPECT_EQ(stripSlash("robot_1/odom"), "robot_1/odom");
  EXPECT_EQ(stripSlash(""), "");
}

}  // namespace
}  // namespace planar
}  // namespace diffbot_msgs

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
