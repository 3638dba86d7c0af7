// Unit tests of the posture law (eq 17-24) on the kinematic closed loop (eq 1).

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "diffbot_control/posture_law.h"
#include "shipped_config.h"

namespace diffbot_control
{
namespace
{

// The default robot and gains: read from posture_controller.yaml and diffbot.yaml (shipped_config.h).
const PostureGains& defaultGains()
{
  return diffbot_testing::shippedConfig().controller.gains;
}
double wheelRadius()  // r [m]
{
  return diffbot_testing::shippedConfig().controller.wheel_radius;
}
double wheelSeparation()  // L [m]
{
  return diffbot_testing::shippedConfig().controller.wheel_separation;
}
double maxWheelSpeed()  // [rad/s]
{
  return diffbot_testing::shippedConfig().controller.limits.max_wheel_speed;
}

constexpr double kStep = 5.0e-3;            // integration step of the kinematic closed loop [s]
constexpr double kHorizon = 30.0;           // longest simulated time per start pose [s]
// Largest increase of V allowed over one step (RK4 rounding; the steps that cross the switch of
// delta at +-pi are split at the switch, see stepAcrossSwitches) [same unit as V].
constexpr double kLyapunovTolerance = 1.0e-12;
// The run stops once V is below this: converged, and far below the controller's tolerances; further
// on, rounding of the coordinates (~1e-17 m) would dominate rho [same unit as V].
constexpr double kConvergedV = 1.0e-10;
// The run also stops once rho is below this fraction of the goal's distance from the origin: the
// coordinates (resolution ~1e-16 of their size) then resolve the bearing to the goal, delta, to
// ~1e-8 rad only and rounding, not the law, moves V. A goal at the origin has no such floor [-].
constexpr double kRelativeRhoFloor = 1.0e-8;
// A run stopped by the rho floor must have reduced V by at least this factor [-].
constexpr double kFloorReduction = 1.0e-4;
constexpr int kSwitchBisections = 40;       // bisections locating a switch inside a step [-]
constexpr double kReachedA = 1.0e-4;        // position [m] and yaw [rad] error at V < kConvergedV
constexpr double kExact = 1.0e-12;          // agreement of quantities that must be equal [m, rad]
// Agreement of the two integrated trajectories: rounding differs between the frames, and the
// difference grows where a step is split at the switch of delta [m, rad].
constexpr double kTrajectoryTolerance = 1.0e-6;

/// A kinematic closed loop: x' = v cos(phi), y' = v sin(phi), phi' = omega, with the law's (v, omega).
using Controller = std::function<BodyVelocity(const Pose2D& robot)>;

Pose2D derivative(const Pose2D& robot, const Controller& controller)
{
  const BodyVelocity body = controller(robot);
  return { body.v * std::cos(robot.yaw), body.v * std::sin(robot.yaw), body.omega };
}

Pose2D add(const Pose2D& a, const Pose2D& b, double scale)
{
  return { a.x + scale * b.x, a.y + scale * b.y, a.yaw + scale * b.yaw };
}

/// One RK4 step of the closed loop; the errors are recomputed from x, y, phi at every stage.
Pose2D rk4(const Pose2D& robot, const Controller& controller, double dt)
{
  const Pose2D k1 = derivative(robot, controller);
  const Pose2D k2 = derivative(add(robot, k1, 0.5 * dt), controller);
  const Pose2D k3 = derivative(add(robot, k2, 0.5 * dt), controller);
  const Pose2D k4 = derivative(add(robot, k3, dt), controller);
  return { robot.x + dt / 6.0 * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x),
           robot.y + dt / 6.0 * (k1.y + 2.0 * k2.y + 2.0 * k3.y + k4.y),
           robot.yaw + dt / 6.0 * (k1.yaw + 2.0 * k2.yaw + 2.0 * k3.yaw + k4.yaw) };
}

/// True when delta or alpha jumped between +pi and -pi (the law's switching line) between two poses.
bool wrapsBetween(const Pose2D& a, const Pose2D& b, const Pose2D& goal)
{
  const PostureErrors ea = postureErrors(a, goal);
  const PostureErrors eb = postureErrors(b, goal);
  return std::abs(ea.delta - eb.delta) > M_PI || std::abs(ea.alpha - eb.alpha) > M_PI;
}

/**
 * One step of the closed loop. omega jumps where delta wraps at +-pi (V is continuous there); an RK4
 * step whose stages straddle the jump mixes the two vector fields and is only first-order accurate,
 * so such a step is split at the switch (located by bisection) and the two sides are integrated apart.
 */
Pose2D stepAcrossSwitches(const Pose2D& robot, const Controller& controller, const Pose2D& goal, double dt,
                          int depth = 0)
{
  const Pose2D next = rk4(robot, controller, dt);
  if (depth > 4 || !wrapsBetween(robot, next, goal))
  {
    return next;
  }
  double lo = 0.0;
  double hi = dt;
  for (int i = 0; i < kSwitchBisections; ++i)
  {
    const double mid = 0.5 * (lo + hi);
    (wrapsBetween(robot, rk4(robot, controller, mid), goal) ? hi : lo) = mid;
  }
  const Pose2D before = rk4(robot, controller, lo);
  const Pose2D after = rk4(before, controller, hi - lo);  // straddles the switch for dt / 2^40
  return stepAcrossSwitches(after, controller, goal, dt - hi, depth + 1);
}

Controller unlimited(const PostureLaw& law, const Pose2D& goal)
{
  return [&law, goal](const Pose2D& robot) { return law.command(postureErrors(robot, goal)); };
}

Controller wheelLimited(const PostureLaw& law, const Pose2D& goal)
{
  return [&law, goal](const Pose2D& robot) {
    return limitWheelSpeeds(law.command(postureErrors(robot, goal)), wheelRadius(), wheelSeparation(),
                            maxWheelSpeed())
        .body;
  };
}

/// A start pose placed in the goal's frame: at distance and bearing from the goal, heading relative to psi.
Pose2D startAround(const Pose2D& goal, double distance, double bearing, double heading)
{
  const double bx = distance * std::cos(bearing);
  const double by = distance * std::sin(bearing);
  return { goal.x + std::cos(goal.yaw) * bx - std::sin(goal.yaw) * by,
           goal.y + std::sin(goal.yaw) * bx + std::cos(goal.yaw) * by, goal.yaw + heading };
}

std::vector<Pose2D> startGrid(const Pose2D& goal)
{
  std::vector<Pose2D> starts;
  // rho tiny (only around a goal at the origin: see kRelativeRhoFloor), small, the paper's scale, far.
  std::vector<double> distances = { 1.0e-3, 0.1, 1.0 };
  if (goal.x == 0.0 && goal.y == 0.0)
  {
    distances.push_back(1.0e-6);
  }
  for (double distance : distances)
  {
    for (int b = 0; b < 8; ++b)  // every quadrant and the axes
    {
      for (int h = -3; h <= 4; ++h)  // headings -3pi/4 ... pi
      {
        starts.push_back(startAround(goal, distance, b * M_PI / 4.0, h * M_PI / 4.0));
      }
    }
  }
  // The goal straight behind the robot: alpha = delta = pi.
  starts.push_back(startAround(goal, 0.2, 0.0, 0.0));
  // alpha just inside -pi and just inside +pi.
  starts.push_back(startAround(goal, 0.2, 0.0, 1.0e-9));
  starts.push_back(startAround(goal, 0.2, 0.0, -1.0e-9));
  // On the switching line delta = pi with a sideways heading.
  starts.push_back(startAround(goal, 0.3, 0.0, M_PI / 2.0));
  return starts;
}

std::string describe(const Pose2D& p)
{
  return "start (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.yaw) + ")";
}

