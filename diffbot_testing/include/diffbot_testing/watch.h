#pragma once

// Watching diffbot from a test the way a navigation stack sees a base: a node's lines on /rosout,
// the simulator's "wheel command" diagnostic on /diagnostics, and the goals of the go_to_pose action
// by id in its status and result topics. Every callback runs in the thread that spins the global
// queue (the test's own, through waitFor), so nothing here needs a lock.

#include <actionlib_msgs/GoalStatus.h>
#include <actionlib_msgs/GoalStatusArray.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <diffbot_msgs/GoToPoseActionResult.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include <cstdint>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace diffbot_testing
{
/// Subscriber queue of the watches [messages]: /rosout and /diagnostics carry every node's traffic.
constexpr uint32_t kWatchQueue = 1000;

/**
 * \brief The lines one node logs on /rosout.
 */
class LogWatch
{
public:
  /// \param nh node handle \param node fully resolved name of the node to watch, e.g. /drop/diffbot_sim
  LogWatch(ros::NodeHandle& nh, const std::string& node) : node_(node)
  {
    sub_ = nh.subscribe("/rosout", kWatchQueue, &LogWatch::callback, this);
  }

  /// \brief Lines at `min_level` or above (rosgraph_msgs::Log::WARN, ERROR, ...) whose text contains every word.
  size_t count(uint8_t min_level, std::initializer_list<std::string> words) const
  {
    return countIf([min_level](uint8_t level) { return level >= min_level; }, words);
  }

  /// \brief Lines at exactly `level` whose text contains every word.
  size_t countAt(uint8_t level, std::initializer_list<std::string> words) const
  {
    return countIf([level](uint8_t line_level) { return line_level == level; }, words);
  }

  /// \brief Publishers connected to /rosout (rosout itself once the node's log reaches it).
  uint32_t publishers() const { return sub_.getNumPublishers(); }

  /// \brief Every line received, one per text line (for failure messages).
  std::string dump() const
  {
    std::ostringstream text;
    for (const rosgraph_msgs::Log& line : lines_)
    {
      text << "  [level " << static_cast<int>(line.level) << "] " << line.msg << "\n";
    }
    return text.str();
  }

private:
  template <typename LevelTest>
  size_t countIf(LevelTest level_test, std::initializer_list<std::string> words) const
  {
    size_t n = 0;
    for (const rosgraph_msgs::Log& line : lines_)
    {
      bool all = level_test(line.level);
      for (const std::string& word : words)
      {
        all = all && line.msg.find(word) != std::string::npos;
      }
      n += all ? 1 : 0;
    }
    return n;
  }

  void callback(const rosgraph_msgs::Log::ConstPtr& msg)
  {
    if (msg->name == node_)
    {
      lines_.push_back(*msg);
    }
  }

  std::string node_;
  ros::Subscriber sub_;
  std::vector<rosgraph_msgs::Log> lines_;
};

/// One report of the simulator's "wheel command" diagnostic.
struct CommandReport
{
  uint8_t level = 0;    ///< diagnostic_msgs::DiagnosticStatus level
  std::string message;  ///< summary: "commanded", "idle: ...", "several nodes publish wheel_cmd/cmd_vel: braking"
  std::string sources;  ///< the nodes that commanded within command_timeout, comma separated
};

/**
 * \brief The simulator's "wheel command" diagnostic (diffbot_sim/src/sim_robot.cpp,
 *        commandDiagnostics): who commands it, and whether it brakes for two commanders.
 */
class CommandDiagnostics
{
public:
  /// \param nh node handle \param sim_node fully resolved name of the simulator node
  CommandDiagnostics(ros::NodeHandle& nh, const std::string& sim_node)
    // diagnostic_updater names a task "<node name without its leading slash>: <task>".
    : name_(sim_node.substr(1) + ": wheel command")
  {
    sub_ = nh.subscribe("/diagnostics", kWatchQueue, &CommandDiagnostics::callback, this);
  }

  const std::vector<CommandReport>& reports() const { return reports_; }

  /// \brief Reports from index `from` on at ERROR level.
  size_t errors(size_t from = 0) const
  {
    size_t n = 0;
    for (size_t i = from; i < reports_.size(); ++i)
    {
      n += reports_[i].level >= diagnostic_msgs::DiagnosticStatus::ERROR ? 1 : 0;
    }
    return n;
  }

  /// \brief Reports from index `from` on that say "commanded" with `source` among the sources.
  size_t commandedBy(const std::string& source, size_t from = 0) const
  {
    size_t n = 0;
    for (size_t i = from; i < reports_.size(); ++i)
    {
      n += reports_[i].level == diagnostic_msgs::DiagnosticStatus::OK && reports_[i].message == "commanded" &&
                   reports_[i].sources.find(source) != std::string::npos ?
               1 :
               0;
    }
    return n;
  }

  /// \brief The reports from index `from` on, one per line (for failure messages).
  std::string dump(size_t from = 0) const
  {
    std::ostringstream text;
    for (size_t i = from; i < reports_.size(); ++i)
    {
      text << "  [level " << static_cast<int>(reports_[i].level) << "] " << reports_[i].message << " (sources "
           << reports_[i].sources << ")\n";
    }
    return text.str();
  }

private:
  void callback(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
  {
    for (const diagnostic_msgs::DiagnosticStatus& status : msg->status)
    {
      if (status.name != name_)
      {
        continue;
      }
      CommandReport report;
      report.level = status.level;
      report.message = status.message;
      for (const diagnostic_msgs::KeyValue& value : status.values)
      {
        if (value.key == "sources")
        {
          report.sources = value.value;
        }
      }
      reports_.push_back(report);
    }
  }

  std::string name_;
  ros::Subscriber sub_;
  std::vector<CommandReport> reports_;
};

/**
 * \brief The goals of the go_to_pose action by id: every id its status list has shown, and the
 *        result of each finished goal.
 */
class GoalWatch
{
public:
  /// \param nh node handle \param action the action's name, relative to nh
  GoalWatch(ros::NodeHandle& nh, const std::string& action)
  {
    status_sub_ = nh.subscribe(action + "/status", kWatchQueue, &GoalWatch::statusCallback, this);
    result_sub_ = nh.subscribe(action + "/result", kWatchQueue, &GoalWatch::resultCallback, this);
  }

  /// \brief Every id the status list has shown so far.
  const std::set<std::string>& seen() const { return seen_; }

  /// \brief The id of a goal in the latest status list that is not among `known` (ACTIVE only when
  ///        `active` is true); "" when there is none.
  std::string newGoal(const std::set<std::string>& known, bool active) const
  {
    for (const actionlib_msgs::GoalStatus& status : latest_)
    {
      if (known.count(status.goal_id.id) == 0 && (!active || status.status == actionlib_msgs::GoalStatus::ACTIVE))
      {
        return status.goal_id.id;
      }
    }
    return "";
  }

  /// \brief The result of the goal with this id, or nullptr while it has none.
  const diffbot_msgs::GoToPoseActionResult* result(const std::string& id) const
  {
    const auto it = results_.find(id);
    return it == results_.end() ? nullptr : &it->second;
  }

  /// \brief True when both topics have a publisher connected.
  bool connected() const { return status_sub_.getNumPublishers() > 0 && result_sub_.getNumPublishers() > 0; }

private:
  void statusCallback(const actionlib_msgs::GoalStatusArray::ConstPtr& msg)
  {
    latest_ = msg->status_list;
    for (const actionlib_msgs::GoalStatus& status : latest_)
    {
      seen_.insert(status.goal_id.id);
    }
  }

  void resultCallback(const diffbot_msgs::GoToPoseActionResult::ConstPtr& msg)
  {
    results_[msg->status.goal_id.id] = *msg;
  }

  ros::Subscriber status_sub_;
  ros::Subscriber result_sub_;
  std::vector<actionlib_msgs::GoalStatus> latest_;
  std::set<std::string> seen_;
  std::map<std::string, diffbot_msgs::GoToPoseActionResult> results_;
};

/// True for the terminal states of a cancelled goal (actionlib: PREEMPTED once active, RECALLED before).
inline bool cancelled(uint8_t status)
{
  return status == actionlib_msgs::GoalStatus::PREEMPTED || status == actionlib_msgs::GoalStatus::RECALLED;
}

}  // namespace diffbot_testing
