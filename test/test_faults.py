# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Faults over real DDS between real processes: a killed arm, floods, Ctrl-C under traffic.

The arm is ``arm_sim`` in realtime mode (its own wall-clock timer, like a driver); the
controller is the installed ``controller`` executable; this test's own node watches the
command topic and the controller's ``~/state`` as a downstream effort controller would.
Bounds carry slack for a busy machine (``make test-under-load``); each says what it is.
"""

from __future__ import annotations

import bisect
import math
import os
import re
import signal
import sys
import time

import numpy as np
import pytest
import rclpy.node
from rclpy.experimental import EventsExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.nodes.controller import WATCHDOG_PERIOD
from ftde_control.realtime import LOOP_PRIORITY
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT
from ftde_msgs_py.qos import COMMAND_QOS, CONTROLLER_STATE_QOS, FEEDBACK_QOS
from ftde_msgs_py.topics import (
    CLOCK,
    CONTROLLER_STATE_RESOLVED,
    EFFORT_COMMANDS,
    GROUND_TRUTH_RESOLVED,
    JOINT_STATES,
)

pytestmark = pytest.mark.slow

ARM_RATE_HZ = 500.0
FEEDBACK_TIMEOUT_S = 0.1
EFFORT_LIMIT = 1500.0  # N m; the paper's 1 rad, 1 Hz sine takes about 450 on this arm
#: the analytic paper arm's M̄ (ftde_sim.demo.INERTIA_BAR['analytic'])
INERTIA_BAR = [7.5, 0.0, 0.0, 6.5]
#: scheduling slack of a loaded 2-core machine on top of what the controller promises
SCHEDULING_SLACK_S = 0.2
#: s after the first command in which a start's torque is judged (a spike comes at once)
START_WINDOW_S = 0.1
#: rad: a start tracks when the controller's error stays within this over 0.5 s
TRACKING_RAD = 0.05
#: s from an arm's start within which the controller must track it (the longest seen in
#: benchmarks/restart_soak.py: 6.7 s, before the command writer was renewed)
TRACK_WITHIN_S = 15.0
#: s a reliable stream may take to reach a loaded observer (this test's process) on top of
#: that: a sample the observer's transport dropped waits for its repair, and the samples
#: behind it with it (0.97 s was seen once in 40 kills beside two CPU hogs)
OBSERVER_DELIVERY_SLACK_S = 1.5
#: the controller's rate (the schema's default: _controller_parameters leaves it)
CONTROLLER_RATE_HZ = 1000.0


def _controller_parameters(use_sim_time: bool) -> list:
    return [
        'law:=ft_tde_ob',
        f'inertia_bar:={INERTIA_BAR}',
        f'effort_limits:=[{EFFORT_LIMIT}, {EFFORT_LIMIT}]',
        'reference.type:=sine',
        'use_measured_effort:=true',
        f'feedback_timeout:={FEEDBACK_TIMEOUT_S}',
        'stop_hold_time:=0.3',
        'start_blend_time:=0.5',
        f'use_sim_time:={str(use_sim_time).lower()}',
    ]


ARM_PARAMETERS = [
    'backend:=analytic',
    'mode:=realtime',
    f'rate_hz:={ARM_RATE_HZ}',
    'wait_for_subscribers:=0',  # a driver does not wait for its controller
    # the paper's disturbance has a 0.5 dq^2 term: an arm left without torque (a stopped
    # controller) spins up until the simulation diverges
    'disturbance:=false',
    'effort_limit:=3000.0',
]
#: both loops at realtime priority, as a driver's and its controller's on a real arm (not in
#: the flood test: there a realtime node would spend its priority on the flood)
REALTIME = [f'thread_priority:={LOOP_PRIORITY}']


class Watcher:
    """The test's node: every command and controller state, stamped on arrival (steady clock)."""

    def __init__(self, context, commands: bool = True):
        self.node = rclpy.node.Node('watcher', context=context)
        self.commands: list = []  # (steady time, torque list)
        self.errors: list = []  # (steady time, the controller's stamp, error per joint)
        self.torques: list = []  # (steady time, the torque of a command, from ~/state)
        if commands:  # a command flood would swamp this process: ~/state has the torques too
            self.node.create_subscription(
                Float64MultiArray, EFFORT_COMMANDS, self._on_command, COMMAND_QOS
            )
        self.node.create_subscription(
            Float64MultiArray, CONTROLLER_STATE_RESOLVED, self._on_state, CONTROLLER_STATE_QOS
        )
        # the events executor keeps up with 1 kHz commands and states where the default one lags
        self.executor = EventsExecutor(context=context)
        self.executor.add_node(self.node)

    def _on_command(self, msg: Float64MultiArray) -> None:
        if msg.layout.data_offset != FLOOD_MARK:  # not the flood's (test_floods_...)
            self.commands.append((time.monotonic(), list(msg.data)))

    def _on_state(self, msg: Float64MultiArray) -> None:
        stamp, values = CONTROLLER_STATE_LAYOUT.split(msg)
        self.errors.append((time.monotonic(), stamp, values['error']))
        self.torques.append((time.monotonic(), values['torque']))

    def spin(self, seconds: float, until=lambda: False, check_every: float = 0.0) -> bool:
        """Spin for ``seconds`` or until ``until()``, asked at most every ``check_every`` s."""
        deadline = time.monotonic() + seconds
        checked = -math.inf
        while time.monotonic() < deadline:
            if time.monotonic() - checked >= check_every:
                checked = time.monotonic()
                if until():
                    return True
            self.executor.spin_once(timeout_sec=0.005)
        return until()

    def commands_since(self, t: float) -> list:
        # bisected: the checks run once per spin, and a linear scan of every command so far
        # made this process lag the 1 kHz streams more the longer a test ran
        return self.commands[bisect.bisect_left(self.commands, t, key=lambda item: item[0]) :]

    def close(self) -> None:
        self.node.destroy_node()


