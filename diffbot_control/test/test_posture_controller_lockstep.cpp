// posture_controller_node in lockstep (param lockstep: true) against a fake lockstep simulator:
// this test publishes /clock and odometry of a robot at rest on the odometry grid, and at every
// control tick waits for the wheel_cmd stamped with that tick before moving the clock on, as
// diffbot_sim_node does with lockstep: true. Then the clock and the odometry jump back: the
// controller must forget the old timeline (last_tick_) so that the odometry on the new one drives
// the ticks again; without that it stays silent, because every new tick is "older" than the last.

#include <diffbot_msgs/WheelVelocities.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace
{

constexpr int64_t kNsPerSecond = 1000000000;
constexpr int64_t kOdomPeriodNs = 10000000;     ///< odometry and /clock step, odom_rate 100 Hz [ns, sim]
constexpr int64_t kControlPeriodNs = 20000000;  ///< control_rate 50 Hz of the .test file [ns, sim]
constexpr int64_t kStartNs = 200 * kNsPerSecond;  ///< first timeline [ns, sim]
constexpr int64_t kJumpToNs = 100 * kNsPerSecond; ///< where the clock jumps back to: 100 s back [ns, sim]
constexpr int kStepsPerPhase = 50;              ///< odometry steps before and after the jump: 0.5 s [-]
constexpr int kResumePeriods = 2;               ///< control must resume within this many control periods [-]
constexpr double kConnectTimeout = 20.0;        ///< wall deadline for the controller to connect [s]
constexpr double kTickWait = 1.0;               ///< wall deadline for the wheel_cmd of one tick [s]
constexpr double kLogWait = 5.0;                ///< wall deadline for a /rosout line to arrive [s]
constexpr double kPollPeriod = 0.0005;          ///< wall period of the polling loops [s]
constexpr char kControllerName[] = "/lockbot/posture_controller";
constexpr char kJumpWarning[] = "time jumped back";

/// Spins until the condition holds or the wall deadline passes; true when it held.
bool waitWall(const std::function<bool()>& condition, double timeout)
{
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok())
  {
    ros::spinOnce();
    if (condition())
    {
      return true;
    }
    if (ros::WallTime::now() > deadline)
    {
      return false;
    }
    ros::WallDuration(kPollPeriod).sleep();
  }
  return false;
}

ros::Time fromNs(int64_t ns)
{
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(ns));
  return t;
}

class LockstepJumpBack : public ::testing::Test
{
protected:
  void SetUp() override
  {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
    wheel_sub_ = nh_.subscribe("wheel_cmd", 1000, &LockstepJumpBack::wheelCallback, this,
                               ros::TransportHints().tcpNoDelay());
    rosout_sub_ = nh_.subscribe("/rosout", 1000, &LockstepJumpBack::logCallback, this);
    ASSERT_TRUE(waitWall(
        [&] {
          return clock_pub_.getNumSubscribers() > 0 && odom_pub_.getNumSubscribers() > 0 &&
                 wheel_sub_.getNumPublishers() > 0 && rosout_sub_.getNumPublishers() > 0;
        },
        kConnectTimeout))
        << "posture_controller_node did not connect";
  }

  bool hasCommandAt(int64_t tick_ns) const
  {
    for (const ros::Time& stamp : wheel_stamps_)
    {
      if (static_cast<int64_t>(stamp.toNSec()) == tick_ns)
      {
        return true;
      }
    }
    return false;
  }

  /// One lockstep step: clock and odometry at the next grid time; at a control tick, waits for
  /// the wheel_cmd stamped with it. \return false when the tick's command did not come in time.
  bool step()
  {
    time_ns_ += kOdomPeriodNs;
    const ros::Time now = fromNs(time_ns_);
    rosgraph_msgs::Clock clock;
    clock.clock = now;
    clock_pub_.publish(clock);
    nav_msgs::Odometry odom;
    odom.header.stamp = now;
    odom.header.frame_id = "odom";
    odom.child_frame_id = "base_link";
    odom.pose.pose.orientation.w = 1.0;
    odom_pub_.publish(odom);
    if (time_ns_ % kControlPeriodNs != 0)
    {
      ros::spinOnce();
      return true;
    }
    const int64_t tick = time_ns_;
    return waitWall([&] { return hasCommandAt(tick); }, kTickWait);
  }

