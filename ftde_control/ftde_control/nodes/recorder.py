# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``recorder``: writes chosen topics, as received (CDR bytes), to a rosbag2 MCAP bag.

Subscribes raw to each topic in ``topics`` once its type is known from the graph, and
writes ``<output>/`` (not set: ``bags/ftde_<local time>``) with ``metadata.yaml``. The bag is
closed cleanly on SIGINT/SIGTERM, once what DDS had delivered is written. Log times are the
node clock's (sim time under ``use_sim_time``, as ``ros2 bag record --use-sim-time``).

Names: ``--ros-args -r /joint_states:=/my_arm/joint_states`` remaps the recorder as it does
the controller, and the bag holds (and the graph is searched for) the name the data really
travels on, ``/my_arm/joint_states``. A topic with no publisher :data:`NO_PUBLISHER_WARNING_S`
seconds after start-up is warned about once, by name.

Durability: a chunk is written when it holds ``chunk_size`` bytes or has been open
``max_chunk_duration`` seconds (wall clock, checked on every message and every 0.1 s), so a
SIGKILL loses at most that much (``ftde bag recover`` returns the rest); a thread fsyncs each
chunk beside the recording, which does not wait for the disk. An fsync slower than
:data:`SLOW_SYNC_S` is warned about once, and the slowest is reported on exit.

Executor: ``EventsExecutor`` driven by ``spin_once`` — measured here to take 20 000 msg/s
where the default executor dropped above ~4 000 msg/s (measured on 2 cores), and ``spin_once``
loops stop on SIGINT where its ``spin()`` was seen not to.
"""

from __future__ import annotations

import importlib
import sys
import time
from functools import partial
from pathlib import Path
from typing import Dict, Optional, Set

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import QoSMessageLostInfo, SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.subscription import Subscription

from ftde_msgs_py import topics as default_topics
from ftde_msgs_py.bag import BagError, BagWriter, default_bag_path, qos_profiles_yaml
from ftde_msgs_py.qos import RECORDER_QOS

from ..core.errors import ParameterError
from ..parameters import node_schema
from . import init_with_stop_signals, node_usage, wants_help
from .parameters import DeclaredParameters

DEFAULT_TOPICS = list(default_topics.RECORDED_BY_DEFAULT)
#: types of ftde's own topics, subscribed at start-up so that nothing is lost to discovery
KNOWN_TYPES = default_topics.MESSAGE_TYPES
#: seconds after start-up when a topic without a publisher is warned about (once)
NO_PUBLISHER_WARNING_S = 3.0
#: seconds at most that a stopping recorder spends writing what DDS has delivered already
DRAIN_S = 1.0
#: seconds an fsync of a chunk may take before the recorder warns that the disk is slow
SLOW_SYNC_S = 0.5


USAGE = f"""\
usage: ros2 run ftde_control recorder [--ros-args -p NAME:=VALUE | --params-file FILE ...]

Records the topics of `topics`, as received, to a rosbag2 MCAP bag: the folder `output` (not
set: bags/ftde_<local time> in the working directory), which must not exist yet. Prints
"recorder ready: <bag>" once it records and "recorder matched <topic>" when a topic has a
publisher; closes the bag cleanly on SIGINT/SIGTERM (after a SIGKILL: `ftde bag recover`).
A remap (-r {default_topics.JOINT_STATES}:=/arm{default_topics.JOINT_STATES}) records the topic \
under its remapped name.
Exit codes: 0 after SIGINT/SIGTERM, 1 if the bag cannot be written, 2 on invalid parameters.
"""

#: command lines shown under ``examples:`` by ``--help``
EXAMPLES = (
    'ros2 run ftde_control recorder --ros-args -p output:=bags/run1',
    f"recorder --ros-args -p output:=bags/run2 -p 'topics:=[{default_topics.JOINT_STATES}, "
    f"{default_topics.CLOCK}]'",
)


def usage() -> str:
    """Return the ``--help`` text: :data:`USAGE`, the schema's parameters, :data:`EXAMPLES`."""
    return node_usage(USAGE, node_schema('recorder'), EXAMPLES)


def message_class(type_name: str):
    """Return the Python class of ``pkg/msg/Type``."""
    package, _, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


