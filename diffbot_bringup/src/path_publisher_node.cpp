// path_publisher: odometry -> nav_msgs/Path for rviz (see path_publisher.h).
#include <diffbot_msgs/wall_time_args.h>

#include "path_publisher.h"

namespace
{
/// What /use_sim_time is remapped to (nobody sets it): the node's time is the odometry's stamps.
constexpr const char* kWallTimeKey = "/path_publisher_runs_on_odometry_time";
}  // namespace

int main(int argc, char** argv)
{
  diffbot_msgs::WallTimeArgs args(argc, argv, kWallTimeKey);
  ros::init(args.argc(), args.argv(), "path_publisher");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  diffbot_bringup::PathPublisher node(nh, pnh);
  ros::spin();
  return 0;
}
