#pragma once

#include <ros/ros.h>

#include <deque>
#include <string>

#include "action_goal.h"
#include "diffbot_control/controller_core.h"

namespace diffbot_control
{

/// No goal that succeeds or is aborted (refused) has its result published sooner than this after the
/// goal arrived [s, wall clock]; cancels and preemptions end at once. rospy's
/// SimpleActionClient (actionlib 1.14, ros/actionlib#206) drops every transition that comes before
/// its send_goal() has stored the new goal handle ("Got a transition callback on a goal handle that
/// we're not tracking"); a goal that ends within that instant never reads DONE, and
/// wait_for_result() waits for ever. In lockstep at full speed a goal can be refused, or reached at
/// its first tick, within a millisecond of its arrival, while the client's thread waits for
/// Python's GIL (switch interval 5 ms) behind its receive threads. 50 ms is ten switch intervals,
/// and costs nothing a goal that takes a control period or more.
constexpr double kMinGoalWallLifetime = 0.05;

/**
 * \brief Ends action goals (result and final status); one that succeeds or is aborted no sooner than
 *        kMinGoalWallLifetime after it arrived: an end that comes earlier waits on a wall timer, so
 *        it is published even while ROS time stands still. Goals still waiting are ended when this
 *        object goes.
 */
class GoalEnds
{
public:
  /// \param nh the node handle whose callback queue runs the wall timer
  explicit GoalEnds(const ros::NodeHandle& nh);
  ~GoalEnds();
  GoalEnds(const GoalEnds&) = delete;
  GoalEnds& operator=(const GoalEnds&) = delete;

  /// \brief Ends the goal with `end`: now, or once it is kMinGoalWallLifetime old.
  void end(const ActionGoal& goal, const GoalEnd& end);
  /// \brief Accepts the goal now and aborts it with `reason` (never driven), as end() times it.
  void refuse(ActionGoal goal, const std::string& reason);

private:
  struct Waiting
  {
    ActionGoal goal;
    GoalEnd end;
    ros::WallTime due;  ///< [wall clock]
  };

  /// Ends every waiting goal that is due and arms the timer for the next.
  void flush();

  ros::NodeHandle nh_;
  ros::WallTimer timer_;
  std::deque<Waiting> waiting_;  ///< in the order of their ends
};

}  // namespace diffbot_control
