# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""bench_echo as a process over real DDS: the floor of ``ftde bench``.

It answers each state, and publishes its ``~/state`` at the controller's decimation so that
both sides of the bench's ratios publish alike.
"""

import signal

import numpy as np
import rclpy.node
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_msgs_py import topics
from ftde_msgs_py.conversions import joint_state_msg
from ftde_msgs_py.qos import COMMAND_QOS, CONTROLLER_STATE_QOS, FEEDBACK_QOS

#: s the echo gets to start and be discovered on a loaded machine
START_S = 60.0
STATES = 7


def _drive(context, spin_until, count):
    """Publish ``count`` states, one at a time, each after the echo answered the last one.

    Returns the commands and the ``~/state`` messages the echo sent.
    """
    node = rclpy.node.Node('echo_probe', context=context)
    commands, states = [], []
    node.create_subscription(
        Float64MultiArray, topics.EFFORT_COMMANDS, commands.append, COMMAND_QOS
    )
    node.create_subscription(
        Float64MultiArray, topics.CONTROLLER_STATE_RESOLVED, states.append, CONTROLLER_STATE_QOS
    )
    publisher = node.create_publisher(JointState, topics.JOINT_STATES, FEEDBACK_QOS)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        msg = joint_state_msg(['joint1', 'joint2'], np.zeros(2), np.zeros(2))
        # the first answer also says that both sides have discovered each other
        assert spin_until(
            executor,
            lambda: publisher.publish(msg) or bool(commands),
            START_S,
        ), 'bench_echo answered no state'
        spin_until(executor, lambda: False, 0.5)  # the last answers to those come in
        commands.clear()
        states.clear()
        for k in range(count):
            msg.header.stamp.sec = 100 + k
            publisher.publish(msg)
            assert spin_until(executor, lambda: len(commands) > k, 10.0), f'no answer to {k}'
        spin_until(executor, lambda: False, 0.5)  # the last states come in
    finally:
        executor.shutdown()
        node.destroy_node()
    return commands, states


def test_answers_every_state_and_publishes_every_kth_state(node_process, ros_context, spin_until):
    echo = node_process('ftde_sim', 'bench_echo', 'state_decimation:=3')
    commands, states = _drive(ros_context, spin_until, STATES)
    assert [list(c.data) for c in commands] == [[100.0 + k] * 2 for k in range(STATES)]
    # answers 1, 1 + 3, ... carry a state (its t the answered state's stamp): 2 or 3 of 7
    stamps = [m.data[0] for m in states]
    assert len(stamps) in (2, 3), stamps
    assert all(100.0 <= t < 100.0 + STATES for t in stamps), stamps
    assert np.diff(stamps).tolist() == [3.0] * (len(stamps) - 1), stamps
    assert echo.stop(signal.SIGINT, timeout=30.0, strict=True) == 0


def test_a_decimation_below_one_is_refused_with_a_message(node_process):
    echo = node_process('ftde_sim', 'bench_echo', 'state_decimation:=0')
    assert echo.wait(START_S) == 2
    assert 'state_decimation must be >= 1' in echo.log
