#include "run_bag.h"

#include <diffbot_msgs/WheelVelocities.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/JointState.h>

#include <algorithm>
#include <map>
#include <sstream>

namespace diffbot_identification
{
namespace
{

struct JointSample
{
  double time = 0.0;
  WheelSpeeds speed;
  WheelSpeeds effort;
  bool has_effort = false;
};

double stampOr(const ros::Time& stamp, const ros::Time& received)
{
  return stamp.isZero() ? received.toSec() : stamp.toSec();
}

std::string topicList(const std::map<std::string, std::string>& types)
{
  std::ostringstream out;
  bool first = true;
  for (const auto& [topic, type] : types)
  {
    out << (first ? "" : ", ") << topic << " (" << type << ")";
    first = false;
  }
  return types.empty() ? "nothing" : out.str();
}

int jointIndex(const sensor_msgs::JointState& js, const std::string& name)
{
  const auto it = std::find(js.name.begin(), js.name.end(), name);
  return it == js.name.end() ? -1 : static_cast<int>(it - js.name.begin());
}

}  // namespace

BagRun readRunBag(const std::string& path, const BagTopics& topics, double r, double track)
{
  BagRun run;
  rosbag::Bag bag;
  try
  {
    bag.open(path, rosbag::bagmode::Read);
  }
  catch (const rosbag::BagException& e)
  {
    run.error = "cannot read bag '" + path + "': " + e.what();
    return run;
  }
  std::map<std::string, std::string> types;
  {
    rosbag::View all(bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections())
    {
      types[c->topic] = c->datatype;
    }
  }
  auto need = [&](const std::string& topic, const std::string& type, const std::string& why) -> std::string {
    const auto it = types.find(topic);
    if (it == types.end())
    {
      return "bag '" + path + "' has no " + topic + " (" + type + ", " + why + "); it holds " + topicList(types);
    }
    if (it->second != type)
    {
      return "bag '" + path + "': " + topic + " is " + it->second + ", expected " + type;
    }
    return {};
  };
  run.error = need(topics.odom, "nav_msgs/Odometry", "the measured body velocities");
  if (run.error.empty())
  {
    run.error = need(topics.joint_states, "sensor_msgs/JointState", "the measured wheel speeds");
  }
  const bool wheel_cmd = types.count(topics.wheel_cmd) > 0;
  if (run.error.empty())
  {
    run.error = wheel_cmd ? need(topics.wheel_cmd, "diffbot_msgs/WheelVelocities", "the wheel references")
                          : need(topics.cmd_vel, "geometry_msgs/Twist", "the references, as " + topics.wheel_cmd +
                                                                            " is absent too");
  }
  if (!run.error.empty())
  {
    return run;
  }
  run.reference_topic = wheel_cmd ? topics.wheel_cmd : topics.cmd_vel;

  std::vector<Measurement> odom;
  std::vector<JointSample> joints;
  std::vector<Reference> refs;
  rosbag::View view(bag, rosbag::TopicQuery({ topics.odom, topics.joint_states, run.reference_topic }));
  for (const rosbag::MessageInstance& m : view)
  {
    if (m.getTopic() == topics.odom)
    {
      const auto o = m.instantiate<nav_msgs::Odometry>();
      Measurement s;
      s.time = stampOr(o->header.stamp, m.getTime());
      s.v = o->twist.twist.linear.x;
      s.omega = o->twist.twist.angular.z;
      s.x = o->pose.pose.position.x;
      s.y = o->pose.pose.position.y;
      const auto& q = o->pose.pose.orientation;
      s.yaw = diffbot_msgs::planar::quaternionYaw(q.x, q.y, q.z, q.w);
      odom.push_back(s);
    }
    else if (m.getTopic() == topics.joint_states)
    {
      const auto js = m.instantiate<sensor_msgs::JointState>();
      const int left = jointIndex(*js, topics.left_joint);
      const int right = jointIndex(*js, topics.right_joint);
      if (left < 0 || right < 0)
      {
        run.error = "bag '" + path + "': " + topics.joint_states + " has no joint '" +
                    (left < 0 ? topics.left_joint : topics.right_joint) + "' (--left-wheel-joint, --right-wheel-joint)";
        return run;
      }
      if (js->velocity.size() != js->name.size())
      {
        run.error = "bag '" + path + "': " + topics.joint_states + " carries no velocity for the wheels";
        return run;
      }
      JointSample j;
      j.time = stampOr(js->header.stamp, m.getTime());
      j.speed = { js->velocity[right], js->velocity[left] };
      j.has_effort = js->effort.size() == js->name.size();
      if (j.has_effort)
      {
        j.effort = { js->effort[right], js->effort[left] };
      }
      joints.push_back(j);
    }
    else if (wheel_cmd)
    {
      const auto w = m.instantiate<diffbot_msgs::WheelVelocities>();
      refs.push_back({ stampOr(w->header.stamp, m.getTime()), { w->right, w->left } });
    }
    else
    {
      const auto t = m.instantiate<geometry_msgs::Twist>();
      refs.push_back({ m.getTime().toSec(), wheelSpeedsFromBody({ t->linear.x, t->angular.z }, r, track) });
    }
  }
  if (odom.empty() || joints.empty() || refs.empty())
  {
    run.error = "bag '" + path + "' has no messages on " +
                (odom.empty() ? topics.odom : joints.empty() ? topics.joint_states : run.reference_topic);
    return run;
  }
  auto by_time = [](const auto& a, const auto& b) { return a.time < b.time; };
  std::stable_sort(odom.begin(), odom.end(), by_time);
  std::stable_sort(joints.begin(), joints.end(), by_time);
  std::stable_sort(refs.begin(), refs.end(), by_time);

  // Wheel speeds (and effort) at the odometry stamps, linearly interpolated; odometry outside
  // the joint states' span, or more than kReferenceHold after the last reference, is dropped.
  run.start_time = odom.front().time;
  const double t0 = run.start_time;
  const double end = std::min(joints.back().time, refs.back().time + kReferenceHold);
  bool effort = true;
  size_t j = 0;
  for (Measurement s : odom)
  {
    if (s.time < joints.front().time || s.time > end)
    {
      continue;
    }
    while (j + 1 < joints.size() && joints[j + 1].time <= s.time)
    {
      ++j;
    }
    const JointSample& a = joints[j];
    const JointSample& b = joints[std::min(j + 1, joints.size() - 1)];
    const double span = b.time - a.time;
    const double w = span > 0.0 ? std::clamp((s.time - a.time) / span, 0.0, 1.0) : 0.0;
    s.wheels = { a.speed.right + w * (b.speed.right - a.speed.right), a.speed.left + w * (b.speed.left - a.speed.left) };
    effort = effort && a.has_effort && b.has_effort;
    if (effort)
    {
      s.effort = { a.effort.right + w * (b.effort.right - a.effort.right),
                   a.effort.left + w * (b.effort.left - a.effort.left) };
    }
    s.time -= t0;
    run.data.samples.push_back(s);
  }
  run.data.has_effort = effort && !run.data.samples.empty();
  for (Reference ref : refs)
  {
    ref.time -= t0;
    run.data.references.push_back(ref);
  }
  if (run.data.samples.empty())
  {
    run.error = "bag '" + path + "': " + topics.odom + " and " + topics.joint_states + " do not overlap in time";
  }
  return run;
}

}  // namespace diffbot_identification
