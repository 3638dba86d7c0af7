// The simulator as a nodelet: the same SimNode as diffbot_sim_node, run on a thread of its own in a
// nodelet manager, so a controller nodelet in the same manager gets odometry without serialisation.

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>

#include <pthread.h>

#include <memory>
#include <thread>

#include "sim_node.h"

namespace diffbot_sim
{

/// Name of the simulator's thread in the manager (at most 15 characters).
constexpr char kThreadName[] = "diffbot_sim";

/**
 * \brief Nodelet "diffbot_sim/SimNodelet": runs SimNode's loop on its own thread. The parameters are
 *        those of diffbot_sim_node (the nodelet's namespace and private namespace). A configuration
 *        error is logged in one FATAL line and shuts the manager down, as the node would exit.
 */
class SimNodelet : public nodelet::Nodelet
{
public:
  ~SimNodelet() override
  {
    if (node_)
    {
      node_->stop();
    }
    if (thread_.joinable())
    {
      thread_.join();
    }
  }

private:
  void onInit() override
  {
    node_ = std::make_unique<SimNode>(getNodeHandle(), getPrivateNodeHandle(), true /* look_for_commands */);
    if (!node_->configured())
    {
      NODELET_FATAL("diffbot_sim: %s", node_->error().c_str());
      ros::requestShutdown();
      return;
    }
    thread_ = std::thread([this] {
      pthread_setname_np(pthread_self(), kThreadName);  // top -H and perf name it
      node_->run();
    });
  }

  std::unique_ptr<SimNode> node_;
  std::thread thread_;
};

}  // namespace diffbot_sim

PLUGINLIB_EXPORT_CLASS(diffbot_sim::SimNodelet, nodelet::Nodelet)
