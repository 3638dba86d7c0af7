#include "controller_group.h"

#include <diffbot_msgs/param_reader.h>
#include <nav_msgs/Odometry.h>

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace diffbot_control
{

ControllerGroup::ControllerGroup(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh, bool keeps_clock)
{
  diffbot_msgs::ParamReader private_reader(private_nh);
  const std::vector<std::string> fleet = diffbot_msgs::readFleet(private_reader);
  bool clock_from_odom = false;
  private_reader.readBool("clock_from_odom", clock_from_odom, false);
  if (!private_reader.ok())
  {
    throw std::invalid_argument(private_reader.error());
  }
  const ControllerParams params = readControllerParams(nh, private_nh);
  if (clock_from_odom && !params.lockstep)
  {
    throw std::invalid_argument("parameter '" + private_nh.resolveName("clock_from_odom") +
                                "' = true needs '" + nh.resolveName("lockstep") +
                                "' = true: only a lockstep simulator stamps the odometry of every /clock with it");
  }
  if (clock_from_odom && !keeps_clock)
  {
    throw std::invalid_argument("parameter '" + private_nh.resolveName("clock_from_odom") +
                                "' = true is for posture_controller_node on /use_sim_time true: a nodelet's clock "
                                "is its manager's, and on wall time there is no simulated clock to take");
  }
  if (keeps_clock)
  {
    // Before the controllers subscribe their odometry (ClockFollower::ofStamps): the time of a
    // message is set before the controllers see it.
    clock_ = clock_from_odom ? diffbot_msgs::ClockFollower::ofStamps<nav_msgs::Odometry>(
                                   fleet.empty() ? nh : ros::NodeHandle(nh, fleet.front()), "odom",
                                   PostureController::odomTransport()) :
                               std::make_unique<diffbot_msgs::ClockFollower>(nh);
  }
  tf_buffer_ = std::make_shared<tf2_ros::Buffer>();
  // "/tf" through the node handle, so a launch file's remap of /tf applies (in a nodelet too). On
  // a queue of its own that no thread waits on: the transforms are taken into the buffer before a
  // controller reads it (a goal's transform, PostureController::takeTransforms) and each time the
  // owner has served the controllers' callbacks (flushCommands). A simulator sends TF at every
  // odometry period; a thread waiting on its queue would be woken for each message, in lockstep
  // two wake-ups a control period the controllers never wait for.
  ros::NodeHandle tf_nh(nh);
  tf_nh.setCallbackQueue(&tf_queue_);
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, tf_nh, false /* spin_thread */);
  if (params.output == OutputType::kWheelCmd)
  {
    // First, every robot's wheel_cmd: roscpp finds the publication of each publish by a linear
    // search of the process's publications in the order they were first advertised, and the
    // commands go out every control period while the rest of a controller's dozen (state, actions,
    // reconfigure, diagnostics) seldom or never. A controller's own advertise of its wheel_cmd
    // then joins this publication.
    for (const std::string& robot : fleet)
    {
      command_places_.push_back(
          ros::NodeHandle(nh, robot).advertise<diffbot_msgs::WheelVelocities>("wheel_cmd", kOutputQueueSize));
    }
  }
  if (fleet.empty())
  {
    controllers_.push_back(std::make_unique<PostureController>(nh, private_nh, params, tf_buffer_));
  }
  for (const std::string& robot : fleet)
  {
    controllers_.push_back(std::make_unique<PostureController>(ros::NodeHandle(nh, robot),
                                                               ros::NodeHandle(private_nh, robot), params, tf_buffer_));
  }
  if (!fleet.empty())
  {
    ROS_INFO("posture controllers for %zu robots, %s to %s", fleet.size(), nh.resolveName(fleet.front()).c_str(),
             nh.resolveName(fleet.back()).c_str());
  }
  grid_.period_ns = params.controlPeriodNs();
  lockstep_ = params.lockstep;
  for (auto& controller : controllers_)
  {
    // A topic goal waits for the next tick; in lockstep the timer may be armed further ahead.
    controller->setTickRequest([this] { scheduleNextTick(ros::Time::now()); });
    controller->setTransformIntake([this] { tf_queue_.callAvailable(); });
    if (clock_from_odom)
    {
      controller->takeClockFromOdometry();
    }
    if (lockstep_ && controllers_.size() > 1)
    {
      controller->holdCommands([this] {
        if (++held_commands_ >= controllers_.size())
        {
          flushCommands();
        }
      });
    }
  }
  timer_ = ros::NodeHandle(nh).createTimer(ros::Duration(1.0 / params.control_rate), &ControllerGroup::timerCallback,
                                           this, true /* oneshot */, false /* autostart */);
  scheduleNextTick(ros::Time::now());
}

void ControllerGroup::flushCommands()
{
  tf_queue_.callAvailable();  // the transforms queued meanwhile (bounded: at least every kCallbackWait)
  if (held_commands_ == 0)
  {
    return;
  }
  for (auto& controller : controllers_)
  {
    controller->flushCommand();
  }
  held_commands_ = 0;
}

void ControllerGroup::scheduleNextTick(const ros::Time& clock)
{
  const int64_t now_ns = static_cast<int64_t>(clock.toNSec());
  int64_t next_ns = grid_.next(now_ns);
  if (lockstep_)
  {
    next_ns = std::numeric_limits<int64_t>::max();
    for (const auto& controller : controllers_)
    {
      next_ns = std::min(next_ns, controller->nextTimerTickNs(now_ns));
    }
  }
  ros::Duration delay;
  delay.fromNSec(next_ns - now_ns);
  timer_.stop();
  timer_.setPeriod(delay);
  timer_.start();
}

void ControllerGroup::timerCallback(const ros::TimerEvent& /*event*/)
{
  // The tick this call serves: the clock moves in odom periods and a busy machine may run the
  // timer a clock step late, so the time is floored to the tick grid. Commands and states are
  // then stamped with the control period they belong to, one period apart.
  const ros::Time clock = ros::Time::now();
  ros::Time tick;
  tick.fromNSec(static_cast<uint64_t>(grid_.floor(static_cast<int64_t>(clock.toNSec()))));
  // Before anything is published: a lockstep simulator waits for this tick's wheel_cmd, so the clock
  // cannot pass the next tick before the timer is armed for it. The delay is measured from the
  // clock itself (the timer counts from it), else a late firing would carry over to the next.
  // When the clock jumps back, roscpp fires the one-shot timer again on the new timeline.
  scheduleNextTick(clock);
  for (auto& controller : controllers_)
  {
    controller->timerTick(tick);
  }
}

}  // namespace diffbot_control
