# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``bench_echo``: the floor of the controller's message path, for ``ftde bench``.

It takes what the controller takes and sends what the controller sends, and does nothing in
between: each sensor_msgs/JointState on :data:`~ftde_msgs_py.topics.JOINT_STATES` (subscribed
with the controller's :data:`~ftde_msgs_py.qos.FEEDBACK_QOS`) is answered at once, in the
callback, by a std_msgs/Float64MultiArray on :data:`~ftde_msgs_py.topics.EFFORT_COMMANDS`
(the controller's :data:`~ftde_msgs_py.qos.COMMAND_QOS`) with one value per joint of the
state. Every value is the state's header stamp in seconds, so that a probe matches the answer
to the state it answers; it is no torque, and no arm must read it. Then, as the controller
does after each command, it sends a ``~/state`` of the controller's layout
(:data:`~ftde_msgs_py.layouts.CONTROLLER_STATE_LAYOUT`, zeros but its stamp) on the
controller's ``~/state`` topic, so that a probe takes the same traffic from both. Same
executor as the controller (``EventsExecutor`` driven by ``spin_once``), same process
start-up, no law, no checks: what the controller's latency exceeds this by is the
controller's own.

Parameters (read-only): ``answer``, ``stamp`` (the default, as above) or ``zeros``, a zero
torque per joint instead, so that the echo can take the controller's place in a loop with an
arm that applies what it gets (``ftde bench``'s lockstep and driver_arm loops; the
``~/state`` carries the stamp either way); ``joints``, the joints it answers for, as the
controller's parameter of that name (not set: every joint of each state; a driver that lists
a gripper's joint too takes only the arm's); ``state_decimation``, the controller's
parameter of that name and default (``~/state`` on answers 1, 1 + k, ...), so that the floor
publishes what the controller does.
"""

from __future__ import annotations

import sys
from typing import List, Optional

import numpy as np
import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from ftde_control.nodes import init_with_stop_signals, node_usage, wants_help
from ftde_control.parameters import node_schema
from ftde_msgs_py import topics
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT
from ftde_msgs_py.qos import COMMAND_QOS, CONTROLLER_STATE_QOS, FEEDBACK_QOS

USAGE = f"""\
usage: ros2 run ftde_sim bench_echo [--ros-args ...]

Answers each JointState on {topics.JOINT_STATES} at once with a Float64MultiArray on
{topics.EFFORT_COMMANDS}: one value per joint, each the state's stamp in s (not a torque).
Then, as the controller does, a state of its layout (zeros but the stamp) on
{topics.CONTROLLER_STATE_RESOLVED}.
With -p answer:=zeros, each command is zeros instead (a loop with an arm that applies it);
with -p joints:=[a, b], one value for each of those joints (default: each joint of the state);
-p state_decimation:=k, the state on answers 1, 1 + k, ... (the controller's default).
The floor of the controller's latency in `ftde bench`. Exit code 0 after SIGINT/SIGTERM;
2 for an unknown answer.
"""

#: what the commands carry: each state's stamp, or a zero torque
ANSWERS = ('stamp', 'zeros')

#: command lines shown under ``examples:`` by ``--help``
EXAMPLES = (
    'ros2 run ftde_sim bench_echo',
    "bench_echo --ros-args -p answer:=zeros -p 'joints:=[joint1, joint2]' -p state_decimation:=1",
)


def usage() -> str:
    """Return the ``--help`` text: :data:`USAGE` (which lists its parameters), :data:`EXAMPLES`."""
    return node_usage(USAGE, None, EXAMPLES)  # no schema: three parameters, declared below


class EchoNode(Node):
    """Subscribe joint states, publish their stamps as commands; see the module docstring."""

    def __init__(self, **node_options) -> None:
        """Create the subscription and the publisher; ``node_options`` go to :class:`Node`."""
        super().__init__('echo', **node_options)
        answer = self.declare_parameter(
            'answer',
            'stamp',
            ParameterDescriptor(
                description="the commands' values: each state's stamp, s, or zeros",
                read_only=True,
            ),
        ).value
        if answer not in ANSWERS:
            raise ValueError(f'answer must be one of {", ".join(ANSWERS)}, not {answer!r}')
        self._zero_answers = answer == 'zeros'
        joints = self.declare_parameter(
            'joints',
            Parameter.Type.STRING_ARRAY,
            ParameterDescriptor(
                description='the joints answered for (not set: every joint of the state)',
                read_only=True,
            ),
        ).value
        self._joints: Optional[List[str]] = list(joints) if joints else None
        decimation = node_schema('controller').parameters['state_decimation']
        self._state_decimation = self.declare_parameter(
            'state_decimation',
            decimation.default,
            ParameterDescriptor(description=decimation.description, read_only=True),
        ).value
        if self._state_decimation < 1:
            raise ValueError(f'state_decimation must be >= 1, not {self._state_decimation}')
        self.answered = 0
        self._command_pub = self.create_publisher(
            Float64MultiArray, topics.EFFORT_COMMANDS, COMMAND_QOS
        )
        self._state_pub = self.create_publisher(
            Float64MultiArray, topics.CONTROLLER_STATE_RESOLVED, CONTROLLER_STATE_QOS
        )
        self._state_msg: Optional[Float64MultiArray] = None
        self._zeros: dict = {}
        self.create_subscription(JointState, topics.JOINT_STATES, self._on_state, FEEDBACK_QOS)

    def _on_state(self, msg: JointState) -> None:
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        names = self._joints if self._joints is not None else list(msg.name)
        n = len(names)
        command = Float64MultiArray()
        command.layout.dim = [MultiArrayDimension(label='joints', size=n, stride=n)]
        command.data = [0.0 if self._zero_answers else stamp] * n
        self._command_pub.publish(command)
        self.answered += 1
        if (self.answered - 1) % self._state_decimation:
            return
        if len(self._zeros.get('torque', ())) != n:
            self._zeros = {field: np.zeros(n) for field in CONTROLLER_STATE_LAYOUT.fields}
            self._state_msg = CONTROLLER_STATE_LAYOUT.message(names, stamp, self._zeros)
        assert self._state_msg is not None
        self._state_msg.data = CONTROLLER_STATE_LAYOUT.data(names, stamp, self._zeros).tolist()
        self._state_pub.publish(self._state_msg)


def main(args=None) -> int:
    """Run the echo node until SIGINT/SIGTERM; returns the exit code."""
    if wants_help(sys.argv if args is None else args):
        print(usage(), end='')
        return 0
    stopped = init_with_stop_signals(args)
    node: Optional[EchoNode] = None
    try:
        node = EchoNode()
        executor = EventsExecutor()
        executor.add_node(node)
        while rclpy.ok() and not stopped():
            executor.spin_once(timeout_sec=0.1)
        node.get_logger().info(f'stopped: answered {node.answered} joint states')
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as error:  # a parameter
        print(f'bench_echo: {error}', file=sys.stderr)
        return 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
