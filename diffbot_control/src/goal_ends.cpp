#include "goal_ends.h"

#include <algorithm>
#include <utility>

namespace diffbot_control
{

GoalEnds::GoalEnds(const ros::NodeHandle& nh) : nh_(nh) {}

GoalEnds::~GoalEnds()
{
  timer_.stop();
  for (Waiting& waiting : waiting_)
  {
    waiting.goal.end(waiting.end);
  }
}

void GoalEnds::end(const ActionGoal& goal, const GoalEnd& end)
{
  const ros::WallTime due = goal.received() + ros::WallDuration(kMinGoalWallLifetime);
  // A cancel or a preemption is at a client's request: the client that sent the goal has stored its
  // handle long before (or has replaced it with its new goal's), so it ends at once.
  if (end.outcome == GoalOutcome::kCanceled || (waiting_.empty() && ros::WallTime::now() >= due))
  {
    ActionGoal(goal).end(end);
    return;
  }
  waiting_.push_back({ goal, end, due });
  flush();
}

void GoalEnds::refuse(ActionGoal goal, const std::string& reason)
{
  goal.accept();
  GoalEnd never_driven;
  never_driven.outcome = GoalOutcome::kAborted;
  never_driven.text = reason;
  end(goal, never_driven);
}

void GoalEnds::flush()
{
  // In order: an end that waits never overtakes an earlier one.
  const ros::WallTime now = ros::WallTime::now();
  while (!waiting_.empty() && waiting_.front().due <= now)
  {
    waiting_.front().goal.end(waiting_.front().end);
    waiting_.pop_front();
  }
  if (waiting_.empty())
  {
    return;
  }
  const ros::WallDuration wait = std::max(waiting_.front().due - now, ros::WallDuration(0, 1));
  timer_ = nh_.createWallTimer(wait, [this](const ros::WallTimerEvent&) { flush(); }, true);
}

}  // namespace diffbot_control
