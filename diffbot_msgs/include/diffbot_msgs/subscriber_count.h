#pragma once

// Whether a publication has subscribers, known without asking roscpp.
//
// ros::Publisher::getNumSubscribers() and every publish() look the topic up by a linear search of
// all the process's publications, under a lock all its threads share: in a nodelet manager with a
// fleet of 100 that is some 1,400 string comparisons per call. A message that is published every
// control period to nobody (controller_state without a listener, an action's latched status)
// costs that search, and the message's construction and serialisation, for nothing. This count is
// kept from the publication's connect and disconnect callbacks instead: a subscriber counts from
// the moment roscpp calls its connect callback on the publisher's callback queue (a message
// published before that is not sent to it, as one published before its connection was not), and
// stops counting at its disconnect callback.

#include <ros/ros.h>

#include <atomic>
#include <memory>

namespace diffbot_msgs
{

/// \brief Counts a publication's subscribers from its connect and disconnect callbacks.
class SubscriberCount
{
public:
  /// \brief The connect callback to pass to NodeHandle::advertise().
  ros::SubscriberStatusCallback onConnect() const
  {
    return [count = count_](const ros::SingleSubscriberPublisher&) { ++*count; };
  }

  /// \brief The disconnect callback to pass to NodeHandle::advertise().
  ros::SubscriberStatusCallback onDisconnect() const
  {
    return [count = count_](const ros::SingleSubscriberPublisher&) { --*count; };
  }

  /// \brief Whether any subscriber is connected; safe from any thread.
  bool any() const { return count_->load() > 0; }

private:
  /// Shared with the callbacks, which roscpp may hold beyond this object.
  std::shared_ptr<std::atomic<int>> count_ = std::make_shared<std::atomic<int>>(0);
};

}  // namespace diffbot_msgs
