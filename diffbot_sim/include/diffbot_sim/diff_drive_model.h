#pragma once

#include <Eigen/Core>

#include "diffbot_sim/model_params.h"

namespace diffbot_sim
{

/// \brief Full state of the simulated robot.
struct ModelState
{
  double x = 0.0;        ///< position in odom [m]
  double y = 0.0;        ///< position in odom [m]
  double phi = 0.0;      ///< heading, wrapped to (-pi, pi] [rad]
  double v = 0.0;        ///< linear body velocity [m/s]
  double omega = 0.0;    ///< angular body velocity [rad/s]
  double theta_r = 0.0;  ///< right wheel angle, cumulative [rad]
  double theta_l = 0.0;  ///< left wheel angle, cumulative [rad]
};

/**
 * \brief Traction force of one wheel from the internal velocity loop (eq 16).
 * \param gain K_in [N s/rad]
 * \param max_force F_max [N]
 * \param reference omega_ref [rad/s]
 * \param actual omega [rad/s]
 * \return K_in (omega_ref - omega), saturated to [-F_max, F_max] [N]
 */
double tractionForce(double gain, double max_force, double reference, double actual);

/**
 * \brief The paper's robot: kinematics (eq 1), dynamics (eq 14-15, m and J from eq 10-11) and the
 *        internal wheel-velocity loop with saturation (eq 16), integrated with fixed-step RK4.
 *
 * Inputs are the reference wheel angular velocities; the model, not the caller, limits what the
 * motors can follow (the traction force saturates at F_max).
 */
class DiffDriveModel
{
public:
  /// State vector [x, y, phi, v, omega, theta_r, theta_l].
  using Vector = Eigen::Matrix<double, 7, 1>;

  /**
   * \brief Builds the model.
   * \param params validated physical parameters
   * \throws std::invalid_argument when params.validate() reports an error
   */
  explicit DiffDriveModel(const ModelParams& params);

  /**
   * \brief Sets the wheel references held until the next call.
   * \param reference omega_Rref, omega_Lref [rad/s]; non-finite values are refused (returns false,
   *        the previous references stay)
   */
  bool setWheelReferences(const WheelSpeeds& reference);

  /// \brief Current wheel references [rad/s].
  const WheelSpeeds& wheelReferences() const { return reference_; }

  /**
   * \brief Advances the state by one RK4 step with the references held.
   * \param dt step [s], must be positive and finite (otherwise nothing happens and false is returned)
   */
  bool step(double dt);

  /**
   * \brief Advances only v and omega by one RK4 step (pose and wheel angles stay): the same v,
   *        omega as step(), for replays that need the velocities alone.
   * \param dt step [s], must be positive and finite (otherwise nothing happens and false is returned)
   */
  bool stepVelocities(double dt);

  /**
   * \brief dv/dt and domega/dt at a body velocity with the current references (eq 14-16).
   * \param v [m/s] \param omega [rad/s]
   * \return [dv/dt [m/s^2], domega/dt [rad/s^2]]
   */
  Eigen::Vector2d accelerations(double v, double omega) const;

  /// \brief Current state.
  const ModelState& state() const { return state_; }

  /**
   * \brief Places the robot at a pose at rest: velocities and references zero, wheel angles kept.
   * \param x [m] \param y [m] \param phi heading [rad], wrapped
   * \return false (nothing changed) when a value is not finite
   */
  bool setPose(double x, double y, double phi);

  /**
   * \brief Sets the whole state, velocities included (references kept), e.g. to start a replay
   *        from a measured state.
   * \param s the new state; phi is wrapped
   * \return false (nothing changed) when a value is not finite
   */
  bool setState(const ModelState& s);

  /// \brief Back to the origin at rest, wheel angles zero, references zero.
  void reset();

  /// \brief Actual wheel angular velocities from v, omega (inverse of eq 4) [rad/s].
  WheelSpeeds wheelSpeeds() const;

  /// \brief Traction forces the internal loop applies now (eq 16) [N].
  WheelSpeeds tractionForces() const;

  /// \brief Time derivative of a state vector with the current references (eq 1, 14-16).
  Vector derivative(const Vector& s) const;

  /// \brief The parameters the model was built with.
  const ModelParams& params() const { return params_; }

  /// \brief State as a vector [x, y, phi, v, omega, theta_r, theta_l].
  static Vector toVector(const ModelState& s);
  /// \brief Vector back to a state (phi not wrapped).
  static ModelState fromVector(const Vector& s);

private:
  ModelParams params_;
  /// What the state's v and omega give at the current references (eq 4, 14-16).
  struct BodyRates
  {
    double wheel_right;  ///< omega_R [rad/s]
    double wheel_left;   ///< omega_L [rad/s]
    double dv;           ///< dv/dt [m/s^2]
    double domega;       ///< domega/dt [rad/s^2]
  };
  BodyRates bodyRates(double v, double omega) const;

  double inverse_radius_;   // 1 / r [1/m]
  double inverse_mass_;     // 1 / (m + 2 J_w / r^2) [1/kg]
  double inverse_inertia_;  // 1 / (J + L^2 J_w / (2 r^2)) [1/(kg m^2)]
  double half_track_;       // L / 2 [m]
  double mc_d_;             // m_c d [kg m]
  ModelState state_;
  WheelSpeeds reference_;
};

/**
 * \brief Wheel accelerations from the matrix form of the dynamics M eta'' + V eta' = B tau (eq 5-9),
 *        used to cross-check eq 14-15.
 * \param params physical parameters
 * \param wheel_speeds eta' = [omega_R, omega_L] [rad/s]
 * \param torques tau = [tau_R, tau_L] [N m]
 * \return eta'' [rad/s^2]
 */
Eigen::Vector2d wheelAccelerationsMatrixForm(const ModelParams& params, const Eigen::Vector2d& wheel_speeds,
                                             const Eigen::Vector2d& torques);

}  // namespace diffbot_sim
