// The test node is the clock: it publishes /clock itself (/use_sim_time true) and a
// diffbot_sim_node with ~publish_clock false follows it, in a namespace.
//
// ClockStart (reliability_clock_start.test, the follower simulator and the posture controller):
// before the first /clock, nothing is published on odom, joint_states or wheel_cmd and both nodes
// stay alive; a goal sent then is refused (no odometry: a goal is not kept for a robot that is not
// there) and not driven later; after the first /clock at kFirstClock, the first odometry is
// stamped within one odom period of it, the controller's first tick within one control period of
// it, and a goal sent then has its first wheel_cmd within one control period of its acceptance
// (the controller commands only while a goal is driven).
//
// FollowerJump (reliability_clock_jump.test, the follower simulator alone): the clock runs, then
// jumps back by 100 s; odometry and TF resume on the new timeline within two odom periods of sim
// time, a warning is logged, the stamps keep increasing (nothing repeated, nothing from the old
// timeline) and every value is finite.

#include <actionlib_msgs/GoalStatusArray.h>
#include <diffbot_msgs/ControllerState.h>
#include <diffbot_msgs/GoToPoseAction.h>
#include <diffbot_msgs/WheelVelocities.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "diffbot_testing/goals.h"
#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/master.h"
#include "diffbot_testing/sim_time.h"
#include "diffbot_testing/wait.h"

namespace
{
using diffbot_testing::Latest;
using diffbot_testing::nsFromSeconds;
using diffbot_testing::timeFromNs;
using diffbot_testing::waitFor;

constexpr double kWallTimeout = 20.0;        ///< deadline of each condition [s, wall]
constexpr double kStepWait = 2.0;            ///< deadline of the wait for one expected message [s, wall]
constexpr int64_t kClockStepNs = 1000000;    ///< the test's clock advances 1 ms per step [ns, sim]
constexpr double kPollPeriod = 0.0005;       ///< wall pause after a clock step [s]
constexpr double kStampTolerance = 1e-6;     ///< spacing of follower stamps vs one odom period [s]
constexpr double kTimeSlack = 1e-9;          ///< slack of "within one period" bounds: 1 ns, a stamp's resolution [s]

bool finiteOdom(const nav_msgs::Odometry& odom)
{
  const auto& p = odom.pose.pose;
  const auto& t = odom.twist.twist;
  for (const double v : { p.position.x, p.position.y, p.position.z, p.orientation.x, p.orientation.y,
                          p.orientation.z, p.orientation.w, t.linear.x, t.linear.y, t.angular.z })
  {
    if (!std::isfinite(v))
    {
      return false;
    }
  }
  return true;
}

bool finiteTransform(const geometry_msgs::TransformStamped& tf)
{
  const auto& tr = tf.transform;
  for (const double v : { tr.translation.x, tr.translation.y, tr.translation.z, tr.rotation.x, tr.rotation.y,
                          tr.rotation.z, tr.rotation.w })
  {
    if (!std::isfinite(v))
    {
      return false;
    }
  }
  return true;
}

/// The test's clock: publishes /clock at a time kept in integer nanoseconds.
class TestClock
{
public:
  explicit TestClock(ros::NodeHandle& nh) : pub_(nh.advertise<rosgraph_msgs::Clock>("/clock", 10)) {}

  /// Sets the clock and publishes it.
  void set(int64_t ns)
  {
    ns_ = ns;
    rosgraph_msgs::Clock clock;
    clock.clock = timeFromNs(ns_);
    pub_.publish(clock);
    ros::spinOnce();
  }

  /// Advances by one step and publishes.
  void step()
  {
    set(ns_ + kClockStepNs);
    ros::WallDuration(kPollPeriod).sleep();
  }

  int64_t ns() const { return ns_; }

