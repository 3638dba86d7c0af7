// The lockstep contract's messages and nothing else: how fast roscpp alone can carry them.
//   lockstep_bound [--robots N] [--seconds S] [--threads 1|2] [--batched] [--joint-states]
//   lockstep_bound --role sim|controller [--robots N] [--seconds S] [--joint-states] [--tf-listener]
//                  [--clock-from-odom]   (two processes; the last for the controller's side)
// prints, from the simulator's side:
//   "lockstep_bound: 100 robots, per-robot topics, 2 threads: 5120 periods in 5.00 s wall: RTF 20.5
//    (9.77 us per robot and period)"
//
// Per control period (20 ms) the simulator publishes two odometry ticks (odom_rate 100 Hz), each
// an Odometry per robot on robot_<i>/odom (latched by diffbot_msgs/latched_publisher.h, as in
// lockstep), one /tf message with every robot's transform and /clock (latched); with
// --joint-states also a JointState per robot. The controller answers the second tick's odometry
// of each robot with a WheelVelocities on robot_<i>/wheel_cmd (latched likewise), and the
// simulator passes the tick when it has every robot's.
// There is no model, no control law, no controller_state, no action, no diagnostics and no
// parameter: what it measures is an upper bound of a real simulator and controller in the same
// arrangement. The hot publications are advertised first, so roscpp's linear search of its
// publications finds each at its best place.
//
// Arrangements:
//   --threads 2   simulator and controller each on its own thread and callback queue, as in a
//                 nodelet manager (the default);
//   --threads 1   both queues served in turn by one thread: no hand-off between threads at all,
//                 roscpp's own per-message cost only;
//   --role        one side per process: run "--role controller" first, then "--role sim"; each
//                 keeps its process's clock as its node does (diffbot_msgs/own_clock.h): the
//                 controller's from /clock, or with --clock-from-odom from robot_0's odometry
//                 stamps and without /clock, as posture_controller_node with ~clock_from_odom;
//   --batched     a change of the contract, for comparison: the fleet's odometry of a tick in one
//                 message (fleet_odom) and its commands in one (fleet_cmd), Float64MultiArray.

#include <diffbot_msgs/WheelVelocities.h>
#include <diffbot_msgs/latched_publisher.h>
#include <diffbot_msgs/own_clock.h>
#include <diffbot_msgs/wall_time_args.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace
{
constexpr int64_t kControlPeriodNs = 20000000;  ///< control period at control_rate 50 Hz [ns]
constexpr int64_t kOdomPeriodNs = 10000000;     ///< odometry period at odom_rate 100 Hz [ns]
constexpr int kDefaultRobots = 1;               ///< [-]
constexpr double kDefaultSeconds = 5.0;         ///< measurement window [s, wall]
constexpr double kWarmup = 1.0;                 ///< run before measuring [s, wall]
constexpr double kConnectTimeout = 30.0;        ///< wait for every link [s, wall]
constexpr double kWait = 0.1;                   ///< one blocking wait on a queue [s, wall]
constexpr uint32_t kQueue = 2000;               ///< publisher and subscriber queues [messages]
constexpr int kOdomFields = 13;                 ///< pose (7) and twist (6) of one robot in fleet_odom [-]
constexpr int kCommandFields = 2;               ///< right, left of one robot in fleet_cmd [-]
constexpr double kNsPerS = 1e9;                 ///< [ns/s]
constexpr double kUsPerS = 1e6;                 ///< [us/s]
/// What /use_sim_time is remapped to: the tool runs on wall time (see rtf_meter).
constexpr const char* kWallTimeKey = "/lockstep_bound_runs_on_wall_time";

struct Options
{
  int robots = kDefaultRobots;
  double seconds = kDefaultSeconds;
  int threads = 2;
  bool batched = false;
  bool joint_states = false;
  bool tf_listener = false;  ///< the controller subscribes /tf (as its TF listener does, on a queue of its own)
  bool keeps_clock = false;  ///< --role sim: sets the process's ros::Time at each /clock, as diffbot_sim_node
  /// --role controller: the time from robot_0's odometry, not /clock (posture_controller_node's ~clock_from_odom)
  bool clock_from_odom = false;
  std::string role = "both";  ///< both | sim | controller
};

std::string robotTopic(int i, const char* name)
{
  return "robot_" + std::to_string(i) + "/" + name;
}

ros::Time stampOf(int64_t ns)
{
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(ns));
  return t;
}

