#pragma once

// What the master knows of the graph, for tests that check who is connected to what.

#include <ros/master.h>
#include <ros/this_node.h>

#include <optional>
#include <string>
#include <vector>

namespace diffbot_testing
{

/// \brief The nodes the master lists as subscribers of `topic` (getSystemState); none when it did not answer.
inline std::optional<std::vector<std::string>> subscribersOf(const std::string& topic)
{
  XmlRpc::XmlRpcValue request;
  XmlRpc::XmlRpcValue response;
  XmlRpc::XmlRpcValue state;
  request[0] = ros::this_node::getName();
  if (!ros::master::execute("getSystemState", request, response, state, false))
  {
    return std::nullopt;
  }
  std::vector<std::string> nodes;
  XmlRpc::XmlRpcValue& subscriptions = state[1];
  for (int i = 0; i < subscriptions.size(); ++i)
  {
    if (static_cast<std::string>(subscriptions[i][0]) == topic)
    {
      for (int j = 0; j < subscriptions[i][1].size(); ++j)
      {
        nodes.push_back(static_cast<std::string>(subscriptions[i][1][j]));
      }
    }
  }
  return nodes;
}

}  // namespace diffbot_testing
