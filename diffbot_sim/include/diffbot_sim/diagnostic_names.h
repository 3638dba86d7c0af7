#pragma once

// Names of the simulator's diagnostics that other nodes and tests look for on /diagnostics, and
// the reader of its lockstep report.

#include <diagnostic_msgs/DiagnosticArray.h>

#include <cstdint>
#include <optional>
#include <string>

namespace diffbot_sim
{

/// Name of the per-robot diagnostic task reporting lockstep (prefixed by "<robot> " in a fleet).
constexpr char kLockstepDiagnosticName[] = "lockstep";
/// Key of a value of the "lockstep" diagnostic: the fully resolved wheel_cmd topic of the robot it
/// waits for. A client finds its robot's status by this key and its own resolved wheel_cmd.
constexpr char kLockstepDiagnosticKey[] = "wheel_cmd";
/// Key of a value of the "lockstep" diagnostic: the last control tick the simulator waited at (or,
/// without a commander, passed), in whole nanoseconds of simulated time [ns].
constexpr char kLockstepTickKey[] = "tick [ns]";

/// \brief One robot's "lockstep" status as the simulator published it.
struct LockstepReport
{
  uint8_t level = diagnostic_msgs::DiagnosticStatus::STALE;  ///< OK: in step with a commander
  std::string message;                                      ///< the status's summary
  int64_t tick_ns = -1;  ///< value of kLockstepTickKey [ns]; -1 when absent or unreadable
};

/**
 * \brief The lockstep status in `msg` of the robot whose resolved wheel_cmd topic is `topic`.
 * \return nothing when `msg` has no such status
 */
inline std::optional<LockstepReport> findLockstepReport(const diagnostic_msgs::DiagnosticArray& msg,
                                                        const std::string& topic)
{
  for (const auto& status : msg.status)
  {
    bool ours = false;
    LockstepReport report;
    for (const auto& value : status.values)
    {
      ours = ours || (value.key == kLockstepDiagnosticKey && value.value == topic);
      if (value.key == kLockstepTickKey)
      {
        try
        {
          report.tick_ns = std::stoll(value.value);
        }
        catch (const std::exception&)
        {
          report.tick_ns = -1;
        }
      }
    }
    if (ours)
    {
      report.level = status.level;
      report.message = status.message;
      return report;
    }
  }
  return std::nullopt;
}

}  // namespace diffbot_sim