  /// Runs n steps; \return the number of control ticks whose command did not come.
  int runSteps(int n)
  {
    int missed = 0;
    for (int i = 0; i < n && ros::ok(); ++i)
    {
      missed += step() ? 0 : 1;
    }
    return missed;
  }

  size_t jumpWarnings() const
  {
    size_t n = 0;
    for (const rosgraph_msgs::Log& log : logs_)
    {
      n += (log.level == rosgraph_msgs::Log::WARN && log.msg.find(kJumpWarning) != std::string::npos) ? 1 : 0;
    }
    return n;
  }

  ros::NodeHandle nh_;
  ros::Publisher clock_pub_;
  ros::Publisher odom_pub_;
  ros::Subscriber wheel_sub_;
  ros::Subscriber rosout_sub_;
  int64_t time_ns_ = kStartNs;  ///< the fake simulator's clock [ns, sim]
  std::vector<ros::Time> wheel_stamps_;
  std::vector<rosgraph_msgs::Log> logs_;

private:
  void wheelCallback(const diffbot_msgs::WheelVelocities::ConstPtr& msg) { wheel_stamps_.push_back(msg->header.stamp); }

  void logCallback(const rosgraph_msgs::Log::ConstPtr& msg)
  {
    if (msg->name == kControllerName)
    {
      logs_.push_back(*msg);
    }
  }
};

TEST_F(LockstepJumpBack, OdometryDrivenTicksResumeOnTheNewTimeline)
{
  // The first timeline: every control tick gets its command, driven by the odometry.
  EXPECT_EQ(runSteps(kStepsPerPhase), 0) << "lockstep ticks missed before the jump";
  ASSERT_TRUE(hasCommandAt(time_ns_ - time_ns_ % kControlPeriodNs)) << "no command at the last tick before the jump";
  const int64_t before_jump_ns = time_ns_;
  EXPECT_EQ(jumpWarnings(), 0u);

  // Jump back by 100 s: the next step publishes /clock and odometry at kJumpToNs.
  time_ns_ = kJumpToNs - kOdomPeriodNs;
  const size_t first_after_jump = wheel_stamps_.size();
  const int64_t resume_deadline_ns = kJumpToNs + kResumePeriods * kControlPeriodNs;
  int missed = 0;
  while (time_ns_ < resume_deadline_ns && ros::ok())
  {
    missed += step() ? 0 : 1;
  }
  bool resumed = false;
  for (size_t i = first_after_jump; i < wheel_stamps_.size(); ++i)
  {
    const int64_t ns = static_cast<int64_t>(wheel_stamps_[i].toNSec());
    resumed = resumed || (ns >= kJumpToNs && ns <= resume_deadline_ns);
  }
  ASSERT_TRUE(resumed) << "no wheel_cmd stamped within " << kResumePeriods
                       << " control periods after the clock jumped back to " << fromNs(kJumpToNs) << " ("
                       << missed << " ticks missed)";
  EXPECT_EQ(missed, 0) << "ticks missed in the first control periods after the jump";

  // Lockstep goes on on the new timeline, one command per tick, none from the old timeline.
  EXPECT_EQ(runSteps(kStepsPerPhase), 0) << "lockstep ticks missed after the jump";
  int64_t previous_ns = 0;
  for (size_t i = first_after_jump; i < wheel_stamps_.size(); ++i)
  {
    const int64_t ns = static_cast<int64_t>(wheel_stamps_[i].toNSec());
    EXPECT_LT(ns, before_jump_ns) << "a command of the old timeline after the jump";
    EXPECT_GE(ns, kJumpToNs) << "a command stamped before the new timeline began";
    EXPECT_EQ(ns % kControlPeriodNs, 0) << "a command off the control grid: " << wheel_stamps_[i];
    if (previous_ns != 0)
    {
      EXPECT_EQ(ns - previous_ns, kControlPeriodNs) << "commands not one control period apart at "
                                                     << wheel_stamps_[i];
    }
    previous_ns = ns;
  }
  EXPECT_TRUE(waitWall([&] { return jumpWarnings() >= 1; }, kLogWait)) << "no warning about the jump";
  EXPECT_EQ(jumpWarnings(), 1u);
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_posture_controller_lockstep");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