  /// True when the nodes subscribe to /clock (master) and every /clock subscriber the master
  /// knows is connected to this publisher, so that the first value published reaches them all.
  bool reaches(const std::vector<std::string>& nodes) const
  {
    const auto subscribers = diffbot_testing::subscribersOf("/clock");
    if (!subscribers)
    {
      return false;
    }
    for (const std::string& node : nodes)
    {
      if (std::find(subscribers->begin(), subscribers->end(), node) == subscribers->end())
      {
        return false;
      }
    }
    return pub_.getNumSubscribers() >= subscribers->size();
  }

private:
  ros::Publisher pub_;
  int64_t ns_ = 0;
};

// ---- /clock not yet published at start ------------------------------------------------------

class ClockStart : public ::testing::Test
{
protected:
  static constexpr double kFirstClock = 1000.0;   ///< the first /clock the test publishes [s, sim]
  static constexpr double kSilentWindow = 1.0;    ///< wall window asserting that nothing is published [s]
  static constexpr double kStartSpan = 0.5;       ///< sim span the clock runs after its first value [s]
  static constexpr double kGoalDistance = 0.5;    ///< the goal ahead, not reached within kStartSpan [m]

  void SetUp() override
  {
    ASSERT_TRUE(nh_.getParam("odom_rate", odom_rate_));
    ASSERT_TRUE(nh_.getParam("control_rate", control_rate_));
    odom_.onMessage([this](const nav_msgs::Odometry& msg) { odom_stamps_.push_back(msg.header.stamp); });
    wheel_.onMessage([this](const diffbot_msgs::WheelVelocities& msg) {
      wheel_stamps_.push_back(msg.header.stamp);
      wheels_finite_ = wheels_finite_ && std::isfinite(msg.right) && std::isfinite(msg.left);
    });
    state_.onMessage([this](const diffbot_msgs::ControllerState& msg) { state_stamps_.push_back(msg.header.stamp); });
  }

  /// Both nodes are up: the topics of each are advertised (the controller's action server last).
  bool nodesUp() const
  {
    return odom_.publishers() > 0 && joints_.publishers() > 0 && wheel_.publishers() > 0 &&
           state_.publishers() > 0 && action_status_.publishers() > 0;
  }