/// Integrates the closed loop and checks that V never increases by more than kLyapunovTolerance.
void expectLyapunovDecrease(const PostureLaw& law, const Pose2D& goal, const Pose2D& start,
                            const Controller& controller)
{
  Pose2D robot = start;
  const double v_start = law.lyapunov(postureErrors(robot, goal));
  double v_previous = v_start;
  const int steps = static_cast<int>(kHorizon / kStep);
  const double rho_floor = kRelativeRhoFloor * std::max(std::abs(goal.x), std::abs(goal.y));
  double worst_increase = 0.0;
  for (int i = 0; i < steps && v_previous >= kConvergedV && postureErrors(robot, goal).rho >= rho_floor; ++i)
  {
    robot = stepAcrossSwitches(robot, controller, goal, kStep);
    const double v_now = law.lyapunov(postureErrors(robot, goal));
    worst_increase = std::max(worst_increase, v_now - v_previous);
    v_previous = v_now;
  }
  EXPECT_LE(worst_increase, kLyapunovTolerance) << describe(start);
  const bool converged = v_previous < kConvergedV ||
                         (postureErrors(robot, goal).rho < rho_floor && v_previous < kFloorReduction * v_start);
  EXPECT_TRUE(converged) << describe(start) << " did not converge within " << kHorizon << " s: V " << v_start
                         << " -> " << v_previous;
}

