# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``/controller/follow_joint_trajectory`` over DDS, with rclpy's ActionClient (issue 24).

One lockstep ``arm_sim`` (the paper's analytic arm, with its disturbance) and one
``controller`` (``reference.type: topic``, use_sim_time) serve every test of this module, in
order; each test leaves the arm holding. The client lives in this process, as MoveIt's
simple controller manager would. Goals are small and slow, so that the law tracks them well
inside the tolerances; the path-tolerance abort asks for what the controller's torque limits
cannot give (the limits hold the arm back). Waits are on events, with generous timeouts: the
lockstep simulation runs at a fraction of real time on a busy machine.
"""

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
import rclpy.node
from action_msgs.msg import GoalStatus
from builtin_interfaces.msg import Duration
from rclpy.action import ActionClient
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from ftde_control.testing import NodeProcesses
from ftde_msgs_py.qos import REFERENCE_QOS
from ftde_msgs_py.testing import private_domain
from ftde_msgs_py.topics import FOLLOW_JOINT_TRAJECTORY_RESOLVED, JOINT_STATES, REFERENCE_RESOLVED

try:
    from control_msgs.action import FollowJointTrajectory
    from control_msgs.msg import JointTolerance
except ImportError as error:  # make venv builds it (third_party/build_control_msgs.py)
    raise ImportError(f'control_msgs is not importable ({error}): run make venv') from error

#: the type hashes of control_msgs 5.8.0 (Jazzy) as released: the generated C header of the
#: release's FollowJointTrajectory (rosidl_generator_c, follow_joint_trajectory__struct.h)
RELEASED_HASHES = {
    'control_msgs/action/FollowJointTrajectory': '738ebcb7a2d7cfa42f9f1001cc99ce3a'
    '4383d1cfe508015d9be8485e4b1c66f6',
    'control_msgs/action/FollowJointTrajectory_Goal': '8a9060704b269608f5a340934cc26e66'
    '869dd14bdac29e2e7fd9ec8b9882d205',
    'control_msgs/action/FollowJointTrajectory_Result': '8002e99ed2c14c6faa522f2a93c26d74'
    '4c5982f254f9e98ff9c6f19789bdb220',
    'control_msgs/action/FollowJointTrajectory_Feedback': '3fd0aaecf71725121ae1ff7f01098a5e'
    '0da581e672be18a6b2c286cb43d96b49',
    'control_msgs/action/FollowJointTrajectory_SendGoal_Request': '179c93691f1f6d1d115881ff88c3917b'
    '7cc6eac2ba4bf56766cc7c4389e19ef1',
    'control_msgs/action/FollowJointTrajectory_GetResult_Response': '08eefbaa146ce02ba45898d5'
    'e99160afd6c4c54a30d159aee0f2ca6035b1580f',
}
JOINTS = ('joint1', 'joint2')
#: s for a process to start and the controller to command (imports, DDS discovery, a blend)
START_S = 90.0
#: s of wall time for a goal of about a second of simulated time, on a loaded machine
GOAL_S = 60.0


def test_the_built_type_hashes_are_the_released_ones():
    import control_msgs

    prefix = Path(control_msgs.__file__).resolve().parents[4]
    description = prefix / 'share' / 'control_msgs' / 'action' / 'FollowJointTrajectory.json'
    hashes = {
        h['type_name']: h['hash_string'] for h in json.loads(description.read_text())['type_hashes']
    }
    for name, value in RELEASED_HASHES.items():
        assert hashes[name] == f'RIHS01_{value}', name
    assert FollowJointTrajectory.Result.PATH_TOLERANCE_VIOLATED == -4


class Client:
    """The test's node: an ActionClient, a trajectory publisher, the arm's joint states."""

    def __init__(self, context):
        self.node = rclpy.node.Node('fjt_client', context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.action = ActionClient(
            self.node, FollowJointTrajectory, FOLLOW_JOINT_TRAJECTORY_RESOLVED
        )
        self.topic = self.node.create_publisher(JointTrajectory, REFERENCE_RESOLVED, REFERENCE_QOS)
        self.q = None
        self.t = -1.0  # the stamp of the last joint state, s of simulated time
        self.seen = 0  # lines of the controller's log already read by :meth:`said`
        # best effort: a reliable reader that this test does not spin would hold the
        # lockstep arm back (it waits for its reliable readers)
        self.node.create_subscription(
            JointState, JOINT_STATES, self._on_state, qos_profile_sensor_data
        )

    def _on_state(self, msg):
        index = [list(msg.name).index(j) for j in JOINTS]
        self.q = np.asarray(msg.position)[index]
        self.t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9

    def spin_until(self, condition, timeout):
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.05)
        return True

    def wait(self, future, timeout=GOAL_S):
        assert self.spin_until(future.done, timeout), 'no answer in time'
        return future.result()

    def send(self, trajectory, feedback=None, **goal):
        """Send a goal; returns its handle (``accepted`` False if rejected)."""
        request = FollowJointTrajectory.Goal(trajectory=trajectory, **goal)
        return self.wait(self.action.send_goal_async(request, feedback_callback=feedback), 30.0)

    def result(self, handle, timeout=GOAL_S):
        return self.wait(handle.get_result_async(), timeout)

    def said(self, process, text, timeout=30.0):
        """Spin until ``process``'s log has a line with ``text`` after ``seen``; return it."""

        def found():
            return [line for line in process.log.splitlines()[self.seen :] if text in line]

        assert self.spin_until(found, timeout), process.tail()
        line = found()[0]
        self.seen = process.log.splitlines().index(line) + 1
        return line


def trajectory(targets, times, names=JOINTS):
    """Return a JointTrajectory through ``targets`` (rad, a row a point) at ``times`` (s)."""
    points = []
    for target, t in zip(targets, times):
        sec = int(t)
        points.append(
            JointTrajectoryPoint(
                positions=[float(v) for v in target],
                time_from_start=Duration(sec=sec, nanosec=int(round((t - sec) * 1e9))),
            )
        )
    return JointTrajectory(joint_names=list(names), points=points)


def tolerance(value, names=JOINTS):
    return [JointTolerance(name=name, position=value) for name in names]


@pytest.fixture(scope='module')
def system(tmp_path_factory):
    """arm_sim and controller on a private domain, and the client; stopped after the module."""
    folder = tmp_path_factory.mktemp('fjt')
    with private_domain() as claim:
        processes = NodeProcesses(claim.domain_id, folder)
        context = Context()
        rclpy.init(context=context, domain_id=claim.domain_id)
        client = None
        try:
            processes('ftde_sim', 'arm_sim', 'backend:=analytic', 'initial_positions:=[0.3, -0.2]')
            controller = processes(
                'ftde_control',
                'controller',
                'use_sim_time:=true',
                'effort_limits:=[400.0, 200.0]',
                'reference.type:=topic',
                'start_blend_time:=0.2',
                'feedback_timeout:=5.0',  # a stall of a busy machine is not a fault here
                'action.allow_partial_joints_goal:=true',
                'action.monitor_rate:=50.0',
            )
            client = Client(context)
            client.said(controller, 'started at t', START_S)
            assert client.action.wait_for_server(timeout_sec=START_S), controller.tail()
            assert client.spin_until(lambda: client.q is not None, START_S)
            yield client, controller, claim.domain_id
        finally:
            if client is not None:
                client.action.destroy()
                client.node.destroy_node()
            rclpy.try_shutdown(context=context)
            processes.stop_all()


def settle(client, seconds=0.3):
    """Let the simulation run on for ``seconds`` of its own time (its stamps).

    Lockstep, its time advances as it is commanded: beside two CPU-bound processes a wall
    second was a third of one of its seconds, and an arm still settling after an abort was
    judged as moving (1 run in 3).
    """
    start = client.t
    assert client.spin_until(lambda: client.t >= start + seconds, GOAL_S), 'the arm stopped'


def test_a_goal_within_its_tolerances_succeeds_with_feedback(system):
    client, _, _ = system
    q0 = client.q.copy()
    feedback = []
    handle = client.send(
        trajectory([q0 + [0.1, -0.05], q0 + [0.2, -0.1]], [0.5, 1.0]),
        feedback=lambda msg: feedback.append(msg.feedback),
        path_tolerance=tolerance(0.05),
        goal_tolerance=tolerance(0.01),
        goal_time_tolerance=Duration(sec=2),
    )
    assert handle.accepted
    answer = client.result(handle)
    assert answer.status == GoalStatus.STATUS_SUCCEEDED, answer.result.error_string
    assert answer.result.error_code == FollowJointTrajectory.Result.SUCCESSFUL
    assert feedback, 'no feedback'
    last = feedback[-1]
    assert list(last.joint_names) == list(JOINTS)
    assert (
        len(last.desired.positions) == len(last.actual.positions) == len(last.error.positions) == 2
    )
    np.testing.assert_allclose(
        np.subtract(last.desired.positions, last.actual.positions), last.error.positions, atol=1e-12
    )
    assert np.abs(last.error.positions).max() < 0.05
    settle(client)
    np.testing.assert_allclose(client.q, q0 + [0.2, -0.1], atol=0.01)


def test_goals_with_wrong_joints_or_times_are_rejected_saying_why(system):
    client, controller, _ = system
    q0 = client.q.copy()
    handle = client.send(trajectory([q0], [1.0], names=('joint1', 'elbow')))
    assert not handle.accepted
    assert "['elbow']" in client.said(controller, 'goal rejected')
    handle = client.send(trajectory([q0 + 0.1, q0], [1.0, 0.5]))
    assert not handle.accepted
    line = client.said(controller, 'not strictly increasing')
    assert 'point 1' in line and 'error code -1' in line


def test_a_path_tolerance_violation_aborts_and_the_arm_holds(system):
    client, _, _ = system
    q0 = client.q.copy()
    # 1 rad in 0.3 s needs more than the controller's 400 N m: the limits hold the arm back
    handle = client.send(trajectory([q0 + [1.0, 0.0]], [0.3]), path_tolerance=tolerance(0.05))
    assert handle.accepted
    answer = client.result(handle)
    assert answer.status == GoalStatus.STATUS_ABORTED
    assert answer.result.error_code == FollowJointTrajectory.Result.PATH_TOLERANCE_VIOLATED
    assert 'joint1 position error' in answer.result.error_string
    settle(client, 1.0)
    held = client.q.copy()
    settle(client, 1.0)
    assert np.abs(client.q - held).max() < 0.02  # held where it was, not falling
    assert np.abs(held[0] - q0[0]) < 0.5  # and near where it was stopped, not at the goal


def test_a_goal_tolerance_not_met_in_goal_time_aborts(system):
    client, _, _ = system
    q0 = client.q.copy()
    # no path tolerance: the arm, held back by the torque limits, is far behind at the end
    handle = client.send(
        trajectory([q0 + [-1.0, 0.0]], [0.3]),
        goal_tolerance=tolerance(0.01),
        goal_time_tolerance=Duration(nanosec=50_000_000),
    )
    assert handle.accepted
    answer = client.result(handle)
    assert answer.status == GoalStatus.STATUS_ABORTED
    assert answer.result.error_code == FollowJointTrajectory.Result.GOAL_TOLERANCE_VIOLATED
    assert 'goal_time_tolerance exceeding by' in answer.result.error_string


def test_a_new_goal_preempts_the_active_one(system):
    client, _, _ = system
    q0 = client.q.copy()
    feedback = []
    first = client.send(
        trajectory([q0 + [0.3, 0.0]], [3.0]), feedback=lambda msg: feedback.append(msg)
    )
    assert first.accepted and client.spin_until(lambda: feedback, GOAL_S)
    second = client.send(trajectory([q0 + [-0.1, 0.1]], [1.0]))
    assert second.accepted
    answer = client.result(first)
    assert answer.status == GoalStatus.STATUS_ABORTED
    assert answer.result.error_code == FollowJointTrajectory.Result.INVALID_GOAL
    assert 'preempted' in answer.result.error_string
    assert client.result(second).status == GoalStatus.STATUS_SUCCEEDED


def test_cancel_holds_where_the_arm_is(system):
    client, _, _ = system
    q0 = client.q.copy()
    feedback = []
    handle = client.send(
        trajectory([q0 + [0.4, 0.0]], [4.0]), feedback=lambda msg: feedback.append(msg)
    )
    assert handle.accepted and client.spin_until(lambda: len(feedback) >= 5, GOAL_S)
    response = client.wait(handle.cancel_goal_async(), 30.0)
    assert len(response.goals_canceling) == 1
    assert client.result(handle).status == GoalStatus.STATUS_CANCELED
    settle(client, 1.0)
    held = client.q.copy()
    settle(client, 1.0)
    assert np.abs(client.q - held).max() < 0.02
    assert held[0] < q0[0] + 0.4 - 0.05  # stopped on the way, not at the goal


def test_a_partial_goal_moves_its_joint_and_holds_the_other(system):
    client, _, _ = system
    q0 = client.q.copy()
    feedback = []
    handle = client.send(
        trajectory([[q0[1] + 0.15]], [1.0], names=('joint2',)),
        feedback=lambda msg: feedback.append(msg.feedback),
        goal_tolerance=tolerance(0.01),
        goal_time_tolerance=Duration(sec=2),
    )
    assert handle.accepted
    answer = client.result(handle)
    assert answer.status == GoalStatus.STATUS_SUCCEEDED, answer.result.error_string
    desired = np.array([f.desired.positions for f in feedback])
    assert np.ptp(desired[:, 0]) < 1e-3  # joint1 held
    settle(client)
    assert abs(client.q[1] - (q0[1] + 0.15)) < 0.01


def test_a_topic_trajectory_preempts_the_goal(system):
    client, _, _ = system
    q0 = client.q.copy()
    feedback = []
    handle = client.send(
        trajectory([q0 + [0.3, 0.0]], [3.0]), feedback=lambda msg: feedback.append(msg)
    )
    assert handle.accepted and client.spin_until(lambda: feedback, GOAL_S)
    assert client.spin_until(lambda: client.topic.get_subscription_count() >= 1, 10.0)
    client.topic.publish(trajectory([q0], [1.0]))
    answer = client.result(handle)
    assert answer.status == GoalStatus.STATUS_ABORTED
    assert answer.result.error_code == FollowJointTrajectory.Result.INVALID_GOAL
    assert 'trajectory topic' in answer.result.error_string


def test_the_guides_moveit_like_client_moves_the_arm(system, tmp_path):
    """docs/real_arm.md's client script, run as it is written, against the module's system."""
    client, _, domain = system
    guide = (Path(__file__).resolve().parents[1] / 'docs' / 'real_arm.md').read_text()
    section = guide[guide.index('## 6. Trajectories from MoveIt') :]
    script = tmp_path / 'moveit_like_client.py'
    script.write_text(re.search(r'```python\n(.*?)```', section, re.S).group(1))
    q0 = client.q.copy()
    env = {**os.environ, 'ROS_DOMAIN_ID': str(domain)}
    run = subprocess.run(
        [sys.executable, str(script)], env=env, capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert 'error_code 0: Goal successfully reached!' in run.stdout
    settle(client)
    np.testing.assert_allclose(client.q, q0 + 0.1, atol=0.01)
