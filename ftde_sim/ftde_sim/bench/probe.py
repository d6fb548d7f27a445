# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Measurements over DDS with a probe in the bench's process: node rate, latency, closed loop.

The :class:`Probe` is one node in the bench's process. It plays a driver for the controller
under test (or for the ``echo`` node, the floor of the same path): it publishes
sensor_msgs/JointState on :data:`~ftde_msgs_py.topics.JOINT_STATES` on its own steady-clock
loop, each stamped with the wall clock at the instant it is published, and takes every command
(:data:`~ftde_msgs_py.topics.EFFORT_COMMANDS`), every controller ``~/state`` and every
``driver_arm`` ``~/stats`` it gets, stamped with the wall clock on arrival. Latency is arrival
minus stamp (one clock, one machine):

* the echo node's command carries the stamp of the state it answers;
* the controller's ``~/state`` carries it (its ``t``) and follows its command at once; the
  command that arrived just before a ``~/state`` is that state's.

The probe is a Python process too: its own delays (publishing, taking messages) are in every
figure, the floor's included, so ratios to the floor are what compares.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import rclpy.node
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.subscription import Subscription
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_msgs_py import topics
from ftde_msgs_py.conversions import ConversionError, joint_state_msg
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT, DRIVER_STATS_LAYOUT
from ftde_msgs_py.qos import COMMAND_QOS, CONTROLLER_STATE_QOS, DIAGNOSTICS_QOS, LIVE_STATE_QOS

from .processes import BenchError, NodeProcess

JOINTS = ('joint1', 'joint2')
#: s a node gets from its start to its first command
START_TIMEOUT_S = 30.0
#: s within which an answer must come after its state before a node's window starts
FRESH_ANSWER_S = 0.05
#: s the closed loop waits for the driver's counters and the controller's ``~/state`` stamped
#: after its window (see :func:`_hears_both`). Counters have come up to 3 s late; a reliable
#: sample a reader missed is sent again at the writer's next heartbeat, every 3 s in Fast DDS
LATE_WAIT_S = 8.0
#: the paper arm's M̄ of the analytic backend (ftde_sim.demo.INERTIA_BAR['analytic']), diagonal
ANALYTIC_INERTIA_BAR = '[7.5, 6.5]'


def percentiles(
    values: Union[Sequence[float], np.ndarray], scale: float = 1.0
) -> Dict[str, Optional[float]]:
    """``{'median', 'p99', 'max'}`` of ``values`` times ``scale`` (``None`` for no values)."""
    if len(values) == 0:
        return {'median': None, 'p99': None, 'max': None}
    array = np.asarray(values, dtype=float) * scale
    return {
        'median': float(np.median(array)),
        'p99': float(np.percentile(array, 99)),
        'max': float(np.max(array)),
    }


@dataclass
class Received:
    """What the probe took from DDS; times are the wall clock (s) on arrival."""

    #: (arrival, values) of each command
    commands: List[Tuple[float, List[float]]] = field(default_factory=list)
    #: (arrival, arrival of the command just before it, or None) of each ``~/state``
    states: List[Tuple[float, Optional[float]]] = field(default_factory=list)
    #: the ``~/state`` messages, in the order of :attr:`states` (decoded afterwards)
    state_messages: List[Float64MultiArray] = field(default_factory=list)
    #: (the driver's time, its wall clock, s; counters) of each driver ``~/stats``
    stats: List[Tuple[float, Dict[str, float]]] = field(default_factory=list)