/// The controller's side: answers each robot's odometry of a control tick with its command.
class Controller
{
public:
  Controller(const Options& options, ros::CallbackQueue* queue) : nh_()
  {
    nh_.setCallbackQueue(queue);
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    if (options.batched)
    {
      cmd_pubs_.push_back(nh_.advertise<std_msgs::Float64MultiArray>("fleet_cmd", kQueue, true));
      subs_.push_back(nh_.subscribe<std_msgs::Float64MultiArray>(
          "fleet_odom", kQueue, [this](const std_msgs::Float64MultiArray::ConstPtr& m) { fleetOdom(*m); },
          ros::VoidConstPtr(), hints));
      return;
    }
    for (int i = 0; i < options.robots; ++i)
    {
      wheel_pubs_.emplace_back();
      wheel_pubs_.back().advertise(nh_, robotTopic(i, "wheel_cmd"), kQueue, true);
    }
    if (options.tf_listener)
    {
      // As the controllers' listener takes them (diffbot_control/src/controller_group.cpp): on a
      // queue of their own that no thread waits on, taken at each odometry. Into nothing: the bound.
      ros::NodeHandle tf_nh;
      tf_nh.setCallbackQueue(&tf_queue_);
      subs_.push_back(tf_nh.subscribe<tf2_msgs::TFMessage>(
          "/tf", kQueue, [](const tf2_msgs::TFMessage::ConstPtr&) {}, ros::VoidConstPtr(), hints));
    }
    for (int i = 0; i < options.robots; ++i)
    {
      subs_.push_back(nh_.subscribe<nav_msgs::Odometry>(
          robotTopic(i, "odom"), kQueue, [this, i](const nav_msgs::Odometry::ConstPtr& m) { odom(i, *m); },
          ros::VoidConstPtr(), hints));
    }
  }

private:
  void odom(int i, const nav_msgs::Odometry& m)
  {
    tf_queue_.callAvailable();
    if (static_cast<int64_t>(m.header.stamp.toNSec()) % kControlPeriodNs != 0)
    {
      return;  // the tick between two control ticks
    }
    auto cmd = boost::make_shared<diffbot_msgs::WheelVelocities>();
    cmd->header.stamp = m.header.stamp;
    cmd->right = m.twist.twist.linear.x;
    cmd->left = m.twist.twist.angular.z;
    wheel_pubs_[i].publish(cmd);
  }

  void fleetOdom(const std_msgs::Float64MultiArray& m)
  {
    const auto stamp_ns = static_cast<int64_t>(m.data.at(0));
    if (stamp_ns % kControlPeriodNs != 0)
    {
      return;
    }
    const size_t robots = (m.data.size() - 1) / kOdomFields;
    auto cmd = boost::make_shared<std_msgs::Float64MultiArray>();
    cmd->data.resize(1 + kCommandFields * robots);
    cmd->data[0] = m.data[0];
    for (size_t i = 0; i < robots; ++i)
    {
      cmd->data[1 + kCommandFields * i] = m.data[1 + kOdomFields * i + 7];
      cmd->data[2 + kCommandFields * i] = m.data[1 + kOdomFields * i + 12];
    }
    cmd_pubs_[0].publish(cmd);
  }

  ros::NodeHandle nh_;
  ros::CallbackQueue tf_queue_;  ///< --tf-listener: the /tf callbacks
  std::vector<ros::Publisher> cmd_pubs_;  ///< --batched: fleet_cmd
  std::vector<diffbot_msgs::LatchedPublisher<diffbot_msgs::WheelVelocities>> wheel_pubs_;
  std::vector<ros::Subscriber> subs_;
};

