#include "action_goal.h"

#include <tf2/LinearMath/Quaternion.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

namespace diffbot_control
{
namespace
{

/// The result a GoalEnd gives a go_to_pose goal.
diffbot_msgs::GoToPoseResult goToPoseResult(const GoalEnd& end)
{
  diffbot_msgs::GoToPoseResult result;
  result.message = end.outcome == GoalOutcome::kSucceeded ? "" : end.text;
  if (end.measured)
  {
    result.reached = end.outcome == GoalOutcome::kSucceeded;
    result.position_error = end.position_error;
    result.yaw_error = end.yaw_error;
    result.elapsed = end.elapsed;
  }
  return result;
}

/// Sets the handle's final status by the outcome.
template <typename Handle, typename Result>
void setOutcome(Handle& handle, GoalOutcome outcome, const Result& result, const std::string& text)
{
  switch (outcome)
  {
    case GoalOutcome::kSucceeded:
      handle.setSucceeded(result, text);
      break;
    case GoalOutcome::kAborted:
      handle.setAborted(result, text);
      break;
    case GoalOutcome::kCanceled:
      handle.setCanceled(result, text);
      break;
  }
}

}  // namespace

ActionGoal::ActionGoal(GoToPoseServer::GoalHandle handle)
  : handle_(handle), source_("go_to_pose goal '" + handle.getGoalID().id + "'")
{
}

ActionGoal::ActionGoal(MoveBaseServer::GoalHandle handle)
  : handle_(handle), source_("move_base goal '" + handle.getGoalID().id + "'")
{
}

const geometry_msgs::PoseStamped& ActionGoal::targetPose() const
{
  return std::visit([](const auto& handle) -> const geometry_msgs::PoseStamped& { return handle.getGoal()->target_pose; },
                    handle_);
}

bool ActionGoal::is(const GoToPoseServer::GoalHandle& handle) const
{
  const auto* mine = std::get_if<GoToPoseServer::GoalHandle>(&handle_);
  return mine != nullptr && *mine == handle;
}

bool ActionGoal::is(const MoveBaseServer::GoalHandle& handle) const
{
  const auto* mine = std::get_if<MoveBaseServer::GoalHandle>(&handle_);
  return mine != nullptr && *mine == handle;
}

void ActionGoal::accept()
{
  std::visit([](auto& handle) { handle.setAccepted(); }, handle_);
}

void ActionGoal::end(const GoalEnd& end)
{
  if (auto* handle = std::get_if<GoToPoseServer::GoalHandle>(&handle_))
  {
    setOutcome(*handle, end.outcome, goToPoseResult(end), end.text);
  }
  else
  {
    setOutcome(std::get<MoveBaseServer::GoalHandle>(handle_), end.outcome, move_base_msgs::MoveBaseResult(), end.text);
  }
}

void ActionGoal::feedback(const PostureErrors& errors, const Pose2D& robot, const ros::Time& stamp,
                          const std::string& frame)
{
  if (auto* handle = std::get_if<GoToPoseServer::GoalHandle>(&handle_))
  {
    diffbot_msgs::GoToPoseFeedback feedback;
    feedback.rho = errors.rho;
    feedback.alpha = errors.alpha;
    feedback.delta = errors.delta;
    handle->publishFeedback(feedback);
    return;
  }
  move_base_msgs::MoveBaseFeedback feedback;
  feedback.base_position.header.stamp = stamp;
  feedback.base_position.header.frame_id = frame;
  feedback.base_position.pose.position.x = robot.x;
  feedback.base_position.pose.position.y = robot.y;
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, robot.yaw);
  feedback.base_position.pose.orientation = tf2::toMsg(q);
  std::get<MoveBaseServer::GoalHandle>(handle_).publishFeedback(feedback);
}

}  // namespace diffbot_control
