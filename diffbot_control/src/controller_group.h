#pragma once

#include <diffbot_msgs/own_clock.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "posture_controller.h"

namespace diffbot_control
{

/// Longest block of the loop that serves a group's callbacks in one wait [s, wall]: how soon it
/// sees a shutdown or the nodelet being unloaded.
constexpr double kCallbackWait = 0.1;
/// The nodelet in lockstep: how long its thread looks for the next callback before it sleeps,
/// while they come this close (diffbot_msgs/callback_wait.h) [s, wall].
constexpr double kLockstepLook = 0.0002;

/**
 * \brief The posture controllers of one node or nodelet, sharing one TF listener.
 *
 * With `~robots` 0 (the default) one controller drives the robot of the node's namespace, its
 * dynamic_reconfigure server on the private namespace. With `~robots` N >= 1 (and `~robot_prefix`,
 * default "robot_") controller i drives the robot in `<ns>/<prefix><i>` (the namespaces of a
 * diffbot_sim fleet) with its reconfigure server in `~<prefix><i>`. The keys (posture_controller.yaml and the
 * robot's wheel geometry) are read once, from the node's namespace, and shared by every controller.
 *
 * One timer serves every controller: it fires at multiples of 1 / control_rate of ROS time, so
 * the ticks fall on the instants of a lockstep simulator's control ticks whatever the start time,
 * and a hundred controllers do not load roscpp's timer manager with a hundred re-armed timers.
 * Outside lockstep it fires at every tick. In lockstep the odometry stamped at the ticks drives the
 * controllers, and the clock's ticks only matter before the first odometry, while it is stale, and
 * while a topic goal waits to be forwarded: the timer is armed for the first tick at which any
 * controller needs it (PostureController::nextTimerTickNs), not for every one. Every re-arm of a
 * sim-time timer wakes roscpp's timer thread and sorts its list of all the process's timers; at
 * every period that lay on the lockstep loop's path.
 */
class ControllerGroup
{
public:
  /**
   * \param nh node handle on the robot's (or fleet's) namespace
   * \param private_nh the node's private handle
   * \param keeps_clock the process keeps its own clock (diffbot_msgs::startOwnClock true): the group
   *        sets it, from /clock, or with `~clock_from_odom` true (lockstep only) from the stamps of
   *        the first robot's odometry; false: roscpp keeps it (a nodelet's manager, or wall time)
   * \throws std::invalid_argument with one line naming the first missing, mistyped or invalid key
   */
  ControllerGroup(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh, bool keeps_clock);

  /// \brief Number of controllers (robots) [-].
  std::size_t size() const { return controllers_.size(); }

  /// \brief True when the controllers run in lockstep with the simulator.
  bool lockstep() const { return lockstep_; }

  /**
   * \brief Takes the transforms queued into the TF buffer and publishes the wheel commands held
   *        back (a lockstep fleet's commands of one tick go out together once every controller has
   *        computed its own, or when the owner has served every callback queued: the owner calls
   *        this each time it has, before it blocks, and at least every kCallbackWait).
   */
  void flushCommands();

private:
  void timerCallback(const ros::TimerEvent& event);
  /// Re-arms the one-shot timer for the next tick after `clock` that a controller needs.
  void scheduleNextTick(const ros::Time& clock);

  std::unique_ptr<diffbot_msgs::ClockFollower> clock_;  ///< keeps_clock: what sets the process's time
  TickGrid grid_;  ///< the ticks k / control_rate
  bool lockstep_ = false;  ///< the timer is armed only for the ticks a controller needs (see the class)
  ros::Timer timer_;
  std::shared_ptr<tf2_ros::Buffer> tf_buffer_;
  ros::CallbackQueue tf_queue_;  ///< the listener's callbacks; served by flushCommands and the controllers
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::vector<ros::Publisher> command_places_;  ///< a fleet's wheel_cmd, advertised before the rest
  std::vector<std::unique_ptr<PostureController>> controllers_;
  std::size_t held_commands_ = 0;  ///< commands held since the last flush [-]
};

}  // namespace diffbot_control