class Probe:
    """A node in this process that drives and watches the node under test (see the module)."""

    def __init__(self, context: Context, joints: Sequence[str] = JOINTS) -> None:
        """Create the node, its publisher and subscriptions, and an EventsExecutor for it."""
        self.node = rclpy.node.Node('bench_probe', context=context)
        self._state_pub = self.node.create_publisher(
            JointState, topics.JOINT_STATES, LIVE_STATE_QOS
        )
        self._command_sub: Optional[Subscription] = None
        self.watch_commands(True)
        self.node.create_subscription(
            Float64MultiArray,
            topics.CONTROLLER_STATE_RESOLVED,
            self._on_controller_state,
            CONTROLLER_STATE_QOS,
        )
        self._stats_sub = self.node.create_subscription(
            Float64MultiArray, topics.DRIVER_STATS_RESOLVED, self._on_stats, DIAGNOSTICS_QOS
        )
        self.executor = EventsExecutor(context=context)
        self.executor.add_node(self.node)
        n = len(joints)
        self._message = joint_state_msg(list(joints), np.full(n, 0.2), np.zeros(n))
        self.received = Received()
        self._unpaired: Optional[float] = None

    def watch_commands(self, on: bool) -> None:
        """Take the commands (or not: a controller's ``~/state`` holds its torques too).

        Every message costs this Python process time; where the probe only watches a closed
        loop, leaving the commands out halves its load, so that it lags less behind the loop.
        """
        if on and self._command_sub is None:
            self._command_sub = self.node.create_subscription(
                Float64MultiArray, topics.EFFORT_COMMANDS, self._on_command, COMMAND_QOS
            )
        elif not on and self._command_sub is not None:
            self.node.destroy_subscription(self._command_sub)
            self._command_sub = None

    def stats_publishers(self) -> int:
        """Return how many publishers of driver counters the probe's subscription matched."""
        return self._stats_sub.get_publisher_count()

    def close(self) -> None:
        """Destroy the node."""
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()

    def clear(self) -> None:
        """Forget what was received."""
        self.received = Received()
        self._unpaired = None

    # -- callbacks ------------------------------------------------------------------------------
    def _on_command(self, msg: Float64MultiArray) -> None:
        now = time.time()
        self.received.commands.append((now, list(msg.data)))
        self._unpaired = now

    def _on_controller_state(self, msg: Float64MultiArray) -> None:
        self.received.states.append((time.time(), self._unpaired))
        self.received.state_messages.append(msg)
        self._unpaired = None

    def _on_stats(self, msg: Float64MultiArray) -> None:
        try:
            t, counts = DRIVER_STATS_LAYOUT.read(msg)
        except ConversionError:
            return
        self.received.stats.append((t, counts))

    def answered_since(self, since: float) -> bool:
        """Tell whether a node answered a state stamped at or after ``since`` (wall clock, s).

        An echo command carries the stamp, a controller's ``~/state`` too; what a node of an
        earlier part sent while it stopped carries older stamps.
        """
        received = self.received
        if received.commands and received.commands[-1][1]:
            if received.commands[-1][1][0] >= since:
                return True
        return bool(received.state_messages) and received.state_messages[-1].data[0] >= since

    def answered_fresh(self, since: float, within: float) -> bool:
        """Tell whether the newest answer is fresh: to a state of ``since`` or later, within s.

        Within ``within`` s of that state's stamp, so that no backlog is left on the path.
        """
        received = self.received
        if received.commands and received.commands[-1][1]:
            arrival, values = received.commands[-1]
            if values[0] >= since and arrival - values[0] <= within:
                return True
        if received.state_messages:
            stamp = received.state_messages[-1].data[0]
            return stamp >= since and received.states[-1][0] - stamp <= within
        return False

    def drain(self, seconds: float = 0.2) -> None:
        """Take what a stopped node sent last (so that no later part counts it), then forget."""
        self.spin(seconds)
        self.clear()

    # -- loops ----------------------------------------------------------------------------------
    def publish_state(self) -> None:
        """Publish the joint state, stamped with the wall clock now."""
        ns = time.time_ns()
        self._message.header.stamp.sec, self._message.header.stamp.nanosec = divmod(
            ns, 1_000_000_000
        )
        self._state_pub.publish(self._message)

    def drive(
        self,
        rate_hz: float,
        seconds: float,
        until: Optional[Callable[[], bool]] = None,
        node: Optional[NodeProcess] = None,
    ) -> int:
        """Publish joint states at ``rate_hz`` for ``seconds`` (steady clock), spinning between.

        Like a driver, a late loop skips the ticks it missed instead of bursting. Stops early
        once ``until()`` holds; raises :class:`BenchError` if ``node`` exits. Returns the
        number of states published.
        """
        period = 1.0 / rate_hz
        start = time.monotonic()
        tick, sent = 0, 0
        checked = start
        while True:
            now = time.monotonic()
            if now - start >= seconds or (until is not None and until()):
                return sent
            if node is not None and now - checked > 0.2:
                node.check()
                checked = now
            due = start + tick * period
            if now >= due:
                self.publish_state()
                sent += 1
                tick = max(tick + 1, int((now - start) / period))
                continue
            self.executor.spin_once(timeout_sec=due - now)

    def spin(
        self,
        seconds: float,
        until: Optional[Callable[[], bool]] = None,
        nodes: Sequence[NodeProcess] = (),
    ) -> bool:
        """Take messages for ``seconds`` or until ``until()``; returns ``until()``'s last value."""
        deadline = time.monotonic() + seconds
        checked = 0.0
        while time.monotonic() < deadline:
            if until is not None and until():
                return True
            if time.monotonic() - checked > 0.2:
                for node in nodes:
                    node.check()
                checked = time.monotonic()
            self.executor.spin_once(timeout_sec=0.01)
        return until is not None and until()


