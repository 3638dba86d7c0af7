// The posture controller as a nodelet: with the simulator nodelet in the same manager, odometry and
// wheel commands pass between them as shared pointers, without serialisation or a socket.

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>

#include <memory>
#include <stdexcept>

#include "controller_group.h"

namespace diffbot_control
{

/**
 * \brief Nodelet "diffbot_control/PostureControllerNodelet": the controllers of
 *        posture_controller_node (one robot or ~robots of a fleet) on the manager's threads. A
 *        configuration error is logged in one FATAL line and shuts the manager down, as the node would exit.
 */
class PostureControllerNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    try
    {
      controllers_ = std::make_unique<ControllerGroup>(getNodeHandle(), getPrivateNodeHandle());
    }
    catch (const std::invalid_argument& e)
    {
      NODELET_FATAL("%s", e.what());
      ros::requestShutdown();
    }
  }

  std::unique_ptr<ControllerGroup> controllers_;
};

}  // namespace diffbot_control

PLUGINLIB_EXPORT_CLASS(diffbot_control::PostureControllerNodelet, nodelet::Nodelet)