  ros::NodeHandle nh_;
  TestClock clock_{ nh_ };
  double odom_rate_ = 0.0;     ///< [Hz]
  double control_rate_ = 0.0;  ///< [Hz]
  Latest<nav_msgs::Odometry> odom_{ nh_, "odom" };
  Latest<sensor_msgs::JointState> joints_{ nh_, "joint_states" };
  Latest<diffbot_msgs::WheelVelocities> wheel_{ nh_, "wheel_cmd" };
  Latest<diffbot_msgs::ControllerState> state_{ nh_, "controller_state" };
  Latest<actionlib_msgs::GoalStatusArray> action_status_{ nh_, "go_to_pose/status" };
  std::vector<ros::Time> odom_stamps_;
  std::vector<ros::Time> wheel_stamps_;
  std::vector<ros::Time> state_stamps_;
  bool wheels_finite_ = true;
};

TEST_F(ClockStart, NothingBeforeTheFirstClockThenBothNodesStartWithinOnePeriod)
{
  ASSERT_TRUE(waitFor([&] { return nodesUp(); }, diffbot_testing::kStartupTimeout))
      << "the simulator and the controller did not come up: publishers of odom " << odom_.publishers()
      << ", joint_states " << joints_.publishers() << ", wheel_cmd " << wheel_.publishers() << ", controller_state "
      << state_.publishers() << ", go_to_pose/status " << action_status_.publishers();
  ASSERT_TRUE(ros::Time::now().isZero()) << "someone else publishes /clock";

  const std::string ns = nh_.getNamespace();
  ASSERT_TRUE(waitFor([&] { return clock_.reaches({ ns + "/diffbot_sim", ns + "/posture_controller" }); },
                      kWallTimeout))
      << "the nodes did not connect to the test's /clock";

  // No /clock yet: a fixed wall window, the only way to observe an absence (callbacks spin).
  waitFor([] { return false; }, kSilentWindow);
  EXPECT_EQ(odom_.count(), 0u) << "odometry before the first /clock";
  EXPECT_EQ(joints_.count(), 0u) << "joint_states before the first /clock";
  EXPECT_EQ(wheel_.count(), 0u) << "a wheel command before the first /clock";
  ASSERT_TRUE(nodesUp()) << "a node died while waiting for /clock";

  // A goal before the first /clock (and odometry): refused, as every goal for a robot that is not
  // there (goal_safety). Through the action (a topic goal is forwarded at a control tick, and there
  // is none before /clock); latched, so it reaches the controller whenever the connection is up.
  // Its end comes on a wall timer: no clock is needed for it.
  ros::Publisher goal_pub = nh_.advertise<diffbot_msgs::GoToPoseActionGoal>("go_to_pose/goal", 1, true);
  const auto goalStatus = [&](const std::string& id) {
    const auto status = action_status_.get();
    if (status)
    {
      for (const actionlib_msgs::GoalStatus& goal_status : status->status_list)
      {
        if (goal_status.goal_id.id == id)
        {
          return static_cast<int>(goal_status.status);
        }
      }
    }
    return -1;
  };
  diffbot_msgs::GoToPoseActionGoal early;
  early.goal_id.id = "before_the_clock";
  early.goal.target_pose = diffbot_testing::makeGoal(kGoalDistance, 0.0);
  goal_pub.publish(early);
  ASSERT_TRUE(waitFor([&] { return goalStatus(early.goal_id.id) == actionlib_msgs::GoalStatus::ABORTED; },
                      kWallTimeout))
      << "the goal before the first /clock was not refused";
  EXPECT_EQ(wheel_.count(), 0u) << "a wheel command before the first /clock and odometry";

  // The first /clock, then 1 ms steps. At every odom (control) period the clock is held until the
  // odometry (controller_state) of that time arrived, so a slow machine cannot shift the stamps.
  const int64_t t0 = nsFromSeconds(kFirstClock);
  const int64_t odom_period = nsFromSeconds(1.0 / odom_rate_);
  const int64_t control_period = nsFromSeconds(1.0 / control_rate_);
  const auto runClockUntil = [&](int64_t end, const std::function<bool()>& done) {
    while (ros::ok() && clock_.ns() <= end && !done())
    {
      const ros::Time now = timeFromNs(clock_.ns());
      if ((clock_.ns() - t0) % odom_period == 0)
      {
        waitFor([&] { return !odom_stamps_.empty() && odom_stamps_.back() >= now; }, kStepWait);
      }
      if ((clock_.ns() - t0) % control_period == 0)
      {
        waitFor([&] { return !state_stamps_.empty() && state_stamps_.back() >= now; }, kStepWait);
      }
      if (done())
      {
        break;
      }
      clock_.step();
    }
  };
  clock_.set(t0);
  const auto controllerHasOdometry = [&] {
    const auto state = state_.get();
    return state && state->status != diffbot_msgs::ControllerState::ODOM_TIMEOUT;
  };
  // Until the controller has ticked with odometry (its first tick may come before the first odometry).
  runClockUntil(t0 + nsFromSeconds(kStartSpan),
                [&] { return !odom_stamps_.empty() && !state_stamps_.empty() && controllerHasOdometry(); });

  const ros::Time first_clock = timeFromNs(t0);
  ASSERT_FALSE(odom_stamps_.empty()) << "no odometry after the first /clock";
  ASSERT_FALSE(state_stamps_.empty()) << "no controller tick after the first /clock";
  EXPECT_TRUE(wheel_stamps_.empty()) << "the refused goal was driven once odometry came";
  const double odom_delay = (odom_stamps_.front() - first_clock).toSec();
  const double state_delay = (state_stamps_.front() - first_clock).toSec();

  // Now a goal (idle, the controller is quiet: a goal makes commands due). The clock is held until
  // it is accepted, so its first command is due at the next control tick whatever the machine.
  ASSERT_TRUE(controllerHasOdometry()) << "the controller has no odometry";
  diffbot_msgs::GoToPoseActionGoal goal;
  goal.goal_id.id = "clock_start";
  goal.goal.target_pose = diffbot_testing::makeGoal(kGoalDistance, 0.0);
  goal_pub.publish(goal);
  ASSERT_TRUE(waitFor([&] { return goalStatus(goal.goal_id.id) == actionlib_msgs::GoalStatus::ACTIVE; },
                      kWallTimeout))
      << "the goal was not accepted";
  const ros::Time accepted = timeFromNs(clock_.ns());
  runClockUntil(clock_.ns() + nsFromSeconds(kStartSpan), [&] { return !wheel_stamps_.empty(); });
  ASSERT_FALSE(wheel_stamps_.empty()) << "no wheel_cmd after the goal";
  const double wheel_after_goal = (wheel_stamps_.front() - accepted).toSec();
  RecordProperty("first_odom_after_first_clock_s", std::to_string(odom_delay));
  RecordProperty("first_tick_after_first_clock_s", std::to_string(state_delay));
  RecordProperty("first_wheel_cmd_after_goal_s", std::to_string(wheel_after_goal));
  std::cout << "first odom " << odom_delay << " s, first controller tick " << state_delay
            << " s after the first /clock; first wheel_cmd " << wheel_after_goal << " s after the goal\n";
  EXPECT_GE(odom_delay, 0.0);
  EXPECT_LE(odom_delay, 1.0 / odom_rate_ + kTimeSlack) << "first odometry later than one odom period after the first /clock";
  EXPECT_GE(state_delay, 0.0);
  EXPECT_LE(state_delay, 1.0 / control_rate_ + kTimeSlack) << "first control tick later than one control period";
  EXPECT_GE(wheel_after_goal, 0.0) << "a wheel command stamped before the goal";
  EXPECT_LE(wheel_after_goal, 1.0 / control_rate_ + kTimeSlack)
      << "first wheel_cmd later than one control period after the goal";
  EXPECT_TRUE(wheels_finite_);
  EXPECT_TRUE(nodesUp()) << "a node died after the first /clock";
}

// ---- /clock jumps back under a follower simulator -----------------------------------------

class FollowerJump : public ::testing::Test
{
protected:
  static constexpr double kStartClock = 1000.0;  ///< the first timeline starts here [s, sim]
  static constexpr double kRunSpan = 0.5;        ///< sim span run on each timeline [s]
  static constexpr double kJumpBack = 100.0;     ///< the clock jumps back by this [s, sim]
  static constexpr int kResumePeriods = 2;       ///< odometry and TF resume within this many odom periods [-]

