# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The node-rate part's driver: joint states on time, the node's commands timed by DDS.

The :class:`~ftde_sim.bench.probe.Probe` publishes from between its executor's callbacks and
stamps what it takes when Python gets to it, so its own jitter is in what it drives and in what
it measures: against the echo node (no law) its 1 kHz period error was 0.56–1.42 at the p99,
above the goal it was to judge (0.25), and its published states alone were 0.34–0.41 (their
stamps' intervals, in one run on a quiet machine). The :class:`Pulse` has neither:

* it is a node with no executor. It publishes each state at its due time on the steady clock:
  it sleeps until :data:`SPIN_S` before it, then busy-waits (a sleep wakes up to ~0.1 ms late
  here); its states' own p99 period error was 0.001–0.1 in the same runs;
* between two states it takes the commands that came (``take_message``, no callback) with
  their DDS timestamps: the **source** timestamp is written by the node's middleware when the
  node publishes (its wall clock, this machine's), so the intervals between them are the
  node's own periods however late the pulse takes them; the reception timestamp is written by
  the pulse's middleware thread on arrival, not by Python.

Consecutive publication sequence numbers tell the node's consecutive commands apart from
commands the pulse's reader dropped (none at the depth of :data:`~ftde_msgs_py.qos.COMMAND_QOS`
so far), so a dropped one is no false period error.

A run can also read a meter (the node's CPU time, :class:`~ftde_sim.bench.cpu.ProcessCpu`) right
after chosen states: :func:`tick_cpu` divides what it rose by between two readings by the
commands the node published between them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np
import rclpy.node
from rclpy.context import Context
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_msgs_py import topics
from ftde_msgs_py.conversions import joint_state_msg
from ftde_msgs_py.qos import COMMAND_QOS, LIVE_STATE_QOS

from .processes import BenchError, NodeProcess

#: s before a state's due time at which the pulse stops sleeping and busy-waits: a third of a
#: core at 1 kHz, and sleeps wake up within it here (0.1 ms left the p99 at 0.1–0.2; 0.6 ms
#: gained nothing over 0.3)
SPIN_S = 0.0003
#: s a take of one command may need; none is started later than this before a due time
TAKE_S = 0.0001
#: s of states per try of :meth:`Pulse.await_answers`
WARM_UP_S = 0.2
#: s a run waits, after its last state, for a command the node published after it: longer
#: than Fast DDS's heartbeat period (3 s), at which a reliable writer re-sends what a reader
#: missed, and the reader delivers nothing after a missed sample until then
DRAIN_S = 4.0


@dataclass
class PulseRun:
    """What one :meth:`Pulse.run` sent and took; times are this machine's wall clock, s.

    Attributes:
        published: each state's stamp (the instant it was published), shape (k,).
        source: each command's DDS source timestamp (the node published it), shape (m,).
        received: each command's DDS reception timestamp in the pulse, shape (m,).
        sequence: each command's publication sequence number (its writer's), shape (m,).
        meter: (wall clock, the meter's value) of each reading of the meter, shape (r, 2).
    """

    published: np.ndarray
    source: np.ndarray
    received: np.ndarray
    sequence: np.ndarray
    meter: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    def window(self, start: float, end: float) -> PulseRun:
        """Return the states published, commands sent (source time), readings in [start, end]."""
        sent = (self.published >= start) & (self.published <= end)
        took = (self.source >= start) & (self.source <= end)
        read = (self.meter[:, 0] >= start) & (self.meter[:, 0] <= end)
        return PulseRun(
            self.published[sent],
            self.source[took],
            self.received[took],
            self.sequence[took],
            self.meter[read],
        )


def period_errors(
    times: np.ndarray, rate_hz: float, consecutive: Optional[np.ndarray] = None
) -> Dict[str, Optional[float]]:
    """|interval − period| / period of ``times`` in their order: median (p50), p99 and max.

    Args:
        times: instants in the order they were meant to follow each other, s, shape (k,).
        rate_hz: the rate they should come at.
        consecutive: shape (k − 1,) booleans, the intervals to keep (default: all).
    """
    intervals = np.diff(np.asarray(times, dtype=float))
    if consecutive is not None:
        intervals = intervals[consecutive]
    if intervals.size == 0:
        return {'p50': None, 'p99': None, 'max': None}
    errors = np.abs(intervals * rate_hz - 1.0)
    return {
        'p50': float(np.median(errors)),
        'p99': float(np.percentile(errors, 99)),
        'max': float(np.max(errors)),
    }


class Pulse:
    """A driver node with no executor: states on time, commands taken with DDS's timestamps.

    Args:
        context: the bench's rclpy context.
        joints: the joint names it publishes.
    """

    def __init__(self, context: Context, joints: Sequence[str]) -> None:
        """Create the node, its state publisher and its command subscription."""
        self.node = rclpy.node.Node('bench_pulse', context=context)
        self._publisher = self.node.create_publisher(
            JointState, topics.JOINT_STATES, LIVE_STATE_QOS
        )
        # taken by hand (take_message), never by an executor: the callback is never called
        self._commands = self.node.create_subscription(
            Float64MultiArray, topics.EFFORT_COMMANDS, lambda _msg: None, COMMAND_QOS
        )
        n = len(joints)
        self._message = joint_state_msg(list(joints), np.full(n, 0.2), np.zeros(n))

    def close(self) -> None:
        """Destroy the node."""
        self.node.destroy_node()

    def _take(self, into: List[tuple]) -> bool:
        """Take one command if one came; append its timestamps. Returns whether one came."""
        taken = self._commands.handle.take_message(self._commands.msg_type, self._commands.raw)
        if taken is None:
            return False
        info = taken[1]
        into.append(
            (
                info['source_timestamp'] * 1e-9,
                info['received_timestamp'] * 1e-9,
                info['publication_sequence_number'],
            )
        )
        return True

    def await_matched(self, node: NodeProcess, timeout_s: float) -> None:
        """Wait until the node's command writer and state reader have matched the pulse's.

        The bench's process outlives many nodes, and what a new node sends has reached it up to
        3 s after it reached another node (:func:`~ftde_sim.bench.probe.closed_loop`).

        Raises:
            BenchError: ``node`` exited, or they did not match within ``timeout_s``.
        """
        deadline = time.monotonic() + timeout_s
        while (
            self._publisher.get_subscription_count() < 1 or self._commands.get_publisher_count() < 1
        ):
            node.check()
            if time.monotonic() > deadline:
                raise BenchError(
                    f'{node.name} did not match the pulse within {timeout_s:g} s (its '
                    f'state readers: {self._publisher.get_subscription_count()}, its command '
                    f'writers: {self._commands.get_publisher_count()})'
                )
            time.sleep(0.01)

    def await_answers(self, rate_hz: float, node: NodeProcess, timeout_s: float) -> None:
        """Publish states at ``rate_hz`` until the node answers one of them; forget what came.

        Matched is not yet delivered: once, in a quick run beside a busy machine's load, a
        controller had matched the pulse, yet the pulse took none of its commands in the
        measured run. (A reliable sample a reader missed comes again at the writer's next
        heartbeat, every 3 s in Fast DDS.)

        Raises:
            BenchError: ``node`` exited, or it answered none within ``timeout_s``.
        """
        deadline = time.monotonic() + timeout_s
        while True:
            since = time.time()
            run = self.run(rate_hz, WARM_UP_S, node)
            if np.any(run.source >= since):
                return
            if time.monotonic() > deadline:
                raise BenchError(
                    f"{node.name} answered none of the pulse's states within {timeout_s:g} s"
                )

    def discard(self) -> None:
        """Take and forget the commands that came (those of an earlier node or phase)."""
        while self._take([]):
            pass

    def run(
        self,
        rate_hz: float,
        seconds: float,
        node: Optional[NodeProcess] = None,
        meter: Optional[Callable[[], float]] = None,
        meter_at: Sequence[float] = (),
    ) -> PulseRun:
        """Publish states at ``rate_hz`` for ``seconds``, taking commands in between.

        Like a driver, a late loop skips the ticks it missed instead of bursting. Raises
        :class:`~ftde_sim.bench.processes.BenchError` if ``node`` exits.

        Args:
            meter: read right after the first state published at or after each of
                ``meter_at`` (s after the first state), e.g. the node's CPU time; it must be
                quick (a microsecond or so: it delays the state after it by that much).
        """
        period = 1.0 / rate_hz
        published: List[float] = []
        taken: List[tuple] = []
        marks = sorted(meter_at) if meter is not None else []
        readings: List[tuple] = []
        stamp = self._message.header.stamp
        start = time.monotonic() + period
        checked = start
        tick = 0
        while True:
            due = start + tick * period
            if due - start >= seconds:
                break
            while due - time.monotonic() > SPIN_S + TAKE_S and self._take(taken):
                pass
            if node is not None and time.monotonic() - checked > 0.2:
                node.check()
                checked = time.monotonic()
            left = due - time.monotonic()
            if left > SPIN_S:
                time.sleep(left - SPIN_S)
            while time.monotonic() < due:
                pass
            ns = time.time_ns()
            stamp.sec, stamp.nanosec = divmod(ns, 1_000_000_000)
            self._publisher.publish(self._message)
            published.append(ns * 1e-9)
            if marks and ns * 1e-9 - published[0] >= marks[0]:
                assert meter is not None  # marks are empty without one
                readings.append((time.time(), meter()))
                del marks[0]
            tick = max(tick + 1, int((time.monotonic() - start) / period) + 1)
        # what the node sent during the run, up to its answer to the last state: commands come
        # in the order they were published, so one published after the last state ends it.
        # With a fixed 50 ms instead, a quick run beside make test-under-load's load counted
        # none of the node's commands (rate ratio 0.0), though the node logged no stop: what
        # had not arrived by then was not counted. With 2 s, once more in make test-under-load
        # (1 kHz, after its warm-up had been answered): a repair comes within a heartbeat.
        last = published[-1] if published else time.time()
        deadline = time.monotonic() + DRAIN_S
        while time.monotonic() < deadline and not (taken and taken[-1][0] >= last):
            if not self._take(taken):
                time.sleep(0.001)
        columns = np.array(taken, dtype=float).reshape(-1, 3)
        return PulseRun(
            np.array(published),
            columns[:, 0],
            columns[:, 1],
            columns[:, 2].astype(np.int64),
            np.array(readings, dtype=float).reshape(-1, 2),
        )


def node_rate_figures(run: PulseRun, rate_hz: float, seconds: float) -> Dict[str, object]:
    """Return the node-rate part's figures from one :meth:`Pulse.run` window of ``seconds``.

    Returns:
        ``rate_ratio``: commands the node published per second (source time) over
        ``rate_hz``, counted by sequence number, so that a command the pulse's reader dropped
        still counts; ``period_error``: p50/p99/max of the node's publication intervals
        (source timestamps, consecutive sequence numbers only) as a fraction of the period;
        ``period_error_received``: the same of the reception timestamps (the node and the
        transport); ``input_period_error``: of the pulse's own states; ``missed_by_reader``:
        commands published in the window that the pulse's reader did not take.
    """
    order = np.argsort(run.sequence)
    sequence = run.sequence[order]
    published = int(sequence[-1] - sequence[0] + 1) if sequence.size else 0
    consecutive = np.diff(sequence) == 1
    return {
        'rate_ratio': published / seconds / rate_hz,
        'period_error': period_errors(run.source[order], rate_hz, consecutive),
        'period_error_received': period_errors(run.received[order], rate_hz, consecutive),
        'input_period_error': period_errors(run.published, rate_hz),
        'missed_by_reader': published - int(sequence.size),
    }


def tick_cpu(run: PulseRun) -> Dict[str, Optional[float]]:
    """Return the node's CPU per command between the first and the last meter reading of ``run``.

    The meter is the node's CPU time (s); the commands are those it published (source time)
    between the two readings, counted by sequence number (as :func:`node_rate_figures` counts
    them, so that one the pulse's reader dropped still counts).

    Returns:
        ``us_per_sample``: µs of CPU per command; ``cpu_s``: the CPU time; ``samples``: the
        commands; ``wall_s``: the wall time between the readings; ``cpu_share``: CPU s per
        wall s (1.0 is a whole core). ``None`` for each without two readings or a command.
    """
    none: Dict[str, Optional[float]] = dict.fromkeys(
        ('us_per_sample', 'cpu_s', 'samples', 'wall_s', 'cpu_share')
    )
    if run.meter.shape[0] < 2:
        return none
    (t0, cpu0), (t1, cpu1) = run.meter[0], run.meter[-1]
    between = np.sort(run.sequence[(run.source >= t0) & (run.source <= t1)])
    if between.size == 0 or t1 <= t0:
        return none
    samples = int(between[-1] - between[0] + 1)
    cpu = float(cpu1 - cpu0)
    return {
        'us_per_sample': cpu / samples * 1e6,
        'cpu_s': cpu,
        'samples': samples,
        'wall_s': float(t1 - t0),
        'cpu_share': cpu / float(t1 - t0),
    }
