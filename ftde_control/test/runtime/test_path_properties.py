# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Properties of the whole message path: ControllerRuntime fed any sequence of inputs."""

import math
from dataclasses import dataclass
from typing import Any, List, Optional

import numpy as np
from arms import DT, T0, Arm, change, make
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ftde_control.runtime import REJECT_REASONS, Phase
from ftde_control.runtime.trajectory_goal import (
    GoalRejected,
    GoalTrajectory,
    Tolerances,
    action_settings_from,
    plan_goal,
)

# -- properties --------------------------------------------------------------------------------
LIMITS = np.array([30.0, 20.0])
finite = st.floats(-3.0, 3.0, allow_nan=False)
weird = st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -0.0])
event = st.one_of(
    st.tuples(st.just('good'), st.integers(1, 30)),
    st.tuples(st.just('tick'), st.integers(1, 5)),
    st.tuples(st.just('gap'), st.floats(0.0, 0.5)),
    st.tuples(
        st.just('bad'),
        st.fixed_dictionaries(
            {
                'names': st.lists(st.sampled_from(['joint1', 'joint2', 'x', '']), max_size=4),
                'positions': st.lists(st.one_of(finite, weird), max_size=4),
                'velocities': st.lists(st.one_of(finite, weird), max_size=4),
                'stamp': st.one_of(
                    st.just(0.0), st.sampled_from([math.nan, -1.0, 1e12]), st.floats(-1.0, 1.0)
                ),
                'relative': st.booleans(),
            }
        ),
    ),
    st.tuples(st.just('clock_back'), st.floats(0.1, 100.0)),
    st.tuples(
        st.just('params'),
        st.fixed_dictionaries(
            {
                'law': st.sampled_from(['tdc', 'ft_tde', 'ft_tde_ob', 'fidc']),
                'reference.type': st.sampled_from(['hold', 'sine', 'multisine', 'topic']),
                'tdc.kp': st.lists(st.floats(1.0, 500.0), min_size=1, max_size=1),
                'max_torque_rate': st.sampled_from([None, [1000.0], [5e4, 1e4]]),
            }
        ),
    ),
    st.tuples(st.just('lifecycle'), st.sampled_from(['deactivate', 'activate'])),
    # FollowJointTrajectory goals (any, valid or not), their cancel, and their verdicts
    st.tuples(
        st.just('goal'),
        st.fixed_dictionaries(
            {
                'names': st.sampled_from([['joint1', 'joint2'], ['joint2'], ['joint1', 'x']]),
                'times': st.lists(st.floats(0.0, 0.5), min_size=1, max_size=3),
                'positions': st.lists(st.one_of(finite, weird), min_size=2, max_size=2),
                'path': st.sampled_from([0.0, 0.01, 0.5]),
            }
        ),
    ),
    st.tuples(st.just('cancel'), st.none()),
)
GOALS = action_settings_from({'action.allow_partial_joints_goal': True}, 2)


def follow(runtime, goal, t):
    """Hand ``goal`` (the strategy's) to the runtime as the action server would."""
    m = len(goal['names'])
    trajectory = GoalTrajectory(
        goal['names'],
        0.0,
        goal['times'],
        [goal['positions'][:m]] * len(goal['times']),
        [[] for _ in goal['times']],
        [[] for _ in goal['times']],
    )
    try:
        planned = plan_goal(trajectory, ('joint1', 'joint2'), GOALS, t)
    except GoalRejected:
        return
    tolerances = Tolerances.defaults(GOALS)
    tolerances.path[:, 0] = goal['path']
    runtime.follow_goal(planned, tolerances)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(event, max_size=25), st.booleans())
