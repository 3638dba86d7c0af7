// The posture law sampled at control_rate driving the dynamic model of diffbot_sim (eq 1-16):
// the paper's four-point experiment without ROS, with the default robot and gains.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "diffbot_control/controller_params.h"
#include "diffbot_control/posture_law.h"
#include "diffbot_sim/diff_drive_model.h"

namespace diffbot_control
{
namespace
{

// Mirror of diffbot_bringup/config/diffbot.yaml (the default robot, TurtleBot3-Burger-like).
diffbot_sim::ModelParams defaultRobot()
{
  diffbot_sim::ModelParams p;
  p.wheel_radius = 0.033;
  p.wheel_separation = 0.160;
  p.chassis_mass = 0.85;
  p.wheel_mass = 0.075;
  p.chassis_inertia = 0.003593;
  p.wheel_inertia = 1.0e-4;
  p.wheel_inertia_diameter = 2.31e-5;
  p.com_offset = -0.02;
  p.wheel_loop_gain = 2.0;
  p.max_traction_force = 1.5;
  return p;
}

ControllerParams defaultController()
{
  ControllerParams c;  // the defaults of ControllerParams are the YAML's values
  c.gains = { 1.0, 3.0, 2.0 };
  return c;
}

constexpr double kPhysicsStep = 1.0e-3;  // physics_rate 1000 Hz [s]
constexpr double kReachDeadline = 10.0;  // "within seconds": each point reached before this [s]
constexpr double kHoldTime = 2.0;        // time the robot is watched after reaching [s]
constexpr double kHoldDrift = 1.0e-3;    // largest drift while holding with zero commands [m]

struct RunResult
{
  bool reached = false;
  double time = 0.0;             // time to reach [s]
  double first_v = 0.0;          // first non-zero commanded v [m/s]
  PostureErrors final_errors;    // errors when reached
  double drift = 0.0;            // movement while holding [m]
  PostureErrors rest_errors;     // errors once the robot has stopped
};

RunResult runToGoal(const Pose2D& goal, const ControllerParams& c)
{
  diffbot_sim::DiffDriveModel model(defaultRobot());
  const PostureLaw law(c.gains);
  const int steps_per_control = static_cast<int>(std::lround(1.0 / (c.control_rate * kPhysicsStep)));
  RunResult result;
  double t = 0.0;
  bool first = true;
  while (t < kReachDeadline)
  {
    const diffbot_sim::ModelState& s = model.state();
    const PostureErrors e = postureErrors({ s.x, s.y, s.phi }, goal);
    if (goalReached({ s.x, s.y, s.phi }, { s.v, s.omega }, goal, c.xy_tolerance, c.yaw_tolerance, kStoppingTime))
    {
      result.reached = true;
      result.time = t;
      result.final_errors = e;
      break;
    }
    const WheelCommand w = limitWheelSpeeds(law.command(e), c.wheel_radius, c.wheel_separation, c.max_wheel_speed);
    if (first)
    {
      result.first_v = w.body.v;
      first = false;
    }
    model.setWheelReferences(w.wheels);
    for (int i = 0; i < steps_per_control; ++i)
    {
      model.step(kPhysicsStep);
    }
    t += steps_per_control * kPhysicsStep;
  }
  if (result.reached)
  {
    const double x0 = model.state().x;
    const double y0 = model.state().y;
    model.setWheelReferences({ 0.0, 0.0 });
    for (int i = 0; i < static_cast<int>(kHoldTime / kPhysicsStep); ++i)
    {
      model.step(kPhysicsStep);
    }
    result.drift = std::hypot(model.state().x - x0, model.state().y - y0);
    const diffbot_sim::ModelState& rest = model.state();
    result.rest_errors = postureErrors({ rest.x, rest.y, rest.phi }, goal);
  }
  return result;
}

struct Point
{
  const char* name;
  double x;
  double y;
};

const Point kPaperPoints[] = { { "A", -0.1, 0.1 }, { "B", 0.1, 0.1 }, { "C", 0.1, -0.1 }, { "D", -0.1, -0.1 } };

TEST(ClosedLoopModel, DefaultGainsReachTheFourPointsWithinSeconds)
{
  const ControllerParams c = defaultController();
  ASSERT_TRUE(c.validate().empty());
  for (const Point& p : kPaperPoints)
  {
    const RunResult r = runToGoal({ p.x, p.y, 0.0 }, c);
    std::printf("point %s: reached %d after %.2f s, first v %.4f m/s, rho %.4f m, yaw error %.4f rad, drift %.2g m\n",
                p.name, r.reached, r.time, r.first_v, r.final_errors.rho, r.final_errors.yaw_error, r.drift);
    EXPECT_TRUE(r.reached) << p.name;
    EXPECT_LT(r.time, kReachDeadline) << p.name;
    EXPECT_LT(r.final_errors.rho, c.xy_tolerance) << p.name;
    EXPECT_LT(std::abs(r.final_errors.yaw_error), c.yaw_tolerance) << p.name;
    EXPECT_LT(r.drift, kHoldDrift) << p.name;
    EXPECT_LT(r.rest_errors.rho, c.xy_tolerance) << p.name;
    EXPECT_LT(std::abs(r.rest_errors.yaw_error), c.yaw_tolerance) << p.name;
  }
}

TEST(ClosedLoopModel, FasterGainsStillStopInsideTheTolerances)
{
  // Higher gains arrive turning faster; the reached test waits until the robot would stop inside.
  for (const PostureGains& gains : { PostureGains{ 2.0, 6.0, 2.0 }, PostureGains{ 3.0, 6.0, 2.0 } })
  {
    ControllerParams c = defaultController();
    c.gains = gains;
    for (const Point& p : kPaperPoints)
    {
      const RunResult r = runToGoal({ p.x, p.y, 0.0 }, c);
      std::printf("K1 %.0f K2 %.0f K3 %.0f point %s: reached %d after %.2f s, at rest rho %.4f m, yaw error %.4f rad\n",
                  gains.k1, gains.k2, gains.k3, p.name, r.reached, r.time, r.rest_errors.rho,
                  r.rest_errors.yaw_error);
      EXPECT_TRUE(r.reached) << p.name;
      EXPECT_LT(r.rest_errors.rho, c.xy_tolerance) << p.name;
      EXPECT_LT(std::abs(r.rest_errors.yaw_error), c.yaw_tolerance) << p.name;
    }
  }
}

TEST(ClosedLoopModel, PointAStartsInReverse)
{
  const RunResult r = runToGoal({ -0.1, 0.1, 0.0 }, defaultController());
  EXPECT_LT(r.first_v, 0.0);
  EXPECT_TRUE(r.reached);
}

TEST(ClosedLoopModel, GoalWithOrientationIsReached)
{
  const ControllerParams c = defaultController();
  const RunResult r = runToGoal({ 0.2, -0.1, 2.0 }, c);
  EXPECT_TRUE(r.reached);
  EXPECT_LT(std::abs(r.final_errors.yaw_error), c.yaw_tolerance);
}

}  // namespace
}  // namespace diffbot_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
