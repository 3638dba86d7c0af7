#include <ros/ros.h>

#include "sim_node.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "diffbot_sim");
  diffbot_sim::SimNode node{ ros::NodeHandle(), ros::NodeHandle("~") };
  if (!node.configured())
  {
    ROS_FATAL("diffbot_sim: %s", node.error().c_str());
    return 1;
  }
  return node.run();
}