def test_any_sequence_of_inputs_keeps_torques_bounded_stops_zero_and_recovers(events, earlier):
    values = {'effort_limits': LIMITS.tolist(), 'stop_hold_time': 0.02, 'start_blend_time': 0.05}
    runtime = make(**values)
    arm = Arm()
    now = 0.0
    active = True
    published = []

    def call(outputs, was_running):
        published.extend(outputs)
        for output in outputs:
            assert np.all(np.isfinite(output.torque)) and output.torque.shape == (2,)
            assert np.all(np.abs(output.torque) <= LIMITS), output.torque
        if was_running and runtime.phase != Phase.RUNNING:  # a stop: its zero goes out at once
            assert outputs and outputs[0].stop and np.all(outputs[0].torque == 0.0)
        for output in outputs:
            arm.torque = np.clip(output.torque, -LIMITS, LIMITS)

    for kind, arg in events:
        running = runtime.phase == Phase.RUNNING
        if kind == 'good':
            for _ in range(arg):
                arm.step()
                now += DT
                running = runtime.phase == Phase.RUNNING
                call(runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now), running)
                running = runtime.phase == Phase.RUNNING
                call(runtime.on_tick(now), running)
        elif kind == 'tick':
            for _ in range(arg):
                now += DT
                running = runtime.phase == Phase.RUNNING
                call(runtime.on_tick(now), running)
        elif kind == 'gap':
            now += arg
            call(runtime.on_watchdog(now, 0.01), running)
        elif kind == 'bad':
            stamp = arm.t + arg['stamp'] if arg['relative'] else arg['stamp']
            out = runtime.on_joint_state(
                stamp, arg['names'], arg['positions'], arg['velocities'], [], arm.t, now
            )
            call(out, running)
        elif kind == 'clock_back':
            arm.t -= arg
        elif kind == 'params':
            params = {k: v for k, v in arg.items() if v is not None}
            change(runtime, **{**values, **params})
            values = {**values, **params}
            call([], running)
        elif kind == 'lifecycle':
            if arg == 'deactivate' and active:
                call(runtime.deactivate(now), running)
                active = False
            elif arg == 'activate' and not active:
                runtime.activate(now)
                active = True
        elif kind == 'goal':
            follow(runtime, arg, arm.t)
        elif kind == 'cancel':
            runtime.cancel_goal()
        runtime.take_goal_verdict()
        assert runtime.status()[2]  # always reportable
    # good data again: the controller commands again, after the hold and the blend
    if not active:
        runtime.activate(now)
    arm = Arm(q=arm.q if np.all(np.isfinite(arm.q)) and np.abs(arm.q).max() < 3 else (0.1, 0.1))
    # a fresh timeline, as after a driver restart: ahead of everything sent so far, or (its
    # clock reset) behind all of it
    arm.t = T0 - 5.0 if earlier else max(arm.t, T0) + 10.0
    before = runtime.counts.commands_sent
    for _ in range(300):
        arm.step()
        now += DT
        running = runtime.phase == Phase.RUNNING
        call(runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now), running)
        running = runtime.phase == Phase.RUNNING
        call(runtime.on_tick(now), running)
    assert runtime.phase == Phase.RUNNING, runtime.status()
    assert runtime.counts.commands_sent > before + 200
    assert set(dict(runtime.status()[2])) >= {f'rejected: {r}' for r in REJECT_REASONS}


# -- more properties, over any sequence of inputs ----------------------------------------------
#: besides those above: the arm's last state sent again (a heartbeat), one of its states stamped
#: before its last (late, out of a queue), and one delivered long after its stamp (stale); each
#: followed by a tick of the control timer, or not
path_event = st.one_of(
    event,
    st.tuples(st.just('resend'), st.tuples(st.none(), st.booleans())),
    st.tuples(st.just('late'), st.tuples(st.floats(1e-4, 0.05), st.booleans())),
    st.tuples(st.just('stale'), st.tuples(st.floats(0.0, 0.3), st.booleans())),
)
#: max_torque_rate to start with (N m/s): tight (a 20 N m limit is 0.4 s away), loose
rates = st.sampled_from([[200.0, 50.0], [1000.0], [5e4, 1e4]])
HOLD = 0.02  # stop_hold_time, s


@dataclass
class Call:
    """One call of the runtime by :class:`Path`, and what it returned."""

    now: float  # the steady clock, s
    phase: Phase  # before the call
    outputs: List[Any]
    stops: int  # stops and deactivations it made (0 or 1)
    rate: Optional[np.ndarray]  # max_torque_rate in force for it, N m/s
    activated: bool = False  # an activation (no outputs)


