#pragma once

// Diagnostics built only while somebody listens.
//
// diagnostic_updater::Updater::update() runs every task of the updater and publishes /diagnostics
// at each ~diagnostic_period of ROS time, whether or not anybody subscribes. In lockstep at 100x
// real time that is a hundred times a wall second for each updater (a controller group has one per
// robot), on the thread that the lockstep loop waits for. DiagnosticsListeners counts the
// subscribers of /diagnostics from the connect callbacks of a second advertisement of the topic
// in the process: roscpp shares the publication between the two, and calls a new advertisement's
// connect callback for the subscribers already connected too. The owner calls update() only while
// any() is true; a subscriber that connects gets the next report within ~diagnostic_period, as it
// would have anyway. The owner's force_update() (a stall, a fault) is not held back.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <diffbot_msgs/subscriber_count.h>
#include <ros/ros.h>

namespace diffbot_msgs
{

/// \brief Whether /diagnostics has a subscriber, from connect callbacks (no lookup per call).
class DiagnosticsListeners
{
public:
  /// \param nh a handle whose callback queue is served (the connect callbacks run on it)
  explicit DiagnosticsListeners(ros::NodeHandle nh)
    : publisher_(nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", kQueue, count_.onConnect(),
                                                                 count_.onDisconnect()))
  {
  }

  /// \brief True while /diagnostics has a subscriber; safe from any thread.
  bool any() const { return count_.any(); }

private:
  /// As diagnostic_updater's advertisement: the first one of the process sets it [messages].
  static constexpr uint32_t kQueue = 1;

  SubscriberCount count_;      ///< before publisher_: its callbacks are passed to the advertisement
  ros::Publisher publisher_;   ///< never published on; kept for its connect callbacks
};

}  // namespace diffbot_msgs
