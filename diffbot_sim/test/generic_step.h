#pragma once

#include "diffbot_sim/diff_drive_model.h"
#include "diffbot_sim/rk4.h"

#include <cmath>

namespace diffbot_testing
{
using diffbot_sim::DiffDriveModel;
using diffbot_sim::ModelParams;
using diffbot_sim::ModelState;
using diffbot_sim::rk4Step;
using diffbot_sim::tractionForce;
using diffbot_sim::wheelSpeedsFromBody;
using diffbot_sim::WheelSpeeds;
using diffbot_sim::wrapAngle;


/**
 * \brief The model step as rk4Step() over DiffDriveModel::derivative(), the generic 7-vector RK4:
 *        the reference that DiffDriveModel::step() must match bit for bit (test_diff_drive_model).
 * \param model the model; its references are held over the step
 * \param dt step [s], positive and finite
 * \return the state after the step, phi wrapped to (-pi, pi]
 */
inline ModelState genericRk4Step(const DiffDriveModel& model, double dt)
{
  const DiffDriveModel::Vector next = rk4Step([&model](const DiffDriveModel::Vector& s) { return model.derivative(s); },
                                              DiffDriveModel::toVector(model.state()), dt);
  ModelState state = DiffDriveModel::fromVector(next);
  state.phi = wrapAngle(state.phi);
  return state;
}

/**
 * \brief The model step as it was before its step was written out and its divisions became
 *        multiplications by inverses: the 7-vector RK4 of eq 1 and 14-16 in their textbook form
 *        (wheel speeds / r, accelerations / effective mass and inertia). The baseline of
 *        bench_diff_drive_model, and what test_diff_drive_model compares the step with (a few ulp).
 * \param model the model (its parameters, references and state)
 * \param dt step [s], positive and finite
 * \return the state after the step, phi wrapped to (-pi, pi]
 */
inline ModelState previousStep(const DiffDriveModel& model, double dt)
{
  const ModelParams& p = model.params();
  const WheelSpeeds reference = model.wheelReferences();
  const double effective_mass = p.effectiveMass();
  const double effective_inertia = p.effectiveInertia();
  const auto derivative = [&](const DiffDriveModel::Vector& s) {
    const double v = s[3];
    const double omega = s[4];
    const WheelSpeeds wheels = wheelSpeedsFromBody({ v, omega }, p.wheel_radius, p.wheel_separation);
    const double force_r = tractionForce(p.wheel_loop_gain, p.max_traction_force, reference.right, wheels.right);
    const double force_l = tractionForce(p.wheel_loop_gain, p.max_traction_force, reference.left, wheels.left);
    const double mc_d = p.chassis_mass * p.com_offset;
    DiffDriveModel::Vector ds;
    ds << v * std::cos(s[2]), v * std::sin(s[2]), omega,
        (force_r + force_l + mc_d * omega * omega) / effective_mass,
        (p.wheel_separation / 2.0 * (force_r - force_l) - mc_d * omega * v) / effective_inertia, wheels.right,
        wheels.left;
    return ds;
  };
  ModelState state = DiffDriveModel::fromVector(rk4Step(derivative, DiffDriveModel::toVector(model.state()), dt));
  state.phi = wrapAngle(state.phi);
  return state;
}

}  // namespace diffbot_testing