TEST(PostureErrors, PaperCaseA)
{
  const PostureErrors e = postureErrors({ 0.0, 0.0, 0.0 }, { -0.1, 0.1, 0.0 });
  EXPECT_NEAR(e.rho, std::sqrt(0.02), kExact);
  EXPECT_NEAR(e.delta, 3.0 * M_PI / 4.0, kExact);
  EXPECT_NEAR(e.alpha, 3.0 * M_PI / 4.0, kExact);
  EXPECT_NEAR(e.yaw_error, 0.0, kExact);
}

TEST(PostureErrors, AnglesWrappedToHalfOpenInterval)
{
  const Pose2D goal{ 0.3, -0.2, 2.5 };
  for (double yaw = -20.0; yaw <= 20.0; yaw += 0.37)
  {
    for (double bearing = -M_PI; bearing <= M_PI; bearing += 0.5)
    {
      const Pose2D robot{ goal.x + std::cos(bearing), goal.y + std::sin(bearing), yaw };
      const PostureErrors e = postureErrors(robot, goal);
      for (double angle : { e.alpha, e.delta, e.yaw_error })
      {
        EXPECT_GT(angle, -M_PI);
        EXPECT_LE(angle, M_PI);
      }
    }
  }
  // The goal straight behind: delta and alpha are +pi, never -pi.
  const PostureErrors behind = postureErrors({ 1.0, -0.0, 0.0 }, { 0.0, 0.0, 0.0 });
  EXPECT_DOUBLE_EQ(behind.delta, M_PI);
  EXPECT_DOUBLE_EQ(behind.alpha, M_PI);
}

TEST(PostureErrors, AtTheGoalPositionDeltaIsZero)
{
  const PostureErrors e = postureErrors({ 0.5, 0.5, 0.3 }, { 0.5, 0.5, -0.2 });
  EXPECT_EQ(e.rho, 0.0);
  EXPECT_EQ(e.delta, 0.0);
  EXPECT_NEAR(e.alpha, -0.5, kExact);
  EXPECT_NEAR(e.yaw_error, -0.5, kExact);
}

TEST(PostureLaw, CosSinOverAlphaLimitAndContinuity)
{
  EXPECT_EQ(cosSinOverAlpha(0.0), 1.0);
  for (double a : { kSmallAlpha * (1.0 - 1e-9), kSmallAlpha * (1.0 + 1e-9), -kSmallAlpha * (1.0 + 1e-9) })
  {
    EXPECT_NEAR(cosSinOverAlpha(a), std::sin(2.0 * a) / (2.0 * a), 1e-15);
  }
  EXPECT_NEAR(cosSinOverAlpha(M_PI / 4.0), 0.5 / (M_PI / 4.0), kExact);
  // And omega at alpha = 0 is finite.
  const PostureLaw law(defaultGains());
  const BodyVelocity body = law.command({ 0.1, 0.2, 0.0, 0.0 });
  EXPECT_NEAR(body.omega, defaultGains().k1 * defaultGains().k3 * 0.2, kExact);
  EXPECT_NEAR(body.v, defaultGains().k1 * 0.1, kExact);
}