# -- what the probe received, in a window -------------------------------------------------------
def commands_in(received: Received, start: float, end: float) -> List[Tuple[float, List[float]]]:
    """Return the commands that arrived in [start, end] (wall clock, s)."""
    return [(a, values) for a, values in received.commands if start <= a <= end]


def echo_latencies(received: Received, start: float, end: float) -> List[float]:
    """Return each echo command's latency in the window: arrival − the stamp it carries, s.

    Only the answers to the window's states (stamped from ``start``) count.
    """
    return [
        a - values[0]
        for a, values in commands_in(received, start, end)
        if values and values[0] >= start
    ]


def controller_rows(received: Received, start: float, end: float):
    """Return the window's ``~/state``: ``(arrivals, command arrivals, rows)`` or ``None``.

    ``rows`` are :class:`~ftde_msgs_py.layouts.LabelledRows`; times are the wall clock, s.

    A ``~/state`` whose command did not arrive just before it is paired with its own arrival.
    """
    kept = [i for i, (a, _cmd) in enumerate(received.states) if start <= a <= end]
    if not kept:
        return None
    rows = CONTROLLER_STATE_LAYOUT.rows([received.state_messages[i] for i in kept])
    arrivals = np.array([received.states[i][0] for i in kept])
    command_arrivals = np.array(
        [
            received.states[i][1] if received.states[i][1] is not None else received.states[i][0]
            for i in kept
        ]
    )
    if rows.t.size != arrivals.size:  # another joint set (never, from one controller)
        raise BenchError('the controller changed its joints during the run')
    return arrivals, command_arrivals, rows


def controller_latencies(received: Received, start: float, end: float) -> List[float]:
    """Return each controller command's latency in the window: arrival − the state's stamp, s.

    Only the answers to the window's states (stamped from ``start``) count.
    """
    found = controller_rows(received, start - 5.0, end + 5.0)
    if found is None:
        return []
    _arrivals, command_arrivals, rows = found
    ours = rows.t >= start
    return (command_arrivals[ours] - rows.t[ours]).tolist()


# -- the node under test ------------------------------------------------------------------------
def controller_parameters(rate_hz: float) -> List[str]:
    """Return the controller's parameters against the probe: FT-TDE-OB holding, ``rate_hz``.

    The probe's arm does not move, so the torque stays small; a stop (feedback lost in a
    hiccup of the probe) costs no hold time (``stop_hold_time`` 0).
    """
    return [
        'law:=ft_tde_ob',
        f'rate_hz:={rate_hz}',
        'effort_limits:=[100.0]',
        'reference.type:=hold',
        'start_blend_time:=0.0',
        'stop_hold_time:=0.0',
        'feedback_timeout:=0.5',
    ]


def start_node(kind: str, rate_hz: float, domain: int, logs: Path, tag: str) -> NodeProcess:
    """Start the controller (``kind`` ``'controller'``) or the echo node (``'echo'``)."""
    log = logs / f'{kind}_{tag}.log'
    if kind == 'controller':
        return NodeProcess(
            'ftde_control', 'controller', domain, log, controller_parameters(rate_hz)
        )
    return NodeProcess('ftde_sim', 'bench_echo', domain, log, [])


