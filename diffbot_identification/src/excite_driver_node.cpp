// excite_driver: drives the robot of its namespace through the excitation of
// include/diffbot_identification/excitation.h (launch/excite.launch records it for the identification).
// Exit code: 0 done, 1 stopped early (box, stale odometry), 2 bad configuration, 3 interrupted.

#include <ros/ros.h>

#include <csignal>
#include <memory>
#include <stdexcept>

#include "excite_driver.h"

namespace
{
void onSigint(int /*signal*/)
{
  // Not ros::shutdown(): the driver commands zero first, then exits.
  diffbot_identification::ExciteDriver::requestStop();
}
}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "excite_driver", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, onSigint);
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  std::unique_ptr<diffbot_identification::ExciteDriver> driver;
  try
  {
    driver = std::make_unique<diffbot_identification::ExciteDriver>(nh, private_nh);
  }
  catch (const std::invalid_argument& e)
  {
    ROS_FATAL("excite_driver: %s", e.what());
    return diffbot_identification::kExciteConfigError;
  }
  return driver->run();
}
