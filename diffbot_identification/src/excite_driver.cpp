#include "excite_driver.h"

#include <diffbot_msgs/WheelVelocities.h>
#include <diffbot_msgs/param_reader.h>
#include <diffbot_sim/diagnostic_names.h>
#include <geometry_msgs/Twist.h>

#include <boost/make_shared.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace diffbot_identification
{
namespace
{
constexpr uint32_t kQueueSize = 100;          ///< publisher and subscriber queues [messages]
constexpr double kWatchPeriod = 0.01;         ///< start, signal and drain checks [s, wall]
constexpr double kWarnPeriod = 2.0;           ///< throttle of the waiting messages [s]
/// Lockstep: a tick whose joint states have not come after this is answered without them [s, wall].
constexpr double kJointStatesWait = 1.0;
constexpr int64_t kTickToleranceNs = 1000;    ///< a stamp this close to a multiple of the period is a tick [ns]
constexpr double kNanosecondsPerSecond = 1.0e9;
using diffbot_msgs::planar::PoseCheck;
}  // namespace

std::atomic<bool> ExciteDriver::stop_requested_{ false };

ExciteDriver::ExciteDriver(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
  : nh_(nh), private_nh_(private_nh)
{
  diffbot_msgs::ParamReader reader(private_nh_);
  std::string config;
  reader.readString("config", config, "");
  reader.readString("bag", bag_path_, "");
  reader.readBool("lockstep", lockstep_, true);
  std::string output;
  reader.readString("output", output, "wheel_cmd");
  ExcitationOptions options;
  reader.readDouble("box", options.box_half_size, 0.0);
  reader.readDouble("speed_fraction", options.speed_fraction, options.speed_fraction);
  reader.readDouble("control_rate", control_rate_, control_rate_);
  reader.readDouble("odom_timeout", odom_timeout_, odom_timeout_);
  double subscribers = wait_for_subscribers_;
  reader.readDouble("wait_for_subscribers", subscribers, subscribers);
  reader.readDouble("drain_time", drain_time_, drain_time_);
  // A relative config or bag is the caller's: roslaunch runs its nodes in $ROS_HOME, not in the
  // folder the user launched from (excite.launch passes that folder, $PWD, as working_directory).
  std::string working_directory;
  reader.readString("working_directory", working_directory, "");
  if (!reader.ok())
  {
    throw std::invalid_argument(reader.error());
  }
  for (std::string* path : { &config, &bag_path_ })
  {
    if (!path->empty() && !working_directory.empty() && std::filesystem::path(*path).is_relative())
    {
      *path = (std::filesystem::path(working_directory) / *path).lexically_normal().string();
    }
  }
  auto refuse = [&](const std::string& key, const std::string& why) {
    throw std::invalid_argument("parameter '" + reader.resolveName(key) + "' " + why);
  };
  if (config.empty())
  {
    refuse("config", "is missing: the path of the robot file (config/diffbot.yaml)");
  }
  if (output != "wheel_cmd" && output != "cmd_vel")
  {
    refuse("output", "= '" + output + "' is invalid: it must be 'wheel_cmd' or 'cmd_vel'");
  }
  cmd_vel_ = output == "cmd_vel";
  if (cmd_vel_ && lockstep_)
  {
    refuse("output", "= 'cmd_vel' cannot be combined with lockstep: the simulator waits for stamped wheel_cmd");
  }
  if (!(control_rate_ > 0.0))
  {
    refuse("control_rate", "= " + std::to_string(control_rate_) + " must be > 0");
  }
  if (!(odom_timeout_ > 0.0))
  {
    refuse("odom_timeout", "= " + std::to_string(odom_timeout_) + " must be > 0");
  }
  if (!(drain_time_ >= 0.0))
  {
    refuse("drain_time", "= " + std::to_string(drain_time_) + " must be >= 0");
  }
  if (!(subscribers >= 0.0) || subscribers != std::floor(subscribers))
  {
    refuse("wait_for_subscribers", "= " + std::to_string(subscribers) + " must be a whole number >= 0");
  }
  if (!lockstep_ && !(options.box_half_size > 0.0))
  {
    refuse("box", "must be > 0 without lockstep: a real robot is driven inside a box around its start");
  }
  wait_for_subscribers_ = static_cast<int>(subscribers);
  period_ns_ = std::llround(kNanosecondsPerSecond / control_rate_);
  options.control_period = static_cast<double>(period_ns_) / kNanosecondsPerSecond;

  RobotFile robot;
  const std::string error = diffbot_sim::loadRobotFile(config, robot);
  if (!error.empty())
  {
    throw std::invalid_argument(error);
  }
  profile_ = std::make_unique<ExcitationProfile>(robot, options);  // throws naming the problem

  if (cmd_vel_)
  {
    command_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", kQueueSize);
  }
  else
  {
    command_pub_ = nh_.advertise<diffbot_msgs::WheelVelocities>("wheel_cmd", kQueueSize);
  }
  // tcpNoDelay: in lockstep the simulator waits for the answer to every tick's odometry.
  odom_sub_ = nh_.subscribe("odom", kQueueSize, &ExciteDriver::odomCallback, this, ros::TransportHints().tcpNoDelay());
  joint_sub_ = nh_.subscribe("joint_states", kQueueSize, &ExciteDriver::jointCallback, this,
                             ros::TransportHints().tcpNoDelay());
  if (lockstep_)
  {
    diagnostics_sub_ = nh_.subscribe("/diagnostics", kQueueSize, &ExciteDriver::diagnosticsCallback, this);
  }
  if (!bag_path_.empty())
  {
    try
    {
      bag_.open(bag_path_ + kActiveBagSuffix, rosbag::bagmode::Write);
    }
    catch (const rosbag::BagException& e)
    {
      refuse("bag", "= '" + bag_path_ + "' cannot be written: " + e.what());
    }
  }
  watch_timer_ = nh_.createWallTimer(ros::WallDuration(kWatchPeriod), &ExciteDriver::watchTimer, this);
  if (!lockstep_)
  {
    paced_timer_ = nh_.createTimer(ros::Duration(1.0 / control_rate_), &ExciteDriver::pacedTick, this);
  }
  ROS_INFO("excite_driver: %s, %.2f s of excitation (%zu segments): linear steps %.3f rad/s, saturating steps "
           "%.3f rad/s straight (saturated %.3f s from rest, %.3f s reversed) and %.3f rad/s rotational (%.3f s, "
           "%.3f s), peak %.3f rad/s; %s; commands on %s%s",
           config.c_str(), profile_->duration(), profile_->segments().size(), profile_->linearStep(),
           profile_->straightStep(), profile_->straightSaturatedTime(false), profile_->straightSaturatedTime(true),
           profile_->rotationStep(), profile_->rotationSaturatedTime(false), profile_->rotationSaturatedTime(true),
           profile_->peakWheelSpeed(),
           options.box_half_size > 0.0 ?
               ("box half-size " + std::to_string(options.box_half_size) + " m (predicted reach " +
                std::to_string(profile_->kinematicExcursion().halfSize()) + " m)").c_str() :
               "no box",
           command_pub_.getTopic().c_str(), lockstep_ ? " in lockstep" : ", paced on the clock");
}

int ExciteDriver::run()
{
  ros::spin();
  if (!finishing_)
  {
    exit_code_ = kExciteInterrupted;  // shut down from outside (rosnode kill)
  }
  closeBag();
  return exit_code_;
}

template <class M>
void ExciteDriver::record(const std::string& topic, const ros::Time& stamp, const M& msg)
{
  if (!recording_)
  {
    return;
  }
  const ros::Time time = std::max(stamp.isZero() ? ros::Time::now() : stamp, ros::TIME_MIN);
  if (time < record_from_)
  {
    return;  // lockstep: a backlog from before the bag's first tick
  }
  try
  {
    bag_.write(topic, time, msg);
  }
  catch (const rosbag::BagException& e)
  {
    ROS_ERROR_THROTTLE(kWarnPeriod, "excite_driver: cannot write %s into %s: %s", topic.c_str(), bag_path_.c_str(),
                       e.what());
  }
}

void ExciteDriver::closeBag()
{
  recording_ = false;
  if (!bag_.isOpen())
  {
    return;
  }
  bag_.close();
  const std::string active = bag_path_ + kActiveBagSuffix;
  if (std::rename(active.c_str(), bag_path_.c_str()) != 0)
  {
    ROS_ERROR("excite_driver: cannot rename %s to %s", active.c_str(), bag_path_.c_str());
    return;
  }
  ROS_INFO("excite_driver: wrote %s", bag_path_.c_str());
}

bool ExciteDriver::isControlTick(const ros::Time& stamp) const
{
  const int64_t ns = static_cast<int64_t>(stamp.toNSec());
  const int64_t nearest = (ns + period_ns_ / 2) / period_ns_ * period_ns_;
  return std::abs(ns - nearest) <= kTickToleranceNs;
}

void ExciteDriver::odomCallback(const nav_msgs::Odometry::ConstPtr& msg)
{
  const geometry_msgs::Pose& p = msg->pose.pose;
  const PoseCheck check = diffbot_msgs::planar::checkPlanarPose(
      { p.position.x, p.position.y, p.position.z, p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w },
      "odom pose.pose");
  if (!check.valid)
  {
    ROS_WARN_THROTTLE(kWarnPeriod, "excite_driver: ignoring odometry: %s", check.error.c_str());
    return;
  }
  pose_ = check.pose;
  last_odom_ = msg;
  record(odom_sub_.getTopic(), msg->header.stamp, *msg);
  odom_stamp_ = msg->header.stamp;
  const ros::Time now = ros::Time::now();
  odom_arrival_ = now.isZero() ? odom_stamp_ : std::max(now, odom_stamp_);
  odom_wall_ = ros::WallTime::now();
  have_odom_ = true;
  if (!lockstep_ || finishing_)
  {
    return;
  }
  if (started_ && !insideBox(pose_))
  {
    finish(kExciteStopped, "odometry left the box");
    return;
  }
  answerTick(false);
}

void ExciteDriver::jointCallback(const sensor_msgs::JointState::ConstPtr& msg)
{
  last_joints_ = msg;
  record(joint_sub_.getTopic(), msg->header.stamp, *msg);
  if (lockstep_ && !finishing_)
  {
    answerTick(false);
  }
}

void ExciteDriver::diagnosticsCallback(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
{
  const auto report = diffbot_sim::findLockstepReport(*msg, command_pub_.getTopic());
  if (report && report->level == diagnostic_msgs::DiagnosticStatus::OK && report->tick_ns >= 0)
  {
    in_step_tick_ns_ = report->tick_ns;
    diagnostics_sub_.shutdown();  // the first report in step is all the start needs
  }
}

void ExciteDriver::answerTick(bool force)
{
  if (finishing_ || !isControlTick(odom_stamp_) || odom_stamp_ <= last_tick_)
  {
    return;
  }
  if (!started_)
  {
    // Zero at once, so that the simulator goes on in step until it reports so.
    last_tick_ = odom_stamp_;
    if (startBlocker(odom_stamp_).empty())
    {
      startAt(odom_stamp_);
    }
    publish({}, odom_stamp_);
    return;
  }
  // The odometry stamped at a tick drives that tick, once the tick's joint states are in too; the
  // simulator waits for the answer, so everything it published before is in the bag.
  if (!force && (!last_joints_ || last_joints_->header.stamp < odom_stamp_))
  {
    return;
  }
  last_tick_ = odom_stamp_;
  const int64_t ticks = ((odom_stamp_ - start_).toNSec() + period_ns_ / 2) / period_ns_;
  command(static_cast<double>(ticks) * profile_->options().control_period, odom_stamp_);
}

std::string ExciteDriver::startBlocker(const ros::Time& tick) const
{
  if (command_pub_.getNumSubscribers() < static_cast<uint32_t>(wait_for_subscribers_))
  {
    return std::to_string(command_pub_.getNumSubscribers()) + " of " + std::to_string(wait_for_subscribers_) +
           " subscribers on " + command_pub_.getTopic();
  }
  if (joint_sub_.getNumPublishers() == 0)
  {
    return "a connection to " + joint_sub_.getTopic();  // joint_states goes only to connected subscribers
  }
  if (in_step_tick_ns_ < 0 || static_cast<int64_t>(tick.toNSec()) < in_step_tick_ns_)
  {
    return "the simulator to report " + command_pub_.getTopic() + " in step (its \"" +
           diffbot_sim::kLockstepDiagnosticName + "\" diagnostic)";
  }
  return "";
}

void ExciteDriver::startAt(const ros::Time& tick)
{
  // The simulator waits for this node at every tick after the one it reported, and this tick is
  // not before it: from here on every tick runs this node's command, the bag begins here.
  record_from_ = tick;
  start_ = tick + ros::Duration().fromNSec(period_ns_);
  started_ = true;
  centre_ = pose_;
  recording_ = bag_.isOpen();
  record(odom_sub_.getTopic(), last_odom_->header.stamp, *last_odom_);
  if (last_joints_ && last_joints_->header.stamp == tick)
  {
    record(joint_sub_.getTopic(), last_joints_->header.stamp, *last_joints_);
  }
  ROS_INFO("excite_driver: the simulator is in step at %.3f s (sim time); the excitation starts at %.3f s",
           tick.toSec(), start_.toSec());
}

void ExciteDriver::watchTimer(const ros::WallTimerEvent& /*event*/)
{
  const ros::WallTime now = ros::WallTime::now();
  if (finishing_)
  {
    if (now >= finish_at_)
    {
      closeBag();
      ros::shutdown();
    }
    return;
  }
  if (stop_requested_)
  {
    finish(kExciteInterrupted, "interrupted (SIGINT)");
    return;
  }
  if (lockstep_ && started_ && isControlTick(odom_stamp_) && odom_stamp_ > last_tick_ &&
      (now - odom_wall_).toSec() > kJointStatesWait)
  {
    ROS_WARN_THROTTLE(kWarnPeriod, "excite_driver: no %s stamped %.3f s after %.1f s (wall); answering without",
                      joint_sub_.getTopic().c_str(), odom_stamp_.toSec(), kJointStatesWait);
    answerTick(true);
    return;
  }
  if (!lockstep_ || started_)
  {
    return;
  }
  const std::string waiting = !have_odom_ || !isControlTick(odom_stamp_) ?
                                  "odometry stamped at a control tick on " + odom_sub_.getTopic() :
                                  startBlocker(odom_stamp_);
  if (!waiting.empty() && waiting != waiting_for_)
  {
    ROS_INFO("excite_driver: waiting for %s", waiting.c_str());
    waiting_for_ = waiting;
  }
}

void ExciteDriver::pacedTick(const ros::TimerEvent& /*event*/)
{
  const ros::Time now = ros::Time::now();
  if (finishing_)
  {
    publish({}, now);  // a base with a command timeout keeps getting zero until the exit
    return;
  }
  const bool fresh = have_odom_ && (now - odom_arrival_).toSec() <= odom_timeout_;
  if (!started_)
  {
    if (!fresh || command_pub_.getNumSubscribers() < static_cast<uint32_t>(wait_for_subscribers_))
    {
      ROS_INFO_THROTTLE(kWarnPeriod, "excite_driver: waiting for fresh odometry on %s and %d subscriber(s) on %s",
                        odom_sub_.getTopic().c_str(), wait_for_subscribers_, command_pub_.getTopic().c_str());
      return;
    }
    started_ = true;
    start_ = now;
    centre_ = pose_;
    recording_ = bag_.isOpen();
    ROS_INFO("excite_driver: start at %.3f s from (x %.3f m, y %.3f m, yaw %.3f rad)", now.toSec(), centre_.x,
             centre_.y, centre_.yaw);
  }
  if (!fresh)
  {
    std::ostringstream why;
    why << "odometry on " << odom_sub_.getTopic() << " is " << (now - odom_arrival_).toSec()
        << " s old (odom_timeout " << odom_timeout_ << " s)";
    finish(kExciteStopped, why.str());
    return;
  }
  if (!insideBox(pose_))
  {
    finish(kExciteStopped, "odometry left the box");
    return;
  }
  command((now - start_).toSec(), now);
}

void ExciteDriver::command(double t, const ros::Time& stamp)
{
  if (t >= profile_->duration())
  {
    finish(kExciteDone, "excitation done");  // commands zero, stamped with this tick
    return;
  }
  publish(profile_->at(t), stamp);
}

void ExciteDriver::publish(const WheelSpeeds& wheels, const ros::Time& stamp)
{
  if (cmd_vel_)
  {
    const RobotFile& robot = profile_->robot();
    const diffbot_msgs::planar::BodyVelocity body = diffbot_msgs::planar::bodyFromWheelSpeeds(
        wheels, robot.params.wheel_radius, robot.params.wheel_separation);
    auto msg = boost::make_shared<geometry_msgs::Twist>();
    msg->linear.x = body.v;
    msg->angular.z = body.omega;
    command_pub_.publish(msg);
    record(command_pub_.getTopic(), ros::Time(), *msg);
    return;
  }
  auto msg = boost::make_shared<diffbot_msgs::WheelVelocities>();
  msg->header.stamp = stamp;
  msg->header.frame_id = "base_link";
  msg->right = wheels.right;
  msg->left = wheels.left;
  command_pub_.publish(msg);
  record(command_pub_.getTopic(), stamp, *msg);
}

bool ExciteDriver::insideBox(const diffbot_msgs::planar::Pose2D& pose) const
{
  const double half = profile_->options().box_half_size;
  if (half <= 0.0)
  {
    return true;
  }
  // The pose in the start pose's frame.
  const double dx = pose.x - centre_.x;
  const double dy = pose.y - centre_.y;
  const double c = std::cos(centre_.yaw);
  const double s = std::sin(centre_.yaw);
  return std::abs(c * dx + s * dy) <= half && std::abs(-s * dx + c * dy) <= half;
}

void ExciteDriver::finish(int code, const std::string& why)
{
  if (finishing_)
  {
    return;
  }
  publish({}, lockstep_ ? last_tick_ : ros::Time::now());
  finishing_ = true;
  exit_code_ = code;
  finish_at_ = ros::WallTime::now() + ros::WallDuration(drain_time_);
  if (code == kExciteDone)
  {
    ROS_INFO("excite_driver: %s after %.3f s; zero commanded, exiting", why.c_str(),
             ((lockstep_ ? last_tick_ : ros::Time::now()) - start_).toSec());
  }
  else
  {
    const ros::Time now = lockstep_ ? last_tick_ : ros::Time::now();
    ROS_ERROR("excite_driver: stopped at %.3f s of %.3f s: %s; zero commanded (pose x %.3f m, y %.3f m)",
              started_ ? (now - start_).toSec() : 0.0, profile_->duration(), why.c_str(), pose_.x, pose_.y);
  }
}

}  // namespace diffbot_identification
