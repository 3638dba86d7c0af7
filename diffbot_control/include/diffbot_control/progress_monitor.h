#pragma once

#include <cstdint>

namespace diffbot_control
{

/// A goal makes progress when the law's Lyapunov function falls below this share of its lowest value
/// so far [-]: 1 % screens out the jitter of a robot that is blocked or ignores its commands, and a
/// converging approach falls by far more than that within any patience of a few seconds.
constexpr double kProgressFraction = 0.01;

/**
 * \brief Judges whether a goal still makes progress, as move_base's controller_patience does, by the
 *        posture law's own Lyapunov function (PostureLaw::lyapunov(), non-increasing along the ideal
 *        closed loop): progress is a new lowest value, at least kProgressFraction below the previous
 *        one. A slow but converging approach keeps making progress; a blocked robot, or a base that
 *        ignores its commands, does not.
 */
class ProgressMonitor
{
public:
  /// \param patience the longest time without progress [s], > 0
  explicit ProgressMonitor(double patience) : patience_(patience) {}

  /// \brief Forgets the lowest value: the next observe() starts counting (a new goal, a jump of time).
  void restart() { started_ = false; }

  /**
   * \brief Takes the Lyapunov function's value at a tick.
   * \param value V at the tick [-, PostureLaw::lyapunov()]
   * \param now_ns the tick [ns]
   * \return true while the goal has made progress within the last patience seconds
   */
  bool observe(double value, int64_t now_ns);

  /// \brief Time since the latest progress, at the latest observe() [s].
  double sinceProgress() const { return since_progress_; }
  /// \brief The longest time without progress [s].
  double patience() const { return patience_; }

private:
  double patience_;
  bool started_ = false;
  double lowest_ = 0.0;         ///< the lowest value so far [-]
  int64_t progress_ns_ = 0;     ///< the tick of the latest progress [ns]
  double since_progress_ = 0.0;  ///< [s]
};

}  // namespace diffbot_control
