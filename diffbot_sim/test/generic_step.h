#pragma once

#include "diffbot_sim/diff_drive_model.h"
#include "diffbot_sim/rk4.h"

namespace diffbot_sim
{
namespace test
{

/**
 * \brief The model step as rk4Step() over DiffDriveModel::derivative() (the 7-vector RK4 the model
 *        used before its step was written out): the reference that DiffDriveModel::step() must
 *        match bit for bit (test_diff_drive_model) and the baseline of bench_diff_drive_model.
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

}  // namespace test
}  // namespace diffbot_sim
