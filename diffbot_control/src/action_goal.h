#pragma once

#include <actionlib/server/action_server.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <geometry_msgs/PoseStamped.h>
#include <move_base_msgs/MoveBaseAction.h>

#include <string>
#include <variant>

#include "diffbot_control/controller_core.h"

namespace diffbot_control
{

using GoToPoseServer = actionlib::ActionServer<diffbot_msgs::GoToPoseAction>;
using MoveBaseServer = actionlib::ActionServer<move_base_msgs::MoveBaseAction>;

/**
 * \brief A goal of either action the controller serves (go_to_pose or move_base), so the rest of the
 *        node handles one kind: accept, end with a GoalEnd, refuse, feedback.
 */
class ActionGoal
{
public:
  explicit ActionGoal(GoToPoseServer::GoalHandle handle);
  explicit ActionGoal(MoveBaseServer::GoalHandle handle);

  /// \brief The pose asked for, as received.
  const geometry_msgs::PoseStamped& targetPose() const;
  /// \brief Its name in messages: "go_to_pose goal '<id>'" or "move_base goal '<id>'".
  const std::string& source() const { return source_; }
  /// \brief True when this is the goal of `handle`.
  bool is(const GoToPoseServer::GoalHandle& handle) const;
  /// \copydoc is
  bool is(const MoveBaseServer::GoalHandle& handle) const;

  /// \brief When it arrived [wall clock].
  ros::WallTime received() const { return received_; }

  /// \brief Sets it active.
  void accept();
  /**
   * \brief Sends its result: GoToPose's with the errors and elapsed time of `end` where measured;
   *        move_base's is empty (the outcome is its status and text).
   */
  void end(const GoalEnd& end);
  /**
   * \brief Publishes feedback: GoToPose's rho, alpha, delta; move_base's base_position.
   * \param errors this tick's posture errors [m, rad]
   * \param robot the robot's pose in `frame` [m, m, rad]
   * \param stamp the tick
   * \param frame the odometry frame
   */
  void feedback(const PostureErrors& errors, const Pose2D& robot, const ros::Time& stamp, const std::string& frame);

private:
  std::variant<GoToPoseServer::GoalHandle, MoveBaseServer::GoalHandle> handle_;
  std::string source_;
  ros::WallTime received_ = ros::WallTime::now();
};

}  // namespace diffbot_control
