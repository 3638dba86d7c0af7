#include "sim_robot.h"

#include "diffbot_sim/diagnostic_names.h"

#include <nav_msgs/Odometry.h>
#include <sensor_msgs/JointState.h>

#include <tf2/LinearMath/Quaternion.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <boost/make_shared.hpp>
#include <cmath>
#include <utility>

namespace diffbot_sim
{
namespace
{
constexpr uint32_t kCommandQueue = 10;    ///< subscriber queue of wheel_cmd / cmd_vel [messages]
/// Publisher queues per subscriber link [messages]: in lockstep at full speed a recorder in another
/// process may fall behind for a while, and a short queue would drop what it records.
constexpr uint32_t kOutputQueue = 2000;
constexpr double kWarnPeriod = 2.0;       ///< throttle period of repeated warnings [s]
constexpr double kRateTolerance = 0.1;    ///< accepted relative deviation of the odom rate (diagnostics) [-]
constexpr int kCovarianceSide = 6;        ///< the 6x6 covariance matrices of nav_msgs/Odometry [-]
using diffbot_msgs::planar::stripSlash;
}  // namespace

SimRobot::SimRobot(ros::NodeHandle nh, const ModelParams& params, const SimSettings& settings, RobotNames names,
                   RobotOutputs outputs, diagnostic_updater::Updater& diagnostics)
  : nh_(std::move(nh))
  , simulator_(params, settings)
  , names_(std::move(names))
  , outputs_(std::move(outputs))
  , log_prefix_(names_.label.empty() ? "diffbot_sim: " : "diffbot_sim " + names_.label + ": ")
{
  wheel_cmd_sub_ = nh_.subscribe("wheel_cmd", kCommandQueue, &SimRobot::wheelCommandCallback, this,
                                 ros::TransportHints().tcpNoDelay());
  cmd_vel_sub_ = nh_.subscribe("cmd_vel", kCommandQueue, &SimRobot::twistCommandCallback, this,
                               ros::TransportHints().tcpNoDelay());
  simulator_.setPose(outputs_.initial_x, outputs_.initial_y, outputs_.initial_yaw);
  initial_pose_sub_ = nh_.subscribe("initialpose", kCommandQueue, &SimRobot::initialPoseCallback, this);
  reset_srv_ = nh_.advertiseService("reset", &SimRobot::resetService, this);
  set_pose_srv_ = nh_.advertiseService("set_pose", &SimRobot::setPoseService, this);
  // Latched in lockstep: a controller whose odom connection comes up while the simulator waits at
  // a tick gets that tick's odometry, computes the command and the simulation goes on. By our own
  // latch (diffbot_msgs/latched_publisher.h), which spares the serialising of every message that
  // roscpp's latch costs a subscriber in the same process.
  odom_pub_.advertise(nh_, "odom", kOutputQueue, settings.lockstep);
  joint_state_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", kOutputQueue, joint_listeners_.onConnect(),
                                                            joint_listeners_.onDisconnect());

  const std::string diagnostic_prefix = names_.label.empty() ? "" : names_.label + " ";
  expected_odom_rate_ = settings.odom_rate;
  odom_frequency_ = std::make_unique<diagnostic_updater::HeaderlessTopicDiagnostic>(
      diagnostic_prefix + "odom", diagnostics,
      diagnostic_updater::FrequencyStatusParam(&expected_odom_rate_, &expected_odom_rate_, kRateTolerance));
  diagnostics.add(diagnostic_prefix + "wheel command", this, &SimRobot::commandDiagnostics);
  if (settings.lockstep)
  {
    diagnostics.add(diagnostic_prefix + kLockstepDiagnosticName, this, &SimRobot::lockstepDiagnostics);
  }
}

void SimRobot::wheelCommandCallback(const ros::MessageEvent<const diffbot_msgs::WheelVelocities>& event)
{
  const auto& msg = event.getMessage();
  if (msg->header.stamp < lockstep_tick_)
  {
    return;  // lockstep: stale, computed for a tick before the one the simulator waits at
  }
  const CommandResult result = simulator_.commandWheels({ msg->right, msg->left }, event.getPublisherName());
  if (result == CommandResult::kAccepted)
  {
    last_command_stamp_ = msg->header.stamp;
  }
  reportCommandResult(result, "wheel_cmd", msg->right, msg->left, event.getPublisherName());
}

