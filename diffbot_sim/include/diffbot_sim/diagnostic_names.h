#pragma once

// Names of the simulator's diagnostics that other nodes and tests look for on /diagnostics.

namespace diffbot_sim
{

/// Name of the per-robot diagnostic task reporting lockstep (prefixed by "<robot> " in a fleet).
constexpr char kLockstepDiagnosticName[] = "lockstep";
/// Key of a value of the "lockstep" diagnostic: the fully resolved wheel_cmd topic of the robot it
/// waits for. A client finds its robot's status by this key and its own resolved wheel_cmd.
constexpr char kLockstepDiagnosticKey[] = "wheel_cmd";

}  // namespace diffbot_sim
