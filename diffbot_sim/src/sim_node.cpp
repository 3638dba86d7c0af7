#include "diffbot_sim/sim_node.h"

#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>

#include <cmath>
#include <stdexcept>

#include "diffbot_sim/param_reader.h"

namespace diffbot_sim
{
namespace
{
constexpr uint32_t kCommandQueue = 10;   ///< subscriber queue of wheel_cmd / cmd_vel [messages]
constexpr uint32_t kOutputQueue = 50;    ///< publisher queues [messages]
constexpr double kWarnPeriod = 2.0;      ///< throttle period of repeated warnings [s]
constexpr double kPoseCovariance = 1e-9; ///< diagonal covariance of the exact pose [m^2, rad^2]
constexpr double kTwistCovariance = 1e-9;///< diagonal covariance of the exact twist [(m/s)^2, (rad/s)^2]
/// Behind the wall-clock schedule by more than this many periods: drop the backlog, do not sprint [-].
constexpr double kMaxLagPeriods = 10.0;
constexpr double kClockEpsilon = 1e-9;  ///< tolerance of clock comparisons in follower mode [s]
constexpr double kLockstepPoll = 0.001;  ///< longest block of one callback wait in lockstep [s, wall]
constexpr double kRateTolerance = 0.1;   ///< accepted relative deviation of the odom rate (diagnostics) [-]
const char* const kLeftJoint = "left_wheel_joint";
const char* const kRightJoint = "right_wheel_joint";
}  // namespace

SimNode::SimNode(ros::NodeHandle nh, ros::NodeHandle private_nh) : nh_(nh), diagnostics_(nh, private_nh)
{
  ParamReader reader(nh_);
  ModelParams params;
  readModelParams(reader, params);
  SimSettings settings;
  reader.readDouble("physics_rate", settings.physics_rate);
  reader.readDouble("odom_rate", settings.odom_rate);
  reader.readDouble("command_timeout", settings.command_timeout);
  reader.readDouble("realtime_factor", settings.realtime_factor);
  reader.readDouble("control_rate", settings.control_rate);
  reader.readBool("lockstep", settings.lockstep, false);
  reader.readDouble("lockstep_timeout", settings.lockstep_timeout, settings.lockstep_timeout);
  if (reader.ok())
  {
    reader.fail(settings.validate());
  }
  ParamReader private_reader(private_nh);
  private_reader.readString("odom_frame", odom_frame_, "odom");
  private_reader.readString("base_frame", base_frame_, "base_link");
  private_reader.readBool("publish_clock", publish_clock_, true);
  if (!publish_clock_ && !ros::Time::isSimTime())
  {
    private_reader.fail("parameter '" + private_nh.resolveName("publish_clock") +
                        "' = false needs /use_sim_time true: a follower steps on another node's /clock");
  }
  if (!publish_clock_ && settings.lockstep)
  {
    private_reader.fail("parameter '" + private_nh.resolveName("publish_clock") +
                        "' = false cannot be combined with lockstep: true");
  }
  reader.fail(private_reader.error());
  if (!reader.ok())
  {
    error_ = reader.error();
    return;
  }
  simulator_ = std::make_unique<Simulator>(params, settings);

  wheel_cmd_sub_ = nh_.subscribe("wheel_cmd", kCommandQueue, &SimNode::wheelCommandCallback, this,
                                 ros::TransportHints().tcpNoDelay());
  cmd_vel_sub_ = nh_.subscribe("cmd_vel", kCommandQueue, &SimNode::twistCommandCallback, this,
                               ros::TransportHints().tcpNoDelay());
  reset_srv_ = nh_.advertiseService("reset", &SimNode::resetService, this);
  set_pose_srv_ = nh_.advertiseService("set_pose", &SimNode::setPoseService, this);
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", kOutputQueue);
  joint_state_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", kOutputQueue);
  if (publish_clock_)
  {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", kOutputQueue);
  }

  diagnostics_.setHardwareID("diffbot_sim");
  expected_odom_rate_ = settings.odom_rate;
  odom_frequency_ = std::make_unique<diagnostic_updater::HeaderlessTopicDiagnostic>(
      "odom", diagnostics_,
      diagnostic_updater::FrequencyStatusParam(&expected_odom_rate_, &expected_odom_rate_, kRateTolerance));
  diagnostics_.add("wheel command", this, &SimNode::commandDiagnostics);
  ROS_INFO("diffbot_sim: r=%.4f m, L=%.4f m, m=%.3f kg, J=%.3g kg m^2, acceleration bound 2F_max/m %.2f m/s^2 "
           "(%.2f with the wheel inertia); "
           "physics %.0f Hz, odom %.0f Hz, realtime_factor %g%s",
           params.wheel_radius, params.wheel_separation, params.totalMass(), params.totalInertia(),
           params.maxLinearAcceleration(),
           2.0 * params.max_traction_force / params.effectiveMass(), settings.physics_rate, settings.odom_rate, settings.realtime_factor,
           settings.lockstep ? ", lockstep with the controller" : "");
}

void SimNode::wheelCommandCallback(const ros::MessageEvent<const diffbot_msgs::WheelVelocities>& event)
{
  const auto& msg = event.getMessage();
  const CommandResult result = simulator_->commandWheels({ msg->right, msg->left }, event.getPublisherName());
  if (result == CommandResult::kAccepted)
  {
    last_command_stamp_ = msg->header.stamp;
  }
  reportCommandResult(result, "wheel_cmd", msg->right, msg->left, event.getPublisherName());
}

void SimNode::reportCommandResult(CommandResult result, const char* topic, double first, double second,
                                  const std::string& publisher)
{
  switch (result)
  {
    case CommandResult::kAccepted:
      break;
    case CommandResult::kNonFinite:
      ROS_WARN_THROTTLE(kWarnPeriod, "diffbot_sim: refused %s with a non-finite value (%g, %g) from %s; "
                        "keeping the last valid command", topic, first, second, publisher.c_str());
      break;
    case CommandResult::kConflict:
      ROS_ERROR_THROTTLE(kWarnPeriod, "diffbot_sim: wheel_cmd/cmd_vel come from more than one node (%s); braking "
                         "and refusing every command until only one node commands",
                         simulator_->recentSources().c_str());
      break;
  }
}

void SimNode::commandDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  const double age = simulator_->commandAge();
  if (simulator_->conflict())
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "several nodes publish wheel_cmd: braking");
  }
  else if (simulator_->watchdogActive())
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no recent command: references zero (watchdog)");
  }
  else
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "commanded");
  }
  status.add("command age [s]", age);
  status.add("command_timeout [s]", simulator_->settings().command_timeout);
  status.add("sources", simulator_->recentSources());
  const WheelSpeeds ref = simulator_->model().wheelReferences();
  status.add("reference right [rad/s]", ref.right);
  status.add("reference left [rad/s]", ref.left);
}

