// posture_controller_node on sim time with no /clock: one warning a few seconds after its start that
// names /use_sim_time and the likely cause; this test publishes nothing and waits on wall time.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include "diffbot_testing/main.h"
#include "diffbot_testing/wait.h"
#include "diffbot_testing/watch.h"

namespace
{

constexpr double kWarningWait = 20.0;  ///< wall deadline for the warning (it comes 5 s after the start) [s]
constexpr double kQuietAfter = 6.0;    ///< wall time after it in which no second one may come [s]
constexpr char kNodeName[] = "/noclock/posture_controller";

TEST(StartupNoClock, TheControllerWarnsOnceThatNoClockCameOnSimTime)
{
  ros::NodeHandle nh;
  diffbot_testing::LogWatch log(nh, kNodeName);
  ASSERT_TRUE(ros::Time::isSimTime());
  const auto warned = [&] {
    return log.countAt(rosgraph_msgs::Log::WARN, { "/use_sim_time is true but no /clock has come", "left it true",
                                                    "use_sim_time:=false" });
  };
  ASSERT_TRUE(diffbot_testing::waitFor([&] { return warned() >= 1; }, kWarningWait))
      << "no warning about the missing /clock";
  diffbot_testing::waitFor([] { return false; }, kQuietAfter);
  EXPECT_EQ(warned(), 1u);
  EXPECT_EQ(log.countAt(rosgraph_msgs::Log::WARN, { "no odometry" }), 0u)
      << "without a clock the missing clock is the news, not the odometry";
  EXPECT_TRUE(ros::Time::now().isZero()) << "something published /clock";
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("test_startup_no_clock")