def _commanding(watcher: Watcher, since: float) -> bool:
    for arrived, command in reversed(watcher.commands):  # newest first: stops at the first
        if arrived < since:
            return False
        if any(command):
            return True
    return False


def _feedback_losses(log: str) -> list:
    """Return how long the controller had waited at each feedback-loss stop in ``log``, s."""
    return [
        float(w) for w in re.findall(r'feedback lost: no accepted joint state for ([0-9.]+) s', log)
    ]


def _zeros_after_last_torque(commands: list) -> bool:
    """Tell whether the newest command is a zero (a stop's), after torques."""
    return bool(commands) and not any(commands[-1][1])


def _samples_since(watcher: Watcher, since: float) -> list:
    """Return (controller stamp s, error (n,) rad, torque (n,) N m) of each ~/state since then."""
    # bisected, as Watcher.commands_since: the tracking check runs at every spin
    first = bisect.bisect_left(watcher.errors, since, key=lambda item: item[0])
    return [
        (t, e, tau)
        for (_s, t, e), (_s2, tau) in zip(watcher.errors[first:], watcher.torques[first:])
    ]


def _last_errors(watcher: Watcher, since: float) -> list:
    """Return the errors of the last 0.5 s of ~/state since ``since``, by its stamps."""
    samples = _samples_since(watcher, since)
    last = max((t for t, _e, _tau in samples), default=math.inf)
    return [e for t, e, _tau in samples if t >= last - 0.5]


def _tracking(samples: list) -> bool:
    """Whether ~/state ``samples`` end in a start of 1 s or more, within TRACKING_RAD for 0.5 s.

    A start begins on the measured pose (a blend of 0.5 s), so its first samples are close by
    any start; one the effort check stops lasts some 50 ms. A gap in the stamps beyond the
    feedback timeout is a stop.
    """
    if not samples:
        return False
    stamps = np.array([t for t, _e, _tau in samples])
    last = stamps[-1]
    run = stamps[stamps >= last - 1.0]
    if last - run[0] < 0.95 or np.any(np.diff(run) > FEEDBACK_TIMEOUT_S):
        return False
    return all(float(np.max(np.abs(e))) < TRACKING_RAD for t, e, _tau in samples if t >= last - 0.5)


def _peak(torques: list) -> float:
    return max((max(abs(x) for x in c) for _, c in torques if len(c)), default=0.0)


