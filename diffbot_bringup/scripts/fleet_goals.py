#!/usr/bin/python3
"""Sends every robot of a fleet one goal and waits until all have answered.

Robot i (namespace <prefix><i>, relative to this node's namespace) gets goal i mod n of the
scenario YAML (four_points.yaml by default: A, B, C, D) through its go_to_pose action, spoken on
the action's plain topics (go_to_pose/goal, go_to_pose/result), so that a hundred robots cost one
publisher and one subscriber each and no status traffic. Every robot starts at the origin of its own
odom frame, where the goals are expressed. The goals go out once every controller has reported a
state with odometry (it refuses a goal before: it keeps no goal for a robot that is not there).

Private parameters:
  ~robots        number of robots (required, >= 1)
  ~robot_prefix  namespace prefix of the robots (default robot_)
  ~scenario      scenario YAML with a `goals` list of {name, x, y, yaw} (default four_points.yaml)
  ~timeout       wall-clock limit of the whole run [s] (default 120)
  ~results_file  when set, one CSV row per robot is written there at the end:
                 robot,goal,goal_x,goal_y,goal_yaw,reached,position_error,yaw_error,elapsed

It logs one summary line and exits 0 when every robot reached its goal, 1 when one did not or the
timeout passed, 2 on a configuration error.
"""

import math
import os
import sys
import threading
import time

import rospy
import yaml
from diffbot_msgs.msg import ControllerState, GoToPoseActionGoal, GoToPoseActionResult

CONNECT_POLL = 0.05  # period of the checks for connections and results [s, wall]
DEFAULT_TIMEOUT = 120.0  # [s, wall]
CSV_HEADER = 'robot,goal,goal_x,goal_y,goal_yaw,reached,position_error,yaw_error,elapsed\n'


class FleetGoals:
    """One goal per robot over the action's topics, and the results as they come."""

    def __init__(self, robots, prefix, goals):
        self.names = [f'{prefix}{i}' for i in range(robots)]
        self.goals = [goals[i % len(goals)] for i in range(robots)]
        self.results = {}
        self.lock = threading.Lock()
        self.goal_pubs = [rospy.Publisher(f'{name}/go_to_pose/goal', GoToPoseActionGoal, queue_size=1, latch=True)
                          for name in self.names]
        self.result_subs = [rospy.Subscriber(f'{name}/go_to_pose/result', GoToPoseActionResult,
                                             self.on_result, callback_args=name) for name in self.names]
        # Until each controller has odometry; each subscription ends at its first such state.
        self.with_odometry = set()
        self.state_subs = {name: rospy.Subscriber(f'{name}/controller_state', ControllerState, self.on_state,
                                                  callback_args=name, queue_size=1) for name in self.names}

    def goal_id(self, name):
        return f'fleet_goals/{name}'

    def on_result(self, msg, name):
        if msg.status.goal_id.id == self.goal_id(name):
            with self.lock:
                self.results.setdefault(name, msg.result)

    def on_state(self, msg, name):
        if msg.status == ControllerState.ODOM_TIMEOUT:
            return
        with self.lock:
            self.with_odometry.add(name)
            sub = self.state_subs.pop(name, None)
        if sub is not None:
            sub.unregister()

    def ready(self):
        """Every controller has reported a state with odometry."""
        with self.lock:
            return len(self.with_odometry) == len(self.names)

    def connected(self):
        return all(p.get_num_connections() > 0 for p in self.goal_pubs) and \
            all(s.get_num_connections() > 0 for s in self.result_subs)

    def send(self):
        stamp = rospy.Time.now()
        for name, goal, pub in zip(self.names, self.goals, self.goal_pubs):
            msg = GoToPoseActionGoal()
            msg.header.stamp = stamp
            msg.goal_id.id = self.goal_id(name)
            msg.goal_id.stamp = stamp
            pose = msg.goal.target_pose
            pose.header.stamp = stamp
            pose.header.frame_id = ''  # the robot's own odom frame
            pose.pose.position.x = float(goal['x'])
            pose.pose.position.y = float(goal['y'])
            pose.pose.orientation.z = math.sin(float(goal.get('yaw', 0.0)) / 2.0)
            pose.pose.orientation.w = math.cos(float(goal.get('yaw', 0.0)) / 2.0)
            pub.publish(msg)

    def answered(self):
        with self.lock:
            return len(self.results) == len(self.names)

    def rows(self):
        with self.lock:
            for name, goal in zip(self.names, self.goals):
                r = self.results.get(name)
                nan = float('nan')
                yield (f"{name},{goal.get('name', '')},{goal['x']},{goal['y']},{goal.get('yaw', 0.0)},"
                       f"{int(bool(r and r.reached))},{r.position_error if r else nan},"
                       f"{r.yaw_error if r else nan},{r.elapsed if r else nan}\n")


