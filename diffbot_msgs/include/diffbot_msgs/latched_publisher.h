#pragma once

// A latched topic without roscpp's cost of latching.
//
// roscpp serialises every message published on a latched topic, to keep it for the subscribers
// that connect later, even when every subscriber is in the same process and is handed the message
// as a shared pointer; for a message with a header its publication then deserialises the header,
// writes its sequence number and serialises it again. In a lockstep fleet of 100 in one nodelet
// manager the latched odometry and wheel_cmd cost the simulator's thread about a third of each
// period that way. This publisher keeps a pointer to the last message instead, and sends that one
// message, serialised once, to each subscriber that connects later, from the publication's connect
// callback (run on the publisher's callback queue, as roscpp runs every connect callback).
//
// What a subscriber sees is what roscpp's latching gives it: the last message published before its
// connection, then every one after. Neither is atomic with the connection: a message published
// while the connection comes up can reach the new subscriber twice (roscpp's latch can even deliver
// the message before it after it). Our receivers take a repeated message as one: the simulator
// drops a command older than its tick and takes the same tick's command again unchanged; the
// controller computes a tick once, on odometry newer than its last tick.
//
// Unlike roscpp's, this latch answers connections, not subscribers: roscpp gives all subscribers of
// a topic in one process one connection, so a second subscriber in a process that already has one
// gets only what is published after it subscribed (docs/SAFETY.md, Limitations).

#include <ros/ros.h>

#include <boost/shared_ptr.hpp>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

namespace diffbot_msgs
{

/// \brief A publication that, when latching, sends its last message to each late subscriber.
template <class M>
class LatchedPublisher
{
public:
  /**
   * \brief Advertises `topic`. \param nh node handle whose callback queue runs the connect callback
   * \param topic topic name, resolved by `nh` \param queue_size roscpp's queue per subscriber link
   * [messages] \param latch false: a plain publication that keeps nothing
   */
  void advertise(ros::NodeHandle& nh, const std::string& topic, uint32_t queue_size, bool latch)
  {
    if (!latch)
    {
      pub_ = nh.advertise<M>(topic, queue_size);
      return;
    }
    latch_ = std::make_shared<Latch>();
    pub_ = nh.advertise<M>(topic, queue_size, [latch = latch_](const ros::SingleSubscriberPublisher& subscriber) {
      const boost::shared_ptr<const M> last = latch->get();
      if (last)
      {
        subscriber.publish(*last);  // to this subscriber alone
      }
    });
  }

  /// \brief Publishes `msg`, which must not change afterwards, and keeps it while latching.
  void publish(const boost::shared_ptr<M>& msg) const
  {
    if (latch_)
    {
      latch_->set(msg);
    }
    pub_.publish(msg);
  }

  /// \brief The publication (topic name, subscriber count).
  const ros::Publisher& publisher() const { return pub_; }

private:
  /// The last message, shared with the connect callback, which roscpp may hold beyond this object.
  class Latch
  {
  public:
    void set(boost::shared_ptr<const M> msg)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_ = std::move(msg);
    }
    boost::shared_ptr<const M> get() const
    {
      std::lock_guard<std::mutex> lock(mutex_);
      return last_;
    }

  private:
    mutable std::mutex mutex_;
    boost::shared_ptr<const M> last_;
  };

  ros::Publisher pub_;
  std::shared_ptr<Latch> latch_;  ///< null when not latching
};

}  // namespace diffbot_msgs