@pytest.mark.parametrize('use_sim_time', [False, True], ids=['steady', 'use_sim_time'])
def test_a_killed_arm_gets_zero_torque_in_time_and_its_restart_resumes_without_a_spike(
    ros_context, node_process, use_sim_time
):
    """SIGKILL the arm mid-run: zero torque within the timeout and a period; restart: no spike.

    With ``use_sim_time`` the arm's /clock dies with it: the watchdog runs on the steady clock,
    so the loss is seen all the same (the issue: never detected, 7.8e5 N m on the restart).
    """
    watcher = Watcher(ros_context)
    controller = node_process(
        'ftde_control',
        'controller',
        *_controller_parameters(use_sim_time),
        *REALTIME,
    )
    arm = None
    try:
        phases = []
        for phase in ('first start', 'restart'):
            arm = node_process(
                'ftde_sim',
                'arm_sim',
                *ARM_PARAMETERS,
                *REALTIME,
            )
            started = time.monotonic()
            log_at_start = len(controller.log)
            stops_at_start = controller.log.count('safe stop:')
            assert watcher.spin(60.0, lambda: _commanding(watcher, started)), (
                f'{phase}: no command\n{controller.log}\n{arm.log}'
            )
            # the blend (0.5 s) and the law's convergence, then until it tracks: a restarted
            # arm's command reader is often matched after its states have reached the
            # controller (discovery), and the effort check stops each start until the
            # commands arrive (up to 9 starts in a row in benchmarks/restart_soak.py)
            watcher.spin(2.5)
            watcher.spin(
                TRACK_WITHIN_S - 2.5,
                # on the last 2 s that came, every 0.1 s (a check at every message would take
                # this process a core)
                lambda: _tracking(_samples_since(watcher, max(started, time.monotonic() - 2.0))),
                check_every=0.1,
            )
            # the last 0.5 s of the controller's samples, and its torques from the first nonzero
            # one on, by its own stamps (~/state): by the test's arrival times, a stall of the
            # test's process beside a busy machine's load left none in the window, and the
            # arm's ground truth reached this process too late for the window once in 20
            # restarts (the start was then judged on nothing)
            samples = _samples_since(watcher, started)
            errors = _last_errors(watcher, started)
            assert errors, f'{phase}: no controller state came\n{controller.log}'
            tracked = _tracking(samples)
            commanding_from = min((t for t, _e, tau in samples if np.any(tau)), default=math.inf)
            window = [(t, tau) for t, _e, tau in samples if t >= commanding_from]
            start = [(t, tau) for t, tau in window if t - commanding_from <= START_WINDOW_S]
            assert start, f'{phase}: no nonzero torque in the controller states\n{controller.log}'
            # a start whose first commands did not reach the arm: the effort check stops it
            unapplied = controller.log[log_at_start:].count('the arm does not apply the commands')
            renewals = controller.log[log_at_start:].count('new DDS writer')
            losses_before_kill = len(_feedback_losses(controller.log))
            stops_before_kill = controller.log.count('safe stop:')
            phases.append(
                {
                    'peak': _peak(window),
                    'start': _peak(start),
                    'errors': errors,
                    'unapplied': unapplied,
                    'renewals': renewals,
                    'tracked_after': time.monotonic() - started,
                    'tracked': tracked,
                    # a safe stop before the kill: a starting arm_sim beside two CPU hogs
                    # stalled past the feedback timeout, or its command reader was matched
                    # after its states had reached the controller (two discovery matches,
                    # one per side) and the effort check found the first commands unapplied.
                    # The arm falls for the hold time, and the resume catches it from where
                    # it fell, which takes what it takes (up to the limits)
                    'stopped': stops_before_kill > stops_at_start,
                }
            )
            arm.stop(signal.SIGKILL)
            # the controller's zeros after its last torque: those of the stop for the lost
            # feedback, or, when the effort check had stopped a start just before the kill and
            # the kill came in that stop's hold, those of that stop
            # (how soon they were sent is judged below, on the controller's own clock; beside
            # make test's parallel files a watcher once had none 5 s after the kill, the
            # controller's log saying they were sent 0.11 s after it)
            assert watcher.spin(
                FEEDBACK_TIMEOUT_S + 15.0, lambda: _zeros_after_last_torque(watcher.commands)
            ), f'{phase}: no zero torque after the arm died\n{controller.log}'
            watcher.spin(0.8)  # the stop's hold (0.3 s), then silence
            # what was in flight at the kill arrives first, then the stop's zeros: those after
            # the last torque. (Not from the first zero after the kill: a start that the effort
            # check stopped just before it put its hold's zeros, then the next start's torques,
            # first.)
            commands = watcher.commands
            last_torque = max(i for i, (_, c) in enumerate(commands) if any(c))
            last_answer = commands[last_torque][0]
            stop_zeros = commands[last_torque + 1 :]
            assert stop_zeros, f'{phase}: torque after the stop\n{commands[-5:]}\n{controller.log}'
            # the controller sends the zero when it finds no accepted state for the feedback
            # timeout: how long it had waited is in its ERROR, on the clock it published by
            # (the promise: the timeout and a period); as the watcher received them, the zero
            # follows the last torque within that and the delivery to a loaded observer
            deadline = time.monotonic() + 10.0  # its ERROR may reach the log file late
            while len(_feedback_losses(controller.log)) <= losses_before_kill:
                if time.monotonic() > deadline:
                    break
                watcher.spin(0.05)
            log = controller.log
            waited = _feedback_losses(log)
            if len(waited) > losses_before_kill:
                after_stop = log[log.rindex('feedback lost') :]
                assert waited[-1] <= FEEDBACK_TIMEOUT_S + 1.0 / ARM_RATE_HZ + SCHEDULING_SLACK_S, (
                    phase,
                    waited,
                )
            else:  # no loss to find: the law was stopped already, and the kill came in the hold
                assert 'safe stop:' in log[log_at_start:], log
                after_stop = log[log.rindex('safe stop:') :]
            # and no start after the kill's stop: nothing it still received resumed the law
            assert 'resumed' not in after_stop, after_stop
            gap = stop_zeros[0][0] - last_answer
            assert gap <= FEEDBACK_TIMEOUT_S + 1.0 / ARM_RATE_HZ + OBSERVER_DELIVERY_SLACK_S, (
                phase,
                gap,
            )
            held = stop_zeros[-1][0] - stop_zeros[0][0]
            zeros = len(stop_zeros)
            # stop_hold_time 0.3 s: the zeros are repeated at every tick, at least at every
            # 10 ms watchdog tick (30 in 0.3 s on a quiet machine), and stop by the hold's end.
            # How long the watcher saw them for is no lower bound: beside two CPU hogs this
            # process once received the first zeros 0.15 s late, and once all of them in one
            # burst. Nor is 30: a stalled controller skips the watchdog ticks it missed (rclpy's
            # timers do not burst), and beside make test-under-load's load the watcher got 26 (with
            # use_sim_time, the watchdog alone sends them). Repeated through the hold is the
            # promise: at least half the ticks. That they stop by the hold's end is judged on
            # what the controller sent, at most one zero a tick and one a watchdog tick: the span
            # over which a loaded watcher received them is delivery (under make test's parallel
            # files, 0.71 s for a 0.3 s hold), bounded as the gap above is
            assert zeros >= 15, (phase, zeros)
            ticks_per_s = CONTROLLER_RATE_HZ + 1.0 / WATCHDOG_PERIOD
            assert zeros <= (0.3 + SCHEDULING_SLACK_S) * ticks_per_s, (phase, zeros)
            assert held <= 0.3 + OBSERVER_DELIVERY_SLACK_S, (phase, held)
            print(
                f'{phase}: zero {gap * 1e3:.1f} ms after the last torque, held {held:.3f} s '
                f'({zeros} zeros)'
            )
            silent_from = time.monotonic()
            watcher.spin(0.3)
            assert not watcher.commands_since(silent_from), 'commands after the hold time'
        first, restart = phases
        print(
            f'peak torque commanded: first start {first["peak"]:.1f} ({first["start"]:.1f} in its '
            f'first {START_WINDOW_S:g} s), restart {restart["peak"]:.1f} ({restart["start"]:.1f}) '
            'N m'
        )
        log = controller.log
        # one per kill; beside two CPU hogs a starting arm_sim once stalled 0.11 s as well
        assert log.count('feedback lost') >= 2, log
        assert controller.stop(timeout=20.0, strict=True) == 0, log
        assert 'Traceback' not in controller.log
        worst = [max(float(np.max(np.abs(e))) for e in phase['errors']) for phase in phases]
        assert 'callback failed' not in log, log
        assert first['tracked'] and worst[0] < TRACKING_RAD, (
            f'tracking within {TRACK_WITHIN_S:g} s',
            worst,
        )
        # the restart starts from the arm's pose (blended reference, estimators reset): the
        # torque rises as at the first start, with no spike (a spike comes at once: the issue's
        # 7.8e5 N m). Each phase's peak over its 2.5 s depends on where on the sine they fall
        # (the reference clock runs on through the stop): 429 to 1215 N m applied beside two
        # CPU hogs, so the start windows are compared (the blend asks more where the sine moves
        # faster: 245 to 585 N m were seen). A stall of the controller's process past the
        # feedback timeout right after the resume once took the arm 0.67 rad off under the
        # held torque, and the law's step across the gap to the limits: such a state now stops
        # the law (runtime), and the stop is one of those allowed below
        # (the restarted arm once got the commands late or never, in about 1 restart in 8: the
        # test's own checks had rescanned every message so far at each event, and that took a
        # core from the processes under test; see commands_since.) In 1 restart of 64 beside
        # two CPU hogs the restarted arm never received a command, start after start, from a
        # writer DDS reported matched with it: a start the arm applies nothing of now puts the
        # commands on a new writer (the 1st, 4th, 16th, ... in a row; its "new DDS writer"
        # warning)
        restart_figures = (
            f'the restart commanded {restart["start"]:.0f} N m in its first {START_WINDOW_S:g} s '
            f'(the first start {first["start"]:.0f}), peak {restart["peak"]:.0f}, error '
            f'{worst[1]:.3f} rad {restart["tracked_after"]:.1f} s after the arm started, '
            f'stopped before the kill: {restart["stopped"]}, starts found unapplied: '
            f'{restart["unapplied"]}, command writers renewed: {restart["renewals"]}'
        )
        print(restart_figures)
        assert restart['tracked'] and worst[1] < TRACKING_RAD, restart_figures
        if restart['stopped']:  # the stop was for one of the two reasons above, and announced
            stops = re.findall(r'safe stop: ([^:]+):', log)
            assert set(stops) <= {'feedback lost', 'the arm does not apply the commands'}, log
        else:  # (its peak over the 2.5 s is no test: a loaded machine's stall of the loop
            # mid-way once took a restart that had started and tracked well to the limit)
            assert not restart['unapplied'], log
            assert restart['start'] <= 2.5 * first['start'] + 100.0, restart_figures
    finally:
        if arm is not None:
            arm.stop(signal.SIGKILL)
        controller.stop(signal.SIGKILL)
        watcher.close()


