#include "sim_node.h"

#include <rosgraph_msgs/Clock.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <boost/make_shared.hpp>
#include <string>
#include <vector>

#include "diffbot_sim/robot_file.h"

namespace diffbot_sim
{
namespace
{
using diffbot_msgs::ParamReader;
using diffbot_msgs::readFleet;

constexpr uint32_t kOutputQueue = 2000; ///< publisher queues per subscriber link (see sim_robot.cpp) [messages]
constexpr double kWarnPeriod = 2.0;     ///< throttle period of repeated warnings [s]
/// Behind the wall-clock schedule by more than this many periods: drop the backlog, do not sprint [-].
constexpr double kMaxLagPeriods = 10.0;
constexpr double kClockEpsilon = 1e-9;  ///< tolerance of clock comparisons in follower mode [s]
constexpr double kLockstepPoll = 0.001; ///< longest block of one callback wait [s, wall]
/// Lockstep at full speed in a nodelet manager: how long the wait for a command looks for it before
/// sleeping, while commands come this close (diffbot_msgs/callback_wait.h) [s, wall].
constexpr double kLockstepCommandLook = 0.0002;
/// While a lockstep wait lasts beyond lockstep_timeout, the diagnostics are published this often
/// (simulated time stands still then, and the updater's own period is in simulated time) [s, wall].
constexpr double kStallReportPeriod = 1.0;
/// Lockstep while no robot has a commander: simulated s per wall s at most [-].
constexpr double kUncommandedRealtimeFactor = 1.0;

/// Reads the private keys of what each robot publishes and where it starts; failures go to `reader`.
RobotOutputs readOutputs(ParamReader& reader)
{
  RobotOutputs outputs;
  reader.readString("left_wheel_joint", outputs.left_joint, outputs.left_joint);
  reader.readString("right_wheel_joint", outputs.right_joint, outputs.right_joint);
  reader.readDoubleList("pose_covariance_diagonal", outputs.pose_covariance_diagonal);
  reader.readDoubleList("twist_covariance_diagonal", outputs.twist_covariance_diagonal);
  reader.readDouble("initial_x", outputs.initial_x, outputs.initial_x);
  reader.readDouble("initial_y", outputs.initial_y, outputs.initial_y);
  reader.readDouble("initial_yaw", outputs.initial_yaw, outputs.initial_yaw);
  if (outputs.left_joint.empty() || outputs.right_joint.empty() || outputs.left_joint == outputs.right_joint)
  {
    reader.fail("parameters '" + reader.resolveName("left_wheel_joint") + "' = '" + outputs.left_joint + "' and '" +
                reader.resolveName("right_wheel_joint") + "' = '" + outputs.right_joint +
                "' must be two different, non-empty joint names");
  }
  const auto check_variances = [&reader](const char* key, const std::vector<double>& diagonal) {
    if (std::any_of(diagonal.begin(), diagonal.end(), [](double variance) { return variance < 0.0; }))
    {
      reader.fail("parameter '" + reader.resolveName(key) + "' has a negative entry: a variance is >= 0");
    }
  };
  check_variances("pose_covariance_diagonal", outputs.pose_covariance_diagonal);
  check_variances("twist_covariance_diagonal", outputs.twist_covariance_diagonal);
  return outputs;
}

/// `nh` with its callbacks on `queue`.
ros::NodeHandle onQueue(ros::NodeHandle nh, ros::CallbackQueue* queue)
{
  nh.setCallbackQueue(queue);
  return nh;
}

}  // namespace

SimNode::SimNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh, bool in_manager, bool keeps_clock)
  : nh_(onQueue(nh, &queue_))
  , private_nh_(onQueue(private_nh, &queue_))
  , keeps_clock_(keeps_clock)
  , command_wait_(queue_, in_manager ? kLockstepCommandLook : 0.0, kLockstepPoll)
  , diagnostics_(nh, private_nh)
  , diagnostics_listeners_(nh_)  // its connect callbacks on the node's queue, which the node serves
{

  ParamReader reader(nh_);
  ModelParams params;
  readModelParams(reader, params);
  SimSettings settings;
  reader.readDouble("physics_rate", settings.physics_rate);
  reader.readDouble("odom_rate", settings.odom_rate);
  reader.readDouble("command_timeout", settings.command_timeout);
  reader.readDouble("realtime_factor", settings.realtime_factor);
  reader.readBool("lockstep", settings.lockstep, false);
  if (settings.lockstep)
  {
    // The controller's key (diffbot_control/config/posture_controller.yaml): the period to wait at.
    reader.readDouble("control_rate", settings.control_rate);
  }
  reader.readDouble("lockstep_timeout", settings.lockstep_timeout, settings.lockstep_timeout);
  if (reader.ok())
  {
    reader.fail(settings.validate());
  }
  ParamReader private_reader(private_nh_);
  RobotNames names;
  private_reader.readString("odom_frame", names.odom_frame, names.odom_frame);
  private_reader.readString("base_frame", names.base_frame, names.base_frame);
  private_reader.readBool("publish_clock", publish_clock_, true);
  private_reader.readBool("publish_tf", publish_tf_, true);
  const RobotOutputs outputs = readOutputs(private_reader);
  const std::vector<std::string> fleet = readFleet(private_reader);
  if (!publish_clock_ && !ros::Time::isSimTime())
  {
    private_reader.fail("parameter '" + private_nh_.resolveName("publish_clock") +
                        "' = false needs /use_sim_time true: a follower steps on another node's /clock");
  }
  if (!publish_clock_ && settings.lockstep)
  {
    private_reader.fail("parameter '" + private_nh_.resolveName("publish_clock") +
                        "' = false cannot be combined with lockstep: true");
  }
  reader.fail(private_reader.error());
  if (!reader.ok())
  {
    error_ = reader.error();
    return;
  }

  diagnostics_.setHardwareID("diffbot_sim");
  if (fleet.empty())
  {
    robots_.push_back(std::make_unique<SimRobot>(nh_, params, settings, names, outputs, diagnostics_));
  }
  for (const std::string& robot : fleet)
  {
    RobotNames fleet_names{ robot + "/" + names.odom_frame, robot + "/" + names.base_frame, robot };
    robots_.push_back(
        std::make_unique<SimRobot>(ros::NodeHandle(nh_, robot), params, settings, fleet_names, outputs, diagnostics_));
  }
  // "/tf" is resolved through the node handle, so a launch file's remap of /tf (one TF tree per
  // robot namespace) applies, in a process and in a nodelet alike.
  if (publish_tf_)
  {
    tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", kOutputQueue);
  }
  if (publish_clock_)
  {
    // Latched in lockstep: a node that connects while the simulator waits at a tick still learns
    // that tick's time (nothing else would be published until its command came).
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", kOutputQueue, settings.lockstep);
  }
  else if (keeps_clock_)
  {
    // What roscpp's own /clock subscription does, here on the node's queue, which it steps on.
    clock_follower_ = std::make_unique<diffbot_msgs::ClockFollower>(nh_, &queue_);
  }
  if (in_manager && settings.lockstep && publish_clock_)
  {
    host_ = &diffbot_msgs::LockstepHost::ofProcess();
  }

  ROS_INFO("diffbot_sim: r=%.4f m, L=%.4f m, m=%.3f kg, J=%.3g kg m^2, acceleration bound 2F_max/m %.2f m/s^2 "
           "(%.2f with the wheel inertia); physics %.0f Hz, odom %.0f Hz, realtime_factor %g%s; %s",
           params.wheel_radius, params.wheel_separation, params.totalMass(), params.totalInertia(),
           params.maxLinearAcceleration(), 2.0 * params.max_traction_force / params.effectiveMass(),
           settings.physics_rate, settings.odom_rate, settings.realtime_factor,
           settings.lockstep ? ", lockstep with the controller" : "",
           fleet.empty() ? "one robot" :
                           (std::to_string(fleet.size()) + " robots, " + nh_.resolveName(fleet.front()) + " to " +
                            nh_.resolveName(fleet.back())).c_str());
}