class Path:
    """The test arm and a runtime, driven by the events above; every call is in :attr:`calls`."""

    def __init__(self, **values):
        self.values = {
            'effort_limits': LIMITS.tolist(),
            'stop_hold_time': HOLD,
            'start_blend_time': 0.05,
            **values,
        }
        self.runtime = make(**self.values)
        self.arm, self.now, self.active = Arm(), 0.0, True
        self.calls: List[Call] = []

    def call(self, method, *args):
        runtime = self.runtime
        phase, stops = runtime.phase, runtime.counts.stops
        rate = runtime.supervision.max_torque_rate
        outputs = method(*args)
        self.calls.append(Call(self.now, phase, outputs, runtime.counts.stops - stops, rate))
        for output in outputs:
            self.arm.torque = np.clip(output.torque, -LIMITS, LIMITS)

    def send(self, stamp=None, now_ros=None):
        """Send the arm's state, stamped ``stamp`` (default: its time), at ``now_ros``."""
        arm = self.arm
        state = arm.state()
        stamp = arm.t if stamp is None else stamp
        now_ros = arm.t if now_ros is None else now_ros
        arrays = (state['names'], state['positions'], state['velocities'], state['efforts'])
        self.call(self.runtime.on_joint_state, stamp, *arrays, now_ros, self.now)

    def good(self, steps):
        for _ in range(steps):
            self.arm.step()
            self.now += DT
            self.send()
            self.call(self.runtime.on_tick, self.now)

    def play(self, events):
        runtime, arm = self.runtime, self.arm
        for kind, arg in events:
            if kind == 'good':
                self.good(arg)
            elif kind == 'tick':
                for _ in range(arg):
                    self.now += DT
                    self.call(runtime.on_tick, self.now)
            elif kind == 'gap':
                self.now += arg
                self.call(runtime.on_watchdog, self.now, 0.01)
            elif kind == 'bad':
                stamp = arm.t + arg['stamp'] if arg['relative'] else arg['stamp']
                state = (arg['names'], arg['positions'], arg['velocities'], [], arm.t, self.now)
                self.call(runtime.on_joint_state, stamp, *state)
            elif kind == 'clock_back':
                arm.t -= arg
            elif kind == 'params':
                params = {k: v for k, v in arg.items() if v is not None}
                self.values = {**self.values, **params}
                change(runtime, **self.values)
            elif kind == 'lifecycle':
                if arg == 'deactivate' and self.active:
                    self.call(runtime.deactivate, self.now)
                    self.active = False
                elif arg == 'activate' and not self.active:
                    self.activate()
            elif kind in ('resend', 'late', 'stale'):
                value, tick = arg
                if kind == 'resend':
                    self.send()
                elif kind == 'late':
                    self.send(stamp=arm.t - value)
                else:
                    self.now += value  # in a queue for ``value`` s: the receiver's clocks ran on
                    self.send(now_ros=arm.t + value)
                if tick:
                    self.call(runtime.on_tick, self.now)

    def activate(self):
        self.calls.append(Call(self.now, self.runtime.phase, [], 0, None, activated=True))
        self.runtime.activate(self.now)
        self.active = True

    def recover(self):
        """Send good states for 0.3 s from a fresh timeline; return how many were commanded."""
        if not self.active:
            self.activate()
        q = self.arm.q
        self.arm = Arm(q=q if np.all(np.isfinite(q)) and np.abs(q).max() < 3 else (0.1, 0.1))
        self.arm.t = max(self.arm.t, T0) + 10.0
        before = self.runtime.counts.commands_sent
        self.good(300)
        assert self.runtime.phase == Phase.RUNNING, self.runtime.status()
        return self.runtime.counts.commands_sent - before

    def commands(self):
        """Yield (call, the command before it since the last start or None, command)."""
        previous = None
        for call in self.calls:
            for output in call.outputs:
                if output.stop:  # the limiter and the law start afresh: a start comes next
                    previous = None
                    continue
                yield call, previous, output
                previous = output


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(path_event, max_size=25), rates)
def test_every_command_keeps_to_the_rate_limit_from_the_torque_sent_before_it(events, rate):
    path = Path(max_torque_rate=rate)
    path.play(events)
    assert path.recover() > 200
    period = 1.0 / path.runtime.config.rate_hz
    checked = 0
    for call, previous, command in path.commands():
        if call.rate is None:  # a runtime change took the rate limit away
            continue
        if previous is None:  # a start: from the zero torque in force, over one period
            last, dt = np.zeros(2), period
        else:
            last = previous.torque
            dt = command.stamp - previous.stamp if command.stamp > previous.stamp else period
        step = np.abs(command.torque - last)
        assert np.all(step <= call.rate * dt * (1.0 + 1e-9) + 1e-12), (step, call.rate, dt)
        checked += 1
    assert checked > 200


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(path_event, max_size=25))
def test_after_a_stop_only_zero_torque_goes_out_until_the_hold_ends_or_an_activation(events):
    path = Path()
    path.play(events)
    path.recover()
    hold_until = -math.inf
    for call in path.calls:
        if call.activated:  # an activation ends a deactivation's hold at once
            hold_until = -math.inf
        if call.stops:  # a stop or a deactivation: its zero at once, first
            first = call.outputs[0]
            assert first.stop and np.all(first.torque == 0.0), call
            hold_until = call.now + HOLD
        for output in call.outputs:
            assert not output.stop or np.all(output.torque == 0.0), output
            if not output.stop:
                assert call.now >= hold_until, call  # no command within a hold
                assert call.phase != Phase.INACTIVE, call  # nor before an activation


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(path_event, max_size=25))
def test_no_refused_sample_reaches_the_law_and_none_reaches_it_twice(events):
    path = Path()
    runtime = path.runtime
    accepted, used, wrong = {}, set(), []
    judge, step, start = runtime.intake.judge, runtime.mixer.step, runtime.mixer.start

    def judged(*args, **kwargs):
        sample = judge(*args, **kwargs)
        if sample is not None:
            accepted[id(sample.q)] = sample  # kept alive: no id is reused
        return sample

    # the runtime takes any exception of the law for a law error (a stop): so what reaches the
    # law is noted here, and judged after the run
    def reaches_the_law(what, t, q, dq=None):
        sample = accepted.get(id(q))  # the accepted sample whose own array this is
        if sample is None or sample.q is not q or sample.stamp != t:
            wrong.append((what, 'not an accepted sample', t, q))
        elif what == 'step' and (dq is not sample.dq or id(sample) in used):
            wrong.append((what, 'stepped on twice, or with other velocities', t, q))
        elif not (np.all(np.isfinite(q)) and (dq is None or np.all(np.isfinite(dq)))):
            wrong.append((what, 'not finite', t, q))
        if what == 'step':
            used.add(id(sample))

    def stepped(t, tau, q, dq, references, applied, last_sent):
        reaches_the_law('step', t, q, dq)
        return step(t, tau, q, dq, references, applied, last_sent)

    def started(t, q, velocity):
        reaches_the_law('start', t, q)
        return start(t, q, velocity)

    runtime.intake.judge, runtime.mixer.step, runtime.mixer.start = judged, stepped, started
    path.play(events)
    assert path.recover() > 200
    assert wrong == []
    commands = [o for call in path.calls for o in call.outputs if not o.stop]
    assert len(commands) == runtime.counts.commands_sent <= len(used)  # each counted, once
    assert runtime.counts.accepted == len(accepted)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(path_event, max_size=25), st.sampled_from([0.05, 0.2]))
def test_every_start_and_resume_commands_from_the_measured_pose(events, blend):
    path = Path(start_blend_time=blend)
    path.play(events)
    assert path.recover() > 200
    starts = 0
    for _, previous, command in path.commands():
        if previous is None:
            q = command.state['error'] + command.state['q_ref']
            scale = max(1.0, float(np.abs(q).max()))
            np.testing.assert_allclose(command.state['error'], 0.0, atol=1e-9 * scale)
            starts += 1
    logged = [
        text for _, text in path.runtime.events if ' started at ' in text or ' resumed at ' in text
    ]
    assert 1 <= starts <= len(logged)  # each start logged (one whose law fails sends nothing)