#: a flood publisher: ``kind`` (state or command), rate in Hz, seconds. It cycles through
#: messages a driver or a buggy node could send, most of them bad, and prints what it sent.
FLOOD = r"""
import math, sys, time
import rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from ftde_msgs_py.conversions import seconds_to_time
from ftde_msgs_py.qos import FEEDBACK_QOS
from ftde_msgs_py.topics import EFFORT_COMMANDS, JOINT_STATES

kind, rate, seconds = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
FLOOD_MARK = int(sys.argv[4])
rclpy.init()
node = Node('flood_' + kind)
nan = math.nan


def state(names, position, stamp):
    msg = JointState(name=names, position=position, velocity=[0.0] * len(position))
    msg.header.stamp = seconds_to_time(stamp)
    msg.header.frame_id = 'flood'
    return msg


if kind == 'state':
    publisher = node.create_publisher(JointState, JOINT_STATES, FEEDBACK_QOS)
    messages = [
        state(['joint1', 'joint2'], [nan, 0.2], 1.0),
        state(['joint1', 'joint1'], [0.2, 0.2], 1.0),
        state(['joint1'], [0.2], 1.0),
        state(['joint1', 'joint2'], [0.2, 0.2], 1e9),
        state(['joint1', 'joint2'], [0.2, 0.2], 0.0),
        state(['joint1', 'joint2'], [50.0, -50.0], 2.0),
        state([], [], 3.0),
    ]
else:
    publisher = node.create_publisher(Float64MultiArray, EFFORT_COMMANDS, FEEDBACK_QOS)
    messages = [
        Float64MultiArray(data=data)
        for data in ([0.0, 0.0], [nan, 0.0], [1e12, 0.0], [1.0, 2.0, 3.0], [], [5.0, -5.0])
    ]
    for message in messages:
        message.layout.data_offset = FLOOD_MARK  # so that the test tells them from the controller's
deadline = time.monotonic() + 20.0
while publisher.get_subscription_count() < 1 and time.monotonic() < deadline:
    time.sleep(0.01)
print('flooding', flush=True)
sent, start = 0, time.monotonic()
while (elapsed := time.monotonic() - start) < seconds:
    # a slower publisher than the rate catches up until the end, not past it (a 30 s flood
    # beside make test's load once ran over by more than 30 s)
    while sent < rate * elapsed and time.monotonic() - start < seconds:
        publisher.publish(messages[sent % len(messages)])
        sent += 1
    time.sleep(0.001)
print(f'sent {sent} in {time.monotonic() - start:.3f} s', flush=True)
node.destroy_node()
rclpy.shutdown()
"""
FLOOD_RATE_HZ = 20_000.0
#: the flood's commands carry this ``layout.data_offset`` (the controller's carry 0)
FLOOD_MARK = 7
FLOOD_S = 30.0