ros::Time SimNode::simStamp() const
{
  return ros::Time(time_offset_ + robots_.front()->simulator().time());
}

void SimNode::publish()
{
  const ros::Time stamp = simStamp();
  // The odometry first: in lockstep the controllers wait for it, and every message published before
  // it (a socket write each for a subscriber in another process) would stand on that path.
  auto tf = boost::make_shared<tf2_msgs::TFMessage>();
  tf->transforms.resize(publish_tf_ ? robots_.size() : 0);
  for (std::size_t i = 0; i < robots_.size(); ++i)
  {
    robots_[i]->publishOdometry(stamp, publish_tf_ ? &tf->transforms[i] : nullptr);
  }
  if (publish_clock_)
  {
    if (keeps_clock_)
    {
      ros::Time::setNow(stamp);  // what this /clock would set in this process through roscpp
    }
    auto clock = boost::make_shared<rosgraph_msgs::Clock>();
    clock->clock = stamp;
    clock_pub_.publish(clock);
  }
  if (publish_tf_)
  {
    tf_pub_.publish(tf);
  }
  for (const auto& robot : robots_)
  {
    robot->publishJointStates(stamp);
  }
}

void SimNode::waitForLockstepCommands()
{
  const ros::Time tick = simStamp();
  const ros::WallTime begin = ros::WallTime::now();
  // At full speed (in a nodelet manager) the commands come within a round trip: looked for first.
  const bool full_speed = !(pacing() > 0.0);
  host(full_speed);
  for (const auto& robot : robots_)
  {
    robot->beginLockstepWait(tick);
  }
  for (const auto& robot : robots_)
  {
    // Simulated time does not pass this tick without the robot's command for it, however late it
    // comes: a late command is waited for, and a commander that hangs with its connection open
    // freezes the simulation (the safe state; lockstep:=false is the mode for liveness). A robot
    // without a connected commander (none yet, or its process has gone and closed the connection)
    // is not waited for: the watchdog keeps it at rest.
    ros::WallTime next_report = begin + ros::WallDuration(settings().lockstep_timeout);
    bool stalled = false;
    while (running() && !robot->commandedFor(tick))
    {
      const ros::WallTime now = ros::WallTime::now();
      if (now >= next_report)
      {
        if (!stalled)
        {
          ROS_WARN("diffbot_sim: lockstep: no %s stamped %.3f s for %.3f s (wall); simulated time waits for it",
                   robot->wheelCommandTopic().c_str(), tick.toSec(), (now - begin).toSec());
          robot->setLockstepStall(begin);
          stalled = true;
        }
        diagnostics_.force_update();
        next_report = now + ros::WallDuration(kStallReportPeriod);
      }
      if (full_speed)
      {
        // The guests first: in a manager the commands come from their callbacks, on this thread.
        if (hosting_ && host_->serveGuests())
        {
          queue_.callAvailable(ros::WallDuration(0.0));
        }
        else
        {
          command_wait_.callAvailable();
        }
      }
      else
      {
        queue_.callAvailable(ros::WallDuration(kLockstepPoll));
      }
    }
    if (stalled)
    {
      ROS_INFO("diffbot_sim: lockstep: %s stamped %.3f s arrived after %.3f s (wall); going on",
               robot->wheelCommandTopic().c_str(), tick.toSec(), (ros::WallTime::now() - begin).toSec());
      robot->setLockstepStall(ros::WallTime());
      diagnostics_.force_update();
    }
  }
}

