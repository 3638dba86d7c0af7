// path_publisher: odometry -> nav_msgs/Path for rviz (see path_publisher.h).
#include "path_publisher.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "path_publisher");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  diffbot_bringup::PathPublisher node(nh, pnh);
  ros::spin();
  return 0;
}
