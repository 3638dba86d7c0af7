// Lockstep does not depend on timing: the four-point experiment runs under this rostest's master
// (four_points.launch, lockstep at full speed) while the test stops the controller's process with
// SIGSTOP for ~stall_seconds of wall time and then continues it (SIGCONT), either in the middle
// of the first goal (~stall: goal) or as soon as the controller has registered, before the first
// goal (~stall: startup). Then it runs the experiment once more, undisturbed, as a roslaunch with
// its own master, and requires byte-identical goal_*.csv and summary.csv (every number at full
// precision). During a stall in a goal, simulated time must stand still and the simulator must
// report the wait as a diagnostics ERROR naming the robot's wheel_cmd.
//
// Private parameters: ~stall ("goal" or "startup"), ~results_dir (where the launch file's runner
// writes), ~stall_seconds [s, wall] (default 3), ~run_timeout [s, wall] (default 120).

#include <diagnostic_msgs/DiagnosticArray.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_sim/diagnostic_names.h>
#include <gtest/gtest.h>
#include <ros/callback_queue.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpc.h>

#include <signal.h>
#include <sys/types.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <string>

#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"
#include "scenario_csv.h"
#include "scenario_runs.h"

namespace
{
using diffbot_msgs::ControllerState;
using diffbot_testing::waitFor;

constexpr double kDefaultStallSeconds = 3.0;  ///< how long the controller is stopped [s, wall]
constexpr double kDefaultRunTimeout = 120.0;  ///< wall deadline of each run [s]
constexpr double kStartupTimeout = 60.0;      ///< deadline for the controller to register [s, wall]
/// The stall in a goal starts once the first goal has run this long (it takes 5.56 s) [s, sim].
constexpr double kStallIntoGoal = 1.0;
/// After SIGSTOP the simulator completes at most the tick in flight; after this it must stand still [s, wall].
constexpr double kSettleTime = 0.5;
constexpr size_t kFourPointGoals = 4;  ///< goals of four_points.yaml [-]
constexpr size_t kReachedColumn = 4;   ///< column of summary.csv that says whether the goal was reached

/// The process id of a ROS node (its XML-RPC getPid), or 0 while it is not registered.
int nodePid(const std::string& node)
{
  XmlRpc::XmlRpcValue request;
  XmlRpc::XmlRpcValue response;
  XmlRpc::XmlRpcValue payload;
  request[0] = ros::this_node::getName();
  request[1] = node;
  if (!ros::master::execute("lookupNode", request, response, payload, false) ||
      payload.getType() != XmlRpc::XmlRpcValue::TypeString)
  {
    return 0;
  }
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port))
  {
    return 0;
  }
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue pid_request;
  XmlRpc::XmlRpcValue pid_response;
  pid_request[0] = ros::this_node::getName();
  const bool ok = client.execute("getPid", pid_request, pid_response);
  client.close();
  if (!ok || pid_response.getType() != XmlRpc::XmlRpcValue::TypeArray || pid_response.size() != 3 ||
      pid_response[2].getType() != XmlRpc::XmlRpcValue::TypeInt)
  {
    return 0;
  }
  return static_cast<int>(pid_response[2]);
}

class LockstepStall : public testing::Test
{
protected:
  void SetUp() override
  {
    ros::NodeHandle private_nh("~");
    private_nh.param<std::string>("stall", mode_, "goal");
    private_nh.param<std::string>("results_dir", results_dir_, "");
    private_nh.param("stall_seconds", stall_seconds_, kDefaultStallSeconds);
    private_nh.param("run_timeout", run_timeout_, kDefaultRunTimeout);
    ASSERT_TRUE(mode_ == "goal" || mode_ == "startup") << "~stall must be goal or startup, not " << mode_;
    ASSERT_FALSE(results_dir_.empty()) << "~results_dir is not set";
    wheel_cmd_topic_ = nh_.resolveName("wheel_cmd");
    // The callbacks run on their own thread as messages arrive: at full lockstep speed the first
    // goal lasts a tenth of a second of wall time, and the stall must land inside it.
    ros::NodeHandle callback_nh(nh_);
    callback_nh.setCallbackQueue(&queue_);
    state_sub_ = callback_nh.subscribe("controller_state", kQueue, &LockstepStall::stateCallback, this);
    diagnostics_sub_ = callback_nh.subscribe("/diagnostics", kQueue, &LockstepStall::diagnosticsCallback, this);
    spinner_.start();
  }

