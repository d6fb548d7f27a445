# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The floor of the recorder's throughput: a raw rclpy subscriber that only counts.

``python -m ftde_sim.bench.counter --ros-args -p topics:='["/a", "/b"]'`` subscribes to each
topic as the ``recorder`` does (sensor_msgs/JointState, ``raw=True``, the recorder's
:data:`~ftde_msgs_py.qos.RECORDER_QOS`, an ``EventsExecutor`` driven by ``spin_once``) and
counts what arrives: no bag, no clock read, no writing. ``ftde bench`` sends it the loads it
sends the recorder (:mod:`ftde_sim.bench.recorder`), so that the recorder's rate without a drop
can be judged against what one Python process taking raw messages over DDS takes here.

It prints, as the recorder does, ``counter matched <topic>`` once a topic has a publisher
(:data:`MATCHED`), and on SIGINT/SIGTERM, after taking what DDS had delivered, ``counter
counted <n> messages`` (:data:`COUNTED`) and the messages DDS reported lost, if any.
"""

from __future__ import annotations

import sys
import time
from functools import partial
from typing import Dict, List, Optional

import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.event_handler import QoSMessageLostInfo, SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState

from ftde_control.nodes import init_with_stop_signals
from ftde_msgs_py.qos import RECORDER_QOS

#: the line that says a topic has a publisher (followed by the topic)
MATCHED = 'counter matched'
#: the last line: the messages counted (``counter counted <n> messages``)
COUNTED = 'counter counted'
#: s at most spent, on a stop, taking what DDS has delivered already (the recorder's too)
DRAIN_S = 1.0


class CounterNode(Node):
    """Subscribe raw to each of the ``topics`` parameter's topics and count the messages."""

    def __init__(self) -> None:
        """Create a raw subscription per topic and the timer that announces matched topics."""
        super().__init__('bench_counter')
        names: List[str] = list(
            self.declare_parameter(
                'topics',
                ['/bench0'],
                ParameterDescriptor(description='topics to count (JointState)', read_only=True),
            ).value
        )
        self.count = 0
        self.lost: Dict[str, int] = {}
        self._names = names
        self._announced: List[str] = []
        for name in names:
            self.create_subscription(
                JointState,
                name,
                self._on_message,
                RECORDER_QOS,
                raw=True,
                event_callbacks=SubscriptionEventCallbacks(
                    message_lost=partial(self._on_lost, name)
                ),
            )
        self.create_timer(0.1, self._announce)

    def _on_message(self, _data: bytes) -> None:
        self.count += 1

    def _on_lost(self, topic: str, info: QoSMessageLostInfo) -> None:
        self.lost[topic] = info.total_count

    def _announce(self) -> None:
        for name in self._names:
            if name not in self._announced and self.count_publishers(name) > 0:
                self._announced.append(name)
                print(f'{MATCHED} {name}', flush=True)

    def drain(self, executor, limit_s: float) -> None:
        """Take what DDS has delivered already: spin until two rounds bring nothing."""
        deadline = time.monotonic() + limit_s
        quiet = 0
        while quiet < 2 and rclpy.ok() and time.monotonic() < deadline:
            before = self.count
            executor.spin_once(timeout_sec=0.02)
            quiet = quiet + 1 if self.count == before else 0


def counted(line: str) -> Optional[int]:
    """Return the count of a :data:`COUNTED` line, or ``None`` for any other line."""
    if not line.startswith(COUNTED):
        return None
    try:
        return int(line[len(COUNTED) :].split()[0])
    except (IndexError, ValueError):
        return None


def main(args=None) -> int:
    """Count until SIGINT/SIGTERM; returns the exit code."""
    stopped = init_with_stop_signals(args)
    node: Optional[CounterNode] = None
    try:
        node = CounterNode()
        executor = EventsExecutor()
        executor.add_node(node)
        while not stopped() and rclpy.ok():
            executor.spin_once(timeout_sec=0.05)
        node.drain(executor, DRAIN_S)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            print(f'{COUNTED} {node.count} messages', flush=True)
            if node.lost:
                print(f'counter: lost before they were counted: {node.lost}', file=sys.stderr)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