/// The simulator's side: publishes the ticks and waits for every robot's command of each control tick.
class Sim
{
public:
  Sim(const Options& options, ros::CallbackQueue* queue) : options_(options), queue_(queue), nh_()
  {
    nh_.setCallbackQueue(queue);
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    const int n = options.robots;
    command_ns_.assign(options.batched ? 1 : n, -1);
    if (options.batched)
    {
      odom_pubs_.push_back(nh_.advertise<std_msgs::Float64MultiArray>("fleet_odom", kQueue, true));
      subs_.push_back(nh_.subscribe<std_msgs::Float64MultiArray>(
          "fleet_cmd", kQueue,
          [this](const std_msgs::Float64MultiArray::ConstPtr& m) { command(0, static_cast<int64_t>(m->data.at(0))); },
          ros::VoidConstPtr(), hints));
    }
    else
    {
      for (int i = 0; i < n; ++i)
      {
        robot_odom_pubs_.emplace_back();
        robot_odom_pubs_.back().advertise(nh_, robotTopic(i, "odom"), kQueue, true);
        odom_pubs_.push_back(robot_odom_pubs_.back().publisher());
      }
      for (int i = 0; i < n; ++i)
      {
        subs_.push_back(nh_.subscribe<diffbot_msgs::WheelVelocities>(
            robotTopic(i, "wheel_cmd"), kQueue,
            [this, i](const diffbot_msgs::WheelVelocities::ConstPtr& m) {
              command(i, static_cast<int64_t>(m->header.stamp.toNSec()));
            },
            ros::VoidConstPtr(), hints));
      }
    }
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", kQueue, true);
    tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", kQueue);
    if (options.joint_states)
    {
      for (int i = 0; i < n; ++i)
      {
        joint_pubs_.push_back(nh_.advertise<sensor_msgs::JointState>(robotTopic(i, "joint_states"), kQueue));
      }
    }
    for (int i = 0; i < n; ++i)
    {
      frames_.push_back({ "robot_" + std::to_string(i) + "/odom", "robot_" + std::to_string(i) + "/base_link" });
    }
  }

  /// Waits until every odometry has its subscriber and every command its publisher; false on timeout.
  bool connected()
  {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(kConnectTimeout);
    for (;;)
    {
      bool all = true;
      for (const ros::Publisher& p : odom_pubs_)
      {
        all = all && p.getNumSubscribers() > 0;
      }
      for (const ros::Subscriber& s : subs_)
      {
        all = all && s.getNumPublishers() > 0;
      }
      if (all)
      {
        return true;
      }
      if (!ros::ok() || ros::WallTime::now() > deadline)
      {
        return false;
      }
      serve(kWait);
    }
  }

  /// One control period: two odometry ticks, then every robot's command of the second. False when
  /// the commands did not come within the connect timeout.
  bool period(const std::function<void()>& pump)
  {
    publishTick(now_ns_ + kOdomPeriodNs);
    publishTick(now_ns_ + kControlPeriodNs);
    now_ns_ += kControlPeriodNs;
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(kConnectTimeout);
    while (waiting_ > 0)
    {
      if (!ros::ok() || ros::WallTime::now() > deadline)
      {
        return false;
      }
      pump();
    }
    return true;
  }

  /// Serves this side's queue for at most `timeout` [s, wall].
  void serve(double timeout)
  {
    queue_->callAvailable(ros::WallDuration(timeout));
  }

private:
  void command(int i, int64_t stamp_ns)
  {
    if (stamp_ns == now_ns_ && command_ns_[i] != now_ns_)
    {
      command_ns_[i] = now_ns_;
      --waiting_;
    }
  }

