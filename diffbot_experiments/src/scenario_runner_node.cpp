// scenario_runner: runs a scenario (diffbot_experiments/config/four_points.yaml) through the posture
// controller and writes the results; the exit code says whether every goal was reached.

#include <ros/ros.h>

#include "scenario_runner.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "scenario_runner");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  diffbot_experiments::ScenarioRunner runner(nh, private_nh);
  return runner.run();
}