void SimNode::twistCommandCallback(const ros::MessageEvent<const geometry_msgs::Twist>& event)
{
  const auto& msg = event.getMessage();
  reportCommandResult(simulator_->commandBody({ msg->linear.x, msg->angular.z }, event.getPublisherName()),
                      "cmd_vel", msg->linear.x, msg->angular.z, event.getPublisherName());
}

bool SimNode::resetService(std_srvs::Empty::Request& /*request*/, std_srvs::Empty::Response& /*response*/)
{
  simulator_->reset();
  ROS_INFO("diffbot_sim: reset to the origin at rest");
  return true;
}

bool SimNode::setPoseService(diffbot_msgs::SetPose::Request& request, diffbot_msgs::SetPose::Response& response)
{
  response.success = simulator_->setPose(request.x, request.y, request.yaw);
  if (!response.success)
  {
    response.message = "refused: x, y and yaw must be finite";
    ROS_WARN("diffbot_sim: set_pose refused non-finite pose (x=%g, y=%g, yaw=%g)", request.x, request.y,
             request.yaw);
    return true;
  }
  ROS_INFO("diffbot_sim: set_pose x=%.4f m, y=%.4f m, yaw=%.4f rad", request.x, request.y, request.yaw);
  return true;
}

void SimNode::publish()
{
  const ModelState& s = simulator_->model().state();
  const ros::Time stamp = simStamp();

  if (publish_clock_)
  {
    rosgraph_msgs::Clock clock;
    clock.clock = stamp;
    clock_pub_.publish(clock);
  }

  geometry_msgs::TransformStamped tf;
  tf.header.stamp = stamp;
  tf.header.frame_id = odom_frame_;
  tf.child_frame_id = base_frame_;
  tf.transform.translation.x = s.x;
  tf.transform.translation.y = s.y;
  tf.transform.rotation.z = std::sin(s.phi / 2.0);
  tf.transform.rotation.w = std::cos(s.phi / 2.0);
  tf_broadcaster_.sendTransform(tf);

  nav_msgs::Odometry odom;
  odom.header = tf.header;
  odom.child_frame_id = base_frame_;
  odom.pose.pose.position.x = s.x;
  odom.pose.pose.position.y = s.y;
  odom.pose.pose.orientation = tf.transform.rotation;
  odom.twist.twist.linear.x = s.v;
  odom.twist.twist.angular.z = s.omega;
  for (int i = 0; i < 6; ++i)
  {
    odom.pose.covariance[i * 7] = kPoseCovariance;
    odom.twist.covariance[i * 7] = kTwistCovariance;
  }
  odom_pub_.publish(odom);

  const WheelSpeeds speeds = simulator_->model().wheelSpeeds();
  const WheelSpeeds forces = simulator_->model().tractionForces();
  const double r = simulator_->model().params().wheel_radius;
  sensor_msgs::JointState joints;
  joints.header.stamp = stamp;
  joints.name = { kLeftJoint, kRightJoint };
  joints.position = { s.theta_l, s.theta_r };
  joints.velocity = { speeds.left, speeds.right };
  joints.effort = { r * forces.left, r * forces.right };  // tau = r F [N m]
  joint_state_pub_.publish(joints);
  odom_frequency_->tick();
}