  void publishTick(int64_t stamp_ns)
  {
    const ros::Time stamp = stampOf(stamp_ns);
    const int n = options_.robots;
    if (stamp_ns % kControlPeriodNs == 0)
    {
      waiting_ = static_cast<int>(command_ns_.size());
    }
    if (options_.batched)
    {
      auto odom = boost::make_shared<std_msgs::Float64MultiArray>();
      odom->data.assign(1 + kOdomFields * n, 0.0);
      odom->data[0] = static_cast<double>(stamp_ns);
      odom_pubs_[0].publish(odom);
    }
    else
    {
      for (int i = 0; i < n; ++i)
      {
        auto odom = boost::make_shared<nav_msgs::Odometry>();
        odom->header.stamp = stamp;
        odom->header.frame_id = frames_[i].first;
        odom->child_frame_id = frames_[i].second;
        odom->pose.pose.orientation.w = 1.0;
        robot_odom_pubs_[i].publish(odom);
      }
    }
    auto clock = boost::make_shared<rosgraph_msgs::Clock>();
    clock->clock = stamp;
    if (options_.keeps_clock)
    {
      ros::Time::setNow(stamp);  // as diffbot_sim_node does (diffbot_msgs/own_clock.h)
    }
    clock_pub_.publish(clock);
    auto tf = boost::make_shared<tf2_msgs::TFMessage>();
    tf->transforms.resize(n);
    for (int i = 0; i < n; ++i)
    {
      tf->transforms[i].header.stamp = stamp;
      tf->transforms[i].header.frame_id = frames_[i].first;
      tf->transforms[i].child_frame_id = frames_[i].second;
      tf->transforms[i].transform.rotation.w = 1.0;
    }
    tf_pub_.publish(tf);
    for (size_t i = 0; i < joint_pubs_.size(); ++i)
    {
      auto joints = boost::make_shared<sensor_msgs::JointState>();
      joints->header.stamp = stamp;
      joints->name = { "left_wheel_joint", "right_wheel_joint" };
      joints->position = { 0.0, 0.0 };
      joints->velocity = { 0.0, 0.0 };
      joints->effort = { 0.0, 0.0 };
      joint_pubs_[i].publish(joints);
    }
  }

  Options options_;
  ros::CallbackQueue* queue_;
  ros::NodeHandle nh_;
  std::vector<ros::Publisher> odom_pubs_;  ///< every odometry publication (fleet_odom or the robots')
  std::vector<diffbot_msgs::LatchedPublisher<nav_msgs::Odometry>> robot_odom_pubs_;
  std::vector<ros::Publisher> joint_pubs_;
  std::vector<ros::Subscriber> subs_;
  std::vector<std::pair<std::string, std::string>> frames_;  ///< odom and base frame of each robot
  ros::Publisher clock_pub_;
  ros::Publisher tf_pub_;
  std::vector<int64_t> command_ns_;  ///< stamp of each robot's last command [ns]
  int64_t now_ns_ = 0;               ///< the simulated time [ns]
  int waiting_ = 0;                  ///< commands of the current control tick still missing [-]
};

/// Runs control periods for the warm-up, then for the window; prints the result. Exit status.
int measure(Sim& sim, const Options& options, const std::function<void()>& pump)
{
  if (!sim.connected())
  {
    std::fprintf(stderr, "lockstep_bound: the links did not connect within %.0f s\n", kConnectTimeout);
    return 1;
  }
  // Control periods until `seconds` of wall time have passed; -1 when commands went missing.
  const auto run = [&sim, &pump](double seconds) -> int64_t {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    int64_t periods = 0;
    for (; ros::WallTime::now() < end; ++periods)
    {
      if (!sim.period(pump))
      {
        std::fprintf(stderr, "lockstep_bound: commands missing for %.0f s\n", kConnectTimeout);
        return -1;
      }
    }
    return periods;
  };
  if (run(kWarmup) < 0)
  {
    return 1;
  }
  const ros::WallTime start = ros::WallTime::now();
  const int64_t periods = run(options.seconds);
  if (periods < 0)
  {
    return 1;
  }
  const double wall = (ros::WallTime::now() - start).toSec();
  const double rtf = static_cast<double>(periods) * kControlPeriodNs / kNsPerS / wall;
  const char* arrangement = options.role != "both" ? "two processes" : options.threads == 1 ? "1 thread" : "2 threads";
  std::printf("lockstep_bound: %d robots, %s, %s%s%s: %lld periods in %.2f s wall: RTF %.3g (%.3g us per robot and "
              "period)\n",
              options.robots, options.batched ? "batched topics" : "per-robot topics", arrangement,
              options.joint_states ? ", joint_states" : "", options.tf_listener ? ", /tf to the controller" : "",
              static_cast<long long>(periods), wall, rtf, wall * kUsPerS / static_cast<double>(periods) / options.robots);
  return 0;
}

