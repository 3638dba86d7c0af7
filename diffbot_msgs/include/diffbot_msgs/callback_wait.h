#pragma once

// Serving a roscpp callback queue in a lockstep loop: look before sleeping.
//
// A thread blocked in CallbackQueue::callAvailable(timeout) sleeps on a condition variable, and
// each message that comes for it then costs a wake-up through the kernel: the publishing thread's
// futex call and the woken thread's return, some microseconds each on a VM, several times the
// work of one robot's period. In lockstep at full speed the messages a thread waits for come in
// bursts (a fleet's odometry, its commands) or within a round trip, so the waiting thread looks at
// its queue for a short while, yielding the core at each look, before it falls back to sleeping.
// It looks only while callbacks keep coming that fast; an idle or paced node sleeps as before.

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <thread>

namespace diffbot_msgs
{

/**
 * \brief Serves a callback queue: while callbacks come at most `poll` apart, waits for the next one
 *        by looking at the queue (yielding between looks) for up to `poll` before sleeping.
 */
class CallbackWait
{
public:
  /**
   * \param queue the queue to serve (outlives this object)
   * \param poll how long to look before sleeping, while callbacks come at most this far apart
   *        [s, wall]; 0: always sleep
   * \param block longest sleep of one wait [s, wall] (how soon the caller sees a stop request)
   */
  CallbackWait(ros::CallbackQueue& queue, double poll, double block) : queue_(queue), poll_(poll), block_(block) {}

  /// \brief Calls the callbacks available, waiting for one first as the class says.
  void callAvailable()
  {
    const ros::WallTime start = ros::WallTime::now();
    if (!poll_.isZero() && start - last_call_ <= poll_)
    {
      const ros::WallTime end = start + poll_;
      while (queue_.isEmpty() && ros::WallTime::now() < end)
      {
        std::this_thread::yield();
      }
    }
    queue_.callAvailable(queue_.isEmpty() ? block_ : ros::WallDuration(0.0));
    if (ros::WallTime::now() - start < block_)
    {
      last_call_ = ros::WallTime::now();  // served callbacks, did not time out
    }
  }

private:
  ros::CallbackQueue& queue_;
  ros::WallDuration poll_;
  ros::WallDuration block_;
  ros::WallTime last_call_;  ///< when callbacks were last served [wall]
};

}  // namespace diffbot_msgs
