// libFuzzer target of the ROS-free model library (diffbot_sim_core): DiffDriveModel, ModelParams.
//
// Properties checked (abort, so libFuzzer reports a crash, when one fails):
//  1. Parameters from raw bytes (any double, NaN and infinities included): the constructor throws
//     std::invalid_argument exactly when ModelParams::validate() reports an error.
//  2. Non-finite wheel references are refused (false, the references stay); finite ones are accepted.
//     A non-finite or non-positive dt is refused (false) and leaves the state untouched.
//  3. The state stays finite (and phi wrapped to (-pi, pi]) in this domain, which is where the model
//     promises it:
//       - parameters within a factor kSpread of a small robot's (diffbot.yaml) either way, the centre
//         of mass within half the wheel separation of the axle (|com_offset| <= L / 2);
//       - dt in (0, kMaxDt]: the step of diffbot.yaml (physics_rate 1000 Hz) or finer;
//       - references up to kMaxReference rad/s (16 times the motor's no-load speed): any number
//         of steps;
//       - references of any finite size (saturated traction force, eq 16): at most
//         kMaxSaturatedTime of simulated time, since the model has no drag and, driven at F_max
//         without end, speeds and omega dt grow until RK4 itself fails (not a defect of the model).
//     Outside it explicit RK4 can lose stability: the first fuzz run found, with dt = 10 ms, a
//     16 mm track, |d| = 0.2 m and 240 m/s wheel speeds, a Coriolis coupling (eq 14-15,
//     omega' ~ m_c d omega v / J) of about 1000 1/s, i.e. lambda dt = -10, which RK4 amplifies.
//  Run by tools/fuzz.sh; also compiled with -fsanitize=address,undefined.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "diffbot_testing/default_params.h"
#include "diffbot_sim/diff_drive_model.h"
#include "diffbot_sim/model_params.h"
#include "diffbot_testing/fuzz_input.h"

namespace
{
using diffbot_testing::FuzzInput;
using diffbot_sim::DiffDriveModel;
using diffbot_sim::ModelParams;
using diffbot_sim::ModelState;
using diffbot_sim::WheelSpeeds;

constexpr double kSpread = 3.0;               ///< parameters in [nominal / kSpread, nominal * kSpread] [-]
constexpr double kMinDt = 1.0e-6;             ///< smallest step of the domain [s]
constexpr double kMaxDt = 1.0e-3;             ///< largest step of the domain: physics_rate 1000 Hz [s]
constexpr double kMaxReference = 1.0e2;       ///< references of unlimited duration [rad/s]
constexpr double kMaxSaturatedTime = 0.1;     ///< simulated time with references of any size [s]
constexpr uint64_t kMaxStepsPerChunk = 500;   ///< steps with one set of references [-]
constexpr uint64_t kRawParamSteps = 10;       ///< steps of a model with raw (unchecked-domain) parameters [-]
constexpr double kPi = 3.14159265358979323846;

/// The parameters of diffbot_description/config/diffbot.yaml (a TurtleBot3-sized robot).
ModelParams nominal()
{
  return diffbot_testing::defaultParams<ModelParams>();
}

/// What a failure report prints besides the message: the model under test, if any.
const DiffDriveModel* g_model = nullptr;

[[noreturn]] void fail(const char* what, double value)
{
  std::fprintf(stderr, "fuzz_model: %s (%.17g)\n", what, value);
  if (g_model != nullptr)
  {
    const ModelParams& p = g_model->params();
    const ModelState& s = g_model->state();
    std::fprintf(stderr,
                 "  params: r %.17g L %.17g m_c %.17g m_w %.17g J_c %.17g J_w %.17g J_m %.17g d %.17g K_in %.17g "
                 "F_max %.17g\n  references: right %.17g left %.17g\n"
                 "  state: x %.17g y %.17g phi %.17g v %.17g omega %.17g theta_r %.17g theta_l %.17g\n",
                 p.wheel_radius, p.wheel_separation, p.chassis_mass, p.wheel_mass, p.chassis_inertia, p.wheel_inertia,
                 p.wheel_inertia_diameter, p.com_offset, p.wheel_loop_gain, p.max_traction_force,
                 g_model->wheelReferences().right, g_model->wheelReferences().left, s.x, s.y, s.phi, s.v, s.omega,
                 s.theta_r, s.theta_l);
  }
  std::abort();
}

void check(bool condition, const char* what, double value = 0.0)
{
  if (!condition)
  {
    fail(what, value);
  }
}

bool finite(const ModelState& s)
{
  return std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.phi) && std::isfinite(s.v) &&
         std::isfinite(s.omega) && std::isfinite(s.theta_r) && std::isfinite(s.theta_l);
}

bool same(const ModelState& a, const ModelState& b)
{
  return a.x == b.x && a.y == b.y && a.phi == b.phi && a.v == b.v && a.omega == b.omega &&
         a.theta_r == b.theta_r && a.theta_l == b.theta_l;
}