/// One hand-computed case of eq 23-24: gains, errors and the expected v and omega.
struct HandCase
{
  PostureGains gains;    // K1 [1/s], K2 [1/s], K3 [-]
  PostureErrors errors;  // rho [m], delta [rad], alpha [rad]
  double v;              // expected v [m/s]
  double omega;          // expected omega [rad/s]
};

// Agreement of command() with the hand-computed values: rounding of a few operations on values of
// at most ~30 [m/s, rad/s]. A wrong gain on alpha (K1 or 2 K2 for K2) moves omega by at least
// (K2 - K1) |alpha| = 2e-4 rad/s here (at alpha = 5e-5), far above this.
constexpr double kHandTolerance = 1.0e-12;  // [m/s, rad/s]

TEST(PostureLaw, CommandMatchesEq23And24ComputedByHand)
{
  // v = K1 rho cos(alpha) (eq 23), omega = K2 alpha + K1 cos(alpha) sin(alpha) / alpha (alpha + K3 delta)
  // (eq 24), seed section III, signs as in posture_law.h (omega > 0 turns left, about +z).
  // The literals were computed independently of posture_law.cpp, with Python's mpmath at 40 digits
  // from the double inputs and printed to 17 significant digits:
  //   from mpmath import mp, mpf, cos, sin; mp.dps = 40
  //   rho, a, d = map(mpf, (rho, alpha, delta)); v = k1 * rho * cos(a)
  //   w = k2 * a + k1 * cos(a) * sin(a) / a * (a + k3 * d)
  // Base gains 2 / 6 / 2, then each gain varied alone (K1 3.5, K2 9.5, K3 0.75), at six alpha != 0:
  // both signs, |alpha| > pi/2 (reversing), 0.01, 5e-5 (below kSmallAlpha: the Taylor branch), and
  // alpha + K3 delta = 0 at K3 = 2 (omega = K2 alpha alone).
  const HandCase cases[] = {
    { { 2.0, 6.0, 2.0 }, { 0.3, -0.4, 0.7 }, 0.45890531237069306, 4.0592214671445053 },
    { { 2.0, 6.0, 2.0 }, { 0.05, 0.6, -1.9 }, -0.032328956686350336, -11.174578671757945 },
    { { 2.0, 6.0, 2.0 }, { 1.2, -2.5, -0.01 }, 2.3998800009999966, -10.079332013359873 },
    { { 2.0, 6.0, 2.0 }, { 0.8, -3.0, 3.0 }, -1.5839879945607128, 18.279415498198926 },
    { { 2.0, 6.0, 2.0 }, { 0.02, 1.0, 5.0e-5 }, 0.039999999950000001, 4.0003999933331667 },
    { { 2.0, 6.0, 2.0 }, { 0.25, 1.3, -2.6 }, -0.42844437668447364, -15.600000000000001 },
    { { 3.5, 6.0, 2.0 }, { 0.3, -0.4, 0.7 }, 0.80308429664871285, 3.9536375675028845 },
    { { 3.5, 6.0, 2.0 }, { 0.05, 0.6, -1.9 }, -0.056575674201113087, -11.005512675576404 },
    { { 3.5, 6.0, 2.0 }, { 1.2, -2.5, -0.01 }, 4.199790001749994, -17.593831023379777 },
    { { 3.5, 6.0, 2.0 }, { 0.8, -3.0, 3.0 }, -2.7719789904812474, 18.48897712184812 },
    { { 3.5, 6.0, 2.0 }, { 0.02, 1.0, 5.0e-5 }, 0.069999999912500001, 7.0004749883330417 },
    { { 3.5, 6.0, 2.0 }, { 0.25, 1.3, -2.6 }, -0.74977765919782887, -15.600000000000001 },
    { { 2.0, 9.5, 2.0 }, { 0.3, -0.4, 0.7 }, 0.45890531237069306, 6.5092214671445051 },
    { { 2.0, 9.5, 2.0 }, { 0.05, 0.6, -1.9 }, -0.032328956686350336, -17.824578671757945 },
    { { 2.0, 9.5, 2.0 }, { 1.2, -2.5, -0.01 }, 2.3998800009999966, -10.114332013359873 },
    { { 2.0, 9.5, 2.0 }, { 0.8, -3.0, 3.0 }, -1.5839879945607128, 28.779415498198926 },
    { { 2.0, 9.5, 2.0 }, { 0.02, 1.0, 5.0e-5 }, 0.039999999950000001, 4.0005749933331667 },
    { { 2.0, 9.5, 2.0 }, { 0.25, 1.3, -2.6 }, -0.42844437668447364, -24.700000000000001 },
    { { 2.0, 6.0, 0.75 }, { 0.3, -0.4, 0.7 }, 0.45890531237069306, 4.7631141314219769 },
    { { 2.0, 6.0, 0.75 }, { 0.05, 0.6, -1.9 }, -0.032328956686350336, -10.93305582007003 },
    { { 2.0, 6.0, 0.75 }, { 1.2, -2.5, -0.01 }, 2.3998800009999966, -3.8297486716932855 },
    { { 2.0, 6.0, 0.75 }, { 0.8, -3.0, 3.0 }, -1.5839879945607128, 17.930146125450269 },
    { { 2.0, 6.0, 0.75 }, { 0.02, 1.0, 5.0e-5 }, 0.039999999950000001, 1.5003999974998333 },
    { { 2.0, 6.0, 0.75 }, { 0.25, 1.3, -2.6 }, -0.42844437668447364, -15.047840840174905 },
  };
  for (const HandCase& c : cases)
  {
    SCOPED_TRACE("K1 " + std::to_string(c.gains.k1) + " K2 " + std::to_string(c.gains.k2) + " K3 " +
                 std::to_string(c.gains.k3) + ", rho " + std::to_string(c.errors.rho) + " delta " +
                 std::to_string(c.errors.delta) + " alpha " + std::to_string(c.errors.alpha));
    const BodyVelocity body = PostureLaw(c.gains).command(c.errors);
    EXPECT_NEAR(body.v, c.v, kHandTolerance);
    EXPECT_NEAR(body.omega, c.omega, kHandTolerance);
  }
}