  void TearDown() override
  {
    unparkController();
    continueController();
    spinner_.stop();
  }

  void stateCallback(const ControllerState::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_state_ = msg;
    const bool in_goal = msg->status == ControllerState::ACTIVE || msg->status == ControllerState::REACHED;
    if (in_goal && first_goal_start_.isZero())
    {
      first_goal_start_ = msg->goal.header.stamp;
    }
    if (in_goal && !stopped_ && controller_pid_ > 0)
    {
      seen_goal_before_stop_ = true;
    }
    if (mode_ == "goal" && !stopped_ && controller_pid_ > 0 && msg->status == ControllerState::ACTIVE &&
        msg->goal.header.stamp == first_goal_start_ && (msg->header.stamp - first_goal_start_).toSec() >= kStallIntoGoal)
    {
      stopController();
    }
  }

  void diagnosticsCallback(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
  {
    const auto report = diffbot_sim::findLockstepReport(*msg, wheel_cmd_topic_);
    if (stopped_ && report && report->level == diagnostic_msgs::DiagnosticStatus::ERROR)
    {
      stall_reported_ = true;
    }
  }

  /// SIGSTOP to the controller; the caller holds mutex_ or runs before the callbacks matter.
  void stopController()
  {
    clock_at_stop_ = ros::Time::now();
    stopped_at_ = ros::WallTime::now();
    ASSERT_EQ(::kill(controller_pid_, SIGSTOP), 0) << "SIGSTOP to pid " << controller_pid_;
    stopped_ = true;
  }

  void continueController()
  {
    if (stopped_ && !continued_ && controller_pid_ > 0)
    {
      EXPECT_EQ(::kill(controller_pid_, SIGCONT), 0) << "SIGCONT to pid " << controller_pid_;
      continued_ = true;
    }
  }

  /// SIGSTOP to the controller once its run is over: the simulator then waits for its commands,
  /// and the two cores are left to the reference run instead of an idle system's full-speed lockstep.
  void parkController()
  {
    if (controller_pid_ > 0 && !parked_)
    {
      EXPECT_EQ(::kill(controller_pid_, SIGSTOP), 0) << "SIGSTOP to pid " << controller_pid_;
      parked_ = true;
    }
  }

  void unparkController()
  {
    if (parked_)
    {
      EXPECT_EQ(::kill(controller_pid_, SIGCONT), 0) << "SIGCONT to pid " << controller_pid_;
      parked_ = false;
    }
  }

  static constexpr uint32_t kQueue = 10000;  ///< subscriber queues [messages]

  ros::NodeHandle nh_;
  ros::CallbackQueue queue_;  ///< the subscriptions' queue, served by spinner_
  ros::AsyncSpinner spinner_{ 1, &queue_ };
  ros::Subscriber state_sub_;
  ros::Subscriber diagnostics_sub_;
  std::string mode_;
  std::string results_dir_;
  std::string wheel_cmd_topic_;
  double stall_seconds_ = kDefaultStallSeconds;  // [s, wall]
  double run_timeout_ = kDefaultRunTimeout;      // [s, wall]

  std::mutex mutex_;
  ControllerState::ConstPtr last_state_;
  ros::Time first_goal_start_;  ///< accepted stamp of the first goal [sim]
  ros::Time clock_at_stop_;     ///< [sim]
  ros::WallTime stopped_at_;
  std::atomic<int> controller_pid_{ 0 };
  std::atomic<bool> stopped_{ false };
  std::atomic<bool> continued_{ false };
  bool parked_ = false;  ///< stopped by parkController() (the test thread only)
  std::atomic<bool> seen_goal_before_stop_{ false };
  std::atomic<bool> stall_reported_{ false };
};

TEST_F(LockstepStall, ResultsAreBitIdenticalToAnUndisturbedRun)
{
  const std::string controller = nh_.resolveName("posture_controller");
  int pid = 0;
  ASSERT_TRUE(waitFor([&] { return (pid = nodePid(controller)) > 0; }, kStartupTimeout))
      << controller << " did not register";
  {
    std::lock_guard<std::mutex> lock(mutex_);
    controller_pid_ = pid;
    if (mode_ == "startup")
    {
      stopController();
    }
  }
  ASSERT_TRUE(waitFor([&] { return stopped_.load(); }, run_timeout_)) << "the first goal never ran "
                                                                      << kStallIntoGoal << " s";
  ros::WallTime stopped_at;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_at = stopped_at_;
  }
  // Two fixed windows, inherent to a stall of a given length and to asserting that time stands still.
  waitFor([&] { return ros::WallTime::now() >= stopped_at + ros::WallDuration(kSettleTime); }, kSettleTime + 1.0);
  const ros::Time clock_settled = ros::Time::now();
  waitFor([&] { return ros::WallTime::now() >= stopped_at + ros::WallDuration(stall_seconds_); }, stall_seconds_ + 1.0);
  const ros::Time clock_before_continue = ros::Time::now();
  ControllerState::ConstPtr state_at_stop;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state_at_stop = last_state_;
  }
  continueController();

  if (mode_ == "goal")
  {
    EXPECT_EQ(clock_before_continue, clock_settled)
        << "simulated time went on while the controller was stopped (from " << clock_settled << " to "
        << clock_before_continue << ")";
    ASSERT_TRUE(state_at_stop != nullptr);
    EXPECT_EQ(state_at_stop->status, ControllerState::ACTIVE)
        << "the stall did not fall inside the first goal: " << state_at_stop->message;
    EXPECT_TRUE(stall_reported_) << "no lockstep diagnostics ERROR for " << wheel_cmd_topic_ << " during the stall";
  }
  else
  {
    EXPECT_FALSE(seen_goal_before_stop_) << "a goal ran before the start-up stall";
    EXPECT_TRUE(first_goal_start_.isZero() || first_goal_start_ > clock_at_stop_)
        << "the first goal started at " << first_goal_start_ << ", before the stall at " << clock_at_stop_;
  }

  // The stalled run completes (the runner writes summary.csv last, atomically) ...
  const std::string summary_path = results_dir_ + "/summary.csv";
  ASSERT_TRUE(waitFor([&] { return std::filesystem::exists(summary_path); }, run_timeout_))
      << "no " << summary_path;
  const diffbot_testing::CsvTable summary = diffbot_testing::readCsv(summary_path);
  ASSERT_TRUE(summary.ok);
  ASSERT_EQ(summary.rows.size(), kFourPointGoals);
  for (const auto& row : summary.rows)
  {
    ASSERT_GT(row.size(), kReachedColumn);
    EXPECT_EQ(row[kReachedColumn], "1") << "goal " << row.front() << " not reached";
  }

  // ... and wrote the same bytes as an undisturbed run.
  parkController();
  const std::string reference = results_dir_ + "_reference";
  const diffbot_testing::RunResult result =
      diffbot_testing::runFourPoints(ros::this_node::getNamespace(), reference, reference + ".log", run_timeout_);
  unparkController();
  ASSERT_TRUE(result.completed) << "the reference run did not complete: " << result.describe();
  for (const std::string& difference : diffbot_testing::resultDifferences(reference, results_dir_))
  {
    ADD_FAILURE() << difference;
  }
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("lockstep_stall_test")
