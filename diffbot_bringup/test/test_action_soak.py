#!/usr/bin/python3
"""Goals through rospy's SimpleActionClient on go_to_pose, in lockstep at full speed.

Each goal is the robot's own pose (reached at its first tick). For each, the client waits for the
result with a wall deadline, as a careful client does (docs: diffbot_control/README.md, "Action
clients"): every goal must end, a terminal state with its result in the client's goal handle.
How many of them wait_for_result() would not have seen end (the client's own race,
ros/actionlib#206, which the controller's minimum result delay makes rare but cannot rule out on
a loaded machine) is counted in the summary line, not asserted: it depends on the client
thread's scheduling, not on the server.
"""

import time
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from diffbot_msgs.msg import ControllerState, GoToPoseAction, GoToPoseGoal

STARTUP_TIMEOUT = 60.0  # wall deadline of the clock, the server and the first state [s]
RESULT_WAIT = 10.0  # wall deadline of each goal's end [s]
POLL = 0.001  # [s, wall]
TERMINAL = (GoalStatus.PREEMPTED, GoalStatus.SUCCEEDED, GoalStatus.ABORTED, GoalStatus.REJECTED,
            GoalStatus.RECALLED, GoalStatus.LOST)


def wait_wall(condition, timeout):
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline and not rospy.is_shutdown():
        time.sleep(POLL)
    return condition()


class ActionSoak(unittest.TestCase):
    def test_every_goal_ends_for_a_simple_action_client(self):
        goals = rospy.get_param('~goals')
        self.assertTrue(wait_wall(lambda: not rospy.Time.now().is_zero(), STARTUP_TIMEOUT), 'no /clock')
        client = actionlib.SimpleActionClient('go_to_pose', GoToPoseAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(STARTUP_TIMEOUT)), 'no go_to_pose server')
        state = rospy.wait_for_message('controller_state', ControllerState, STARTUP_TIMEOUT)
        self.assertTrue(wait_wall(lambda: rospy.wait_for_message('controller_state', ControllerState).status !=
                                  ControllerState.ODOM_TIMEOUT, STARTUP_TIMEOUT), state.message)
        unended, hung, reached = [], [], 0
        start = time.monotonic()
        for i in range(goals):
            goal = GoToPoseGoal()
            goal.target_pose.header.frame_id = 'odom'
            goal.target_pose.pose.orientation.w = 1.0
            client.send_goal(goal)
            done = wait_wall(lambda: client.simple_state == actionlib.SimpleGoalState.DONE, RESULT_WAIT)
            ended = client.get_state() in TERMINAL and client.get_result() is not None
            if not ended:
                unended.append((i, client.get_state(), client.get_goal_status_text()))
            elif not done:
                hung.append((i, client.get_state(), client.get_goal_status_text()))
            reached += 1 if ended and client.get_result().reached else 0
        rospy.loginfo(f'action_soak: {goals} goals in {time.monotonic() - start:.1f} s (wall): {reached} reached, '
                      f'{len(unended)} without an end, {len(hung)} that wait_for_result() would wait for for ever')
        self.assertEqual(unended, [], 'goals without an end in the client')
        self.assertEqual(reached, goals)


if __name__ == '__main__':
    rospy.init_node('action_soak')
    rostest.rosrun('diffbot_bringup', 'action_soak', ActionSoak)