def test_floods_on_the_state_and_command_topics_crash_nothing_and_memory_stays_bounded(
    ros_context, node_process, tmp_path
):
    """20 kHz of mostly bad states into the controller and commands into the arm, for 30 s."""
    watcher = Watcher(ros_context, commands=False)
    arm_times = []  # (steady time, the arm's simulated time) from its ground truth
    watcher.node.create_subscription(
        Float64MultiArray,
        GROUND_TRUTH_RESOLVED,
        lambda msg: arm_times.append((time.monotonic(), msg.data[0])),
        CONTROLLER_STATE_QOS,
    )
    controller = node_process(
        'ftde_control',
        'controller',
        *_controller_parameters(False),
    )
    arm = node_process('ftde_sim', 'arm_sim', *ARM_PARAMETERS)
    logs = {kind: tmp_path / f'flood_{kind}.log' for kind in ('state', 'command')}
    floods = []

    def commanding_since(t):
        return any(s >= t for s, _ in watcher.torques)

    try:
        assert watcher.spin(60.0, lambda: commanding_since(0.0)), controller.log
        watcher.spin(1.0)
        floods = [
            node_process.command(
                [
                    sys.executable,
                    '-c',
                    FLOOD,
                    kind,
                    str(FLOOD_RATE_HZ),
                    str(FLOOD_S),
                    str(FLOOD_MARK),
                ],
                name=f'flood_{kind}',
                log=log,
            )
            for kind, log in logs.items()
        ]
        assert watcher.spin(
            30.0, lambda: all('flooding' in log.read_text() for log in logs.values())
        )
        flood_start = time.monotonic()
        rss = {'controller': [], 'arm': []}
        while time.monotonic() - flood_start < FLOOD_S:
            watcher.spin(1.0)
            for name, node in (('controller', controller), ('arm', arm)):
                assert node.running(), f'{name} exited under the flood:\n{node.log}'
                rss[name].append(node.rss_kib())
        for flood in floods:
            flood.wait(30)
        rates = [
            int(log.read_text().split('sent ')[1].split()[0]) / FLOOD_S for log in logs.values()
        ]
        # the arm kept its own clock: its simulated time advanced with the wall clock
        during = [(s, t) for s, t in arm_times if flood_start + 1.0 <= s <= flood_start + FLOOD_S]
        assert len(during) >= 2, (len(arm_times), flood_start, arm.log[-2000:])
        realtime_share = (during[-1][1] - during[0][1]) / (during[-1][0] - during[0][0])
        recovered = time.monotonic()
        # good data again: the controller commands the arm again (from a resumed safe stop)
        assert watcher.spin(20.0, lambda: commanding_since(recovered)), controller.log
        torques = np.array([torque for _, torque in watcher.torques])
        print(
            f'flood rates {rates} Hz, arm realtime share {realtime_share:.2f}; '
            f'{len(torques)} torques, max |tau| {np.abs(torques).max():.1f} N m; '
            f'RSS growth after 5 s (kB): '
            f'{ {name: sizes[-1] - sizes[4] for name, sizes in rss.items()} }'
        )
        # a flood it was: 20 kHz idle; beside make test's load (two CPU hogs, 3 more workers) the
        # publishers reached 2,287 and 2,926 a second. A flood is at least twice the
        # controller's rate (as ftde bench counts one): more than its ticks can take one by one
        assert min(rates) >= 2 * CONTROLLER_RATE_HZ, rates
        # the arm shares 2 cores with both floods and the controller here: 0.39-0.45 on an
        # otherwise idle machine, 1.0 with the command flood alone. Before it kept only the
        # commands' bytes (decoding them all on arrival), it ran at 0.01-0.03 under both floods.
        # Beside make test's load (two CPU hogs, the other test files on 3 more workers) 0.0998
        # was seen: the bound, 0.05, still tells that regression apart
        assert realtime_share >= 0.05, realtime_share
        assert np.isfinite(torques).all() and np.abs(torques).max() <= EFFORT_LIMIT
        for name, sizes in rss.items():
            # past the first seconds (allocator warm-up), no growth with the messages
            assert sizes[-1] - sizes[4] <= 16 * 1024, (name, sizes)
        assert controller.stop(timeout=20.0, strict=True) == 0
        assert arm.stop(timeout=20.0, strict=True) == 0
        for node in (controller, arm):
            assert 'Traceback' not in node.log, node.log
    finally:
        for flood in floods:
            flood.kill()
        arm.stop(signal.SIGKILL)
        controller.stop(signal.SIGKILL)
        watcher.close()


