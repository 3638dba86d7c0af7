// ProgressMonitor without ROS: progress is a new lowest value of the Lyapunov function, at least
// kProgressFraction below the previous lowest; no progress for longer than the patience ends it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "diffbot_control/progress_monitor.h"

namespace diffbot_control
{
namespace
{

constexpr int64_t kNsPerSecond = 1000000000;
constexpr double kPatience = 2.0;  ///< [s]

TEST(ProgressMonitor, AConstantValueRunsOutOfPatienceJustAfterIt)
{
  ProgressMonitor monitor(kPatience);
  EXPECT_TRUE(monitor.observe(1.0, 10 * kNsPerSecond));
  EXPECT_TRUE(monitor.observe(1.0, 12 * kNsPerSecond)) << "at the patience itself";
  EXPECT_EQ(monitor.sinceProgress(), kPatience);
  EXPECT_FALSE(monitor.observe(1.0, 12 * kNsPerSecond + 1));
  EXPECT_EQ(monitor.patience(), kPatience);
}

TEST(ProgressMonitor, OnlyAFallOfMoreThanTheFractionIsProgress)
{
  ProgressMonitor monitor(kPatience);
  monitor.observe(1.0, 0);
  EXPECT_TRUE(monitor.observe(1.0 - 0.5 * kProgressFraction, kNsPerSecond));
  EXPECT_EQ(monitor.sinceProgress(), 1.0) << "a fall of half the fraction is jitter";
  EXPECT_TRUE(monitor.observe(0.98, 2 * kNsPerSecond));
  EXPECT_EQ(monitor.sinceProgress(), 0.0);
  // A rise, then back to the lowest value: no progress; patience counts from the last fall.
  EXPECT_TRUE(monitor.observe(5.0, 3 * kNsPerSecond));
  EXPECT_TRUE(monitor.observe(0.98, 4 * kNsPerSecond));
  EXPECT_FALSE(monitor.observe(0.975, 4 * kNsPerSecond + 1));
  EXPECT_TRUE(monitor.observe(0.5, 5 * kNsPerSecond)) << "progress after the patience ran out counts again";
}

TEST(ProgressMonitor, ASlowExponentialApproachKeepsMakingProgress)
{
  // V(t) = exp(-t / tau) with a time constant far above the patience: it falls by 1 % in 0.01 tau.
  const double tau = 100.0 * kPatience;
  ProgressMonitor monitor(kPatience);
  const int64_t period_ns = kNsPerSecond / 50;
  for (int k = 0; k < 50 * 60; ++k)
  {
    const double t = static_cast<double>(k) / 50.0;
    ASSERT_TRUE(monitor.observe(std::exp(-t / tau), k * period_ns)) << "t " << t;
  }
}

TEST(ProgressMonitor, RestartForgetsTheLowestValue)
{
  ProgressMonitor monitor(kPatience);
  monitor.observe(0.1, 0);
  monitor.restart();
  EXPECT_TRUE(monitor.observe(1.0, 100 * kNsPerSecond)) << "a higher value starts the new count";
  EXPECT_EQ(monitor.sinceProgress(), 0.0);
  EXPECT_FALSE(monitor.observe(1.0, 103 * kNsPerSecond));
}

TEST(ProgressMonitor, NotANumberIsNeverProgress)
{
  ProgressMonitor monitor(kPatience);
  monitor.observe(1.0, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(monitor.observe(nan, kNsPerSecond));
  EXPECT_FALSE(monitor.observe(nan, 3 * kNsPerSecond));
}

}  // namespace
}  // namespace diffbot_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
