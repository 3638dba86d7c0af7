#pragma once

/**
 * \file
 * \brief path_publisher: turns the odometry of one robot into a nav_msgs/Path for rviz.
 *
 * Subscribes `odom` (nav_msgs/Odometry), publishes `path` (nav_msgs/Path, latched, in the frame of
 * the odometry header). A pose is appended only when the robot has moved or turned enough since
 * the last appended pose; the path is capped in length and cleared when the odometry jumps (a
 * `reset` / `set_pose` teleport, or time running backwards as when a bag restarts).
 *
 * Its time is the odometry's: a changed path is published at most `~publish_rate` times a second
 * of odometry stamps, from the odometry callback. So the node needs no ROS time, and runs on wall
 * time whatever /use_sim_time says (path_publisher_node.cpp): on sim time roscpp would subscribe
 * it to every /clock message, two a control period in lockstep, for nothing.
 */

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>

#include <cstddef>

namespace diffbot_bringup
{

/// Default smallest distance between two appended poses [m] (private param `~min_distance`).
constexpr double kDefaultMinDistance = 0.002;
/// Default smallest heading change between two appended poses [rad] (private param `~min_angle`).
constexpr double kDefaultMinAngle = 0.05;
/// Default largest number of poses kept; the oldest are dropped (private param `~max_poses`).
constexpr int kDefaultMaxPoses = 5000;
/**
 * Default distance between two consecutive odometry messages above which the robot is taken to
 * have been teleported and the path is cleared [m] (private param `~jump_distance`). It must exceed
 * the largest distance driven between two messages (max_wheel_speed 6 rad/s x r 0.033 m / odom_rate
 * 100 Hz = 2 mm) and stay below the jump of a reset after a four-point run (0.14 m).
 */
constexpr double kDefaultJumpDistance = 0.05;
/// Default rate at which a changed path is published [Hz] (private param `~publish_rate`).
constexpr double kDefaultPublishRate = 10.0;

/// Settings of PathAccumulator.
struct PathSettings
{
  double min_distance = kDefaultMinDistance;  ///< [m]
  double min_angle = kDefaultMinAngle;        ///< [rad]
  std::size_t max_poses = kDefaultMaxPoses;   ///< [-], at least 1
  double jump_distance = kDefaultJumpDistance;  ///< [m]
};

/**
 * \brief ROS-free bookkeeping of the path (no node handle): decimation, cap and jump detection.
 */
class PathAccumulator
{
public:
  /// What add() did with a pose.
  enum class Result
  {
    kSkipped,   ///< too close to the last appended pose
    kAppended,  ///< appended
    kCleared,   ///< odometry jumped: path cleared, the pose starts a new one
  };

  /// \param settings thresholds and cap (max_poses below 1 is taken as 1)
  explicit PathAccumulator(const PathSettings& settings);

  /**
   * \brief Offers one odometry pose.
   * \param pose pose of the robot, header.frame_id = odometry frame, header.stamp = odometry stamp
   * \return what was done; the path changed unless kSkipped
   */
  Result add(const geometry_msgs::PoseStamped& pose);

  /// \brief Empties the path and forgets the last odometry pose.
  void clear();

  /// \brief The path so far (header: frame and stamp of the latest odometry pose offered).
  const nav_msgs::Path& path() const { return path_; }

  /// \brief Number of times the path was cleared because the odometry jumped.
  std::size_t jumps() const { return jumps_; }

private:
  /// \brief True when pose is too far from last_, in another frame, or earlier in time.
  bool isJump(const geometry_msgs::PoseStamped& pose) const;

  PathSettings settings_;
  nav_msgs::Path path_;
  geometry_msgs::PoseStamped last_;  ///< latest pose offered (appended or not)
  bool has_last_ = false;
  std::size_t jumps_ = 0;
};

/**
 * \brief When a changed path is due, by the odometry's stamps: at most once a period of them, and
 *        at once when they run backwards (a restarted clock or bag). ROS-free.
 */
class PublishSchedule
{
public:
  /// \param period shortest time between two publications [s] (1 / ~publish_rate)
  explicit PublishSchedule(double period) : period_(period) {}

  /// \brief True when a path stamped `stamp` may go out now; then the next is due a period later.
  bool due(const ros::Time& stamp);

private:
  ros::Duration period_;
  ros::Time next_;  ///< earliest stamp of the next publication
  ros::Time last_;  ///< stamp of the last call
};

/**
 * \brief The node: subscribes `odom`, publishes `path` (relative names, latched).
 *
 * The odometry callback stores the pose into the accumulator and, when the path changed and its
 * PublishSchedule says so, publishes it.
 */
class PathPublisher
{
public:
  /**
   * \param nh node handle in the robot's namespace (topics)
   * \param pnh private node handle (parameters)
   */
  PathPublisher(ros::NodeHandle& nh, ros::NodeHandle& pnh);

private:
  /// \brief Stores the pose of one odometry message; publishes the path when changed and due.
  void odomCallback(const nav_msgs::Odometry::ConstPtr& msg);

  /// \brief Reads the private parameters, with the defaults above, clamped to valid values.
  static PathSettings readSettings(ros::NodeHandle& pnh);

  PathAccumulator accumulator_;
  PublishSchedule schedule_;
  bool changed_ = false;  ///< the path changed since it was last published
  ros::Subscriber odom_sub_;
  ros::Publisher path_pub_;
};

}  // namespace diffbot_bringup