#: a Fast DDS profile: participants announce a 300 s lease (how long a silent one stays matched)
LONG_LEASE_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="long_lease" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>300</sec></leaseDuration>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
"""


def test_sigint_to_a_lockstep_arm_held_up_by_a_stopped_recorder_exits_0(
    ros_context, node_process, tmp_path
):
    """The arm waits in a publish for a recorder that takes nothing; SIGINT ends it cleanly.

    The arm takes SIGINT as a request now, between callbacks: rclpy's own handler shut the
    context down under whatever callback ran (once after the flood test: a publish raised,
    exit 1). That race is not reproduced here; what is, is that the request also ends a
    publish that waits for a stalled reader, which no longer sees its context shut down.
    """
    # the stopped recorder's participant stays matched for 5 min, not Fast DDS's default 20 s:
    # beside make test's load the arm took longer than 20 s to fill the 5000 samples, and then
    # dropped the reader instead of waiting for it (69,262 steps, no wait)
    profile = tmp_path / 'long_lease.xml'
    profile.write_text(LONG_LEASE_PROFILE)
    recorder = node_process(
        'ftde_control',
        'recorder',
        f'output:={tmp_path / "bag"}',
        f'topics:=["{JOINT_STATES}", "{GROUND_TRUTH_RESOLVED}", "{CLOCK}"]',
        env={**os.environ, 'FASTRTPS_DEFAULT_PROFILES_FILE': str(profile)},
    )
    node = rclpy.node.Node('responder', context=ros_context)
    commands = node.create_publisher(Float64MultiArray, EFFORT_COMMANDS, COMMAND_QOS)
    answered = []

    def answer(_msg: JointState) -> None:  # the lockstep arm steps once per command
        commands.publish(Float64MultiArray(data=[0.0, 0.0]))
        answered.append(time.monotonic())

    node.create_subscription(JointState, JOINT_STATES, answer, FEEDBACK_QOS)
    executor = EventsExecutor(context=ros_context)
    executor.add_node(node)

    def spin_until(condition, seconds: float) -> bool:
        deadline = time.monotonic() + seconds
        while not condition() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
        return condition()

    # it starts once it has matched both readers of /joint_states (this test's and the
    # recorder's), and the recorder's of its ground truth and /clock
    arm = node_process(
        'ftde_sim',
        'arm_sim',
        'backend:=analytic',
        'mode:=lockstep',
        'disturbance:=false',
        'wait_for_subscribers:=2',
    )
    try:
        assert spin_until(lambda: len(answered) >= 200, 60.0), (recorder.log, arm.log)
        recorder.send_signal(signal.SIGSTOP)  # it acknowledges nothing from here on
        # the KEEP_ALL history fills (5000 samples), and the arm's publish waits for the recorder
        assert spin_until(lambda: 'to catch up' in arm.log, 120.0), (len(answered), arm.log)
        # at once, not when DDS gives the stopped reader up (its lease, 20 s by default)
        assert arm.stop(signal.SIGINT, timeout=10.0, strict=True) == 0, arm.log
        assert 'Traceback' not in arm.log, arm.log
    finally:
        arm.stop(signal.SIGKILL)
        # SIGINT, not SIGKILL: stopped, it may hold the mutex of a Fast DDS shared-memory port,
        # and killed so it leaves it locked: every participant created after it on this machine
        # then hung (seen: all of a make test run's later nodes, in rclpy's Node())
        recorder.send_signal(signal.SIGCONT)
        recorder.stop(timeout=20.0, strict=True)
        node.destroy_node()