void SimRobot::twistCommandCallback(const ros::MessageEvent<const geometry_msgs::Twist>& event)
{
  const auto& msg = event.getMessage();
  reportCommandResult(simulator_.commandBody({ msg->linear.x, msg->angular.z }, event.getPublisherName()),
                      "cmd_vel", msg->linear.x, msg->angular.z, event.getPublisherName());
}

void SimRobot::reportCommandResult(CommandResult result, const char* topic, double first, double second,
                                   const std::string& publisher)
{
  switch (result)
  {
    case CommandResult::kAccepted:
      break;
    case CommandResult::kNonFinite:
      ROS_WARN_THROTTLE(kWarnPeriod, "%srefused %s with a non-finite value (%g, %g) from %s; "
                        "keeping the last valid command", log_prefix_.c_str(), topic, first, second, publisher.c_str());
      break;
    case CommandResult::kConflict:
      ROS_ERROR_THROTTLE(kWarnPeriod, "%swheel_cmd/cmd_vel come from more than one node (%s); braking "
                         "and refusing every command until only one node commands",
                         log_prefix_.c_str(), simulator_.recentSources().c_str());
      break;
  }
}

bool SimRobot::resetService(std_srvs::Empty::Request& /*request*/, std_srvs::Empty::Response& /*response*/)
{
  simulator_.reset();
  simulator_.setPose(outputs_.initial_x, outputs_.initial_y, outputs_.initial_yaw);
  ROS_INFO("%sreset to the start pose (x=%.4f m, y=%.4f m, yaw=%.4f rad) at rest", log_prefix_.c_str(),
           outputs_.initial_x, outputs_.initial_y, outputs_.initial_yaw);
  return true;
}

std::string SimRobot::teleport(double x, double y, double yaw)
{
  if (!simulator_.setPose(x, y, yaw))
  {
    return "x, y and yaw must be finite";
  }
  ROS_INFO("%sset_pose x=%.4f m, y=%.4f m, yaw=%.4f rad", log_prefix_.c_str(), x, y, yaw);
  return "";
}

bool SimRobot::setPoseService(diffbot_msgs::SetPose::Request& request, diffbot_msgs::SetPose::Response& response)
{
  const std::string error = teleport(request.x, request.y, request.yaw);
  response.success = error.empty();
  if (!response.success)
  {
    response.message = "refused: " + error;
    ROS_WARN("%sset_pose refused non-finite pose (x=%g, y=%g, yaw=%g)", log_prefix_.c_str(), request.x, request.y,
             request.yaw);
  }
  return true;
}

void SimRobot::initialPoseCallback(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg)
{
  const geometry_msgs::Pose& pose = msg->pose.pose;
  std::string error;
  const std::string frame = stripSlash(msg->header.frame_id);
  if (!frame.empty() && frame != stripSlash(names_.odom_frame))
  {
    error = "header.frame_id '" + msg->header.frame_id + "' is not the odometry frame '" + names_.odom_frame + "'";
  }
  else
  {
    const diffbot_msgs::planar::PoseCheck check = diffbot_msgs::planar::checkPlanarPose(
        { pose.position.x, pose.position.y, pose.position.z, pose.orientation.x, pose.orientation.y,
          pose.orientation.z, pose.orientation.w },
        "pose.pose");
    error = check.valid ? teleport(check.pose.x, check.pose.y, check.pose.yaw) : check.error;
  }
  if (!error.empty())
  {
    ROS_WARN("%srefused initialpose from %s: %s", log_prefix_.c_str(),
             msg->header.frame_id.empty() ? "(no frame)" : msg->header.frame_id.c_str(), error.c_str());
  }
}

void SimRobot::commandDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  if (simulator_.conflict())
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "several nodes publish wheel_cmd/cmd_vel: braking");
  }
  else if (simulator_.watchdogActive())
  {
    // The normal idle state: a controller commands only while it drives to a goal, as move_base does.
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "idle: no recent command, references zero (watchdog)");
  }
  else
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "commanded");
  }
  status.add("command age [s]", simulator_.commandAge());
  status.add("command_timeout [s]", simulator_.settings().command_timeout);
  status.add("sources", simulator_.recentSources());
  const WheelSpeeds ref = simulator_.model().wheelReferences();
  status.add("reference right [rad/s]", ref.right);
  status.add("reference left [rad/s]", ref.left);
}

