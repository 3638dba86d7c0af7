#include <diffbot_msgs/own_clock.h>
#include <diffbot_msgs/wall_time_args.h>
#include <ros/ros.h>

#include "sim_node.h"

int main(int argc, char** argv)
{
  // roscpp on wall time, without its /clock subscription: the node keeps the clock (diffbot_msgs/own_clock.h).
  diffbot_msgs::WallTimeArgs args(argc, argv, diffbot_msgs::kOwnClockKey);
  ros::init(args.argc(), args.argv(), "diffbot_sim");
  ros::NodeHandle nh;
  const bool keeps_clock = diffbot_msgs::startOwnClock();
  diffbot_sim::SimNode node{ nh, ros::NodeHandle("~"), false, keeps_clock };
  if (!node.configured())
  {
    ROS_FATAL("diffbot_sim: %s", node.error().c_str());
    return 1;
  }
  return node.run();
}