  void SetUp() override
  {
    ASSERT_TRUE(nh_.getParam("odom_rate", odom_rate_));
    odom_.onMessage([this](const nav_msgs::Odometry& msg) { odoms_.push_back(msg); });
    tf_.onMessage([this](const tf2_msgs::TFMessage& msg) {
      for (const geometry_msgs::TransformStamped& t : msg.transforms)
      {
        if (t.child_frame_id == "base_link")
        {
          transforms_.push_back(t);
        }
      }
    });
    rosout_sub_ = nh_.subscribe("/rosout", 1000, &FollowerJump::logCallback, this);
    sim_name_ = nh_.getNamespace() + "/diffbot_sim";
    ASSERT_TRUE(waitFor(
        [&] {
          return odom_.publishers() > 0 && tf_.publishers() > 0 && rosout_sub_.getNumPublishers() > 0 &&
                 clock_.reaches({ sim_name_ });
        },
        diffbot_testing::kStartupTimeout))
        << "diffbot_sim_node did not come up";
  }

  /// Runs the clock from `from` for a span in 1 ms steps, holding it at every odom period until
  /// the odometry of that time arrived.
  void run(int64_t from, int64_t span)
  {
    const int64_t period = nsFromSeconds(1.0 / odom_rate_);
    clock_.set(from);
    waitFor([&] { return !odoms_.empty() && odoms_.back().header.stamp + ros::Duration(1.0 / odom_rate_) > timeFromNs(from); },
            kStepWait);
    while (ros::ok() && clock_.ns() < from + span)
    {
      clock_.step();
      if ((clock_.ns() - from) % period == 0)
      {
        const ros::Time now = timeFromNs(clock_.ns());
        waitFor([&] { return !odoms_.empty() && odoms_.back().header.stamp + ros::Duration(1.0 / odom_rate_) > now; },
                kStepWait);
      }
    }
  }