void SimRobot::advancePeriod()
{
  const WheelSpeeds before = simulator_.model().wheelReferences();
  simulator_.advancePeriod();
  const bool active = simulator_.watchdogActive();
  if (active && !watchdog_was_active_)
  {
    if (before.right != 0.0 || before.left != 0.0)
    {
      // The commander stopped while it drove the robot: worth a warning.
      ROS_WARN("%sno wheel command for %.3f s (command_timeout) while the references were (%g, %g) rad/s: set to "
               "zero, the robot brakes",
               log_prefix_.c_str(), simulator_.settings().command_timeout, before.right, before.left);
    }
    else
    {
      // The normal idle state: the last command was zero (a controller ends its goals so).
      ROS_DEBUG("%sno wheel command for %.3f s (command_timeout): idle, references zero", log_prefix_.c_str(),
                simulator_.settings().command_timeout);
    }
  }
  watchdog_was_active_ = active;
}

void SimRobot::lockstepDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  const uint32_t publishers = wheel_cmd_sub_.getNumPublishers();
  if (!lockstep_stall_since_.isZero())
  {
    const double waited = (ros::WallTime::now() - lockstep_stall_since_).toSec();
    status.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR,
                    "waiting %.1f s (wall) for %s stamped %.3f s: simulated time stands still", waited,
                    wheelCommandTopic().c_str(), lockstep_tick_.toSec());
    status.add("waiting since [s, wall]", lockstep_stall_since_.toSec());
  }
  else if (publishers == 0)
  {
    status.summaryf(diagnostic_msgs::DiagnosticStatus::WARN,
                    "no commander on %s: not waited for, the watchdog keeps the robot at rest",
                    wheelCommandTopic().c_str());
  }
  else
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "in step with its commander");
  }
  status.add(kLockstepDiagnosticKey, wheelCommandTopic());
  status.add("publishers", publishers);
  status.add("tick [s]", lockstep_tick_.toSec());
  status.add(kLockstepTickKey, static_cast<int64_t>(lockstep_tick_.toNSec()));
}

bool SimRobot::commandedFor(const ros::Time& tick) const
{
  // Not "or no command yet": a simulator that ran free until the first command would run ahead of
  // a controller still starting, whose commands would then all be stale, and never wait at all.
  return hasCommandFor(tick) || !hasCommander();
}

bool SimRobot::hasCommander() const
{
  return wheel_cmd_sub_.getNumPublishers() > 0;
}

void SimRobot::publishOdometry(const ros::Time& stamp, geometry_msgs::TransformStamped* tf)
{
  const ModelState& s = simulator_.model().state();
  tf2::Quaternion rotation;
  rotation.setRPY(0.0, 0.0, s.phi);

  // A new message each time: a published shared message is handed to in-process subscribers as is.
  auto odom = boost::make_shared<nav_msgs::Odometry>();
  odom->header.stamp = stamp;
  odom->header.frame_id = names_.odom_frame;
  odom->child_frame_id = names_.base_frame;
  odom->pose.pose.position.x = s.x;
  odom->pose.pose.position.y = s.y;
  odom->pose.pose.orientation = tf2::toMsg(rotation);
  if (tf != nullptr)
  {
    tf->header = odom->header;
    tf->child_frame_id = names_.base_frame;
    tf->transform.translation.x = s.x;
    tf->transform.translation.y = s.y;
    tf->transform.translation.z = 0.0;
    tf->transform.rotation = odom->pose.pose.orientation;
  }
  odom->twist.twist.linear.x = s.v;
  odom->twist.twist.angular.z = s.omega;
  for (int i = 0; i < kCovarianceSide; ++i)
  {
    odom->pose.covariance[i * (kCovarianceSide + 1)] = outputs_.pose_covariance_diagonal[i];
    odom->twist.covariance[i * (kCovarianceSide + 1)] = outputs_.twist_covariance_diagonal[i];
  }
  odom_pub_.publish(odom);
  odom_frequency_->tick();
}

void SimRobot::publishJointStates(const ros::Time& stamp)
{
  const ModelState& s = simulator_.model().state();
  if (!joint_listeners_.any())
  {
    return;  // nobody listens (a fleet without robot_state_publisher): spare the message and the lookup
  }
  const WheelSpeeds speeds = simulator_.model().wheelSpeeds();
  const WheelSpeeds forces = simulator_.model().tractionForces();
  const double r = simulator_.model().params().wheel_radius;
  auto joints = boost::make_shared<sensor_msgs::JointState>();
  joints->header.stamp = stamp;
  joints->name = { outputs_.left_joint, outputs_.right_joint };
  joints->position = { s.theta_l, s.theta_r };
  joints->velocity = { speeds.left, speeds.right };
  joints->effort = { r * forces.left, r * forces.right };  // tau = r F [N m]
  joint_state_pub_.publish(joints);
}

}  // namespace diffbot_sim
