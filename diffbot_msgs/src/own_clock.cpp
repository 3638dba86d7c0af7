#include "diffbot_msgs/own_clock.h"

#include <ros/master.h>
#include <ros/this_node.h>
#include <ros/time.h>
#include <rosgraph_msgs/Clock.h>

namespace diffbot_msgs
{

namespace
{
/// Messages of /clock kept for the callback: only the newest counts [-].
constexpr uint32_t kClockQueue = 1;

/// The master's /use_sim_time, past the remap.
bool masterUsesSimTime()
{
  // What ros::param::get does, without resolving the key through the remappings.
  XmlRpc::XmlRpcValue request;
  XmlRpc::XmlRpcValue response;
  XmlRpc::XmlRpcValue payload;
  request[0] = ros::this_node::getName();
  request[1] = "/use_sim_time";
  if (!ros::master::execute("getParam", request, response, payload, true))
  {
    return false;  // not set
  }
  return payload.getType() == XmlRpc::XmlRpcValue::TypeBoolean && static_cast<bool>(payload);
}
}  // namespace

bool startOwnClock()
{
  if (!masterUsesSimTime())
  {
    return false;
  }
  ros::Time::setNow(ros::Time());  // simulated time from 0, as roscpp starts it, before anything reads it
  return true;
}

void ImmediateCallbackQueue::addCallback(const ros::CallbackInterfacePtr& callback, uint64_t /*owner_id*/)
{
  if (callback->ready())
  {
    callback->call();
  }
}

void ImmediateCallbackQueue::removeByID(uint64_t /*owner_id*/) {}

ClockFollower::ClockFollower(ros::NodeHandle nh, ros::CallbackQueueInterface* queue)
{
  ros::SubscribeOptions options;
  options.init<rosgraph_msgs::Clock>("/clock", kClockQueue,
                                     [](const rosgraph_msgs::Clock::ConstPtr& msg) { ros::Time::setNow(msg->clock); });
  // The transport as roscpp's own subscription asks for it (no tcpNoDelay): the lockstep loop does
  // not wait for /clock (controllers tick on the odometry), and tcpNoDelay measured no faster
  // (docs/BENCHMARKS.md, item 8).
  subscribe(nh, options, queue);
}

void ClockFollower::subscribe(ros::NodeHandle& nh, ros::SubscribeOptions& options, ros::CallbackQueueInterface* queue)
{
  options.callback_queue = queue != nullptr ? queue : &queue_;
  subscriber_ = nh.subscribe(options);
}

}  // namespace diffbot_msgs
