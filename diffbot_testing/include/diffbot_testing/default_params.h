#pragma once

// The test robot's defaults, shared by the gtests, the fuzz targets and the benchmarks of every
// package. Templates over the parameter structs (diffbot_sim::ModelParams, diffbot_sim::SimSettings,
// or any struct with these members), so that the kit itself depends on no package of ours.

namespace diffbot_testing
{

/**
 * \brief The default robot of the project.
 *
 * These numbers mirror diffbot_description/config/diffbot.yaml (the one source of truth): test_sim_defaults
 * fails when the two differ. The tests use them so that what they check is the robot the nodes simulate.
 * \tparam ModelParams the parameter struct to fill (diffbot_sim::ModelParams)
 */
template <class ModelParams>
ModelParams defaultParams()
{
  ModelParams p;
  p.wheel_radius = 0.033;             // r [m]
  p.wheel_separation = 0.160;         // L [m]
  p.chassis_mass = 0.85;              // m_c [kg]
  p.wheel_mass = 0.075;               // m_w [kg]
  p.chassis_inertia = 0.003593;       // J_c [kg m^2]
  p.wheel_inertia = 1.0e-4;           // J_w [kg m^2]
  p.wheel_inertia_diameter = 2.31e-5; // J_m [kg m^2]
  p.com_offset = -0.02;               // d [m]
  p.wheel_loop_gain = 2.0;            // K_in [N s/rad]
  p.max_traction_force = 1.5;         // F_max [N]
  return p;
}

/**
 * \brief The simulator keys of diffbot_description/config/diffbot.yaml (mirrored; test_sim_defaults checks it).
 * \tparam SimSettings the settings struct to fill (diffbot_sim::SimSettings)
 */
template <class SimSettings>
SimSettings defaultSettings()
{
  SimSettings s;
  s.physics_rate = 1000.0;   // [Hz]
  s.odom_rate = 100.0;       // [Hz]
  s.command_timeout = 0.5;   // [s]
  s.realtime_factor = 1.0;   // [-]
  s.control_rate = 50.0;     // [Hz] (the controller's key, shared for lockstep)
  return s;
}

}  // namespace diffbot_testing