class RecorderNode(Node):
    """Records raw messages; see the module docstring."""

    def __init__(self, **node_options) -> None:
        """Declare the parameters and open the bag; ``node_options`` go to :class:`Node`."""
        super().__init__('recorder', **node_options)
        p = DeclaredParameters(self, node_schema('recorder')).values  # read-only: read once
        # the names as given (what rclpy remaps when subscribing) by the names the data travels on
        self._given = {self.resolve_topic_name(name): name for name in p['topics']}
        self.wanted = list(self._given)
        self.path = Path(p['output']) if p['output'] is not None else default_bag_path()
        self.writer = BagWriter(
            self.path,
            compression=p['compression'],
            chunk_size=p['chunk_size'],
            max_file_bytes=p['max_bag_size'] or 0,  # not set: no split
            max_file_duration_s=p['max_bag_duration'] or 0.0,
            max_chunk_duration_s=p['max_chunk_duration'],
        )
        self.error: Optional[BagError] = None
        self.written = 0
        self._warned_slow_sync = False
        self._recorded: Dict[str, Optional[Subscription]] = {}  # None: type unknown
        #: messages DDS reports lost per topic (dropped by a writer before this reader had them)
        self.lost: Dict[str, int] = {}
        self._announced: Set[str] = set()
        self._warned: Set[str] = set()
        for name, given in self._given.items():
            known = KNOWN_TYPES.get(given, KNOWN_TYPES.get(name))  # ftde's names, or remapped
            if known is not None:
                self._subscribe(name, known)
        # graph discovery and chunk deadlines run on the steady clock: under use_sim_time there
        # may be no /clock yet, or a quiet one
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._started = time.monotonic()
        self.create_timer(0.1, self._discover, clock=steady)
        self.create_timer(0.1, self._close_due_chunk, clock=steady)
        # no discovery here: its "recorder matched" lines come after main's "recorder ready"
        # (a publisher found at once here printed them first, and a reader of the first line
        # took that for a failed start)
        self.get_logger().info(f'recording {self.wanted} to {self.path}')

    def _discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self.wanted and name not in self._recorded and types:
                self._subscribe(name, types[0])
        for name in self.wanted:
            if name not in self._announced and self.count_publishers(name) > 0:
                self._announced.add(name)
                print(f'recorder matched {name}', flush=True)  # orchestrators wait for this line
        if time.monotonic() - self._started >= NO_PUBLISHER_WARNING_S:
            for name in self.wanted:
                if name not in self._announced and name not in self._warned:
                    self._warned.add(name)
                    remapped = (
                        f' (remapped from {self._given[name]})' if name != self._given[name] else ''
                    )
                    self.get_logger().warn(
                        f'no publisher of {name}{remapped} after {NO_PUBLISHER_WARNING_S:g} s: '
                        'nothing is recorded from it until one appears; is its node running, '
                        'or does the topic need a remap (-r FROM:=TO)?'
                    )

    def _subscribe(self, name: str, type_name: str) -> None:
        try:
            cls = message_class(type_name)
        except (ImportError, AttributeError, ValueError):
            self.get_logger().error(f'cannot record {name}: unknown type {type_name}')
            self._recorded[name] = None
            return
        self.writer.add_topic(name, type_name, qos_profiles_yaml(history='keep_all', depth=0))
        self._recorded[name] = self.create_subscription(  # rclpy remaps the given name
            cls,
            self._given[name],
            partial(self._write, name),
            RECORDER_QOS,
            raw=True,
            event_callbacks=SubscriptionEventCallbacks(message_lost=partial(self._on_lost, name)),
        )

    def _on_lost(self, topic: str, info: QoSMessageLostInfo) -> None:
        self.lost[topic] = info.total_count
        self.get_logger().warn(
            f'messages on {topic} were lost before the recorder had them ({info.total_count} '
            'so far): the bag misses them',
            throttle_duration_sec=1.0,
        )

    def _write(self, topic: str, data: bytes) -> None:
        if self.error is not None:
            return
        try:
            self.writer.write(topic, data, self.get_clock().now().nanoseconds)
            self.written += 1
        except BagError as error:  # e.g. the disk is full: stop recording, keep what is on disk
            self._failed(error)

    def _close_due_chunk(self) -> None:
        if self.error is not None:
            return
        try:
            self.writer.close_chunk_if_due()
        except BagError as error:
            self._failed(error)
        if not self._warned_slow_sync and self.writer.slowest_sync_s > SLOW_SYNC_S:
            self._warned_slow_sync = True
            self.get_logger().warning(
                f'the disk is slow: an fsync of a chunk took {self.writer.slowest_sync_s:.2f} s '
                '(the recording does not wait for it)'
            )

    def _failed(self, error: BagError) -> None:
        self.error = error
        self.get_logger().error(f'recording stopped: {error}')

    def drain(self, executor, limit_s: float) -> None:
        """Write what DDS has delivered already: spin ``executor`` until two rounds bring nothing.

        A stop signal ends the main loop between two messages; those queued behind it (a
        recorder that fell behind) are still the run's.
        """
        deadline = time.monotonic() + limit_s
        quiet = 0
        while quiet < 2 and self.error is None and rclpy.ok() and time.monotonic() < deadline:
            before = self.written
            executor.spin_once(timeout_sec=0.02)
            quiet = quiet + 1 if self.written == before else 0

    def close(self) -> None:
        """Finish the bag: its last chunk, the summary and metadata.yaml."""
        self.writer.close()


def main(args=None) -> int:
    """Run the recorder until SIGINT/SIGTERM; returns the exit code (0 after ``--help``)."""
    if wants_help(sys.argv if args is None else args):  # before rclpy: no node, no bag
        print(usage(), end='')
        return 0
    stopped = init_with_stop_signals(args)
    node = None
    code = 0
    try:
        node = RecorderNode()
        executor = EventsExecutor()
        executor.add_node(node)
        print(f'recorder ready: {node.path}', flush=True)
        while not stopped() and rclpy.ok() and node.error is None:
            executor.spin_once(timeout_sec=0.05)
        node.drain(executor, DRAIN_S)
        if node.lost:
            print(f'recorder: lost before they were recorded: {node.lost}', file=sys.stderr)
        if node.error is not None:
            print(f'recorder: {node.error}', file=sys.stderr)
            code = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except BagError as error:
        print(f'recorder: {error}', file=sys.stderr)
        code = 1
    except ParameterError as error:
        print(f'recorder: {error}', file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            try:
                node.close()
                print(f'recorder closed {node.path}: {node.written} messages', flush=True)
            except BagError as error:
                print(f'recorder: {error}', file=sys.stderr)
                code = 1
            if node.writer.slowest_sync_s > SLOW_SYNC_S:
                slowest = node.writer.slowest_sync_s
                print(
                    f'recorder: the slowest fsync of a chunk took {slowest:.2f} s', file=sys.stderr
                )
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
