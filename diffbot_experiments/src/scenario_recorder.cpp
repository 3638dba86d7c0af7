// ROS-free row recorder of the scenario runner (include/diffbot_experiments/scenario_recorder.h).

#include "scenario_recorder.h"

#include <diffbot_msgs/planar.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iterator>
#include <limits>
#include <sstream>

namespace diffbot_experiments
{
namespace
{

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// A state belongs to the goal being run when its goal position is this close [m].
constexpr double kGoalMatchTolerance = 1e-6;
/// Digits of the nanoseconds in a printed stamp [-].
constexpr int kNsDigits = 9;

/// Drops the oldest entries of a map by stamp beyond the history.
template <typename Map>
void trimHistory(Map& by_stamp)
{
  while (by_stamp.size() > RowRecorder::kRecorderHistory)
  {
    by_stamp.erase(by_stamp.begin());
  }
}

/// Value with the largest stamp <= t of a map by stamp, or nullptr.
template <typename Map>
const typename Map::mapped_type* atOrBefore(const Map& by_stamp, int64_t t_ns)
{
  auto it = by_stamp.upper_bound(t_ns);
  return it == by_stamp.begin() ? nullptr : &std::prev(it)->second;
}

/// True when a map by stamp holds an entry stamped t or later.
template <typename Map>
bool reaches(const Map& by_stamp, int64_t t_ns)
{
  return !by_stamp.empty() && by_stamp.rbegin()->first >= t_ns;
}

/// Erases the entries older than the latest one with stamp <= t.
template <typename Map>
void prune(Map& by_stamp, int64_t t_ns)
{
  auto it = by_stamp.upper_bound(t_ns);
  if (it != by_stamp.begin())
  {
    by_stamp.erase(by_stamp.begin(), std::prev(it));
  }
}

}  // namespace

double durationToSec(int64_t duration_ns)
{
  int64_t sec = duration_ns / kNsPerSecond;
  int64_t nsec = duration_ns % kNsPerSecond;
  if (nsec < 0)
  {
    nsec += kNsPerSecond;
    --sec;
  }
  return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
}

int64_t secToDurationNs(double seconds)
{
  const int64_t sec = static_cast<int64_t>(std::floor(seconds));
  const int64_t nsec = static_cast<int64_t>(std::round((seconds - static_cast<double>(sec)) * 1e9));
  return sec * kNsPerSecond + nsec;
}

std::string formatStamp(int64_t stamp_ns)
{
  std::ostringstream text;
  text << stamp_ns / kNsPerSecond << '.' << std::setw(kNsDigits) << std::setfill('0') << stamp_ns % kNsPerSecond;
  return text.str();
}

void RowRecorder::addOdom(const OdomSample& odom)
{
  latest_odom_ = odom;
  ++odom_count_;
  odom_.push_back(odom);
  while (!active_ && odom_.size() > kRecorderHistory)
  {
    odom_.pop_front();
  }
}

void RowRecorder::addCommand(int64_t stamp_ns, const MeasuredWheels& command)
{
  commands_[stamp_ns] = command;
  if (!active_)
  {
    trimHistory(commands_);
  }
}

void RowRecorder::addState(const StateSample& state)
{
  latest_state_ = state;
  latest_accepted_ns_ = std::max(latest_accepted_ns_, state.goal_accepted_ns);
  states_[state.stamp_ns] = state;
  if (!active_)
  {
    trimHistory(states_);
  }
}

void RowRecorder::addJoints(int64_t stamp_ns, const MeasuredWheels& wheels)
{
  joints_[stamp_ns] = wheels;
  if (!active_)
  {
    trimHistory(joints_);
  }
}

void RowRecorder::beginGoal(const Pose2D& target, double time_limit)
{
  active_ = true;
  previous_accepted_ns_ = latest_accepted_ns_;
  target_ = target;
  time_limit_ = time_limit;
  start_ns_.reset();
  reached_ns_.reset();
  end_ns_.reset();
  samples_.clear();
  stamps_ns_.clear();
}

bool RowRecorder::stateOfGoal(const StateSample& state) const
{
  // The acceptance stamp tells this goal from an earlier one with the same target.
  return (state.status == ControllerStatus::kActive || state.status == ControllerStatus::kReached) &&
         state.goal_accepted_ns > previous_accepted_ns_ &&
         std::hypot(state.goal.x - target_.x, state.goal.y - target_.y) <= kGoalMatchTolerance;
}

void RowRecorder::updateGoalTicks()
{
  // The earliest state of this goal is its first tick. Only states not older than the last
  // flushed row are kept, and the start is found before any row is flushed.
  for (const auto& entry : states_)
  {
    const StateSample& state = entry.second;
    if (!stateOfGoal(state))
    {
      continue;
    }
    if (!start_ns_)
    {
      start_ns_ = state.stamp_ns;
    }
    if (!reached_ns_ && state.status == ControllerStatus::kReached)
    {
      reached_ns_ = state.stamp_ns;
      return;
    }
  }
}

bool RowRecorder::rowsCompleteUpToEnd() const
{
  if (!end_ns_)
  {
    return false;
  }
  const int64_t end_ns = *end_ns_;
  const bool odom_done = latest_odom_ && latest_odom_->stamp_ns >= end_ns &&
                         (odom_.empty() || odom_.front().stamp_ns > end_ns);
  return odom_done &&
         (!start_ns_ || (reaches(commands_, end_ns) && reaches(states_, end_ns) && reaches(joints_, end_ns)));
}

void RowRecorder::flushRows(bool closing)
{
  updateGoalTicks();
  if (!start_ns_)
  {
    return;  // rows before the goal's first tick are not written; their odometry waits
  }
  const int64_t start_ns = *start_ns_;
  // No row after the REACHED tick or the time limit, even before the goal is closed.
  int64_t end_ns = start_ns + secToDurationNs(time_limit_);
  if (reached_ns_)
  {
    end_ns = std::min(end_ns, *reached_ns_);
  }
  if (end_ns_)
  {
    end_ns = std::min(end_ns, *end_ns_);
  }
  while (!odom_.empty())
  {
    const OdomSample& odom = odom_.front();
    const int64_t t_ns = odom.stamp_ns;
    if (t_ns < start_ns || t_ns > end_ns)
    {
      odom_.pop_front();  // before the first tick, or after the last row
      continue;
    }
    const bool ready = reaches(commands_, t_ns) && reaches(states_, t_ns) && reaches(joints_, t_ns);
    if (!ready && !closing)
    {
      return;
    }
    Sample sample;
    sample.t = durationToSec(t_ns - start_ns);
    sample.x = odom.x;
    sample.y = odom.y;
    sample.phi = diffbot_msgs::planar::wrapAngle(odom.yaw);  // (-pi, pi]
    sample.v = odom.v;
    sample.omega = odom.omega;
    if (const MeasuredWheels* command = atOrBefore(commands_, t_ns))
    {
      sample.wheel_ref_right = command->right;
      sample.wheel_ref_left = command->left;
    }
    const StateSample* state = atOrBefore(states_, t_ns);
    const bool state_of_goal = state != nullptr && stateOfGoal(*state);
    sample.rho = state_of_goal ? state->rho : kNaN;
    sample.alpha = state_of_goal ? state->alpha : kNaN;
    sample.delta = state_of_goal ? state->delta : kNaN;
    samples_.push_back(sample);
    stamps_ns_.push_back(t_ns);
    odom_.pop_front();
    // Later rows have larger stamps: only the latest command and state <= t can still be needed.
    prune(commands_, t_ns);
    prune(states_, t_ns);
  }
}

std::vector<Sample> RowRecorder::finishGoal(double wheel_radius, double wheel_separation, size_t& from_joints)
{
  active_ = false;
  from_joints = fillWheelSpeeds(samples_, stamps_ns_, joints_, wheel_radius, wheel_separation);
  return samples_;
}

}  // namespace diffbot_experiments
