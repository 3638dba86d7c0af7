#pragma once

// Latest-message capture of a topic: the newest message and a count, with a wait on the count.

#include <ros/ros.h>

#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <utility>

#include "diffbot_testing/wait.h"

namespace diffbot_testing
{

/**
 * \brief Subscribes to a topic and keeps the latest message and a count.
 */
template <typename Msg>
class Latest
{
public:
  /// \param nh node handle \param topic topic name, relative to nh \param queue subscriber queue size
  Latest(ros::NodeHandle& nh, const std::string& topic, uint32_t queue = 100)
  {
    sub_ = nh.subscribe<Msg>(topic, queue, [this](const typename Msg::ConstPtr& msg) {
      std::lock_guard<std::mutex> lock(mutex_);
      msg_ = msg;
      ++count_;
      if (on_message_)
      {
        on_message_(*msg);
      }
    });
  }

  /// \brief Latest message, or nullptr before the first.
  typename Msg::ConstPtr get() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return msg_;
  }

  /// \brief Number of messages received.
  size_t count() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return count_;
  }

  /// \brief Waits (wall deadline) until at least n messages have arrived in total.
  bool waitForCount(size_t n, double timeout = kStartupTimeout)
  {
    return waitFor([&] { return count() >= n; }, timeout);
  }

  /// \brief Optional hook called for every message in the callback (for recording series).
  void onMessage(std::function<void(const Msg&)> hook) { on_message_ = std::move(hook); }

  /// \brief Number of publishers connected.
  uint32_t publishers() const { return sub_.getNumPublishers(); }

private:
  ros::Subscriber sub_;
  mutable std::mutex mutex_;
  typename Msg::ConstPtr msg_;
  size_t count_ = 0;
  std::function<void(const Msg&)> on_message_;
};

}  // namespace diffbot_testing
