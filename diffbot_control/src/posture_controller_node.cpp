// posture_controller_node: drives the robot (or a fleet, ~robots) to a goal posture with the law of
// Cerkala et al. (2015).

#include <diffbot_msgs/own_clock.h>
#include <diffbot_msgs/wall_time_args.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <cstdlib>
#include <memory>
#include <stdexcept>

#include "controller_group.h"

int main(int argc, char** argv)
{
  // roscpp on wall time, without its /clock subscription: the node takes /clock itself, in the
  // network thread that reads it, or in lockstep with ~clock_from_odom the odometry's stamps
  // (diffbot_msgs/own_clock.h, ControllerGroup).
  diffbot_msgs::WallTimeArgs args(argc, argv, diffbot_msgs::kOwnClockKey);
  ros::init(args.argc(), args.argv(), "posture_controller");
  ros::NodeHandle nh;  // the robot's namespace: topics, action and the keys of diffbot.yaml
  const bool keeps_clock = diffbot_msgs::startOwnClock();  // then the group sets it (~clock_from_odom)
  ros::NodeHandle private_nh("~");
  std::unique_ptr<diffbot_control::ControllerGroup> controllers;
  try
  {
    controllers = std::make_unique<diffbot_control::ControllerGroup>(nh, private_nh, keeps_clock);
  }
  catch (const std::invalid_argument& e)
  {
    ROS_FATAL("%s", e.what());
    return EXIT_FAILURE;
  }
  // ros::spin(), and after every batch of callbacks the wheel commands a lockstep fleet holds back
  // to send together (ControllerGroup::flushCommands). It sleeps between callbacks, unlike the
  // nodelet's thread (posture_controller_nodelet.cpp): across processes roscpp's own threads take
  // each message in and out, and a thread looking for callbacks would only take their core.
  ros::CallbackQueue& queue = *ros::getGlobalCallbackQueue();
  while (ros::ok())
  {
    queue.callAvailable(ros::WallDuration(diffbot_control::kCallbackWait));
    controllers->flushCommands();
  }
  return EXIT_SUCCESS;
}