double scaled(FuzzInput& in, double value) { return value * in.logUniform(1.0 / kSpread, kSpread); }

/// Property 1 on raw parameters; a few steps of an accepted model (sanitizers only).
void rawParameters(FuzzInput& in)
{
  ModelParams p;
  p.wheel_radius = in.raw();
  p.wheel_separation = in.raw();
  p.chassis_mass = in.raw();
  p.wheel_mass = in.raw();
  p.chassis_inertia = in.raw();
  p.wheel_inertia = in.raw();
  p.wheel_inertia_diameter = in.raw();
  p.com_offset = in.raw();
  p.wheel_loop_gain = in.raw();
  p.max_traction_force = in.raw();
  const bool valid = p.validate().empty();
  try
  {
    DiffDriveModel model(p);
    check(valid, "invalid parameters accepted by the constructor");
    model.setWheelReferences({ in.raw(), in.raw() });
    for (uint64_t i = 0; i < kRawParamSteps; ++i)
    {
      model.step(in.uniform(kMinDt, kMaxDt));
    }
  }
  catch (const std::invalid_argument&)
  {
    check(!valid, "valid parameters refused by the constructor");
  }
}

/// Properties 2 and 3 in the domain.
void domain(FuzzInput& in)
{
  const ModelParams base = nominal();
  ModelParams p;
  p.wheel_radius = scaled(in, base.wheel_radius);
  p.wheel_separation = scaled(in, base.wheel_separation);
  p.chassis_mass = scaled(in, base.chassis_mass);
  p.wheel_mass = scaled(in, base.wheel_mass);
  p.chassis_inertia = scaled(in, base.chassis_inertia);
  p.wheel_inertia = scaled(in, base.wheel_inertia);
  p.wheel_inertia_diameter = scaled(in, base.wheel_inertia_diameter);
  p.com_offset = in.uniform(-0.5 * p.wheel_separation, 0.5 * p.wheel_separation);
  p.wheel_loop_gain = scaled(in, base.wheel_loop_gain);
  p.max_traction_force = scaled(in, base.max_traction_force);
  check(p.validate().empty(), "a parameter set of the domain is invalid");
  DiffDriveModel model(p);
  g_model = &model;
  struct Forget
  {
    ~Forget() { g_model = nullptr; }
  } forget;

  double saturated_time = 0.0;  // simulated time with references beyond kMaxReference [s]
  while (in.more())
  {
    // References: raw bytes (any double) or within kMaxReference.
    WheelSpeeds reference;
    if (in.integer(0, 1) == 0)
    {
      reference = { in.raw(), in.raw() };
    }
    else
    {
      reference = { in.uniform(-kMaxReference, kMaxReference), in.uniform(-kMaxReference, kMaxReference) };
    }
    const WheelSpeeds before = model.wheelReferences();
    const bool finite_reference = std::isfinite(reference.right) && std::isfinite(reference.left);
    check(model.setWheelReferences(reference) == finite_reference, "finite references refused / non-finite accepted");
    if (!finite_reference)
    {
      check(model.wheelReferences().right == before.right && model.wheelReferences().left == before.left,
            "refused references changed the references");
    }
    const bool large = std::abs(model.wheelReferences().right) > kMaxReference ||
                       std::abs(model.wheelReferences().left) > kMaxReference;

    // A step of raw size: refused unless positive and finite (then replaced by one of the domain).
    const double raw_dt = in.raw();
    const ModelState unchanged = model.state();
    if (!(std::isfinite(raw_dt) && raw_dt > 0.0))
    {
      check(!model.step(raw_dt), "a non-finite or non-positive dt was accepted", raw_dt);
      check(same(unchanged, model.state()), "a refused step changed the state", raw_dt);
    }

    const double dt = in.uniform(kMinDt, kMaxDt);
    const uint64_t steps = in.integer(1, kMaxStepsPerChunk);
    for (uint64_t i = 0; i < steps; ++i)
    {
      if (large)
      {
        if (saturated_time + dt > kMaxSaturatedTime)
        {
          break;
        }
        saturated_time += dt;
      }
      check(model.step(dt), "a step of the domain was refused", dt);
      const ModelState& s = model.state();
      check(finite(s), "non-finite state", dt);
      check(s.phi > -kPi - 1e-12 && s.phi <= kPi + 1e-12, "phi not wrapped", s.phi);
      const WheelSpeeds forces = model.tractionForces();
      check(std::abs(forces.right) <= p.max_traction_force && std::abs(forces.left) <= p.max_traction_force,
            "traction force beyond F_max", forces.right);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  FuzzInput in(data, size);
  if (in.integer(0, 1) == 0)
  {
    rawParameters(in);
  }
  else
  {
    domain(in);
  }
  return 0;
}
