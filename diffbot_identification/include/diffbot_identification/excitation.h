#pragma once

// ROS-free excitation profile for the identification of the model (issue 12): piecewise constant
// wheel references as a function of time that make every identifiable group of eq 14-16 show in
// the data (K_in / M, K_in / I, m_c d / M, F_max / K_in), computed from a robot file's parameters,
// and a box-bounded variant whose kinematic prediction stays inside a square around the start.

#include <diffbot_msgs/planar.h>
#include <diffbot_sim/model_params.h>
#include <diffbot_sim/robot_file.h>

#include <string>
#include <vector>

namespace diffbot_identification
{

using diffbot_msgs::planar::WheelSpeeds;

/// The robot file the excitation is computed from (its physical keys and max_wheel_speed).
using diffbot_sim::RobotFile;

/// \brief How the excitation is built.
struct ExcitationOptions
{
  /// Half-size of the square around the start pose (axes of the start frame) the kinematic
  /// prediction must stay in; 0 = unbounded [m].
  double box_half_size = 0.0;
  /// Fraction of max_wheel_speed the excitation uses at most (a real motor's voltage limit, not in
  /// the model, lies near max_wheel_speed) [-].
  double speed_fraction = 0.8;
  /// Control period the segment lengths are whole multiples of [s].
  double control_period = 0.02;
};

/// \brief What a segment is there for.
enum class Phase
{
  kRest,        ///< zero references
  kLinear,      ///< a small step: the wheel loop stays below F_max (K_in / M, K_in / I)
  kSaturating,  ///< a step large enough for the wheel loop to saturate at F_max (F_max / K_in)
  kTurning,     ///< turning while moving and spinning (the m_c d omega v and m_c d omega^2 terms)
};

/// \brief Name of a phase ("rest", "linear", "saturating", "turning").
const char* phaseName(Phase phase);

/// \brief One piece of the profile: constant references over [start, start + duration).
struct Segment
{
  Phase phase = Phase::kRest;  ///< what it excites
  double start = 0.0;          ///< from the profile's start [s]
  double duration = 0.0;       ///< [s]
  WheelSpeeds reference;       ///< omega_Rref, omega_Lref [rad/s]
};

/// \brief Extent of a predicted path in the start pose's frame [m].
struct Excursion
{
  double max_abs_x = 0.0;  ///< largest |x| [m]
  double max_abs_y = 0.0;  ///< largest |y| [m]
  /// \brief Largest of the two: the half-size of the smallest square around the start that holds it [m].
  double halfSize() const { return max_abs_x > max_abs_y ? max_abs_x : max_abs_y; }
};

/**
 * \brief The excitation: rest; small straight and turning steps (linear regime); straight and
 *        turning steps and reversals that saturate the wheel loop; arcs forward and backward in
 *        both directions and spins both ways (turning while moving). Every moving segment has its
 *        mirror (the same references negated, or an arc retraced backwards), so the kinematic
 *        prediction returns to the start after each pair and both signs of every input occur.
 *
 * "Hard enough" is computed from the robot: a step of the straight (rotational) wheel speed of
 * Delta keeps the loop saturated for (Delta - F_max / K_in) M r / (2 F_max)
 * ((Delta - F_max / K_in) 2 r I / (L^2 F_max)) with M = m + 2 J_w / r^2, I = J + L^2 J_w / (2 r^2);
 * the saturating step is the one that saturates for kTargetSaturatedTime from rest, at most
 * speed_fraction * max_wheel_speed, and its reversal (twice the step) must saturate for at least
 * kMinSaturatedTime, or the robot cannot be excited within its wheel speed limit.
 */
class ExcitationProfile
{
public:
  /// Saturated time the saturating step aims at from rest [s] (10 odometry periods at 100 Hz).
  static constexpr double kTargetSaturatedTime = 0.1;
  /// Saturated time the reversal of the saturating step must reach at least [s].
  static constexpr double kMinSaturatedTime = 0.05;
  /// The linear steps are this fraction of F_max / K_in: the loop stays at half its limit [-].
  static constexpr double kLinearFraction = 0.5;

  /**
   * \brief Builds the profile for a robot.
   * \param robot the robot file's parameters (validated here)
   * \param options box, speed fraction, control period
   * \throws std::invalid_argument naming the value when the robot or the options are invalid, when
   *         the wheel speed limit cannot saturate the loop, or when no profile fits the box
   */
  ExcitationProfile(const RobotFile& robot, const ExcitationOptions& options);

  /**
   * \brief The references at a time from the profile's start.
   * \param t [s]; before 0 and from duration() on the references are zero
   * \return omega_Rref, omega_Lref [rad/s]
   */
  WheelSpeeds at(double t) const;

  /// \brief The segment at a time, or nullptr outside [0, duration()).
  const Segment* segmentAt(double t) const;

  /// \brief Length of the whole profile, ending at rest [s].
  double duration() const { return duration_; }

  /// \brief The segments in order.
  const std::vector<Segment>& segments() const { return segments_; }

  /// \brief Wheel speed of the linear steps [rad/s].
  double linearStep() const { return linear_step_; }
  /// \brief Wheel speed of the straight saturating steps [rad/s].
  double straightStep() const { return straight_step_; }
  /// \brief Wheel speed of the rotational saturating steps (right = -left) [rad/s].
  double rotationStep() const { return rotation_step_; }
  /// \brief Largest wheel speed of the profile [rad/s].
  double peakWheelSpeed() const;

  /**
   * \brief Predicted saturated time of the straight step from rest and of its reversal [s], by the
   *        formula in the class description.
   */
  double straightSaturatedTime(bool reversal) const;
  /// \brief The same for the rotational step [s].
  double rotationSaturatedTime(bool reversal) const;

  /**
   * \brief Extent of the kinematic prediction (the wheels follow their references exactly, eq 1-4)
   *        from the start pose.
   * \param step integration step [s]
   */
  Excursion kinematicExcursion(double step = 1.0e-3) const;

  /// \brief The robot the profile was built for.
  const RobotFile& robot() const { return robot_; }

  /// \brief The options the profile was built with (the box may have shrunk the holds, not the box).
  const ExcitationOptions& options() const { return options_; }

private:
  /// Builds the segments for a hold-time and speed scale; returns "" or why it cannot.
  std::string build(double hold_scale, double speed_scale);
  void add(Phase phase, double duration, double right, double left);
  double roundUp(double duration) const;

  RobotFile robot_;
  ExcitationOptions options_;
  std::vector<Segment> segments_;
  double duration_ = 0.0;
  double linear_step_ = 0.0;
  double straight_step_ = 0.0;
  double rotation_step_ = 0.0;
};

}  // namespace diffbot_identification
