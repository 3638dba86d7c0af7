// The posture controller as a nodelet: with the simulator nodelet in the same manager, odometry and
// wheel commands pass between them as shared pointers, without serialisation or a socket.

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <pthread.h>

#include <atomic>
#include <memory>
#include <stdexcept>
#include <thread>

#include <diffbot_msgs/callback_wait.h>
#include <diffbot_msgs/lockstep_host.h>

#include "controller_group.h"

namespace diffbot_control
{

/// Name of the controllers' thread in the manager (at most 15 characters).
constexpr char kThreadName[] = "diffbot_control";

/**
 * \brief Nodelet "diffbot_control/PostureControllerNodelet": the controllers of
 *        posture_controller_node (one robot or ~robots of a fleet) on a thread of their own. A
 *        configuration error is logged in one FATAL line and shuts the manager down, as the node would exit.
 *
 * The callbacks (odometry, goals, the tick timer, the action servers, dynamic_reconfigure) run on
 * the nodelet's own queue, served by one thread, as posture_controller_node's ros::spin() serves
 * them: one at a time, in order. The manager's worker threads would take each callback through
 * two hand-offs (its dispatch thread, then a worker) and one callback per hand-off; this thread is
 * woken once by the odometry and drains every callback queued meanwhile (a fleet's odometry of
 * one period in one wake-up). In lockstep that hand-off is on the critical path of every period,
 * and the thread looks for the next callback for a while before it sleeps (kLockstepLook): the
 * simulator's odometry comes within a round trip through the manager, and a sleep would cost a
 * wake-up each time. (posture_controller_node does not look: across processes roscpp's own threads
 * carry each message, and a looking thread would only take their core.)
 *
 * In lockstep the queue joins the process's lockstep host (diffbot_msgs/lockstep_host.h): while a
 * simulator nodelet of the manager runs lockstep at full speed, its thread serves this queue in
 * its waits for the commands, and this thread stands aside. One thread at a time serves the queue.
 */
class PostureControllerNodelet : public nodelet::Nodelet
{
public:
  ~PostureControllerNodelet() override
  {
    stop_ = true;
    if (guest_)
    {
      guest_->interrupt();
    }
    if (thread_.joinable())
    {
      thread_.join();
    }
    guest_.reset();        // the host no longer serves the queue
    controllers_.reset();  // unsubscribes before the queue goes
  }

private:
  void onInit() override
  {
    ros::NodeHandle nh(getNodeHandle());
    ros::NodeHandle private_nh(getPrivateNodeHandle());
    nh.setCallbackQueue(&queue_);
    private_nh.setCallbackQueue(&queue_);
    try
    {
      controllers_ = std::make_unique<ControllerGroup>(nh, private_nh, false /* keeps_clock: the manager's */);
    }
    catch (const std::invalid_argument& e)
    {
      NODELET_FATAL("%s", e.what());
      ros::requestShutdown();
      return;
    }
    if (controllers_->lockstep())
    {
      guest_ = diffbot_msgs::LockstepHost::ofProcess().join(queue_, [this] { controllers_->flushCommands(); });
    }
    thread_ = std::thread([this] {
      pthread_setname_np(pthread_self(), kThreadName);  // top -H and perf name it
      diffbot_msgs::CallbackWait wait(queue_, controllers_->lockstep() ? kLockstepLook : 0.0, kCallbackWait);
      while (!stop_ && ros::ok())
      {
        if (guest_ && guest_->lend())
        {
          continue;  // a simulator nodelet's thread served the queue meanwhile; ours again now
        }
        wait.callAvailable();
        controllers_->flushCommands();  // every callback queued is served: send what is held
      }
    });
  }

  ros::CallbackQueue queue_;  ///< serves every callback of the controllers; outlives them
  std::unique_ptr<ControllerGroup> controllers_;
  std::unique_ptr<diffbot_msgs::LockstepHost::Guest> guest_;  ///< in lockstep: lent to a simulator nodelet's thread
  std::atomic<bool> stop_{ false };
  std::thread thread_;
};

}  // namespace diffbot_control

PLUGINLIB_EXPORT_CLASS(diffbot_control::PostureControllerNodelet, nodelet::Nodelet)
