#include "diffbot_experiments/batch_engine.h"

#include <diffbot_control/controller_core.h>
#include <diffbot_msgs/param_reader.h>
#include <diffbot_msgs/yaml_params.h>
#include <diffbot_sim/robot_file.h>
#include <ros/time.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace diffbot_experiments
{
namespace
{
using diffbot_control::ControllerCore;
using diffbot_control::ControlStatus;
using diffbot_control::OdometrySample;
using diffbot_control::TickResult;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// The one goal of a run, as the controller names it [-].
constexpr diffbot_control::GoalId kGoalId = 1;
/// The commanding node as the simulator knows it (its single-commander policy sees one source) [-].
constexpr const char* kCommandSource = "/posture_controller";
/// The odometry topic, named in the controller core's messages [-].
constexpr const char* kOdomTopic = "odom";

/// The odometry message of a model state: its stamp and pose as the simulator and the nodes read it.
struct Odometry
{
  int64_t stamp_ns = 0;     ///< ros::Time(simulated time) [ns]
  Pose2D controller_pose;   ///< the controller's pose (checkPlanarPose of the quaternion) [m, m, rad]
  double runner_phi = 0.0;  ///< the runner's yaw: wrapAngle(tf2::getYaw(quaternion)) [rad]
  diffbot_msgs::planar::BodyVelocity velocity;  ///< twist v [m/s], omega [rad/s]
};

/// A planar pose as a message carries it: the position and the quaternion of tf2's setRPY(0, 0, yaw).
diffbot_msgs::planar::PoseInput poseMessage(double x, double y, double yaw)
{
  tf2::Quaternion rotation;
  rotation.setRPY(0.0, 0.0, yaw);
  diffbot_msgs::planar::PoseInput input;
  input.px = x;
  input.py = y;
  input.qx = rotation.x();
  input.qy = rotation.y();
  input.qz = rotation.z();
  input.qw = rotation.w();
  return input;
}

Odometry odometryOf(const diffbot_sim::Simulator& sim)
{
  const diffbot_sim::ModelState& s = sim.model().state();
  Odometry odom;
  odom.stamp_ns = static_cast<int64_t>(ros::Time(sim.time()).toNSec());
  const diffbot_msgs::planar::PoseInput input = poseMessage(s.x, s.y, s.phi);
  const diffbot_msgs::planar::PoseCheck check = diffbot_msgs::planar::checkPlanarPose(input, "odom pose.pose");
  if (!check.valid)
  {
    throw std::runtime_error("the simulator's odometry was refused: " + check.error);
  }
  odom.controller_pose = check.pose;
  odom.runner_phi =
      diffbot_msgs::planar::wrapAngle(tf2::getYaw(tf2::Quaternion(input.qx, input.qy, input.qz, input.qw)));
  odom.velocity = { s.v, s.omega };
  return odom;
}

/// The goal as the controller gets it from the scenario runner: the go_to_pose target (its
/// quaternion from tf2's setRPY, as the runner makes it) read back by checkPlanarPose, as the controller reads it.
Pose2D goalAsSent(const Pose2D& goal)
{
  const diffbot_msgs::planar::PoseCheck check =
      diffbot_msgs::planar::checkPlanarPose(poseMessage(goal.x, goal.y, goal.yaw), "target_pose.pose");
  if (!check.valid)
  {
    throw std::invalid_argument("the controller would refuse the goal: " + check.error);
  }
  return check.pose;
}

std::string finiteField(const char* name, double value)
{
  if (std::isfinite(value))
  {
    return {};
  }
  std::ostringstream text;
  text << name << " = " << value << " is not finite";
  return text.str();
}

}  // namespace

diffbot_sim::SimSettings EngineConfig::lockstepSim() const
{
  diffbot_sim::SimSettings settings = sim;
  settings.lockstep = true;
  settings.control_rate = controller.control_rate;
  settings.realtime_factor = 0.0;
  return settings;
}

diffbot_control::ControllerParams EngineConfig::lockstepController() const
{
  diffbot_control::ControllerParams params = controller;
  params.lockstep = true;
  params.output = diffbot_control::OutputType::kWheelCmd;
  return params;
}

std::string EngineConfig::validate() const
{
  std::string error = robot.validate();
  if (error.empty())
  {
    error = lockstepController().validate();
  }
  if (error.empty())
  {
    error = lockstepSim().validate();
  }
  return error;
}

namespace
{
/// The engine's keys, read as the nodes read them from the parameter server (the same readers).
std::string readEngineConfig(const XmlRpc::XmlRpcValue& keys, EngineConfig& config)
{
  EngineConfig result;
  diffbot_msgs::ParamReader reader(keys);
  diffbot_sim::readModelParams(reader, result.robot);

  diffbot_sim::SimSettings& s = result.sim;
  reader.readDouble("physics_rate", s.physics_rate);
  reader.readDouble("odom_rate", s.odom_rate);
  reader.readDouble("command_timeout", s.command_timeout);

  diffbot_control::ControllerParams& c = result.controller;
  diffbot_control::readControllerKeys(reader, c);
  c.wheel_radius = result.robot.wheel_radius;
  c.wheel_separation = result.robot.wheel_separation;
  if (reader.ok())
  {
    reader.fail(result.validate());
  }
  if (!reader.ok())
  {
    return reader.error();
  }
  config = result;
  return {};
}

}  // namespace

std::string parseEngineConfig(const std::vector<std::string>& documents, EngineConfig& config)
{
  XmlRpc::XmlRpcValue keys;
  const std::string error = diffbot_msgs::parseYamlKeys(documents, keys);
  return error.empty() ? readEngineConfig(keys, config) : error;
}

std::string loadEngineConfig(const std::vector<std::string>& paths, EngineConfig& config)
{
  XmlRpc::XmlRpcValue keys;
  std::string error = diffbot_msgs::loadYamlKeys(paths, keys);
  if (error.empty())
  {
    error = readEngineConfig(keys, config);
    std::string files;
    for (const std::string& path : paths)
    {
      files += (files.empty() ? "" : ", ") + path;
    }
    error = error.empty() ? error : files + ": " + error;
  }
  return error;
}

std::string BatchRun::validate() const
{
  const std::pair<const char*, double> fields[] = {
    { "start.x", start.x }, { "start.y", start.y }, { "start.yaw", start.yaw },
    { "goal.x", goal.x },   { "goal.y", goal.y },   { "goal.yaw", goal.yaw },
  };
  for (const auto& [field, value] : fields)
  {
    std::string error = finiteField(field, value);
    if (!error.empty())
    {
      return "run '" + name + "': " + error;
    }
  }
  if (!std::isfinite(time_limit) || time_limit <= 0.0)
  {
    std::ostringstream text;
    text << "run '" << name << "': time_limit = " << time_limit << " must be a finite number > 0";
    return text.str();
  }
  return {};
}

namespace
{
/// The lockstep loop of one valid run; throws when the simulator or the controller refuses something.
void simulate(const EngineConfig& config, const BatchRun& run, BatchResult& result)
{
  const ScenarioGoal goal{ run.name, run.goal, run.time_limit };
  diffbot_sim::Simulator sim(config.robot, config.lockstepSim());
  ControllerCore core(config.lockstepController(), kOdomTopic);
  sim.setPose(run.start.x, run.start.y, run.start.yaw);

  // The simulator's first odometry, at t = 0 before its loop (no tick: the grid's ticks start
  // after it); the goal is then active before the first tick, as the runner's goal is after its reset.
  const auto feed = [&core](const Odometry& odom) {
    OdometrySample sample;
    sample.stamp_ns = odom.stamp_ns;
    sample.received_ns = odom.stamp_ns;  // lockstep: the clock is published with the odometry
    sample.pose = odom.controller_pose;
    sample.velocity = odom.velocity;
    return core.addOdometry(sample);
  };
  feed(odometryOf(sim));
  core.setGoal(kGoalId, goalAsSent(run.goal), 0);

  // The runner's last row is at most the first tick + time_limit (as ros::Duration counts it).
  const int64_t limit_ns = static_cast<int64_t>(ros::Duration(run.time_limit).toNSec());
  int64_t start_ns = -1;
  int64_t reached_ns = -1;
  std::vector<Sample> samples;
  bool driven = false;  // an active tick has commanded the robot
  while (reached_ns < 0)
  {
    sim.advancePeriod();
    const Odometry odom = odometryOf(sim);
    if (start_ns >= 0 && odom.stamp_ns > start_ns + limit_ns)
    {
      break;  // the time limit: no row, no tick after it
    }
    const bool tick_due = feed(odom).tick_due;
    std::optional<TickResult> tick;
    if (tick_due)
    {
      tick = core.tick(odom.stamp_ns);
      if (start_ns < 0)
      {
        if (!tick->has_goal)
        {
          throw std::logic_error("the controller's first tick has no goal");
        }
        start_ns = tick->goal_start_ns;
      }
      ++result.ticks;
      for (const auto& end : tick->ended)
      {
        if (end.id == kGoalId && end.outcome == diffbot_control::GoalOutcome::kSucceeded)
        {
          reached_ns = odom.stamp_ns;
        }
      }
      if (tick->status == ControlStatus::kActive)
      {
        const diffbot_control::WheelCommand& command = tick->command;
        result.max_wheel_speed =
            std::max({ result.max_wheel_speed, std::abs(command.wheels.right), std::abs(command.wheels.left) });
        result.limited = result.limited || command.scale < 1.0;
        if (!driven)
        {
          driven = true;
          result.started_in_reverse = command.body.v < 0.0;
        }
      }
    }
    if (start_ns >= 0 && odom.stamp_ns >= start_ns)
    {
      Sample sample;
      sample.t = diffbot_control::nsToSeconds(odom.stamp_ns - start_ns);
      sample.x = odom.controller_pose.x;
      sample.y = odom.controller_pose.y;
      sample.phi = odom.runner_phi;
      sample.v = odom.velocity.v;
      sample.omega = odom.velocity.omega;
      samples.push_back(sample);
    }
    if (tick && tick->send_command)
    {
      // Applied from this tick on: the simulator takes it while it waits at the tick.
      if (sim.commandWheels(tick->command.wheels, kCommandSource) != diffbot_sim::CommandResult::kAccepted)
      {
        throw std::runtime_error("the simulator refused the controller's command");
      }
    }
  }
  const bool reached = reached_ns >= 0;
  result.summary =
      summarize(goal, samples, reached, reached ? diffbot_control::nsToSeconds(reached_ns - start_ns) : kNaN);
  result.simulated_time = sim.time();
  if (run.keep_path)
  {
    result.path = std::move(samples);
  }
}
}  // namespace

BatchResult runOne(const EngineConfig& config, const BatchRun& run)
{
  const ScenarioGoal goal{ run.name, run.goal, run.time_limit };
  BatchResult result;
  result.error = config.validate();
  if (result.error.empty())
  {
    result.error = run.validate();
  }
  if (!result.error.empty())
  {
    result.summary = summarize(goal, {}, false, kNaN);
    return result;
  }

  try
  {
    simulate(config, run, result);
  }
  catch (const std::exception& e)
  {
    result = BatchResult();
    result.error = "run '" + run.name + "': " + e.what();
    result.summary = summarize(goal, {}, false, kNaN);
  }
  return result;
}


std::vector<BatchResult> runBatch(const EngineConfig& config, const std::vector<BatchRun>& runs, unsigned threads,
                                  const BatchProgress& progress)
{
  std::vector<BatchResult> results(runs.size());
  if (threads == 0)
  {
    threads = std::max(1u, std::thread::hardware_concurrency());
  }
  threads = static_cast<unsigned>(std::min<size_t>(threads, std::max<size_t>(runs.size(), 1)));
  std::atomic<size_t> next{ 0 };
  std::atomic<size_t> finished{ 0 };
  const auto work = [&] {
    for (size_t i = next++; i < runs.size(); i = next++)
    {
      results[i] = runOne(config, runs[i]);  // each slot written by one thread only
      const size_t done = ++finished;
      if (progress)
      {
        progress(done);
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t)
  {
    pool.emplace_back(work);
  }
  work();
  for (std::thread& thread : pool)
  {
    thread.join();
  }
  return results;
}

std::string formatBatchRow(const BatchRun& run, const BatchResult& result)
{
  const GoalSummary& s = result.summary;
  std::string row = run.name;
  for (const double value : { run.start.x, run.start.y, run.start.yaw, run.goal.x, run.goal.y, run.goal.yaw })
  {
    row += "," + formatNumber(value);
  }
  row += s.reached ? ",1" : ",0";
  for (const double value : { s.time_to_reach, s.position_error, s.yaw_error, s.path_length, s.min_v,
                              result.max_wheel_speed })
  {
    row += "," + formatNumber(value);
  }
  row += result.limited ? ",1" : ",0";
  row += result.started_in_reverse ? ",1" : ",0";
  row += "," + formatNumber(result.simulated_time);
  return row;
}

std::string formatBatchCsv(const std::vector<BatchRun>& runs, const std::vector<BatchResult>& results)
{
  std::string text = std::string(kBatchCsvHeader) + "\n";
  for (size_t i = 0; i < runs.size() && i < results.size(); ++i)
  {
    text += formatBatchRow(runs[i], results[i]) + "\n";
  }
  return text;
}

}  // namespace diffbot_experiments