def await_answers(
    probe: Probe, node: NodeProcess, state_hz: float, settle_s: float, since: float
) -> None:
    """Drive the node until it answers a state of ``since`` or later, then ``settle_s`` more.

    And until an answer comes within :data:`FRESH_ANSWER_S` of its state: beside a busy
    machine's load, a new node's first answers have reached the probe 2 s late, and the
    backlog came in the measured window.
    """
    probe.drive(state_hz, START_TIMEOUT_S, until=lambda: probe.answered_since(since), node=node)
    if not probe.answered_since(since):
        node.check()
        raise BenchError(f'{node.name} sent no command within {START_TIMEOUT_S:g} s')
    probe.drive(
        state_hz,
        START_TIMEOUT_S,
        until=lambda: probe.answered_fresh(since, FRESH_ANSWER_S),
        node=node,
    )
    probe.drive(state_hz, settle_s, node=node)


def measure_node(
    probe: Probe,
    kind: str,
    rate_hz: float,
    state_hz: float,
    seconds: float,
    domain: int,
    logs: Path,
    settle_s: float = 0.5,
) -> Dict[str, Any]:
    """Run one node (controller at ``rate_hz``, or echo) with states at ``state_hz``.

    Returns:
        ``rate_ratio``: commands per second at the probe over ``rate_hz``; ``latency_s``:
        median, p99, max of state → command; ``latencies``: each, s. (The node's periods are
        :mod:`~ftde_sim.bench.pulse`'s, whose timing is not the probe's.)
    """
    probe.clear()
    since = time.time()
    with start_node(kind, rate_hz, domain, logs, f'{rate_hz:g}') as node:
        await_answers(probe, node, state_hz, settle_s, since)
        probe.clear()
        start = time.time()
        probe.drive(state_hz, seconds, node=node)
        end = time.time()
        probe.spin(0.05)  # the answers to the last states
        received = probe.received
    probe.drain()
    arrivals = [a for a, _values in commands_in(received, start, end)]
    latencies = (
        echo_latencies(received, start, end + 0.05)
        if kind == 'echo'
        else controller_latencies(received, start, end + 0.05)
    )
    return {
        'rate_ratio': len(arrivals) / (end - start) / rate_hz,
        'latency_s': percentiles(latencies),
        'latencies': latencies,
    }


# -- the realtime closed loop against driver_arm -------------------------------------------------
def _hears_both(probe: Probe, since: float) -> bool:
    """Tell whether the probe has driver counters and a controller state stamped after ``since``.

    The probe's process outlives many nodes, and a new one's counters have reached it up to 3 s
    after the node's commands reached the controller (in 2 of 30 quick loops on a quiet
    machine, the counters of its first 2–3 s never came), so a window starts only once both
    have come, and ends only once both have come from after it.
    """
    return probe.answered_since(since) and any(t > since for t, _counts in probe.received.stats)