TEST(PostureLaw, LyapunovDecreasesOnGridAroundGoalOrientationZero)
{
  const PostureLaw law(defaultGains());
  const Pose2D goal{ 0.0, 0.0, 0.0 };
  for (const Pose2D& start : startGrid(goal))
  {
    expectLyapunovDecrease(law, goal, start, unlimited(law, goal));
  }
}

TEST(PostureLaw, LyapunovDecreasesOnGridWithWheelSpeedLimitAndAnyGoal)
{
  const PostureLaw law(defaultGains());
  for (const Pose2D& goal : { Pose2D{ 0.0, 0.0, 0.0 }, Pose2D{ 0.4, -0.3, 2.0 }, Pose2D{ -1.0, 0.5, M_PI } })
  {
    for (const Pose2D& start : startGrid(goal))
    {
      expectLyapunovDecrease(law, goal, start, wheelLimited(law, goal));
    }
  }
}

TEST(PostureLaw, LyapunovDecreasesWithOtherGains)
{
  const PostureLaw law(PostureGains{ 2.0, 5.0, 1.0 });
  const Pose2D goal{ 0.2, 0.1, -1.0 };
  for (const Pose2D& start : startGrid(goal))
  {
    expectLyapunovDecrease(law, goal, start, unlimited(law, goal));
  }
}

