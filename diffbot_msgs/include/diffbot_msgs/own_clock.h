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
//   (ClockFollower): what roscpp's subscription does, without the hand-off;
// - or, in lockstep with ~clock_from_odom true, the controller at each odometry of its (first)
//   robot, from its header.stamp, in the network thread that has read it, and no /clock at all
//   (ClockFollower::ofStamps): diffbot_sim stamps the odometry of every period with the /clock it
//   publishes with it, so the time is the same, and two messages a control period fewer cross
//   between the processes.
// Their ros::Time is then the simulated time as before, and timers on it fire as before.
//
// A nodelet manager keeps roscpp's subscription: its other nodelets share the process's clock and
// may start before the simulator.

#include <ros/callback_queue_interface.h>
#include <ros/node_handle.h>
#include <ros/subscriber.h>

#include <ros/time.h>
#include <ros/transport_hints.h>

#include <cstdint>
#include <memory>
#include <string>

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

  /**
   * \brief The clock taken from the header stamps of a topic instead of /clock: ros::Time::setNow
   *        at each message's header.stamp, forward or back, in the network thread that reads it.
   *        Only where every /clock comes with a message of that topic stamped with it, on one
   *        connection (diffbot_sim in lockstep: a robot's odometry of every period).
   *
   * Made before the process's other subscribers of the topic: roscpp hands a message to a topic's
   * callbacks in the order they subscribed, so the time is set before the others are queued (and
   * the message is deserialised once, here, for all of them).
   * \tparam M a message type with a std_msgs/Header `header`
   * \param nh the handle the topic is resolved in (its remaps apply)
   * \param topic the topic, relative to nh
   * \param hints the transport the process's other subscribers ask for (the first subscriber's wins)
   */
  template <class M>
  static std::unique_ptr<ClockFollower> ofStamps(ros::NodeHandle nh, const std::string& topic,
                                                 const ros::TransportHints& hints);

private:
  ClockFollower() = default;
  /// Subscribes `options` with its callbacks on `queue`, or null: at once (queue_).
  void subscribe(ros::NodeHandle& nh, ros::SubscribeOptions& options, ros::CallbackQueueInterface* queue);

  ImmediateCallbackQueue queue_;  ///< outlives the subscription
  ros::Subscriber subscriber_;
};

template <class M>
std::unique_ptr<ClockFollower> ClockFollower::ofStamps(ros::NodeHandle nh, const std::string& topic,
                                                       const ros::TransportHints& hints)
{
  constexpr uint32_t kStampQueue = 1;  ///< messages kept for the callback: only the newest counts [-]
  std::unique_ptr<ClockFollower> follower(new ClockFollower());
  ros::SubscribeOptions options;
  options.init<M>(topic, kStampQueue, [](const typename M::ConstPtr& msg) { ros::Time::setNow(msg->header.stamp); });
  options.transport_hints = hints;
  follower->subscribe(nh, options, nullptr);
  return follower;
}

}  // namespace diffbot_msgs
