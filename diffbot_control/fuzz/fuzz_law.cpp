// libFuzzer target of the ROS-free posture-law library (diffbot_control_core): postureErrors,
// PostureLaw, limitWheelSpeeds, goalReached, PostureGains::validate.
//
// Properties checked (abort, so libFuzzer reports a crash, when one fails):
//  1. Gains from raw bytes (any double): the PostureLaw constructor throws std::invalid_argument
//     exactly when PostureGains::validate() reports an error; setGains() refuses exactly those and
//     keeps the previous gains.
//  2. In the domain below, nothing is NaN or infinite: rho >= 0; delta, alpha and the yaw error in
//     [-pi, pi]; v, omega; the limited wheel speeds within max_wheel_speed, scale in (0, 1], and
//     the body velocity they give. The domain covers every robot and goal a real run can see, with
//     margins of many orders of magnitude:
//       positions up to kMaxCoordinate m either side, yaws up to kMaxYaw rad (unwrapped),
//       gains in [kMinGain, kMaxGain], wheel radius and separation in [kMinLength, kMaxLength] m,
//       max_wheel_speed in [kMinWheelSpeed, kMaxWheelSpeed] rad/s.
//     Beyond it finite inputs can overflow (the difference of two positions near DBL_MAX is infinite,
//     K1 rho overflows for rho near DBL_MAX); the node's goal and odometry checks keep such values out.
//  3. Raw finite poses of any size: no crash and no undefined behaviour (sanitizers).
//  Run by tools/fuzz.sh; also compiled with -fsanitize=address,undefined.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "diffbot_control/posture_law.h"
#include "diffbot_testing/fuzz_input.h"

