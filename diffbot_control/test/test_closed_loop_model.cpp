// The posture law sampled at control_rate driving the dynamic model of diffbot_sim (eq 1-16):
// the paper's four-point experiment without ROS, with the default robot (diffbot.yaml) and gains
// (posture_controller.yaml).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "diffbot_control/controller_params.h"
#include "diffbot_control/posture_law.h"
#include "diffbot_sim/diff_drive_model.h"
#include "diffbot_sim/robot_file.h"
#include "shipped_config.h"

namespace diffbot_control
{
namespace
{

// The default controller settings, read from posture_controller.yaml and diffbot.yaml.
ControllerParams defaultController()
{
  return diffbot_testing::shippedConfig().controller;
}

/// The default robot and the simulator's physics step, read from diffbot.yaml.
struct ShippedRobot
{
  std::string error;               ///< empty when every key was read and is valid
  diffbot_sim::ModelParams robot;  ///< the physical keys (paper section II)
  double physics_rate = 0.0;       ///< simulator integration rate [Hz]
};

const ShippedRobot& shippedRobot()
{
  static const ShippedRobot shipped = [] {
    ShippedRobot s;
    diffbot_sim::RobotFile file;
    s.error = diffbot_sim::loadRobotFile(diffbot_testing::shippedYamlPath(), file);
    if (s.error.empty())
    {
      s.robot = file.params;
      diffbot_msgs::ParamReader reader(file.keys);
      reader.readDouble("physics_rate", s.physics_rate);
      s.error = reader.error();
    }
    if (s.error.empty() && !(s.physics_rate > 0.0))
    {
      s.error = "physics_rate must be a finite number > 0";
    }
    return s;
  }();
  return shipped;
}

diffbot_sim::ModelParams defaultRobot()
{
  return shippedRobot().robot;
}

/// Fails the whole test binary when the robot file cannot be read.
class ShippedRobotEnvironment : public ::testing::Environment
{
public:
  void SetUp() override { ASSERT_EQ(shippedRobot().error, "") << "the default robot is needed"; }
};

constexpr double kReachDeadline = 10.0;  // "within seconds": each point reached before this [s]
constexpr double kHoldTime = 2.0;        // time the robot is watched after reaching [s]
constexpr double kHoldDrift = 1.0e-3;    // largest drift while holding with zero commands [m]
// At the end of the hold the robot is at rest: |v| and |omega| below these [m/s], [rad/s]. The
// model has no friction, so a robot still moving at the end of the hold would be moving for ever.
constexpr double kRestSpeed = 1.0e-6;
constexpr double kRestRate = 1.0e-5;
// The time to reach each goal is within this of its expected value [s] (2.5 control periods): the
// four-point experiment in lockstep (the same law at control_rate on the same model, through ROS:
// scenario_four_points) takes kExpectedTimeAD for A and D and kExpectedTimeBC for B and C at the
// shipped gains. Changing the gains in diffbot.yaml changes both: update both tests.
constexpr double kReachTimeTolerance = 0.05;
constexpr double kExpectedTimeAD = 5.56;  // [s]
constexpr double kExpectedTimeBC = 3.30;  // [s]
// The robot drives backwards when v is below minus this [m/s]: more than the ~0.1 mm/s reverse
// drift that the centre-of-mass offset causes when a forward start turns, far less than the
// ~35 mm/s at which A and D back up.
constexpr double kReverseSpeed = 0.01;

struct RunResult
{
  bool reached = false;
  double time = 0.0;             // time to reach [s]
  double first_v = 0.0;          // first commanded v [m/s]
  double min_v = 0.0;            // lowest v of the robot (the model's state) until reached [m/s]
  PostureErrors final_errors;    // errors when reached
  double drift = 0.0;            // movement while holding [m]
  double hold_max_rho = 0.0;     // largest rho while holding [m]
  double hold_max_yaw = 0.0;     // largest |yaw error| while holding [rad]
  PostureErrors rest_errors;     // errors at the end of the hold
  diffbot_sim::BodyVelocity rest_velocity;  // v [m/s], omega [rad/s] at the end of the hold
};

RunResult runToGoal(const Pose2D& goal, const ControllerParams& c)
{
  diffbot_sim::DiffDriveModel model(defaultRobot());
  const PostureLaw law(c.gains);
  const double physics_step = 1.0 / shippedRobot().physics_rate;  // [s]
  const int steps_per_control = static_cast<int>(std::lround(1.0 / (c.control_rate * physics_step)));
  RunResult result;
  double t = 0.0;
  bool first = true;
  while (t < kReachDeadline)
  {
    const diffbot_sim::ModelState& s = model.state();
    const PostureErrors e = postureErrors({ s.x, s.y, s.phi }, goal);
    if (goalReached({ s.x, s.y, s.phi }, { s.v, s.omega }, goal, c.xy_tolerance, c.yaw_tolerance, c.stopping_time))
    {
      result.reached = true;
      result.time = t;
      result.final_errors = e;
      break;
    }
    const WheelCommand w = limitVelocity(law.command(e), c.wheel_radius, c.wheel_separation, c.limits);
    if (first)
    {
      result.first_v = w.body.v;
      first = false;
    }
    model.setWheelReferences(w.wheels);
    for (int i = 0; i < steps_per_control; ++i)
    {
      model.step(physics_step);
      result.min_v = std::min(result.min_v, model.state().v);
    }
    t += steps_per_control * physics_step;
  }
  if (result.reached)
  {
    // Keep simulating after the verdict, as the node does: it holds with zero commands.
    const double x0 = model.state().x;
    const double y0 = model.state().y;
    model.setWheelReferences({ 0.0, 0.0 });
    for (int i = 0; i < static_cast<int>(std::lround(kHoldTime / physics_step)); ++i)
    {
      model.step(physics_step);
      const diffbot_sim::ModelState& s = model.state();
      const PostureErrors e = postureErrors({ s.x, s.y, s.phi }, goal);
      result.hold_max_rho = std::max(result.hold_max_rho, e.rho);
      result.hold_max_yaw = std::max(result.hold_max_yaw, std::abs(e.yaw_error));
    }
    const diffbot_sim::ModelState& rest = model.state();
    result.drift = std::hypot(rest.x - x0, rest.y - y0);
    result.rest_errors = postureErrors({ rest.x, rest.y, rest.phi }, goal);
    result.rest_velocity = { rest.v, rest.omega };
  }
  return result;
}

/// The robot stayed inside the tolerances through the hold and ended it at rest, at the goal.
void expectHeldAtRest(const RunResult& r, const ControllerParams& c, const std::string& name)
{
  EXPECT_LT(r.hold_max_rho, c.xy_tolerance) << name << ": left the position tolerance after the verdict";
  EXPECT_LT(r.hold_max_yaw, c.yaw_tolerance) << name << ": left the yaw tolerance after the verdict";
  EXPECT_LT(r.drift, kHoldDrift) << name;
  EXPECT_LT(std::abs(r.rest_velocity.v), kRestSpeed) << name << ": not at rest after the hold";
  EXPECT_LT(std::abs(r.rest_velocity.omega), kRestRate) << name << ": not at rest after the hold";
  EXPECT_LT(r.rest_errors.rho, c.xy_tolerance) << name;
  EXPECT_LT(std::abs(r.rest_errors.yaw_error), c.yaw_tolerance) << name;
}

struct Point
{
  const char* name;
  double x;
  double y;
  double expected_time;  // time to reach at the shipped gains [s]
};

const Point kPaperPoints[] = { { "A", -0.1, 0.1, kExpectedTimeAD },
                               { "B", 0.1, 0.1, kExpectedTimeBC },
                               { "C", 0.1, -0.1, kExpectedTimeBC },
                               { "D", -0.1, -0.1, kExpectedTimeAD } };

TEST(ClosedLoopModel, DefaultGainsReachTheFourPointsWithinSeconds)
{
  const ControllerParams c = defaultController();
  ASSERT_TRUE(c.validate().empty());
  for (const Point& p : kPaperPoints)
  {
    const RunResult r = runToGoal({ p.x, p.y, 0.0 }, c);
    std::printf("point %s: reached %d after %.3f s, first v %.4f m/s, min v %.4f m/s, rho %.4f m, yaw error %.4f "
                "rad, drift %.2g m, at rest v %.2g m/s omega %.2g rad/s\n",
                p.name, r.reached, r.time, r.first_v, r.min_v, r.final_errors.rho, r.final_errors.yaw_error,
                r.drift, r.rest_velocity.v, r.rest_velocity.omega);
    ASSERT_TRUE(r.reached) << p.name << " not reached within " << kReachDeadline << " s";
    EXPECT_NEAR(r.time, p.expected_time, kReachTimeTolerance) << p.name;
    expectHeldAtRest(r, c, p.name);
    // A and D lie behind the robot (alpha(0) = +-3pi/4): it backs up (seed, Fig. 7-8); B and C
    // lie ahead and are reached driving forward.
    if (p.x < 0.0)
    {
      EXPECT_LT(r.min_v, -kReverseSpeed) << p.name << " never drove backwards";
    }
    else
    {
      EXPECT_GT(r.min_v, -kReverseSpeed) << p.name << " drove backwards";
    }
  }
}

TEST(ClosedLoopModel, FasterGainsStillStopInsideTheTolerances)
{
  // Higher gains than the shipped ones arrive turning faster; the reached test waits until the
  // robot would stop inside.
  const PostureGains base = defaultController().gains;
  for (const PostureGains& gains :
       { PostureGains{ 1.5 * base.k1, base.k2, base.k3 }, PostureGains{ 1.5 * base.k1, 1.5 * base.k2, base.k3 } })
  {
    ControllerParams c = defaultController();
    c.gains = gains;
    for (const Point& p : kPaperPoints)
    {
      const RunResult r = runToGoal({ p.x, p.y, 0.0 }, c);
      std::printf("K1 %.1f K2 %.1f K3 %.1f point %s: reached %d after %.3f s, at rest rho %.4f m, yaw error %.4f "
                  "rad\n",
                  gains.k1, gains.k2, gains.k3, p.name, r.reached, r.time, r.rest_errors.rho, r.rest_errors.yaw_error);
      ASSERT_TRUE(r.reached) << p.name;
      // Faster than at the shipped gains (the same path, traced faster until the wheel-speed limit).
      EXPECT_LT(r.time, p.expected_time + kReachTimeTolerance) << p.name;
      expectHeldAtRest(r, c, p.name);
    }
  }
}

TEST(ClosedLoopModel, PointAStartsInReverse)
{
  const RunResult r = runToGoal({ -0.1, 0.1, 0.0 }, defaultController());
  EXPECT_LT(r.first_v, 0.0);
  EXPECT_LT(r.min_v, -kReverseSpeed);
  EXPECT_TRUE(r.reached);
}

TEST(ClosedLoopModel, GoalWithOrientationIsReached)
{
  const ControllerParams c = defaultController();
  const RunResult r = runToGoal({ 0.2, -0.1, 2.0 }, c);
  ASSERT_TRUE(r.reached);
  expectHeldAtRest(r, c, "(0.2, -0.1, 2.0)");
}

}  // namespace
}  // namespace diffbot_control

int main(int argc, char** argv)
{
  return diffbot_testing::runTestsWithShippedConfig(argc, argv, { new diffbot_control::ShippedRobotEnvironment });
}
