#pragma once

// Reading a recorded run (excite.launch's bag) into the identification library's RunData, with
// the rosbag C++ API.

#include <string>

#include "identification.h"

namespace diffbot_identification
{

/// \brief Topics and joint names of a run's bag.
struct BagTopics
{
  std::string wheel_cmd = "/wheel_cmd";        ///< diffbot_msgs/WheelVelocities references (stamped)
  std::string cmd_vel = "/cmd_vel";            ///< geometry_msgs/Twist references, when wheel_cmd is absent
  std::string joint_states = "/joint_states";  ///< sensor_msgs/JointState
  std::string odom = "/odom";                  ///< nav_msgs/Odometry, twist in the base frame
  std::string left_joint = "left_wheel_joint";
  std::string right_joint = "right_wheel_joint";
};

/// A run's samples end this long after its last reference (the simulator's default
/// command_timeout: later the robot brakes by itself) [s].
constexpr double kReferenceHold = 0.5;

/// \brief What readRunBag() read.
struct BagRun
{
  std::string error;            ///< non-empty: one line saying what is wrong
  RunData data;
  std::string reference_topic;  ///< the topic the references came from
  double start_time = 0.0;      ///< bag time of the first odometry sample (the data's t = 0) [s]
};

/**
 * \brief Reads a run: references (wheel_cmd, else cmd_vel turned into wheel speeds by eq 2-3 with
 *        r and L), odometry, and the wheel speeds (and effort) of joint_states interpolated to the
 *        odometry's stamps. Times are header stamps (the bag's receive time where a stamp is zero
 *        or the message has none), relative to the first odometry sample.
 * \param path bag file
 * \param topics topic and joint names
 * \param wheel_radius r [m] (for cmd_vel)
 * \param wheel_separation L [m] (for cmd_vel)
 */
BagRun readRunBag(const std::string& path, const BagTopics& topics, double wheel_radius, double wheel_separation);

}  // namespace diffbot_identification