void SimNode::simulatePeriod()
{
  for (auto& robot : robots_)
  {
    robot->advancePeriod();
  }
  publish();
  if (diagnostics_listeners_.any())
  {
    diagnostics_.update();  // every task at ~diagnostic_period of sim time (diagnostics_listeners.h)
  }
}

int SimNode::runFollower()
{
  const double period = 1.0 / settings().odom_rate;  // [s, sim]
  while (running() && ros::Time::now().isZero())
  {
    queue_.callAvailable(ros::WallDuration(kLockstepPoll));
  }
  time_offset_ = ros::Time::now().toSec();
  ROS_INFO("diffbot_sim: following /clock from %.3f s", time_offset_);
  publish();
  while (running())
  {
    queue_.callAvailable(ros::WallDuration(kLockstepPoll));
    const double now = ros::Time::now().toSec();
    if (now + period < simStamp().toSec())
    {
      ROS_WARN("diffbot_sim: /clock jumped back from %.3f s to %.3f s; following it", simStamp().toSec(), now);
      time_offset_ = now - robots_.front()->simulator().time();
    }
    while (running() && simStamp().toSec() + period <= now + kClockEpsilon)
    {
      simulatePeriod();
    }
  }
  return 0;
}

void SimNode::host(bool on)
{
  if (host_ == nullptr || on == hosting_)
  {
    return;
  }
  if (on)
  {
    hosting_ = host_->open(this);  // false: another simulator of the manager hosts
  }
  else
  {
    host_->close(this);
    hosting_ = false;
  }
}

