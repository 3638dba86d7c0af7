#include "own_clock.h"

#include <ros/master.h>
#include <ros/this_node.h>
#include <ros/time.h>

namespace diffbot_sim
{

namespace
{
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

}  // namespace diffbot_sim
