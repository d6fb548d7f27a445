# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The recorder's throughput without a drop, and the speed of reading and analysing bags.

For each load (topics × messages/s per topic), a publisher in this process sends 2-joint
JointState messages to a real ``recorder`` process over FastDDS for a few seconds; the bag is
read back and its messages counted. The loads rise until one loses a message (or the publisher
cannot send at the load's rate); the figure is the highest rate sent without a drop.

The floor: at each load, right after the recorder, the same publisher sends the same load to
a :mod:`~ftde_sim.bench.counter` (a raw subscriber with the recorder's QoS and executor that
only counts), whose loads rise the same way: what the recorder takes, as a share of what a bare
subscriber takes in the same run, is the recorder's own cost.
"""

from __future__ import annotations

import signal
import statistics
import sys
import time
from pathlib import Path
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np
import rclpy.node
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from ftde_msgs_py.bag import read_messages
from ftde_msgs_py.conversions import joint_state_msg, seconds_to_time
from ftde_msgs_py.qos import RECORDER_QOS

from .counter import COUNTED, MATCHED, counted
from .probe import START_TIMEOUT_S
from .processes import BenchError, NodeProcess

#: (topics, messages/s per topic), in rising total rate
LOADS: Tuple[Tuple[int, float], ...] = (
    (1, 1000),
    (5, 1000),
    (5, 2000),
    (5, 4000),
    (5, 6000),
    (5, 8000),
)
QUICK_LOADS: Tuple[Tuple[int, float], ...] = ((1, 1000), (5, 2000))
#: the publisher must send at least this share of a load's rate for the load to count
SENT_SHARE = 0.9
#: the goal of the issue, messages/s without a drop
GOAL_MSGS_PER_S = 20_000.0
#: s the publisher waits, after a load, for the recorder to acknowledge every message: longer
#: than Fast DDS's heartbeat period (3 s), after which a reliable writer sends a missed one again
ACK_WAIT_S = 10.0
#: what takes a load: the recorder, and its floor (:mod:`~ftde_sim.bench.counter`)
SINKS = ('recorder', 'counter')


def record_load(
    context: Context,
    domain: int,
    folder: Path,
    topics: int,
    rate: float,
    seconds: float,
    sink: str = 'recorder',
) -> Dict[str, object]:
    """Send ``topics`` × ``rate`` msg/s for ``seconds`` to a recorder; count what it wrote.

    With ``sink`` ``'counter'``, to the recorder's floor (:mod:`~ftde_sim.bench.counter`)
    instead; what it counted is ``recorded`` and there is no bag.

    Returns:
        ``sink``, ``topics``, ``rate_per_topic``, ``sent``, ``recorded``, ``dropped``,
        ``sent_per_s`` (what the publisher achieved, msg/s), ``blocked`` (the recorder fell so
        far behind that a KEEP_ALL history stayed full for Fast DDS's 100 ms blocking time:
        the load ends there, a limit as a drop is), ``acked`` (the recorder acknowledged every
        message within :data:`ACK_WAIT_S`), ``ack_wait_s`` (how long that took, s) and
        ``bag`` (its folder, a str; ``None`` for the counter).
    """
    names = [f'/bench{i}' for i in range(topics)]
    bag = folder / f'load_{topics}x{int(rate)}'
    listed = 'topics:=[' + ','.join(f'"{n}"' for n in names) + ']'
    folder.mkdir(parents=True, exist_ok=True)
    log = folder / f'{sink}_{topics}x{int(rate)}.log'
    if sink == 'recorder':
        recorder = NodeProcess(
            'ftde_control', 'recorder', domain, log, [f'output:={bag}', listed], keep_lines=True
        )
        matched_line = 'recorder matched'
    elif sink == 'counter':
        argv = [sys.executable, '-m', 'ftde_sim.bench.counter', '--ros-args', '-p', listed]
        recorder = NodeProcess.command(argv, domain, log, keep_lines=True, name='counter')
        matched_line = MATCHED
    else:
        raise ValueError(f'sink must be one of {SINKS}, not {sink!r}')
    node = rclpy.node.Node('bench_publisher', context=context)
    try:
        publishers = [node.create_publisher(JointState, name, RECORDER_QOS) for name in names]
        executor = EventsExecutor(context=context)
        executor.add_node(node)
        # the recorder announces each topic it has subscribed to
        deadline = time.monotonic() + START_TIMEOUT_S
        while len({line.split()[-1] for line in _matched(recorder, matched_line)}) < topics:
            recorder.check()  # BenchError with its log if it exited
            if time.monotonic() > deadline:
                raise BenchError(
                    f'the {sink} subscribed to fewer than {topics} topics within '
                    f'{START_TIMEOUT_S:g} s; its log {recorder.log_path}:\n{recorder.tail()}'
                )
            time.sleep(0.02)
        settle = time.monotonic() + 0.5
        while time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.05)
        sent, period = 0, 1.0 / rate
        message = joint_state_msg(['joint1', 'joint2'], np.zeros(2), np.zeros(2))
        start = time.monotonic()
        tick = 0
        blocked = False
        while not blocked:
            now = time.monotonic()
            if now - start >= seconds:
                break
            due = start + tick * period
            if due > now:
                time.sleep(due - now)
            message.position = [tick * 1e-3, 0.0]
            message.header.stamp = seconds_to_time(tick * period)
            for publisher in publishers:
                try:
                    publisher.publish(message)
                except _rclpy.RCLError:  # the recorder held the whole history 100 ms: behind
                    blocked = True
                    break
                sent += 1
            tick += 1
        achieved = sent / (time.monotonic() - start)
        # the recorder acknowledges what it has queued: a sample it missed (its reader starved
        # on a busy machine) comes again at the writer's next heartbeat, so a fixed wait would
        # count a late sample as lost
        ack_start = time.monotonic()
        acked = all(
            publisher.wait_for_all_acked(Duration(seconds=ACK_WAIT_S)) for publisher in publishers
        )
        ack_wait = time.monotonic() - ack_start
        executor.shutdown(timeout_sec=1.0)
    finally:
        recorder.stop(signal.SIGINT, timeout=30.0)
        node.destroy_node()
    if sink == 'recorder':
        recorded = sum(1 for _ in read_messages(bag))
    else:
        counts = [n for n in map(counted, recorder.lines) if n is not None]
        if not counts:
            raise BenchError(f'the counter exited with code {recorder.returncode}, no {COUNTED}')
        recorded = counts[-1]
    return {
        'sink': sink,
        'topics': topics,
        'rate_per_topic': rate,
        'sent': sent,
        'recorded': recorded,
        'dropped': sent - recorded,
        'blocked': blocked,
        'acked': acked,
        'ack_wait_s': ack_wait,
        'sent_per_s': achieved,
        'bag': str(bag) if sink == 'recorder' else None,
    }


def _matched(process: NodeProcess, prefix: str) -> List[str]:
    """Return the lines of ``process`` (kept) that begin with ``prefix``."""
    return [line for line in list(process.lines) if line.startswith(prefix)]


def recorder_ramp(
    context: Context,
    domain: int,
    folder: Path,
    loads: Sequence[Tuple[int, float]],
    seconds: float,
    sinks: Sequence[str] = SINKS,
) -> Dict[str, Dict[str, Any]]:
    """Rise through ``loads`` until one drops a message, blocks, or cannot be sent at its rate.

    Each of ``sinks`` (the recorder, its floor) takes each load in turn, one right after the
    other, and rises until a load ends it.

    Returns:
        Per sink: ``best``, the highest rate sent without a drop (msg/s); ``loads``, every
        load's figures (:func:`record_load`); ``bag``, the bag of that load (``None`` if the
        first dropped, or for the counter).
    """
    ramps: Dict[str, Dict[str, Any]] = {
        sink: {'best': 0.0, 'loads': [], 'bag': None} for sink in sinks
    }
    rising = list(sinks)
    for topics, rate in loads:
        for sink in list(rising):
            ramp = ramps[sink]
            result = record_load(context, domain, folder, topics, rate, seconds, sink)
            ramp['loads'].append(result)
            achieved = float(result['sent_per_s'])  # type: ignore[arg-type]
            if result['dropped'] != 0 or result['blocked']:
                rising.remove(sink)
                continue
            if achieved > ramp['best']:
                ramp['best'] = achieved
                ramp['bag'] = None if result['bag'] is None else Path(str(result['bag']))
            if achieved < SENT_SHARE * topics * rate:
                rising.remove(sink)  # the publisher, not the sink, is the limit now
        if not rising:
            break
    return ramps


def read_speed(bag: Path, repeats: int = 3) -> Dict[str, float]:
    """Time reading ``bag``: msg/s as raw CDR and decoded (``rclpy.serialization``), medians."""
    raw, decoded = [], []
    count = 0
    for _ in range(repeats):
        start = time.perf_counter()
        count = sum(1 for _ in read_messages(bag))
        raw.append(count / (time.perf_counter() - start))
        start = time.perf_counter()
        for _topic, _type, _time, data in read_messages(bag):
            deserialize_message(data, JointState)
        decoded.append(count / (time.perf_counter() - start))
    return {
        'messages': count,
        'raw_msgs_per_s': statistics.median(raw),
        'decoded_msgs_per_s': statistics.median(decoded),
    }


def analysis_speed(bag: Path, repeats: int = 3) -> Dict[str, float]:
    """Time ``load_run`` and ``compute_metrics`` of an analytic arm's run: msg/s, median."""
    from ftde_control.analysis.bags import load_run
    from ftde_control.analysis.metrics import compute_metrics

    from ..demo import INERTIA_BAR

    m_bar = np.array(INERTIA_BAR['analytic']).reshape(2, 2)
    count = sum(1 for _ in read_messages(bag))
    speeds = []
    for _ in range(repeats):
        start = time.perf_counter()
        compute_metrics(load_run(bag, m_bar))
        speeds.append(count / (time.perf_counter() - start))
    return {'messages': count, 'msgs_per_s': statistics.median(speeds)}