namespace
{
using diffbot_control::BodyVelocity;
using diffbot_control::Pose2D;
using diffbot_control::PostureErrors;
using diffbot_control::PostureGains;
using diffbot_control::PostureLaw;
using diffbot_control::WheelCommand;
using diffbot_testing::FuzzInput;

constexpr double kMinCoordinate = 1.0e-9;   ///< smallest non-zero |position| of the domain [m]
constexpr double kMaxCoordinate = 1.0e6;    ///< largest |position| of the domain [m]
constexpr double kMaxYaw = 1.0e3;           ///< largest |yaw| of the domain, unwrapped [rad]
constexpr double kMinGain = 1.0e-6;         ///< gains of the domain [1/s, -]
constexpr double kMaxGain = 1.0e6;
constexpr double kMinLength = 1.0e-4;       ///< wheel radius and separation of the domain [m]
constexpr double kMaxLength = 10.0;
constexpr double kMinWheelSpeed = 1.0e-3;   ///< max_wheel_speed of the domain [rad/s]
constexpr double kMaxWheelSpeed = 1.0e4;
constexpr double kMaxTolerance = 1.0;       ///< goal tolerances of the domain [m, rad]
constexpr double kMaxStoppingTime = 10.0;   ///< stopping time of goalReached [s]
constexpr double kRelativeSlack = 1.0e-9;   ///< rounding allowed on the wheel-speed limit [-]
constexpr double kPi = 3.14159265358979323846;
constexpr double kAngleSlack = 1.0e-12;     ///< rounding allowed on the angle ranges [rad]

[[noreturn]] void fail(const char* what, double value)
{
  std::fprintf(stderr, "fuzz_law: %s (%.17g)\n", what, value);
  std::abort();
}

void check(bool condition, const char* what, double value = 0.0)
{
  if (!condition)
  {
    fail(what, value);
  }
}

bool angle(double a) { return std::isfinite(a) && a >= -kPi - kAngleSlack && a <= kPi + kAngleSlack; }

/// Property 1.
void rawGains(FuzzInput& in)
{
  const PostureGains gains{ in.raw(), in.raw(), in.raw() };
  const bool valid = gains.validate().empty();
  try
  {
    PostureLaw law(gains);
    check(valid, "invalid gains accepted by the constructor", gains.k1);
    const PostureGains other{ in.raw(), in.raw(), in.raw() };
    const bool other_valid = other.validate().empty();
    const std::string error = law.setGains(other);
    check(error.empty() == other_valid, "setGains disagrees with validate", other.k1);
    const PostureGains& now = law.gains();
    const PostureGains& expected = other_valid ? other : gains;
    check(now.k1 == expected.k1 && now.k2 == expected.k2 && now.k3 == expected.k3, "setGains left wrong gains");
  }
  catch (const std::invalid_argument&)
  {
    check(!valid, "valid gains refused by the constructor", gains.k1);
  }
}

/// Property 3: raw finite poses, sanitizers only.
void rawPoses(FuzzInput& in)
{
  const Pose2D robot{ in.raw(), in.raw(), in.raw() };
  const Pose2D goal{ in.raw(), in.raw(), in.raw() };
  const PostureLaw law({ in.logUniform(kMinGain, kMaxGain), in.logUniform(kMinGain, kMaxGain),
                         in.logUniform(kMinGain, kMaxGain) });
  if (!(std::isfinite(robot.x) && std::isfinite(robot.y) && std::isfinite(robot.yaw) && std::isfinite(goal.x) &&
        std::isfinite(goal.y) && std::isfinite(goal.yaw)))
  {
    return;
  }
  const PostureErrors errors = diffbot_control::postureErrors(robot, goal);
  const BodyVelocity body = law.command(errors);
  diffbot_control::limitWheelSpeeds(body, in.logUniform(kMinLength, kMaxLength), in.logUniform(kMinLength, kMaxLength),
                                    in.logUniform(kMinWheelSpeed, kMaxWheelSpeed));
}

/// Property 2.
void domain(FuzzInput& in)
{
  auto coordinate = [&] { return in.signedLog(kMinCoordinate, kMaxCoordinate); };
  const Pose2D robot{ coordinate(), coordinate(), in.uniform(-kMaxYaw, kMaxYaw) };
  const Pose2D goal{ coordinate(), coordinate(), in.uniform(-kMaxYaw, kMaxYaw) };
  const PostureGains gains{ in.logUniform(kMinGain, kMaxGain), in.logUniform(kMinGain, kMaxGain),
                            in.logUniform(kMinGain, kMaxGain) };
  check(gains.validate().empty(), "gains of the domain refused", gains.k1);
  const PostureLaw law(gains);
  const double radius = in.logUniform(kMinLength, kMaxLength);
  const double separation = in.logUniform(kMinLength, kMaxLength);
  const double max_wheel_speed = in.logUniform(kMinWheelSpeed, kMaxWheelSpeed);

  const PostureErrors e = diffbot_control::postureErrors(robot, goal);
  check(std::isfinite(e.rho) && e.rho >= 0.0, "rho", e.rho);
  check(angle(e.delta), "delta", e.delta);
  check(angle(e.alpha), "alpha", e.alpha);
  check(angle(e.yaw_error), "yaw_error", e.yaw_error);
  check(std::isfinite(diffbot_control::cosSinOverAlpha(e.alpha)), "cos sin / alpha", e.alpha);
  check(std::isfinite(law.lyapunov(e)) && law.lyapunov(e) >= 0.0, "lyapunov", law.lyapunov(e));

  const BodyVelocity body = law.command(e);
  check(std::isfinite(body.v), "v", body.v);
  check(std::isfinite(body.omega), "omega", body.omega);

  const WheelCommand command = diffbot_control::limitWheelSpeeds(body, radius, separation, max_wheel_speed);
  const double limit = max_wheel_speed * (1.0 + kRelativeSlack);
  check(std::isfinite(command.wheels.right) && std::abs(command.wheels.right) <= limit, "wheel right",
        command.wheels.right);
  check(std::isfinite(command.wheels.left) && std::abs(command.wheels.left) <= limit, "wheel left",
        command.wheels.left);
  check(std::isfinite(command.scale) && command.scale > 0.0 && command.scale <= 1.0, "scale", command.scale);
  check(std::isfinite(command.body.v) && std::isfinite(command.body.omega), "limited body velocity", command.body.v);

  const BodyVelocity measured{ in.signedLog(kMinCoordinate, kMaxCoordinate), in.signedLog(kMinCoordinate, kMaxCoordinate) };
  diffbot_control::goalReached(robot, measured, goal, in.uniform(0.0, kMaxTolerance), in.uniform(0.0, kMaxTolerance),
                               in.uniform(0.0, kMaxStoppingTime));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  FuzzInput in(data, size);
  switch (in.integer(0, 2))
  {
    case 0:
      rawGains(in);
      break;
    case 1:
      rawPoses(in);
      break;
    default:
      domain(in);
      break;
  }
  return 0;
}
