#pragma once

// Goal builders: planar poses for the goal topic, the go_to_pose action and rviz's 2D Pose Estimate,
// their orientation made by tf2 from a yaw; the wait for a controller that takes goals.

#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseGoal.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/Quaternion.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <string>

#include "diffbot_testing/latest.h"
#include "diffbot_testing/wait.h"

namespace diffbot_testing
{

/// \brief The rotation about z by yaw [rad], as a message.
inline geometry_msgs::Quaternion yawQuaternion(double yaw)
{
  tf2::Quaternion rotation;
  rotation.setRPY(0.0, 0.0, yaw);
  return tf2::toMsg(rotation);
}

/**
 * \brief A planar goal pose.
 * \param x [m] \param y [m] \param yaw [rad] \param frame frame id of the header
 */
inline geometry_msgs::PoseStamped makeGoal(double x, double y, double yaw = 0.0, const std::string& frame = "odom")
{
  geometry_msgs::PoseStamped goal;
  goal.header.frame_id = frame;
  goal.pose.position.x = x;
  goal.pose.position.y = y;
  goal.pose.orientation = yawQuaternion(yaw);
  return goal;
}

/// \brief A go_to_pose goal for the pose.
inline diffbot_msgs::GoToPoseGoal makeActionGoal(const geometry_msgs::PoseStamped& pose)
{
  diffbot_msgs::GoToPoseGoal goal;
  goal.target_pose = pose;
  return goal;
}

/**
 * \brief A go_to_pose goal for a planar pose.
 * \param x [m] \param y [m] \param yaw [rad] \param frame frame id of the header
 */
inline diffbot_msgs::GoToPoseGoal makeActionGoal(double x, double y, double yaw = 0.0,
                                                  const std::string& frame = "odom")
{
  return makeActionGoal(makeGoal(x, y, yaw, frame));
}

/**
 * \brief rviz's 2D Pose Estimate: a planar pose with (zero) covariance.
 * \param x [m] \param y [m] \param yaw [rad] \param frame frame id of the header
 */
inline geometry_msgs::PoseWithCovarianceStamped poseEstimate(double x, double y, double yaw,
                                                              const std::string& frame = "odom")
{
  geometry_msgs::PoseWithCovarianceStamped msg;
  msg.header.frame_id = frame;
  msg.pose.pose.position.x = x;
  msg.pose.pose.position.y = y;
  msg.pose.pose.orientation = yawQuaternion(yaw);
  return msg;
}

/**
 * \brief Waits (wall deadline) until the controller's latest state has odometry (any status but
 *        ODOM_TIMEOUT): before that the controller refuses goals, as it does not keep a goal for a
 *        robot that is not there.
 * \param state the controller's controller_state \param timeout [s, wall]
 */
inline bool waitForControllerOdometry(const Latest<diffbot_msgs::ControllerState>& state,
                                      double timeout = kStartupTimeout)
{
  return waitFor(
      [&] {
        const diffbot_msgs::ControllerState::ConstPtr msg = state.get();
        return msg && msg->status != diffbot_msgs::ControllerState::ODOM_TIMEOUT;
      },
      timeout);
}

}  // namespace diffbot_testing
