#pragma once

// Recorded runs made in-process by diffbot_sim_core for the identification tests: the test robots
// (all differing from the default), an excitation (small steps, saturating steps, turning while
// moving, both signs) and the measurement noise of issue 12.

#include <algorithm>
#include <cmath>
#include <random>

#include "diffbot_testing/default_params.h"
#include "diffbot_sim/diff_drive_model.h"
#include "identification.h"

namespace diffbot_testing
{
using diffbot_sim::DiffDriveModel;
using diffbot_sim::ModelParams;
using diffbot_sim::ModelState;
using diffbot_sim::WheelSpeeds;

/// Heavier: three times the chassis, heavier wheels and motors (inertias of the same shapes scaled).
inline ModelParams heavierRobot()
{
  ModelParams p = defaultParams<ModelParams>();
  p.chassis_mass = 3.0;              // [kg]
  p.wheel_mass = 0.15;               // [kg]
  p.chassis_inertia = 0.0127;        // [kg m^2], the default box at 3 kg
  p.wheel_inertia = 2.0e-4;          // [kg m^2]
  p.wheel_inertia_diameter = 4.6e-5; // [kg m^2]
  return p;
}

/// Centre of mass 4 cm ahead of the axle (battery over the front).
inline ModelParams comAheadRobot()
{
  ModelParams p = defaultParams<ModelParams>();
  p.com_offset = 0.04;  // [m]
  return p;
}

/// Stronger motors: higher loop gain and traction limit.
inline ModelParams strongerRobot()
{
  ModelParams p = defaultParams<ModelParams>();
  p.wheel_loop_gain = 3.0;     // [N s/rad]
  p.max_traction_force = 4.0;  // [N]
  return p;
}

/// How a test run is made.
struct RunSpec
{
  double duration = 40.0;        ///< [s]
  bool saturate = true;          ///< false: only steps the motors follow without saturating
  /// sigma as a fraction of the run's peak |v|, |omega|, wheel speed and effort [-]
  double noise_fraction = 0.0;
  unsigned seed = 12;            ///< noise and excitation seed
  double control_period = 0.02;  ///< reference period (50 Hz, the controller's rate) [s]
  double sample_period = 0.01;   ///< odometry / joint_states period (100 Hz) [s]
  double physics_step = 1.0e-3;  ///< simulator step (1000 Hz) [s]
};

/// Largest common wheel reference of the excitation [rad/s].
constexpr double kExciteCommon = 4.0;
/// Largest differential wheel reference of the excitation [rad/s].
constexpr double kExciteDifferential = 6.0;
/// Hold of a small step [s].
constexpr double kSmallStepHold = 0.08;
/// A saturating jump to a random level every this long [s].
constexpr double kJumpPeriod = 1.5;
/// Small steps per wheel, a fraction of F_max / K_in (so the motors follow without saturating) [-].
constexpr double kSmallStepFraction = 0.95;
/// A jump goes at least this fraction of the largest references out, so the robot turns while it moves [-].
constexpr double kJumpMinFraction = 0.5;

/**
 * \brief Simulates a run: a random walk of small steps of the common and differential wheel
 *        references in turn (both signs, so the robot turns while it moves forward and backward),
 *        with a jump to a random level at least kJumpMinFraction out every kJumpPeriod when
 *        spec.saturate (the motors saturate).
 *        Samples are recorded before the reference of the same instant is applied, as the
 *        simulator publishes before it takes the command of that tick.
 */
inline diffbot_identification::RunData simulateRun(const ModelParams& truth, const RunSpec& spec)
{
  diffbot_identification::RunData data;
  data.has_effort = true;
  DiffDriveModel model(truth);
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double small = kSmallStepFraction * truth.max_traction_force / truth.wheel_loop_gain;
  const int steps_per_sample = static_cast<int>(std::lround(spec.sample_period / spec.physics_step));
  const int samples_per_tick = static_cast<int>(std::lround(spec.control_period / spec.sample_period));
  const int ticks_per_hold = static_cast<int>(std::lround(kSmallStepHold / spec.control_period));
  const int ticks_per_jump = static_cast<int>(std::lround(kJumpPeriod / spec.control_period));
  const int samples = static_cast<int>(std::lround(spec.duration / spec.sample_period));
  double common = 0.0;
  double differential = 0.0;
  // A step of at least this fraction of its largest size, so every step shows a transient [-].
  constexpr double kMinStepFraction = 0.6;
  auto magnitude = [&](double low) {
    const double u = unit(rng);
    return (u >= 0.0 ? 1.0 : -1.0) * (low + (1.0 - low) * std::abs(u));
  };
  auto smallStep = [&](double value, double limit) {
    const double step = small * magnitude(kMinStepFraction);
    return std::abs(value + step) > limit ? value - step : value + step;
  };
  for (int k = 0; k <= samples; ++k)
  {
    const double t = k * spec.sample_period;
    diffbot_identification::Measurement s;
    const ModelState& st = model.state();
    s.time = t;
    s.v = st.v;
    s.omega = st.omega;
    s.wheels = model.wheelSpeeds();
    const WheelSpeeds f = model.tractionForces();
    s.effort = { truth.wheel_radius * f.right, truth.wheel_radius * f.left };
    s.x = st.x;
    s.y = st.y;
    s.yaw = st.phi;
    data.samples.push_back(s);
    if (k % samples_per_tick == 0)
    {
      const int tick = k / samples_per_tick;
      if (tick > 0 && spec.saturate && tick % ticks_per_jump == 0)
      {
        common = kExciteCommon * magnitude(kJumpMinFraction);
        differential = kExciteDifferential * magnitude(kJumpMinFraction);
      }
      else if (tick > 0 && tick % ticks_per_hold == 0)
      {
        // Common and differential steps in turn: each wheel's error stays below F_max / K_in.
        if ((tick / ticks_per_hold) % 2 == 0)
        {
          common = smallStep(common, kExciteCommon);
        }
        else
        {
          differential = smallStep(differential, kExciteDifferential);
        }
      }
      const WheelSpeeds ref{ common + differential, common - differential };
      model.setWheelReferences(ref);
      data.references.push_back({ t, ref });
    }
    for (int i = 0; i < steps_per_sample; ++i)
    {
      model.step(spec.physics_step);
    }
  }
  if (spec.noise_fraction > 0.0)
  {
    double peak_v = 0.0, peak_w = 0.0, peak_wheel = 0.0, peak_effort = 0.0;
    for (const auto& s : data.samples)
    {
      peak_v = std::max(peak_v, std::abs(s.v));
      peak_w = std::max(peak_w, std::abs(s.omega));
      peak_wheel = std::max({ peak_wheel, std::abs(s.wheels.right), std::abs(s.wheels.left) });
      peak_effort = std::max({ peak_effort, std::abs(s.effort.right), std::abs(s.effort.left) });
    }
    std::mt19937 noise_rng(spec.seed + 1);
    std::normal_distribution<double> nv(0.0, spec.noise_fraction * peak_v);
    std::normal_distribution<double> nw(0.0, spec.noise_fraction * peak_w);
    std::normal_distribution<double> nwheel(0.0, spec.noise_fraction * peak_wheel);
    std::normal_distribution<double> neffort(0.0, spec.noise_fraction * peak_effort);
    for (auto& s : data.samples)
    {
      s.v += nv(noise_rng);
      s.omega += nw(noise_rng);
      s.wheels.right += nwheel(noise_rng);
      s.wheels.left += nwheel(noise_rng);
      s.effort.right += neffort(noise_rng);
      s.effort.left += neffort(noise_rng);
    }
  }
  return data;
}

}  // namespace diffbot_testing