bool parse(int argc, char** argv, Options* options)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    try
    {
      if (a == "--robots" && has_value)
      {
        options->robots = std::stoi(argv[++i]);
      }
      else if (a == "--seconds" && has_value)
      {
        options->seconds = std::stod(argv[++i]);
      }
      else if (a == "--threads" && has_value)
      {
        options->threads = std::stoi(argv[++i]);
      }
      else if (a == "--role" && has_value)
      {
        options->role = argv[++i];
      }
      else if (a == "--batched")
      {
        options->batched = true;
      }
      else if (a == "--joint-states")
      {
        options->joint_states = true;
      }
      else if (a == "--tf-listener")
      {
        options->tf_listener = true;
      }
      else if (a == "--clock-from-odom")
      {
        options->clock_from_odom = true;
      }
      else if (a == "--wall-time")
      {
        // handled before ros::init
      }
      else
      {
        return false;
      }
    }
    catch (const std::exception&)
    {
      return false;
    }
  }
  return options->robots >= 1 && options->seconds > 0.0 && (options->threads == 1 || options->threads == 2) &&
         (!options->clock_from_odom || options->role == "controller") &&
         (options->role == "both" || options->role == "sim" || options->role == "controller");
}
}  // namespace

int main(int argc, char** argv)
{
  const bool wall_time =
      std::find_if(argv, argv + argc, [](const char* a) { return std::strcmp(a, "--wall-time") == 0; }) != argv + argc;
  // A side in a process of its own keeps its clock as its node does (diffbot_msgs/own_clock.h):
  // the simulator's sets it at each /clock it publishes, the controller's at each it receives.
  bool own_process = false;
  for (int i = 1; i + 1 < argc; ++i)
  {
    own_process = own_process || (std::strcmp(argv[i], "--role") == 0 && (std::strcmp(argv[i + 1], "sim") == 0 ||
                                                                         std::strcmp(argv[i + 1], "controller") == 0));
  }
  diffbot_msgs::WallTimeArgs args(argc, argv, own_process && !wall_time ? diffbot_msgs::kOwnClockKey : kWallTimeKey,
                                 wall_time || own_process);
  ros::init(args.argc(), args.argv(), "lockstep_bound", ros::init_options::AnonymousName);
  Options options;
  if (!parse(args.argc(), args.argv(), &options))
  {
    std::fprintf(stderr,
                 "usage: lockstep_bound [--robots N>=1] [--seconds S>0] [--threads 1|2] [--batched] [--joint-states] "
                 "[--tf-listener] [--role both|sim|controller [--clock-from-odom]] [--wall-time]\n");
    return 2;
  }
  ros::CallbackQueue sim_queue;
  ros::CallbackQueue controller_queue;
  const bool keeps_clock = own_process && !wall_time && diffbot_msgs::startOwnClock();
  if (options.role == "controller")
  {
    std::unique_ptr<diffbot_msgs::ClockFollower> clock;
    if (keeps_clock)
    {
      // As posture_controller_node's ControllerGroup: before the controller's odometry subscription.
      clock = options.clock_from_odom ?
                  diffbot_msgs::ClockFollower::ofStamps<nav_msgs::Odometry>(
                      ros::NodeHandle(), robotTopic(0, "odom"), ros::TransportHints().tcpNoDelay()) :
                  std::make_unique<diffbot_msgs::ClockFollower>(ros::NodeHandle());
    }
    Controller controller(options, &controller_queue);
    while (ros::ok())
    {
      controller_queue.callAvailable(ros::WallDuration(kWait));
    }
    return 0;
  }
  options.keeps_clock = keeps_clock;
  Sim sim(options, &sim_queue);
  if (options.role == "sim")
  {
    return measure(sim, options, [&sim] { sim.serve(kWait); });
  }
  Controller controller(options, &controller_queue);
  if (options.threads == 1)
  {
    return measure(sim, options, [&sim, &controller_queue] {
      controller_queue.callAvailable();
      sim.serve(0.0);
    });
  }
  std::thread controller_thread([&controller_queue] {
    while (ros::ok())
    {
      controller_queue.callAvailable(ros::WallDuration(kWait));
    }
  });
  const int status = measure(sim, options, [&sim] { sim.serve(kWait); });
  ros::shutdown();
  controller_thread.join();
  return status;
}