TEST(PostureLaw, MirroredStartsGiveMirroredCommands)
{
  const PostureLaw law(defaultGains());
  const Pose2D goal{ 0.0, 0.0, 0.0 };
  for (double x = -1.0; x <= 1.0; x += 0.25)
  {
    for (double y = 0.05; y <= 1.0; y += 0.25)
    {
      for (double yaw = -3.0; yaw <= 3.0; yaw += 0.5)
      {
        const Pose2D start{ x, y, yaw };
        const Pose2D mirrored{ x, -y, -yaw };  // mirror about the goal's x axis
        const PostureErrors e = postureErrors(start, goal);
        const PostureErrors m = postureErrors(mirrored, goal);
        if (std::abs(std::abs(e.alpha) - M_PI) < 1e-6)
        {
          continue;  // alpha = pi is its own mirror image
        }
        EXPECT_NEAR(m.alpha, -e.alpha, kExact);
        EXPECT_NEAR(m.delta, -e.delta, kExact);
        const BodyVelocity c = law.command(e);
        const BodyVelocity cm = law.command(m);
        EXPECT_NEAR(cm.v, c.v, kExact) << describe(start);
        EXPECT_NEAR(cm.omega, -c.omega, kExact) << describe(start);
        const WheelCommand w = limitWheelSpeeds(c, wheelRadius(), wheelSeparation(), maxWheelSpeed());
        const WheelCommand wm = limitWheelSpeeds(cm, wheelRadius(), wheelSeparation(), maxWheelSpeed());
        EXPECT_NEAR(wm.wheels.right, w.wheels.left, kExact);
        EXPECT_NEAR(wm.wheels.left, w.wheels.right, kExact);
      }
    }
  }
}

TEST(PostureLaw, PaperCaseAStartsInReverse)
{
  const PostureLaw law(defaultGains());
  const Pose2D origin{ 0.0, 0.0, 0.0 };
  const Pose2D a{ -0.1, 0.1, 0.0 };
  const BodyVelocity first = law.command(postureErrors(origin, a));
  EXPECT_LT(first.v, 0.0);
  EXPECT_GT(first.omega, 0.0);  // turning left, towards +y, while backing
  const WheelCommand wheels = limitWheelSpeeds(first, wheelRadius(), wheelSeparation(), maxWheelSpeed());
  EXPECT_LT(wheels.body.v, 0.0);

  // The closed loop from the origin reaches A with orientation 0.
  Pose2D robot = origin;
  const Controller controller = wheelLimited(law, a);
  for (int i = 0; i < static_cast<int>(kHorizon / kStep) && law.lyapunov(postureErrors(robot, a)) >= kConvergedV;
       ++i)
  {
    robot = stepAcrossSwitches(robot, controller, a, kStep);
  }
  const PostureErrors e = postureErrors(robot, a);
  EXPECT_LT(e.rho, kReachedA);
  EXPECT_LT(std::abs(e.yaw_error), kReachedA);
}

TEST(PostureLaw, PaperPointsBAndCStartForward)
{
  const PostureLaw law(defaultGains());
  EXPECT_GT(law.command(postureErrors({ 0, 0, 0 }, { 0.1, 0.1, 0.0 })).v, 0.0);
  EXPECT_GT(law.command(postureErrors({ 0, 0, 0 }, { 0.1, -0.1, 0.0 })).v, 0.0);
  EXPECT_LT(law.command(postureErrors({ 0, 0, 0 }, { -0.1, -0.1, 0.0 })).v, 0.0);
}

