// diffbot_msgs::DiagnosticsListeners (rostest, one process): counts the subscribers of
// /diagnostics from the connect callbacks of its own advertisement, beside another publisher of
// the topic in the process (as diagnostic_updater's), and for subscribers that were there first.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <diffbot_msgs/diagnostics_listeners.h>
#include <gtest/gtest.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <functional>

namespace
{

constexpr double kDeadline = 10.0;   ///< longest wait for a condition [s, wall]
constexpr double kServeWait = 0.01;  ///< one wait on the publisher's queue [s, wall]
constexpr uint32_t kQueue = 1;       ///< [messages]

/// Serves `queue` until `done` holds or kDeadline passes; true when it held.
bool serveUntil(ros::CallbackQueue& queue, const std::function<bool()>& done)
{
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(kDeadline);
  while (!done() && ros::WallTime::now() < deadline)
  {
    queue.callAvailable(ros::WallDuration(kServeWait));
  }
  return done();
}

void ignore(const diagnostic_msgs::DiagnosticArray::ConstPtr& /*msg*/) {}

TEST(DiagnosticsListeners, CountsSubscribersThatComeAndGo)
{
  ros::CallbackQueue queue;
  ros::NodeHandle nh;
  nh.setCallbackQueue(&queue);
  // The updater's advertisement first, as in the nodes.
  ros::Publisher updater = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", kQueue);
  diffbot_msgs::DiagnosticsListeners listeners(nh);
  queue.callAvailable(ros::WallDuration(kServeWait));
  EXPECT_FALSE(listeners.any()) << "nobody subscribes yet";

  ros::NodeHandle sub_nh;
  ros::Subscriber sub = sub_nh.subscribe("/diagnostics", kQueue, &ignore);
  EXPECT_TRUE(serveUntil(queue, [&listeners] { return listeners.any(); })) << "the subscriber never counted";
  sub.shutdown();
  EXPECT_TRUE(serveUntil(queue, [&listeners] { return !listeners.any(); })) << "the subscriber that left still counts";
}

TEST(DiagnosticsListeners, CountsASubscriberThatWasThereFirst)
{
  ros::CallbackQueue queue;
  ros::NodeHandle nh;
  nh.setCallbackQueue(&queue);
  ros::Publisher updater = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", kQueue);
  ros::NodeHandle sub_nh;
  ros::Subscriber sub = sub_nh.subscribe("/diagnostics", kQueue, &ignore);
  ASSERT_TRUE(serveUntil(queue, [&updater] { return updater.getNumSubscribers() > 0; })) << "no connection";

  diffbot_msgs::DiagnosticsListeners listeners(nh);  // after the subscriber has connected
  EXPECT_TRUE(serveUntil(queue, [&listeners] { return listeners.any(); })) << "the earlier subscriber never counted";
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_diagnostics_listeners");
  ros::NodeHandle nh;  // starts roscpp
  return RUN_ALL_TESTS();
}
