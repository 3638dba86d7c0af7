#pragma once

// A process that keeps roscpp's clock itself.
//
// On /use_sim_time true roscpp subscribes every process to /clock and sets its time in a thread of
// its own: the network thread reads each message and hands it to roscpp's internal callback queue,
// whose thread wakes to call ros::Time::setNow. In lockstep between two processes /clock comes
// twice a control period, and each hand-off (a wake-up of a thread and the locks the two threads
// share) stood on the loop's path.
//
// So diffbot_sim_node and posture_controller_node start roscpp on wall time (WallTimeArgs with
// kOwnClockKey: no /clock subscription) and, where the master's /use_sim_time is true, put roscpp
// on simulated time themselves with ros::Time::setNow: at 0 before anything reads the time (as
// roscpp does at its start; startOwnClock), then
// - the simulator at each /clock it publishes, just before publishing it, and as a follower
//   (~publish_clock false) at each /clock it receives, through a ClockFollower on its own queue
//   (it steps on them);
// - the controller at each /clock it receives, in the network thread that has read it
//   (ClockFollower): what roscpp's subscription does, without the hand-off.
// Their ros::Time is then the simulated time as before, and timers on it fire as before.
//
// A nodelet manager keeps roscpp's subscription: its other nodelets share the process's clock and
// may start before the simulator.

#include <ros/callback_queue_interface.h>
#include <ros/node_handle.h>
#include <ros/subscriber.h>

#include <cstdint>

namespace diffbot_msgs
{

/// The key /use_sim_time is remapped to in a node that keeps its own clock (nobody sets it):
/// roscpp starts on wall time.
constexpr const char* kOwnClockKey = "/diffbot_keeps_its_own_clock";

/**
 * \brief After ros::init with /use_sim_time remapped to kOwnClockKey: puts roscpp on simulated time
 *        at 0 where the master's /use_sim_time is true (read past the remap: ros::param would read
 *        the remapped key; unset or not a boolean counts as false, as roscpp takes it).
 * \return true when the process is now on simulated time and its owner keeps the clock
 */
bool startOwnClock();

/**
 * \brief A callback queue that calls each callback at once, in the thread that adds it: for a
 *        subscription, roscpp's network thread that has just read the message. Only for short
 *        callbacks that are safe in any thread; nothing is ever queued.
 */
class ImmediateCallbackQueue : public ros::CallbackQueueInterface
{
public:
  /// Calls the callback. A subscription's is busy only while another thread calls it (two
  /// publishers, one of them in this process); its message then stays for the next call.
  void addCallback(const ros::CallbackInterfacePtr& callback, uint64_t owner_id) override;
  /// Nothing is queued, so nothing is removed.
  void removeByID(uint64_t owner_id) override;
};

/**
 * \brief roscpp's /clock subscription for a process that keeps its own clock (startOwnClock true):
 *        ros::Time::setNow at each /clock, by default in the network thread that reads it.
 */
class ClockFollower
{
public:
  /**
   * \param nh any handle of the process ("/clock" is global; a launch file's remap of it applies)
   * \param queue where the callbacks go (outlives this object); null: called at once, in the
   *        network thread (ImmediateCallbackQueue)
   */
  explicit ClockFollower(ros::NodeHandle nh, ros::CallbackQueueInterface* queue = nullptr);
  ClockFollower(const ClockFollower&) = delete;
  ClockFollower& operator=(const ClockFollower&) = delete;

private:
  ImmediateCallbackQueue queue_;  ///< outlives the subscription
  ros::Subscriber subscriber_;
};

}  // namespace diffbot_msgs
