# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``player``: replays a rosbag2 MCAP bag onto its topics, with /clock from the recorded times.

Publishes each message's recorded CDR bytes unchanged, at its recorded log time scaled by
``rate``, starting ``start_offset`` seconds into the bag, optionally looping; ``topics``
selects (not set: all), and ``--ros-args -r old:=new`` remaps as for any node. With
``publish_clock`` (default) it publishes ``/clock`` at each replayed time and leaves out a
recorded ``/clock``, so subscribers with ``use_sim_time`` follow the bag. Works on any
rosbag2 MCAP bag (or single ``.mcap`` file); the topics and types come from the bag's summary.

A message type that is not installed: with ``topics`` set, a topic of that type is an error
naming the topic and type (exit code 2, as for the other errors); without ``topics``, the
topic is left out with a warning, and the rest is played. A ``topics`` entry the bag does not
have is left out with a warning naming it; if none is left, that is an error.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Dict, List

import rclpy
import rclpy.time
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.publisher import Publisher
from rosgraph_msgs.msg import Clock

from ftde_msgs_py import topics as default_topics
from ftde_msgs_py.bag import BagError, BagFormatError, read_messages, topic_types
from ftde_msgs_py.qos import PLAYBACK_QOS

from ..parameters import node_schema
from . import init_with_stop_signals, node_usage, wants_help
from .parameters import DeclaredParameters
from .recorder import message_class

#: seconds to wait after the subscribers are seen: the writer sees a match before the reader
#: does, and a reliable, volatile reader drops what comes before its side has matched
MATCH_SETTLE_S = 0.5
#: seconds to wait at the end for reliable subscribers to acknowledge the last messages
ACK_TIMEOUT_S = 10.0


USAGE = f"""\
usage: ros2 run ftde_control player --ros-args -p bag:=BAG [-p NAME:=VALUE | --params-file FILE ...]

Replays a rosbag2 MCAP bag (a folder or one .mcap file) onto its topics, each message's
recorded bytes at its recorded time scaled by `rate`, with {default_topics.CLOCK} from the
recorded times (for subscribers with use_sim_time). Prints "player ready" before the first
message and "player done: N messages" at the end. -r FROM:=TO remaps a topic as for any node.
Exit codes: 0 once played (or after SIGINT/SIGTERM), 2 on invalid parameters or a bag that
cannot be read.
"""

#: command lines shown under ``examples:`` by ``--help``
EXAMPLES = (
    'ros2 run ftde_control player --ros-args -p bag:=bags/paper_pybullet_1s',
    'player --ros-args -p bag:=bags/run1 -p rate:=0.5 '
    f"-p 'topics:=[{default_topics.JOINT_STATES}]'",
)


def usage() -> str:
    """Return the ``--help`` text: :data:`USAGE`, the schema's parameters, :data:`EXAMPLES`."""
    return node_usage(USAGE, node_schema('player'), EXAMPLES)


class UnknownTypeError(ValueError):
    """A topic to play has a message type that is not installed."""