  size_t jumpWarnings() const
  {
    size_t n = 0;
    for (const rosgraph_msgs::Log& log : logs_)
    {
      n += log.level == rosgraph_msgs::Log::WARN && log.msg.find("jumped back") != std::string::npos ? 1 : 0;
    }
    return n;
  }

  /// Index of the first element from `begin` whose stamp lies in [lo, hi]; size() when none.
  template <typename T>
  static size_t firstIn(const std::vector<T>& series, size_t begin, const ros::Time& lo, const ros::Time& hi)
  {
    for (size_t i = begin; i < series.size(); ++i)
    {
      const ros::Time& stamp = series[i].header.stamp;
      if (stamp >= lo && stamp <= hi)
      {
        return i;
      }
    }
    return series.size();
  }

  /// Checks that the stamps from `begin` increase by one odom period each; \return how many were checked.
  template <typename T>
  size_t expectIncreasing(const std::vector<T>& series, size_t begin, const char* what) const
  {
    for (size_t i = begin + 1; i < series.size(); ++i)
    {
      const double dt = (series[i].header.stamp - series[i - 1].header.stamp).toSec();
      EXPECT_GT(dt, 0.0) << what << " stamp not increasing at " << series[i].header.stamp;
      EXPECT_NEAR(dt, 1.0 / odom_rate_, kStampTolerance) << what << " stamps not one odom period apart at "
                                                         << series[i].header.stamp;
    }
    return series.size() - begin;
  }

  void logCallback(const rosgraph_msgs::Log::ConstPtr& msg)
  {
    if (msg->name == sim_name_)
    {
      logs_.push_back(*msg);
    }
  }

