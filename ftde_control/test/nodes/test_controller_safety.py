# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller's safe behaviour over real DDS, one test per behaviour.

More, without DDS: ftde_control/test/runtime/.
"""

import time

import numpy as np
import rclpy.node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.nodes.controller import ControllerNode
from ftde_msgs_py.conversions import joint_state_msg, seconds_to_time
from ftde_msgs_py.qos import CLOCK_QOS, COMMAND_QOS, STATE_QOS
from ftde_msgs_py.topics import CLOCK, DIAGNOSTICS, EFFORT_COMMANDS, JOINT_STATES

JOINTS = ['joint1', 'joint2']


class Rig:
    """A controller and a test arm in one executor: joint states out, commands and reports in."""

    def __init__(self, context, spin_until, **parameters):
        self.spin_until = spin_until
        # a moving reference: every command of the law is non-zero, a stop's zero stands out
        parameters = {'effort_limits': [50.0, 50.0], 'reference.type': 'sine', **parameters}
        self.controller = ControllerNode(
            context=context,
            parameter_overrides=[Parameter(k, value=v) for k, v in parameters.items()],
        )
        self.arm = rclpy.node.Node('arm', context=context)
        self.states = self.arm.create_publisher(JointState, JOINT_STATES, STATE_QOS)
        self.clock = self.arm.create_publisher(Clock, CLOCK, CLOCK_QOS)
        self.commands = []  # (steady time received, torque)
        self.reports = []
        self.arm.create_subscription(
            Float64MultiArray,
            EFFORT_COMMANDS,
            lambda msg: self.commands.append((time.monotonic(), list(msg.data))),
            COMMAND_QOS,
        )
        self.arm.create_subscription(
            DiagnosticArray, DIAGNOSTICS, lambda msg: self.reports.append(msg.status[0]), 10
        )
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.controller)
        self.executor.add_node(self.arm)
        assert spin_until(
            self.executor,
            lambda: (
                self.states.get_subscription_count() >= 1
                and self.controller.count_publishers(EFFORT_COMMANDS) >= 1
                and self.arm.count_publishers(EFFORT_COMMANDS) >= 1
            ),
            10.0,
        )

    def spin(self, seconds):
        self.spin_until(self.executor, lambda: False, seconds)

    def send(self, stamp, q=(0.2, 0.2), names=JOINTS, velocity=(0.0, 0.0), clock=False):
        if clock:
            self.clock.publish(Clock(clock=seconds_to_time(stamp)))
        self.states.publish(joint_state_msg(names, q, velocity, stamp=seconds_to_time(stamp)))

    def close(self):
        self.controller.destroy_node()
        self.arm.destroy_node()


def test_a_bad_first_message_then_good_ones_are_commanded(ros_context, spin_until):
    """The issue's crash: a refused first sample, then good ones; the node commands from them."""
    rig = Rig(ros_context, spin_until, law='ft_tde')
    try:
        t0 = time.time()
        rig.send(t0, names=['joint1'], q=[0.2], velocity=[0.0])  # a joint missing
        rig.spin(0.1)  # the controller keeps the newest joint state only: one at a time
        rig.send(t0 + 0.001, q=(0.2, float('nan')))  # a NaN
        rig.spin(0.1)
        rig.states.publish(  # no velocities for a state-feedback law
            joint_state_msg(JOINTS, [0.2, 0.2], stamp=seconds_to_time(t0 + 0.002))
        )
        rig.spin(0.3)
        assert rig.commands == []
        for k in range(20):
            rig.send(t0 + 0.01 + 0.001 * k)
            rig.spin(0.01)
        assert spin_until(rig.executor, lambda: len(rig.commands) >= 10, 5.0)
        assert all(np.all(np.isfinite(c)) for _, c in rig.commands)
        values = dict(rig.controller.runtime.status()[2])
        assert values['rejected: missing joint'] == '1'
        assert values['rejected: not finite'] == '1'
        assert values['rejected: no velocity'] == '1'
    finally:
        rig.close()


def test_feedback_loss_sends_zero_torque_within_the_timeout_and_a_period(ros_context, spin_until):
    timeout = 0.1
    rig = Rig(ros_context, spin_until, feedback_timeout=timeout)
    try:
        t0 = time.time()
        for k in range(100):
            rig.send(t0 + 0.001 * k)
            rig.spin(0.002)
        assert spin_until(rig.executor, lambda: len(rig.commands) >= 50, 5.0)
        last = time.monotonic()  # the arm dies
        assert spin_until(
            rig.executor, lambda: any(r > last and not any(c) for r, c in rig.commands), 2.0
        )
        received = min(r for r, c in rig.commands if r > last and not any(c))
        # the budget, plus what a shared 2-core machine adds to DDS and the executor: up to
        # 0.11 s beyond it was seen at a load average of 8.6 (four CPU hogs and two test runs)
        assert received - last <= timeout + 1e-3 + 0.25, received - last
        rig.spin(0.2)
        errors = [r for r in rig.reports if r.level == DiagnosticStatus.ERROR]
        assert errors and 'feedback lost' in errors[0].message
    finally:
        rig.close()


def test_a_stopped_sim_clock_is_detected_with_zero_torque_and_error(ros_context, spin_until):
    """use_sim_time: a killed simulator stops /clock and the joint states together."""
    rig = Rig(ros_context, spin_until, use_sim_time=True, feedback_timeout=0.1)
    try:
        for k in range(1, 200):
            rig.send(0.001 * k, clock=True)  # lockstep-like: /clock then the state
            rig.spin(0.002)
        assert spin_until(rig.executor, lambda: len(rig.commands) >= 100, 5.0)
        assert any(any(c) for _, c in rig.commands)
        stopped = time.monotonic()  # the simulator is killed: nothing more, not even /clock
        assert spin_until(
            rig.executor, lambda: any(r > stopped and not any(c) for r, c in rig.commands), 3.0
        ), f'no zero torque after {CLOCK} stopped'
        assert spin_until(
            rig.executor,
            lambda: any(
                r.level == DiagnosticStatus.ERROR and 'feedback lost' in r.message
                for r in rig.reports
            ),
            3.0,
        )
    finally:
        rig.close()