class PlayerNode(Node):
    """Replays a bag; see the module docstring."""

    def __init__(self, **node_options) -> None:
        """Build the player; ``node_options`` go to :class:`rclpy.node.Node` (``context``, …)."""
        super().__init__('player', **node_options)
        # validated by the schema (bag is required: no bag, no default); read-only, read once
        p = DeclaredParameters(self, node_schema('player')).values
        self.bag = Path(p['bag'])
        self.rate = p['rate']
        self.start_offset = p['start_offset']
        self.loop = p['loop']
        self.selected = list(p['topics'] or [])  # not set: every topic
        self.publish_clock = p['publish_clock']
        self.wait_for_subscribers = p['wait_for_subscribers']
        self._topic_publishers: Dict[str, Publisher] = {}
        types = topic_types(self.bag)
        if self.selected:
            absent = [topic for topic in self.selected if topic not in types]
            if absent:
                self.get_logger().warn(
                    f'{self.bag} has no messages on {absent}: left out (it has {sorted(types)})'
                )
            types = {topic: types[topic] for topic in self.selected if topic in types}
        if self.publish_clock:
            types.pop(default_topics.CLOCK, None)
        unknown: List[str] = []
        for topic, type_name in types.items():
            try:
                message_type = message_class(type_name)
            except (ImportError, AttributeError, ValueError) as error:
                text = f'cannot play {topic}: message type {type_name} is not installed'
                if self.selected:
                    raise UnknownTypeError(
                        f'{text} ({type(error).__name__}: {error}); install its package or '
                        'leave it out of topics'
                    ) from error
                self.get_logger().warn(f'{text}: left out')
                unknown.append(topic)
                continue
            self._topic_publishers[topic] = self.create_publisher(message_type, topic, PLAYBACK_QOS)
        if not self._topic_publishers:
            raise BagFormatError(
                f'{self.bag} has none of the topics {self.selected or "(any)"}'
                + (f' whose type is installed (left out: {unknown})' if unknown else '')
            )
        types = {topic: types[topic] for topic in self._topic_publishers}
        self._clock_publisher = (  # not _clock: that is Node's own (get_clock())
            self.create_publisher(Clock, default_topics.CLOCK, PLAYBACK_QOS)
            if self.publish_clock
            else None
        )
        self.played = 0
        self.get_logger().info(f'playing {sorted(types)} from {self.bag} at {self.rate:g}x')

    def ready(self) -> bool:
        """Tell whether every topic has ``wait_for_subscribers`` subscribers."""
        return all(
            p.get_subscription_count() >= self.wait_for_subscribers
            for p in self._topic_publishers.values()
        )

    def wait_for_acks(self, timeout_s: float) -> bool:
        """Wait until every subscriber acknowledged what was published; false on a timeout."""
        deadline = time.monotonic() + timeout_s
        publishers = list(self._topic_publishers.values())
        if self._clock_publisher is not None:
            publishers.append(self._clock_publisher)
        return all(
            p.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))
            for p in publishers
        )

    def play_once(self, should_stop) -> None:
        """Publish the bag once, paced by the recorded log times."""
        first = None
        wall_start = time.monotonic()
        last_clock = None
        for topic, _type, log_time, data in read_messages(self.bag, list(self._topic_publishers)):
            if first is None:
                first = log_time
            offset = (log_time - first) * 1e-9 - self.start_offset
            if offset < 0.0:
                continue
            delay = wall_start + offset / self.rate - time.monotonic()
            if delay > 0.0:
                time.sleep(delay)
            if should_stop():
                return
            if self._clock_publisher is not None and log_time != last_clock:
                self._clock_publisher.publish(
                    Clock(clock=rclpy.time.Time(nanoseconds=log_time).to_msg())
                )
                last_clock = log_time
            self._topic_publishers[topic].publish(data)
            self.played += 1


def main(args=None) -> int:
    """Run the player node until the bag has played (or SIGINT/SIGTERM); returns the exit code.

    With ``-h``/``--help`` it prints :func:`usage` and returns 0 before ``rclpy.init``.
    """
    if wants_help(sys.argv if args is None else args):
        print(usage(), end='')
        return 0
    stopped = init_with_stop_signals(args)
    node = None
    code = 0
    try:
        node = PlayerNode()
        deadline = time.monotonic() + 30.0
        while not node.ready() and not stopped() and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        settled = time.monotonic() + (MATCH_SETTLE_S if node.wait_for_subscribers else 0.0)
        while time.monotonic() < settled and not stopped():
            rclpy.spin_once(node, timeout_sec=0.05)
        print('player ready', flush=True)
        while not stopped():
            node.play_once(stopped)
            if not node.loop:
                break
        if not stopped() and not node.wait_for_acks(ACK_TIMEOUT_S):  # reliable ones get it all
            node.get_logger().warn(
                f'a subscriber did not acknowledge the last messages within {ACK_TIMEOUT_S:g} s'
            )
        print(f'player done: {node.played} messages', flush=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, BagError) as error:
        print(f'player: {error}', file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