void SimNode::logWatchdogTransitions()
{
  const bool active = simulator_->watchdogActive();
  if (active && !watchdog_was_active_)
  {
    ROS_WARN("diffbot_sim: no wheel command for %.3f s (command_timeout): wheel references set to zero",
             simulator_->settings().command_timeout);
  }
  watchdog_was_active_ = active;
}

void SimNode::waitForLockstepCommand(ros::CallbackQueue& queue)
{
  // Without a commander there is nothing to wait for (the watchdog keeps the robot at rest).
  if (wheel_cmd_sub_.getNumPublishers() == 0)
  {
    return;
  }
  const ros::Time tick = simStamp();
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(simulator_->settings().lockstep_timeout);
  while (ros::ok() && last_command_stamp_ < tick)
  {
    if (ros::WallTime::now() > deadline)
    {
      ROS_WARN_THROTTLE(kWarnPeriod, "diffbot_sim: lockstep: no wheel_cmd stamped %.3f s within %.3f s (wall); "
                        "going on, the watchdog stops the robot if commands stay away",
                        tick.toSec(), simulator_->settings().lockstep_timeout);
      return;
    }
    queue.callAvailable(ros::WallDuration(kLockstepPoll));
  }
}

void SimNode::simulatePeriod()
{
  simulator_->advancePeriod();
  logWatchdogTransitions();
  publish();
  diagnostics_.update();
}

int SimNode::runFollower(ros::CallbackQueue& queue)
{
  const double period = 1.0 / simulator_->settings().odom_rate;  // [s, sim]
  while (ros::ok() && ros::Time::now().isZero())
  {
    queue.callAvailable(ros::WallDuration(kLockstepPoll));
  }
  time_offset_ = ros::Time::now().toSec();
  ROS_INFO("diffbot_sim: following /clock from %.3f s", time_offset_);
  publish();
  while (ros::ok())
  {
    queue.callAvailable(ros::WallDuration(kLockstepPoll));
    const double now = ros::Time::now().toSec();
    if (now + period < simStamp().toSec())
    {
      ROS_WARN("diffbot_sim: /clock jumped back from %.3f s to %.3f s; following it", simStamp().toSec(), now);
      time_offset_ = now - simulator_->time();
    }
    while (ros::ok() && simStamp().toSec() + period <= now + kClockEpsilon)
    {
      simulatePeriod();
    }
  }
  return 0;
}

int SimNode::run()
{
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  if (!publish_clock_)
  {
    return runFollower(*queue);
  }
  const SimSettings& settings = simulator_->settings();
  const double period = 1.0 / settings.odom_rate;  // [s, sim]
  publish();  // t = 0: lets subscribers see the initial pose
  ros::WallTime wall_start = ros::WallTime::now();
  double sim_start = simulator_->time();
  while (ros::ok())
  {
    queue->callAvailable(ros::WallDuration(0.0));
    simulatePeriod();
    if (settings.lockstep && simulator_->atControlTick())
    {
      waitForLockstepCommand(*queue);
    }
    if (settings.realtime_factor > 0.0)
    {
      const double wall_due = (simulator_->time() - sim_start) / settings.realtime_factor;
      const ros::WallTime due = wall_start + ros::WallDuration(wall_due);
      const ros::WallTime now = ros::WallTime::now();
      if (now < due)
      {
        (due - now).sleep();
      }
      else if ((now - due).toSec() > kMaxLagPeriods * period / settings.realtime_factor)
      {
        ROS_WARN_THROTTLE(kWarnPeriod, "diffbot_sim: cannot keep realtime_factor %g; running as fast as it can",
                          settings.realtime_factor);
        wall_start = now;
        sim_start = simulator_->time();
      }
    }
  }
  return 0;
}

}  // namespace diffbot_sim
