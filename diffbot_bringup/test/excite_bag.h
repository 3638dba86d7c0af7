#pragma once

// What an excitation bag (excite_driver's ~bag) holds, summed up for the excitation rostests.

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <nav_msgs/Odometry.h>
#include <sensor_msgs/JointState.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

namespace diffbot_testing
{

/// \brief Counts, joint efforts and the path's extent of a bag.
struct ExciteBagSummary
{
  std::map<std::string, std::size_t> counts;       ///< messages per topic [-]
  double max_effort[2] = { -HUGE_VAL, -HUGE_VAL };  ///< largest effort of joint 0 and 1 [N m]
  double min_effort[2] = { HUGE_VAL, HUGE_VAL };    ///< smallest effort of joint 0 and 1 [N m]
  std::size_t malformed_joint_states = 0;           ///< joint_states without 2 names, positions, velocities, efforts
  double max_abs_x = 0.0;  ///< largest |x| of /odom in the frame of its first pose [m]
  double max_abs_y = 0.0;  ///< largest |y| of /odom in the frame of its first pose [m]

  /// \brief The topics the bag holds.
  std::set<std::string> topics() const
  {
    std::set<std::string> names;
    for (const auto& entry : counts)
    {
      names.insert(entry.first);
    }
    return names;
  }
};

/// \brief Reads every message of an open bag.
inline ExciteBagSummary summarizeExciteBag(const rosbag::Bag& bag)
{
  ExciteBagSummary summary;
  bool have_start = false;
  double x0 = 0.0;
  double y0 = 0.0;
  double yaw0 = 0.0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag))
  {
    ++summary.counts[m.getTopic()];
    if (auto odom = m.instantiate<nav_msgs::Odometry>())
    {
      const auto& p = odom->pose.pose;
      const double yaw = 2.0 * std::atan2(p.orientation.z, p.orientation.w);  // planar pose
      if (!have_start)
      {
        have_start = true;
        x0 = p.position.x;
        y0 = p.position.y;
        yaw0 = yaw;
      }
      const double dx = p.position.x - x0;
      const double dy = p.position.y - y0;
      summary.max_abs_x = std::max(summary.max_abs_x, std::abs(std::cos(yaw0) * dx + std::sin(yaw0) * dy));
      summary.max_abs_y = std::max(summary.max_abs_y, std::abs(-std::sin(yaw0) * dx + std::cos(yaw0) * dy));
    }
    else if (auto joints = m.instantiate<sensor_msgs::JointState>())
    {
      if (joints->name.size() != 2 || joints->position.size() != 2 || joints->velocity.size() != 2 ||
          joints->effort.size() != 2)
      {
        ++summary.malformed_joint_states;
        continue;
      }
      for (int i = 0; i < 2; ++i)
      {
        summary.max_effort[i] = std::max(summary.max_effort[i], joints->effort[i]);
        summary.min_effort[i] = std::min(summary.min_effort[i], joints->effort[i]);
      }
    }
  }
  return summary;
}

}  // namespace diffbot_testing