double SimNode::pacing() const
{
  const double requested = settings().realtime_factor;
  if (!settings().lockstep || commanded_)
  {
    return requested;
  }
  // Lockstep without a commander yet (or any more): nothing to wait for, and as fast as possible
  // would flood the nodes still starting with simulated minutes of odometry at rest (backlogs
  // their start-up must then wade through). At most real time until a commander connects.
  return requested > 0.0 ? std::min(requested, kUncommandedRealtimeFactor) : kUncommandedRealtimeFactor;
}

bool SimNode::anyCommander() const
{
  return std::any_of(robots_.begin(), robots_.end(), [](const auto& robot) { return robot->hasCommander(); });
}

void SimNode::updateCommanded(const ros::Time& tick)
{
  commanded_ =
      std::any_of(robots_.begin(), robots_.end(), [&tick](const auto& robot) { return robot->hasCommandFor(tick); }) ||
      anyCommander();
}

int SimNode::run()
{
  if (!publish_clock_)
  {
    return runFollower();
  }
  const double period = 1.0 / settings().odom_rate;  // [s, sim]
  publish();  // t = 0: lets subscribers see the initial pose
  commanded_ = anyCommander();  // not updateCommanded: at t = 0 the zero stamp of "no command yet" would count
  ros::WallTime wall_start = ros::WallTime::now();
  double sim_start = robots_.front()->simulator().time();
  double realtime_factor = pacing();
  while (running())
  {
    queue_.callAvailable(ros::WallDuration(0.0));
    simulatePeriod();
    if (settings().lockstep && robots_.front()->simulator().atControlTick())
    {
      waitForLockstepCommands();
      updateCommanded(simStamp());
    }
    const double sim_now = robots_.front()->simulator().time();
    const double factor = pacing();
    if (factor != realtime_factor)
    {
      // A new schedule from here (lockstep: the first commander came, or the last one went).
      realtime_factor = factor;
      wall_start = ros::WallTime::now();
      sim_start = sim_now;
    }
    if (realtime_factor > 0.0)
    {
      const ros::WallTime due = wall_start + ros::WallDuration((sim_now - sim_start) / realtime_factor);
      ros::WallTime now = ros::WallTime::now();
      // Sleep in short slices that serve the callbacks, so commands and services are taken in time.
      while (running() && now < due)
      {
        queue_.callAvailable(ros::WallDuration(std::min(kLockstepPoll, (due - now).toSec())));
        now = ros::WallTime::now();
      }
      if ((now - due).toSec() > kMaxLagPeriods * period / realtime_factor)
      {
        ROS_WARN_THROTTLE(kWarnPeriod, "diffbot_sim: cannot keep realtime_factor %g; running as fast as it can",
                          realtime_factor);
        wall_start = now;
        sim_start = sim_now;
      }
    }
  }
  host(false);  // the guests' threads take their queues back
  return 0;
}

}  // namespace diffbot_sim
