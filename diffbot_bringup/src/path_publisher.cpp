#include "path_publisher.h"

#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace diffbot_bringup
{

namespace
{

/// Smallest absolute difference between two angles [rad], in [0, pi].
double angleDistance(double a, double b)
{
  return std::fabs(std::remainder(a - b, 2.0 * M_PI));
}

/// Distance between the positions of two poses in the x-y plane [m].
double planarDistance(const geometry_msgs::Pose& a, const geometry_msgs::Pose& b)
{
  return std::hypot(a.position.x - b.position.x, a.position.y - b.position.y);
}

}  // namespace

PathAccumulator::PathAccumulator(const PathSettings& settings) : settings_(settings)
{
  settings_.max_poses = std::max<std::size_t>(settings_.max_poses, 1);
}

void PathAccumulator::clear()
{
  path_.poses.clear();
  has_last_ = false;
}

bool PathAccumulator::isJump(const geometry_msgs::PoseStamped& pose) const
{
  return pose.header.frame_id != last_.header.frame_id || pose.header.stamp < last_.header.stamp ||
         planarDistance(pose.pose, last_.pose) > settings_.jump_distance;
}

PathAccumulator::Result PathAccumulator::add(const geometry_msgs::PoseStamped& pose)
{
  Result result = Result::kAppended;
  if (has_last_ && isJump(pose))
  {
    path_.poses.clear();
    ++jumps_;
    result = Result::kCleared;
  }
  last_ = pose;
  has_last_ = true;
  path_.header = pose.header;

  if (result != Result::kCleared && !path_.poses.empty())
  {
    const geometry_msgs::Pose& tail = path_.poses.back().pose;
    const bool moved = planarDistance(pose.pose, tail) > settings_.min_distance;
    const bool turned =
        angleDistance(tf2::getYaw(pose.pose.orientation), tf2::getYaw(tail.orientation)) > settings_.min_angle;
    if (!moved && !turned)
    {
      return Result::kSkipped;
    }
  }

  path_.poses.push_back(pose);
  if (path_.poses.size() > settings_.max_poses)
  {
    path_.poses.erase(path_.poses.begin(),
                      path_.poses.begin() + static_cast<std::ptrdiff_t>(path_.poses.size() - settings_.max_poses));
  }
  return result;
}

PathSettings PathPublisher::readSettings(ros::NodeHandle& pnh)
{
  PathSettings settings;
  pnh.param("min_distance", settings.min_distance, kDefaultMinDistance);
  pnh.param("min_angle", settings.min_angle, kDefaultMinAngle);
  pnh.param("jump_distance", settings.jump_distance, kDefaultJumpDistance);
  int max_poses = kDefaultMaxPoses;
  pnh.param("max_poses", max_poses, kDefaultMaxPoses);
  if (max_poses < 1)
  {
    ROS_WARN("path_publisher: ~max_poses %d is below 1; using 1", max_poses);
    max_poses = 1;
  }
  settings.max_poses = static_cast<std::size_t>(max_poses);
  settings.min_distance = std::max(settings.min_distance, 0.0);
  settings.min_angle = std::max(settings.min_angle, 0.0);
  if (settings.jump_distance <= settings.min_distance)
  {
    ROS_WARN("path_publisher: ~jump_distance %.4f m is not above ~min_distance %.4f m; using %.4f m",
             settings.jump_distance, settings.min_distance, kDefaultJumpDistance);
    settings.jump_distance = std::max(kDefaultJumpDistance, 2.0 * settings.min_distance);
  }
  return settings;
}

bool PublishSchedule::due(const ros::Time& stamp)
{
  const bool backwards = stamp < last_;
  last_ = stamp;
  if (!backwards && stamp < next_)
  {
    return false;
  }
  next_ = stamp + period_;
  return true;
}

namespace
{
/// ~publish_rate, positive [Hz].
double readPublishRate(ros::NodeHandle& pnh)
{
  double rate = kDefaultPublishRate;
  pnh.param("publish_rate", rate, kDefaultPublishRate);
  if (!(rate > 0.0))
  {
    ROS_WARN("path_publisher: ~publish_rate %.3f Hz is not positive; using %.1f Hz", rate, kDefaultPublishRate);
    rate = kDefaultPublishRate;
  }
  return rate;
}
}  // namespace

PathPublisher::PathPublisher(ros::NodeHandle& nh, ros::NodeHandle& pnh)
  : accumulator_(readSettings(pnh)), schedule_(1.0 / readPublishRate(pnh))
{
  path_pub_ = nh.advertise<nav_msgs::Path>("path", 1, /*latch=*/true);
  odom_sub_ = nh.subscribe("odom", 50, &PathPublisher::odomCallback, this);
}

void PathPublisher::odomCallback(const nav_msgs::Odometry::ConstPtr& msg)
{
  geometry_msgs::PoseStamped pose;
  pose.header = msg->header;
  pose.pose = msg->pose.pose;
  const PathAccumulator::Result result = accumulator_.add(pose);
  if (result == PathAccumulator::Result::kCleared)
  {
    ROS_INFO("path_publisher: odometry jumped (reset or set_pose); path cleared");
  }
  changed_ = changed_ || result != PathAccumulator::Result::kSkipped;
  if (changed_ && schedule_.due(msg->header.stamp))
  {
    path_pub_.publish(accumulator_.path());
    changed_ = false;
  }
}

}  // namespace diffbot_bringup
