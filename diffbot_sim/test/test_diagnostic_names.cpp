// diffbot_sim::findLockstepReport: a client finds its own robot's lockstep status among those of a
// fleet by its resolved wheel_cmd, with the tick in whole nanoseconds.

#include <gtest/gtest.h>

#include <string>

#include "diffbot_sim/diagnostic_names.h"

namespace
{
using diagnostic_msgs::DiagnosticStatus;
using diffbot_sim::findLockstepReport;

/// A "lockstep" status as the simulator publishes it for the robot of `topic`.
DiagnosticStatus lockstepStatus(uint8_t level, const std::string& message, const std::string& topic,
                                const std::string& tick_ns)
{
  DiagnosticStatus status;
  status.level = level;
  status.name = std::string("diffbot_sim: ") + diffbot_sim::kLockstepDiagnosticName;
  status.message = message;
  diagnostic_msgs::KeyValue value;
  value.key = diffbot_sim::kLockstepDiagnosticKey;
  value.value = topic;
  status.values.push_back(value);
  value.key = "tick [s]";
  value.value = "1.04";
  status.values.push_back(value);
  value.key = diffbot_sim::kLockstepTickKey;
  value.value = tick_ns;
  status.values.push_back(value);
  return status;
}

TEST(LockstepReport, FindsTheRobotByItsWheelCmdWithTheTickInNanoseconds)
{
  diagnostic_msgs::DiagnosticArray msg;
  DiagnosticStatus other;
  other.name = "diffbot_sim: odom";
  msg.status.push_back(other);
  msg.status.push_back(lockstepStatus(DiagnosticStatus::WARN, "no commander", "/robot_0/wheel_cmd", "20000000"));
  // Beyond a double's 15 digits: 12345678.90 s and 1 ns.
  msg.status.push_back(
      lockstepStatus(DiagnosticStatus::OK, "in step with its commander", "/robot_1/wheel_cmd", "12345678900000001"));

  const auto report = findLockstepReport(msg, "/robot_1/wheel_cmd");
  ASSERT_TRUE(report.has_value());
  EXPECT_EQ(DiagnosticStatus::OK, report->level);
  EXPECT_EQ("in step with its commander", report->message);
  EXPECT_EQ(12345678900000001LL, report->tick_ns);

  const auto first = findLockstepReport(msg, "/robot_0/wheel_cmd");
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(DiagnosticStatus::WARN, first->level);
  EXPECT_EQ(20000000LL, first->tick_ns);

  EXPECT_FALSE(findLockstepReport(msg, "/wheel_cmd").has_value());
}

TEST(LockstepReport, AnUnreadableTickIsMinusOne)
{
  diagnostic_msgs::DiagnosticArray msg;
  msg.status.push_back(lockstepStatus(DiagnosticStatus::OK, "in step with its commander", "/wheel_cmd", "soon"));
  const auto report = findLockstepReport(msg, "/wheel_cmd");
  ASSERT_TRUE(report.has_value());
  EXPECT_EQ(-1, report->tick_ns);
}

}  // namespace