TEST(PostureLaw, GoalOrientationIsTheRotatedProblem)
{
  const PostureLaw law(defaultGains());
  const Pose2D goal{ 0.7, -0.4, 2.2 };
  const Pose2D origin_goal{ 0.0, 0.0, 0.0 };
  // Robot pose expressed in the goal's frame.
  const auto toGoalFrame = [&goal](const Pose2D& p) {
    const double dx = p.x - goal.x;
    const double dy = p.y - goal.y;
    return Pose2D{ std::cos(goal.yaw) * dx + std::sin(goal.yaw) * dy,
                   -std::sin(goal.yaw) * dx + std::cos(goal.yaw) * dy, p.yaw - goal.yaw };
  };
  for (const Pose2D& start : startGrid(goal))
  {
    const BodyVelocity c = law.command(postureErrors(start, goal));
    const BodyVelocity r = law.command(postureErrors(toGoalFrame(start), origin_goal));
    if (std::abs(std::abs(postureErrors(start, goal).alpha) - M_PI) < 1e-6)
    {
      continue;  // on the switching line rounding may pick either side
    }
    EXPECT_NEAR(c.v, r.v, 1e-9) << describe(start);
    EXPECT_NEAR(c.omega, r.omega, 1e-9) << describe(start);
  }

  // The same motion: integrate both problems and compare in the goal frame, until the robot is so
  // close to the goal that the coordinates no longer resolve delta (kRelativeRhoFloor).
  Pose2D robot{ 0.2, 0.5, -0.4 };
  Pose2D rotated = toGoalFrame(robot);
  const Controller controller = wheelLimited(law, goal);
  const Controller rotated_controller = wheelLimited(law, origin_goal);
  const double rho_floor = kRelativeRhoFloor * std::max(std::abs(goal.x), std::abs(goal.y));
  for (int i = 0; i < 5000 && postureErrors(robot, goal).rho >= rho_floor; ++i)
  {
    robot = stepAcrossSwitches(robot, controller, goal, kStep);
    rotated = stepAcrossSwitches(rotated, rotated_controller, origin_goal, kStep);
  }
  const Pose2D back = toGoalFrame(robot);
  EXPECT_NEAR(back.x, rotated.x, kTrajectoryTolerance);
  EXPECT_NEAR(back.y, rotated.y, kTrajectoryTolerance);
  EXPECT_NEAR(back.yaw, rotated.yaw, kTrajectoryTolerance);
  EXPECT_GT(std::hypot(rotated.x - toGoalFrame({ 0.2, 0.5, -0.4 }).x, rotated.y - toGoalFrame({ 0.2, 0.5, -0.4 }).y),
            0.1);  // and the robot did move
}

TEST(GoalReached, NeedsTheErrorsWithinToleranceNowAndAfterStopping)
{
  const Pose2D goal{ 0.1, -0.1, 0.5 };
  const double xy = 0.005;
  const double yaw = 0.02;
  const double stop = 0.05;
  EXPECT_TRUE(goalReached({ 0.101, -0.1, 0.51 }, { 0.0, 0.0 }, goal, xy, yaw, stop));
  EXPECT_FALSE(goalReached({ 0.107, -0.1, 0.5 }, { 0.0, 0.0 }, goal, xy, yaw, stop));   // rho 7 mm
  EXPECT_FALSE(goalReached({ 0.1, -0.1, 0.53 }, { 0.0, 0.0 }, goal, xy, yaw, stop));    // yaw 0.03 rad
  EXPECT_FALSE(goalReached({ 0.1, -0.1, 0.51 }, { 0.0, 1.0 }, goal, xy, yaw, stop));    // turning out
  EXPECT_TRUE(goalReached({ 0.1, -0.1, 0.51 }, { 0.0, -0.2 }, goal, xy, yaw, stop));    // turning in
  EXPECT_FALSE(goalReached({ 0.1, -0.1, 0.5 }, { 0.2, 0.0 }, goal, xy, yaw, stop));     // 1 cm on
  EXPECT_TRUE(goalReached({ 0.1, -0.1, 0.5 }, { std::nan(""), 0.0 }, goal, xy, yaw, stop));
  // The yaw tolerance holds across the wrap at +-pi.
  EXPECT_TRUE(goalReached({ 0.0, 0.0, -M_PI + 0.005 }, { 0.0, 0.0 }, { 0.0, 0.0, M_PI - 0.005 }, xy, yaw, stop));
}

