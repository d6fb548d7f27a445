# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A driver that publishes best effort: qos_overrides parameters let the controller listen."""

import rclpy.node
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.nodes.controller import ControllerNode
from ftde_msgs_py.conversions import joint_state_msg, seconds_to_time
from ftde_msgs_py.qos import COMMAND_QOS
from ftde_msgs_py.topics import EFFORT_COMMANDS, JOINT_STATES

BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)


def _commands_from_a_best_effort_driver(ros_context, spin_until, overrides):
    controller = ControllerNode(
        context=ros_context,
        parameter_overrides=[
            Parameter('inertia_bar', value=[7.5, 6.5]),
            Parameter('effort_limits', value=[5000.0, 5000.0]),
            *overrides,
        ],
    )
    driver = rclpy.node.Node('driver', context=ros_context)
    publisher = driver.create_publisher(JointState, JOINT_STATES, BEST_EFFORT)
    commands = []
    driver.create_subscription(
        Float64MultiArray, EFFORT_COMMANDS, lambda msg: commands.append(msg), COMMAND_QOS
    )
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(controller)
    executor.add_node(driver)
    try:
        # the graph shows the subscription whether or not its QoS matches
        assert spin_until(executor, lambda: driver.count_subscribers(JOINT_STATES) >= 1, 10.0)
        spin_until(executor, lambda: publisher.get_subscription_count() >= 1, 1.0)
        for k in range(50):
            stamp = seconds_to_time(1.0 + 0.001 * k)
            publisher.publish(joint_state_msg(['joint1', 'joint2'], [0.2, 0.2], stamp=stamp))
            spin_until(executor, lambda: len(commands) > k, 0.2)
        return commands
    finally:
        executor.shutdown()
        controller.destroy_node()
        driver.destroy_node()


def test_a_reliable_controller_hears_nothing_from_a_best_effort_driver(ros_context, spin_until):
    assert _commands_from_a_best_effort_driver(ros_context, spin_until, []) == []


def test_qos_override_makes_the_controller_listen_best_effort(ros_context, spin_until):
    override = Parameter(
        f'qos_overrides.{JOINT_STATES}.subscription.reliability', value='best_effort'
    )
    commands = _commands_from_a_best_effort_driver(ros_context, spin_until, [override])
    assert len(commands) >= 10
