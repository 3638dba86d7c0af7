#pragma once

// Checks of a robot's odometry: its yaw, at rest at the origin (and the controller has seen it
// there), at rest at a goal within the tolerances.

#include <diffbot_msgs/ControllerState.h>
#include <geometry_msgs/Quaternion.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_srvs/Empty.h>
#include <tf2/utils.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "diffbot_testing/latest.h"
#include "diffbot_testing/wait.h"

namespace diffbot_testing
{

/// \brief The yaw of an orientation [rad].
inline double yawOf(const geometry_msgs::Quaternion& q)
{
  return tf2::getYaw(q);
}

/// \brief The yaw of the odometry's pose [rad].
inline double yawOf(const nav_msgs::Odometry& odom)
{
  return yawOf(odom.pose.pose.orientation);
}

/**
 * \brief Whether odometry shows the robot at the origin of odom, heading 0, at rest.
 * \param odom the odometry
 * \param position_tolerance largest distance from the origin [m] and |yaw| [rad]
 * \param speed_tolerance largest |v| [m/s] and |omega| [rad/s]
 */
inline bool atOriginAtRest(const nav_msgs::Odometry& odom, double position_tolerance, double speed_tolerance)
{
  return std::hypot(odom.pose.pose.position.x, odom.pose.pose.position.y) < position_tolerance &&
         std::abs(yawOf(odom)) < position_tolerance && std::abs(odom.twist.twist.linear.x) < speed_tolerance &&
         std::abs(odom.twist.twist.angular.z) < speed_tolerance;
}

/**
 * \brief Whether odometry shows the robot at (x, y, yaw), at rest.
 * \param odom the odometry
 * \param x [m] \param y [m] \param yaw [rad]
 * \param pose_tolerance largest |x error|, |y error| [m] and |yaw error| [rad]
 * \param speed_tolerance largest |v| [m/s] and |omega| [rad/s]
 */
inline bool atRestAt(const nav_msgs::Odometry& odom, double x, double y, double yaw, double pose_tolerance,
                     double speed_tolerance)
{
  return std::abs(odom.pose.pose.position.x - x) < pose_tolerance &&
         std::abs(odom.pose.pose.position.y - y) < pose_tolerance &&
         std::abs(std::remainder(yawOf(odom) - yaw, 2.0 * M_PI)) < pose_tolerance &&
         std::abs(odom.twist.twist.linear.x) < speed_tolerance && std::abs(odom.twist.twist.angular.z) < speed_tolerance;
}

/**
 * \brief Whether the controller has seen the robot at the origin: idle, or with a goal whose rho is
 *        the goal's distance from the origin.
 * \param state the latest controller_state
 * \param tolerance [m]
 */
inline bool controllerSeesOrigin(const diffbot_msgs::ControllerState& state, double tolerance)
{
  return state.status == diffbot_msgs::ControllerState::IDLE ||
         std::abs(state.rho - std::hypot(state.goal.pose.position.x, state.goal.pose.position.y)) < tolerance;
}

/// The tolerances of "at rest at a pose".
struct RestCheck
{
  double xy_tolerance = 0.0;   ///< largest distance from the pose [m]
  double yaw_tolerance = 0.0;  ///< largest |yaw error| [rad]
  double stopped_speed = 0.0;  ///< |v| [m/s] and |omega| [rad/s] below this: at rest
  double timeout = kStartupTimeout;  ///< wall deadline for the robot to come to rest [s]
};

/**
 * \brief Waits until the odometry shows the robot at rest, then checks its pose against (x, y, yaw)
 *        and the tolerances (gtest failures naming `what`); prints the errors.
 * \param odom the latest odometry (at least one message received)
 * \param x [m] \param y [m] \param yaw [rad] \param check tolerances \param what the goal's name
 */
inline void expectAtRestAt(const Latest<nav_msgs::Odometry>& odom, double x, double y, double yaw,
                           const RestCheck& check, const std::string& what)
{
  ASSERT_TRUE(waitFor(
      [&] {
        const auto latest = odom.get();
        return std::abs(latest->twist.twist.linear.x) < check.stopped_speed &&
               std::abs(latest->twist.twist.angular.z) < check.stopped_speed;
      },
      check.timeout))
      << what << ": the robot does not stop";
  const auto latest = odom.get();
  const double position_error = std::hypot(latest->pose.pose.position.x - x, latest->pose.pose.position.y - y);
  const double yaw_error = std::remainder(yaw - yawOf(*latest), 2.0 * M_PI);
  std::printf("%s: at rest with position error %.5f m, yaw error %.5f rad\n", what.c_str(), position_error,
              yaw_error);
  EXPECT_LT(position_error, check.xy_tolerance) << what;
  EXPECT_LT(std::abs(yaw_error), check.yaw_tolerance) << what;
}

/**
 * \brief Calls the simulator's reset and waits until the robot is at the origin at rest and the
 *        controller has seen it there (gtest failures otherwise).
 * \param reset the simulator's std_srvs/Empty reset service
 * \param odom, state the latest odometry and controller_state (at least one of each received)
 * \param start_tolerance the origin within this [m, rad] \param stopped_speed at rest below this
 *        [m/s, rad/s] \param timeout wall deadline of each wait [s]
 */
inline void resetToOrigin(ros::ServiceClient& reset, const Latest<nav_msgs::Odometry>& odom,
                          const Latest<diffbot_msgs::ControllerState>& state, double start_tolerance,
                          double stopped_speed, double timeout)
{
  std_srvs::Empty srv;
  ASSERT_TRUE(reset.call(srv));
  ASSERT_TRUE(waitFor([&] { return atOriginAtRest(*odom.get(), start_tolerance, stopped_speed); }, timeout))
      << "the robot did not come back to the origin";
  ASSERT_TRUE(waitFor([&] { return controllerSeesOrigin(*state.get(), start_tolerance); }, timeout))
      << "the controller did not see the robot at the origin";
}

}  // namespace diffbot_testing