TEST(WheelSpeeds, ScalingKeepsCurvature)
{
  const double velocities[] = { -1.0, -0.3, -0.05, 0.0, 0.05, 0.3, 1.0 };
  const double rates[] = { -8.0, -2.0, -0.1, 0.0, 0.1, 2.0, 8.0 };
  for (double v : velocities)
  {
    for (double omega : rates)
    {
      const BodyVelocity body{ v, omega };
      const WheelCommand c = limitWheelSpeeds(body, wheelRadius(), wheelSeparation(), maxWheelSpeed());
      const WheelSpeeds raw = diffbot_msgs::planar::wheelSpeedsFromBody(body, wheelRadius(), wheelSeparation());
      const double largest = std::max(std::abs(raw.right), std::abs(raw.left));
      const double peak = std::max(std::abs(c.wheels.right), std::abs(c.wheels.left));
      EXPECT_LE(peak, maxWheelSpeed() * (1.0 + 1e-12));
      if (largest > maxWheelSpeed())
      {
        EXPECT_NEAR(peak, maxWheelSpeed(), 1e-12);  // the faster wheel at the limit
        EXPECT_LT(c.scale, 1.0);
      }
      else
      {
        EXPECT_EQ(c.scale, 1.0);
        EXPECT_NEAR(c.wheels.right, raw.right, kExact);
        EXPECT_NEAR(c.wheels.left, raw.left, kExact);
      }
      // Same factor on both: the ratio v / omega (the radius of the path) is kept.
      EXPECT_NEAR(c.body.v * omega, c.body.omega * v, 1e-12);
      EXPECT_NEAR(c.body.v, c.scale * v, kExact);
      EXPECT_NEAR(c.body.omega, c.scale * omega, kExact);
      // The wheel speeds give back the body velocity (eq 4).
      const BodyVelocity back = diffbot_msgs::planar::bodyFromWheelSpeeds(c.wheels, wheelRadius(), wheelSeparation());
      EXPECT_NEAR(back.v, c.body.v, 1e-12);
      EXPECT_NEAR(back.omega, c.body.omega, 1e-12);
    }
  }
}

TEST(WheelSpeeds, NonFiniteInputGivesZero)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const BodyVelocity& body : { BodyVelocity{ nan, 0.0 }, BodyVelocity{ 0.0, inf } })
  {
    const WheelCommand c = limitWheelSpeeds(body, wheelRadius(), wheelSeparation(), maxWheelSpeed());
    EXPECT_EQ(c.wheels.right, 0.0);
    EXPECT_EQ(c.wheels.left, 0.0);
    EXPECT_EQ(c.body.v, 0.0);
  }
  EXPECT_EQ(limitWheelSpeeds({ 0.1, 0.1 }, wheelRadius(), wheelSeparation(), 0.0).wheels.right, 0.0);
}

TEST(PostureGains, InvalidGainsAreRefusedNamingTheGain)
{
  const double bad_values[] = { 0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                                std::numeric_limits<double>::infinity() };
  const char* names[] = { "K1", "K2", "K3" };
  for (int which = 0; which < 3; ++which)
  {
    for (double bad : bad_values)
    {
      PostureGains gains = defaultGains();
      (which == 0 ? gains.k1 : which == 1 ? gains.k2 : gains.k3) = bad;
      const std::string error = gains.validate();
      EXPECT_NE(error.find(std::string("'") + names[which] + "'"), std::string::npos) << error;
      try
      {
        PostureLaw law(gains);
        ADD_FAILURE() << "gains with " << names[which] << " = " << bad << " were accepted";
      }
      catch (const std::invalid_argument& e)
      {
        EXPECT_NE(std::string(e.what()).find(names[which]), std::string::npos) << e.what();
      }
      PostureLaw law(defaultGains());
      EXPECT_FALSE(law.setGains(gains).empty());
      EXPECT_EQ(law.gains().k1, defaultGains().k1);
      EXPECT_EQ(law.gains().k2, defaultGains().k2);
      EXPECT_EQ(law.gains().k3, defaultGains().k3);
    }
  }
  // Valid gains, each different from the shipped ones, replace all three.
  PostureLaw law(defaultGains());
  const PostureGains other{ defaultGains().k1 + 1.0, defaultGains().k2 + 1.0, defaultGains().k3 + 1.0 };
  EXPECT_TRUE(law.setGains(other).empty());
  EXPECT_EQ(law.gains().k1, other.k1);
  EXPECT_EQ(law.gains().k2, other.k2);
  EXPECT_EQ(law.gains().k3, other.k3);
}

}  // namespace
}  // namespace diffbot_control

int main(int argc, char** argv)
{
  return diffbot_testing::runTestsWithShippedConfig(argc, argv);
}