def main():
    rospy.init_node('fleet_goals')
    robots = rospy.get_param('~robots', 0)
    prefix = rospy.get_param('~robot_prefix', 'robot_')
    timeout = float(rospy.get_param('~timeout', DEFAULT_TIMEOUT))
    results_file = rospy.get_param('~results_file', '')
    scenario = rospy.get_param('~scenario', '')
    if not isinstance(robots, int) or robots < 1:
        rospy.logfatal(f"fleet_goals: parameter '{rospy.resolve_name('~robots')}' = {robots!r} must be a whole number >= 1")
        return 2
    try:
        with open(scenario) as f:
            goals = yaml.safe_load(f)['goals']
        if not goals or any('x' not in g or 'y' not in g for g in goals):
            raise ValueError('needs a non-empty goals list with x and y')
    except (OSError, KeyError, TypeError, ValueError, yaml.YAMLError) as e:
        rospy.logfatal(f"fleet_goals: parameter '{rospy.resolve_name('~scenario')}' = '{scenario}': {e}")
        return 2

    deadline = time.monotonic() + timeout
    fleet = FleetGoals(robots, prefix, goals)

    def until(condition):
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            if condition():
                return True
            time.sleep(CONNECT_POLL)
        return condition()

    if not until(fleet.connected) or not until(lambda: not rospy.Time.now().is_zero()):
        rospy.logerr(f'fleet_goals: the {robots} controllers did not all connect within {timeout} s (wall)')
        return 1
    if not until(fleet.ready):
        rospy.logerr(f'fleet_goals: {robots - len(fleet.with_odometry)} of the {robots} controllers had no '
                     f'odometry within {timeout} s (wall)')
        return 1
    start_sim, start_wall = rospy.Time.now(), time.monotonic()
    fleet.send()
    rospy.loginfo(f'fleet_goals: sent {robots} goals at {start_sim.to_sec():.3f} s')
    all_answered = until(fleet.answered)
    sim_s, wall_s = (rospy.Time.now() - start_sim).to_sec(), time.monotonic() - start_wall
    rows = list(fleet.rows())
    reached = sum(1 for row in rows if row.split(',')[5] == '1')
    errors = [float(row.split(',')[6]) for row in rows if row.split(',')[5] == '1']
    if results_file:
        tmp = results_file + '.tmp'
        with open(tmp, 'w') as f:
            f.write(CSV_HEADER)
            f.writelines(rows)
        os.replace(tmp, results_file)
    summary = (f'fleet_goals: {reached} of {robots} robots reached their goals in {sim_s:.2f} s (sim), '
               f'{wall_s:.2f} s (wall); largest position error {max(errors) if errors else float("nan"):.4f} m')
    if reached == robots:
        rospy.loginfo(summary)
        return 0
    rospy.logerr(summary + ('' if all_answered else f'; no answer from {robots - len(fleet.results)} within {timeout} s'))
    return 1


if __name__ == '__main__':
    sys.exit(main())