def closed_loop(
    probe: Probe,
    rate_hz: float,
    seconds: float,
    domain: int,
    logs: Path,
    kind: str = 'controller',
) -> Dict[str, Any]:
    """Run the controller against ``driver_arm`` (analytic backend), both at ``rate_hz``.

    The paper's sine, FT-TDE-OB, the torque that acted read from JointState.effort; the window
    of ``seconds`` starts 0.5 s after the start blend (0.5 s). With ``kind`` ``'echo'``, the
    echo node (zero torques, each state answered at once) takes the controller's place: the
    floor of the same loop (its tracking error and torques are then the arm's drift and zeros,
    no figure of merit). The probe only watches, and
    only the controller's ``~/state`` (which holds its torques) and the driver's ``~/stats``:
    the window is taken on their own clocks (the driver's sample stamps and its counters' time,
    the wall clock), so that a probe lagging behind the loop does not move it.

    Returns:
        ``fresh_command_share``: the driver's ticks in the window that applied a command that
        arrived since the tick before (its ``~/stats``); ``late_ticks`` in the window;
        ``latency_s``: median, p99, max of the driver's sample stamp → the arrival at the probe
        of the ``~/state`` the controller sent right after its command; ``tracking_rms_rad``:
        the worst joint's RMS error; ``torque_step_nm``: median over consecutive samples of the
        largest joint's |Δτ| (both from ``~/state``); ``waited_after_window_s``: how long the
        window's last counters and states took to come (DDS repairs a missed one late).

    Raises:
        BenchError: a node exited, or no counters or states came after the window.
    """
    tag = f'{rate_hz:g}'
    probe.watch_commands(False)
    probe.clear()
    since = time.time()
    if kind == 'echo':
        controller = NodeProcess(
            'ftde_sim',
            'bench_echo',
            domain,
            logs / f'loop_echo_{tag}.log',
            ['answer:=zeros', f'joints:=[{", ".join(JOINTS)}]'],  # the controller's joints
        )
    else:
        controller = NodeProcess(
            'ftde_control',
            'controller',
            domain,
            logs / f'loop_controller_{tag}.log',
            [
                'law:=ft_tde_ob',
                f'rate_hz:={rate_hz}',
                f'inertia_bar:={ANALYTIC_INERTIA_BAR}',
                'effort_limits:=[1000.0]',  # the driver's default limit
                'reference.type:=sine',
                'use_measured_effort:=true',
                'start_blend_time:=0.5',
            ],
        )
    with controller:
        driver = NodeProcess(
            'ftde_sim',
            'driver_arm',
            domain,
            logs / f'loop_driver_arm_{tag}{"_echo" if kind == "echo" else ""}.log',
            [
                'backend:=analytic',
                f'rate_hz:={rate_hz}',
                'publish_effort:=true',
                'stats_period:=0.25',
            ],
        )
        with driver:
            nodes = (controller, driver)
            if not probe.spin(START_TIMEOUT_S, lambda: _hears_both(probe, since), nodes):
                raise BenchError(
                    f'the closed loop got no {topics.CONTROLLER_STATE_RESOLVED} and '
                    f'{topics.DRIVER_STATS_RESOLVED} within {START_TIMEOUT_S:g} s (it got '
                    f'{len(probe.received.stats)} {topics.DRIVER_STATS_RESOLVED}, from '
                    f'{probe.stats_publishers()} matched publisher(s))'
                )
            probe.spin(1.0, nodes=nodes)  # the blend and 0.5 s
            start = time.time()
            probe.spin(seconds, nodes=nodes)
            end = time.time()
            waited = time.monotonic()
            repaired = probe.spin(LATE_WAIT_S, lambda: _hears_both(probe, end), nodes)
            waited = time.monotonic() - waited
            received = probe.received
            matched = probe.stats_publishers()
    probe.drain()
    probe.watch_commands(True)
    if not repaired:
        raise BenchError(
            f'the closed loop got no {topics.DRIVER_STATS_RESOLVED} and '
            f'{topics.CONTROLLER_STATE_RESOLVED} stamped after its window within '
            f'{LATE_WAIT_S:g} s (it got {len(received.stats)} {topics.DRIVER_STATS_RESOLVED}, '
            f'from {matched} matched publisher(s))'
        )
    # the counters at the window's ends: the last ones of the driver's time <= start (else its
    # first) and <= end (else its last); a stalled machine may have held some back
    stats = sorted(received.stats, key=lambda item: item[0])
    before = [item for item in stats if item[0] <= start] or stats[:1]
    after = [item for item in stats if item[0] <= end] or stats[-1:]
    if not stats or after[-1][1]['ticks'] <= before[-1][1]['ticks']:
        raise BenchError(
            f'driver_arm sent too few {topics.DRIVER_STATS_RESOLVED} ({len(received.stats)})'
        )
    (first_t, first), (last_t, last) = before[-1], after[-1]
    ticks = last['ticks'] - first['ticks']
    fresh = last['fresh_command_ticks'] - first['fresh_command_ticks']
    found = controller_rows(received, start - 5.0, end + 5.0)
    if found is None:
        raise BenchError(f'no {topics.CONTROLLER_STATE_RESOLVED} in the closed loop window')
    arrivals, _command_arrivals, rows = found
    window = (rows.t >= start) & (rows.t <= end)
    errors = rows.values['error'][window]
    torques = rows.values['torque'][window]
    steps = np.max(np.abs(np.diff(torques, axis=0)), axis=1) if len(torques) > 1 else []
    return {
        'waited_after_window_s': waited,
        'fresh_command_share': fresh / ticks if ticks else 0.0,
        'ticks': ticks,
        'counted_s': last_t - first_t,
        'late_ticks': last['late_ticks'] - first['late_ticks'],
        'latency_s': percentiles((arrivals - rows.t)[window]),
        'tracking_rms_rad': float(np.max(np.sqrt(np.mean(errors**2, axis=0)))),
        'torque_step_nm': float(np.median(steps)) if len(steps) else None,
    }