  ros::NodeHandle nh_;
  TestClock clock_{ nh_ };
  double odom_rate_ = 0.0;  ///< [Hz]
  Latest<nav_msgs::Odometry> odom_{ nh_, "odom", 1000 };
  Latest<tf2_msgs::TFMessage> tf_{ nh_, "tf", 1000 };
  ros::Subscriber rosout_sub_;
  std::string sim_name_;
  std::vector<nav_msgs::Odometry> odoms_;
  std::vector<geometry_msgs::TransformStamped> transforms_;
  std::vector<rosgraph_msgs::Log> logs_;
};

TEST_F(FollowerJump, OdometryAndTfResumeOnTheNewTimelineWithAWarning)
{
  const int64_t start = nsFromSeconds(kStartClock);
  const int64_t span = nsFromSeconds(kRunSpan);
  const ros::Duration period(1.0 / odom_rate_);
  run(start, span);
  ASSERT_FALSE(odoms_.empty()) << "no odometry on the first timeline";
  ASSERT_FALSE(transforms_.empty()) << "no TF on the first timeline";
  const ros::Time last_before = odoms_.back().header.stamp;
  EXPECT_GE(last_before, timeFromNs(start + span) - period) << "the follower fell behind the clock";
  // The simulator sends each period's TF after its odometry, on another connection: wait for the
  // TF of the last period, so that nothing of the first timeline is still in flight at the jump.
  ASSERT_TRUE(waitFor([&] { return transforms_.back().header.stamp >= last_before; }, kWallTimeout))
      << "no TF stamped " << last_before << ", the last odometry's stamp";
  EXPECT_EQ(jumpWarnings(), 0u);
  expectIncreasing(odoms_, 0, "odom");
  expectIncreasing(transforms_, 0, "TF");
  const size_t odom_jump = odoms_.size();
  const size_t tf_jump = transforms_.size();

  // Back by 100 s, then 1 ms steps up to two odom periods, where the clock is held: by then the
  // follower must have published odometry and TF stamped on the new timeline.
  const int64_t jump_to = clock_.ns() - nsFromSeconds(kJumpBack);
  const ros::Time new_start = timeFromNs(jump_to);
  const ros::Time resume_deadline = new_start + ros::Duration(kResumePeriods / odom_rate_);
  // Held at the new time until the simulator says it saw the jump, so that it sees it there.
  clock_.set(jump_to);
  EXPECT_TRUE(waitFor([&] { return jumpWarnings() >= 1; }, kWallTimeout)) << "no warning about the jump";
  while (ros::ok() && timeFromNs(clock_.ns()) < resume_deadline)
  {
    clock_.step();
  }
  EXPECT_TRUE(waitFor([&] { return firstIn(odoms_, odom_jump, new_start, resume_deadline) < odoms_.size(); },
                      kWallTimeout))
      << "no odometry within " << kResumePeriods << " odom periods after the clock jumped back to " << new_start;
  EXPECT_TRUE(waitFor([&] { return firstIn(transforms_, tf_jump, new_start, resume_deadline) < transforms_.size(); },
                      kWallTimeout))
      << "no TF within " << kResumePeriods << " odom periods after the clock jumped back to " << new_start;
  const size_t odom_resume = firstIn(odoms_, odom_jump, new_start, resume_deadline);
  if (odom_resume < odoms_.size())
  {
    const double delay = (odoms_[odom_resume].header.stamp - new_start).toSec();
    RecordProperty("first_odom_after_jump_s", std::to_string(delay));
    std::cout << "first odometry " << delay << " s of sim time after the clock jumped back\n";
  }

  // The new timeline runs on: nothing from the old one, stamps increasing, all finite.
  run(clock_.ns(), span);
  ASSERT_LT(odom_resume, odoms_.size());
  const size_t tf_resume = firstIn(transforms_, tf_jump, new_start, resume_deadline);
  ASSERT_LT(tf_resume, transforms_.size());
  for (size_t i = odom_jump; i < odom_resume; ++i)
  {
    ADD_FAILURE() << "odometry stamped " << odoms_[i].header.stamp << " after the jump, before the new timeline";
  }
  for (size_t i = tf_jump; i < tf_resume; ++i)
  {
    ADD_FAILURE() << "TF stamped " << transforms_[i].header.stamp << " after the jump, before the new timeline";
  }
  EXPECT_GT(expectIncreasing(odoms_, odom_resume, "odom"), static_cast<size_t>(kRunSpan * odom_rate_ / 2));
  EXPECT_GT(expectIncreasing(transforms_, tf_resume, "TF"), static_cast<size_t>(kRunSpan * odom_rate_ / 2));
  EXPECT_LT(odoms_.back().header.stamp, timeFromNs(start)) << "odometry back on the old timeline";
  for (const nav_msgs::Odometry& odom : odoms_)
  {
    EXPECT_TRUE(finiteOdom(odom)) << "non-finite odometry at " << odom.header.stamp;
  }
  for (const geometry_msgs::TransformStamped& t : transforms_)
  {
    EXPECT_TRUE(finiteTransform(t)) << "non-finite TF at " << t.header.stamp;
  }
  EXPECT_EQ(jumpWarnings(), 1u);
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("reliability_clock_test")
