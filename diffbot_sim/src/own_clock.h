#pragma once

// The simulator's process keeps roscpp's clock itself.
//
// On /use_sim_time true roscpp subscribes every process to /clock, the simulator's own too. Each
// /clock the simulator publishes (two a control period at the default rates) then also goes to its
// own process: to roscpp's internal callback queue, with a wake-up of the thread that serves it and
// the locks the two threads then share, only to set the time the simulator has just decided. In
// lockstep between two processes that was a tenth of each control period's wall time.
//
// So diffbot_sim_node starts roscpp on wall time (WallTimeArgs with kOwnClockKey: no /clock
// subscription) and, where the master's /use_sim_time is true, puts roscpp on simulated time itself
// with ros::Time::setNow: at 0 before anything reads the time (as roscpp does at its start), then
// at each /clock it publishes, just before publishing it; as a follower (~publish_clock false) at
// each /clock it receives, as roscpp's own subscription would. Its ros::Time is then the simulated
// time as before, set at the tick rather than a thread hop after it.
//
// A nodelet manager keeps roscpp's subscription: its other nodelets share the process's clock and
// may start before the simulator.

namespace diffbot_sim
{

/// The key /use_sim_time is remapped to in diffbot_sim_node (nobody sets it): roscpp starts on wall time.
constexpr const char* kOwnClockKey = "/diffbot_sim_keeps_its_own_clock";

/**
 * \brief After ros::init with /use_sim_time remapped to kOwnClockKey: puts roscpp on simulated time
 *        at 0 where the master's /use_sim_time is true (read past the remap: ros::param would read
 *        the remapped key; unset or not a boolean counts as false, as roscpp takes it).
 * \return true when the process is now on simulated time and its owner keeps the clock
 */
bool startOwnClock();

}  // namespace diffbot_sim
