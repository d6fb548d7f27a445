# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller's message path without ROS: checks, safe stops, resumes, blends, limits."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ftde_control.config import build_config, controller_schema
from ftde_control.core import ParameterError
from ftde_control.runtime import (
    ERROR,
    OK,
    REJECT_REASONS,
    WARN,
    ControllerRuntime,
    Phase,
    start_checks,
    supervision_from,
)

JOINTS = ('joint1', 'joint2')
DT = 1e-3
T0 = 1000.0  # stamps and the ROS clock, s (a wall clock would be ~1.7e9)
#: parameters for the test arm below (inertia 2 kg m^2: M-bar 1.5 keeps (A5), 0.25 < 1)
#: and ~/state with every command (state_decimation 1), which these tests read
ARM = {
    'effort_limits': [300.0, 300.0],
    'law': 'tdc',
    'inertia_bar': [1.5, 1.5],
    'state_decimation': 1,
}


def make(**values):
    """Return a configured runtime, activated at steady time 0."""
    values = {**ARM, **values}
    checked = controller_schema().validate(values)
    runtime = ControllerRuntime(build_config(checked), supervision_from(checked, 2))
    runtime.activate(0.0)
    return runtime


def change(runtime, **values):
    """Set runtime parameters, as the node does after validating them."""
    checked = controller_schema().validate({**ARM, **values})
    runtime.reconfigure(build_config(checked), supervision_from(checked, 2))


class Arm:
    """A unit-inertia double integrator per joint, with gravity-like load, stepped at 1 kHz."""

    def __init__(self, q=(0.3, -0.2)):
        self.q, self.dq, self.t = np.array(q, dtype=float), np.zeros(2), T0
        self.torque = np.zeros(2)

    def step(self):
        ddq = self.torque / 2.0 - np.array([3.0, 1.0])
        self.dq = self.dq + DT * ddq
        self.q = self.q + DT * self.dq
        self.t += DT

    def state(self):
        return dict(
            stamp=self.t,
            names=list(JOINTS),
            positions=self.q.tolist(),
            velocities=self.dq.tolist(),
            efforts=[],
        )


def feed(runtime, arm, steps, now, apply=True):
    """Run the loop: the arm publishes, the runtime commands; returns (outputs, steady now)."""
    outputs = []
    for _ in range(steps):
        arm.step()
        now += DT
        out = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now)
        out += runtime.on_tick(now)
        for output in out:
            if apply:
                arm.torque = output.torque
        outputs += out
    return outputs, now


def torques(outputs):
    return np.array([o.torque for o in outputs])


def test_a_bad_first_message_is_counted_and_the_next_good_one_starts_the_law():
    runtime = make()
    arm = Arm()
    assert runtime.on_joint_state(T0, ['joint1'], [0.1], [], [], T0, 0.0) == []  # missing
    assert runtime.on_joint_state(T0, list(JOINTS), [0.1, math.nan], [0, 0], [], T0, 0.0) == []
    twice = ['joint1', 'joint1', 'joint2']
    assert runtime.on_joint_state(T0, twice, [0, 0, 0], [0, 0, 0], [], T0, 0.0) == []
    assert runtime.on_joint_state(T0, list(JOINTS), [0.1, 0.2], [], [], T0, 0.0) == []  # no dq
    assert runtime.phase == Phase.WAITING
    level, message, _ = runtime.status()
    assert level == WARN and 'no velocity' in message
    outputs, _ = feed(runtime, arm, 5, 0.0)
    assert len(outputs) == 5 and not any(o.stop for o in outputs)
    counts = dict(runtime.status()[2])
    assert counts['rejected: missing joint'] == '1' and counts['rejected: not finite'] == '1'
    assert counts['rejected: no velocity'] == '1' and counts['rejected: duplicated joint'] == '1'
    assert counts['commands_sent'] == '5' and runtime.status()[:2] == (OK, 'tracking')


def test_hold_starts_at_the_measured_pose_without_a_torque_step():
    runtime = make(law='tdc')
    arm = Arm(q=(0.7, -0.4))
    outputs, _ = feed(runtime, arm, 3000, 0.0)
    first = outputs[0].state
    np.testing.assert_allclose(first['error'], 0.0, atol=1e-12)  # q_ref: the measured pose
    assert np.abs(first['dq_ref']).max() < 0.01  # the arm's velocity: nearly at rest
    assert np.abs(torques(outputs[:1])).max() < 1.0  # no error, no estimate yet: no kick
    assert np.abs(np.diff(torques(outputs), axis=0)).max() < 6.5  # TDE takes up the 6 N m load
    np.testing.assert_allclose(arm.q, [0.7, -0.4], atol=2e-3)  # held against the load


@pytest.mark.parametrize(
    'bad, reason',
    [
        (dict(stamp=0.0), 'stamp zero'),
        (dict(same_stamp=True, jump=1e-4), 'stamp repeated'),  # another state, same stamp
        (dict(stamp_shift=-0.5), 'stamp backwards'),
        (dict(stamp_shift=100.0), 'stamp in the future'),
        (dict(jump=1.0), 'position jump'),
        (dict(nan=True), 'not finite'),
        (dict(names=['joint2', 'joint2']), 'duplicated joint'),
        (dict(short=True), 'wrong length'),
    ],
)
def test_a_refused_sample_while_commanding_stops_safely_and_the_law_resumes(bad, reason):
    runtime = make(stop_hold_time=0.05, start_blend_time=0.2)
    arm = Arm()
    outputs, now = feed(runtime, arm, 200, 0.0)
    if not bad.get('same_stamp'):
        arm.step()
    state = arm.state()
    if 'stamp' in bad:
        state['stamp'] = bad['stamp']
    if bad.get('same_stamp'):
        state['stamp'] = arm.t
    state['stamp'] += bad.get('stamp_shift', 0.0)
    if 'jump' in bad:
        state['positions'] = (arm.q + bad['jump']).tolist()
    if bad.get('nan'):
        state['positions'] = [math.nan, 0.0]
    if 'names' in bad:
        state['names'] = bad['names']
    if bad.get('short'):
        state['positions'] = [0.1]
    stop = runtime.on_joint_state(**state, now_ros=arm.t, now=now)
    assert [o.stop for o in stop] == [True] and np.all(stop[0].torque == 0.0)
    level, message, values = runtime.status()
    assert level == ERROR and reason in message, message
    assert dict(values)[f'rejected: {reason}'] == '1'
    assert [text for level, text in runtime.take_events() if level == 'error'] == [
        f'safe stop: joint state refused ({runtime.intake.last_refusal}); zero torque sent, '
        'not commanding'
    ]
    arm.torque = np.zeros(2)
    during, now = feed(runtime, arm, 40, now)  # the hold: zero torque at every tick
    assert during and all(o.stop and np.all(o.torque == 0.0) for o in during)
    after, now = feed(runtime, arm, 400, now)
    commands = [o for o in after if not o.stop]
    assert commands and runtime.phase == Phase.RUNNING
    # resumed from the measured pose, without a torque spike
    np.testing.assert_allclose(commands[0].state['error'], 0.0, atol=1e-9)
    assert np.abs(commands[0].torque).max() < 5.0
    assert runtime.take_events().count(('error', '')) == 0


def test_a_resume_blends_from_the_pose_even_when_the_start_does_not():
    """``start_blend_time`` 0 (the paper's start) on a sine: the resume still blends.

    Found beside the loaded tests: a lockstep demo stalled past its feedback timeout and
    resumed unblended onto the sine that ran on through the stop (9.6e4 N m).
    """
    runtime = make(
        law='tdc',
        stop_hold_time=0.05,
        start_blend_time=0.0,
        change_blend_time=0.5,
        **{'reference.type': 'sine', 'reference.amplitude': [0.5, 0.5]},
    )
    arm = Arm(q=(0.0, 0.0))
    outputs, now = feed(runtime, arm, 5, 0.0)
    assert np.abs(outputs[0].state['error']).max() > 0.0  # unblended: the paper's start
    arm.torque = np.zeros(2)
    now += 0.5  # feedback lost: the stop; the arm coasts, the reference runs on
    stop = runtime.on_tick(now)
    assert stop and stop[0].stop
    arm.q, arm.dq, arm.t = np.array([0.4, -0.3]), np.zeros(2), arm.t + 0.5
    _, now = feed(runtime, arm, 60, now, apply=False)  # the hold
    outputs, now = feed(runtime, arm, 600, now)
    commands = [o for o in outputs if not o.stop]
    assert commands and runtime.phase == Phase.RUNNING
    # from the pose (the arm falls under its load through the hold: not exactly 0)
    np.testing.assert_allclose(commands[0].state['error'], 0.0, atol=1e-3)
    # unblended, the first command would act on the error to the sine
    assert np.abs(torques(commands[:50])).max() < 150.0
    # the blend ends on the sine: after 0.5 s the reference is the configured one
    late = commands[-1].state
    assert np.abs(late['q_ref'] - 0.5 * np.sin(2 * np.pi * (arm.t - T0 - DT))).max() < 1e-6, late


def test_a_start_far_from_the_reference_never_drives_the_arm_past_its_speed_bound():
    """A start 150 rad off the sine: the blend is stretched, and the arm follows it.

    Found by the flood test beside a loaded machine: flooded commands had spun the arm round
    to -152 rad; the resume blended onto the sine in 0.5 s, the law drove the arm at its limits
    past max_joint_speed, the gate refused its samples as position jumps, and the arm, at zero
    torque and without friction, spun on: the controller never commanded again.
    """
    runtime = make(
        law='tdc',
        max_joint_speed=100.0,
        **{'reference.type': 'sine', 'reference.amplitude': [0.5, 0.5]},
    )
    arm = Arm(q=(150.0, -0.2))
    outputs, now = feed(runtime, arm, 12000, 0.0)
    events = ' '.join(text for _, text in runtime.take_events())
    assert 'takes 5.62 s, not 2' in events, events
    assert not any(o.stop for o in outputs), events
    assert np.abs(np.array([o.state['dq_ref'] for o in outputs])).max() < 52.0
    assert runtime.phase == Phase.RUNNING and runtime.counts.rejected['position jump'] == 0
    late = outputs[-1].state  # on the sine, 12 s later
    assert np.abs(late['error']).max() < 0.01, late


def test_a_stray_sample_ahead_of_the_arm_in_a_stop_does_not_block_its_samples():
    """Another publisher's valid-looking sample, stamped ahead of the arm, during a stop's hold.

    Found by a flood over DDS: accepted during the hold, it had every later sample of the arm
    refused as "stamp backwards", and the controller never resumed once the flood ended.
    """
    runtime = make(stop_hold_time=0.05, start_blend_time=0.2)
    arm = Arm()
    _, now = feed(runtime, arm, 100, 0.0)
    jump = runtime.on_joint_state(arm.t + 1e-3, list(JOINTS), [2, 2], [0, 0], [], arm.t, now)
    assert jump[0].stop and runtime.phase == Phase.STOPPED
    arm.torque = np.zeros(2)
    _, now = feed(runtime, arm, 10, now)
    assert runtime.holding(now)
    # ahead of the arm's clock, not of the receiver's (now_ros): accepted, not commanded
    stray = dict(names=list(JOINTS), positions=[0.0, 0.0], velocities=[0, 0], efforts=[])
    assert runtime.on_joint_state(arm.t + 50.0, **stray, now_ros=arm.t + 60.0, now=now) == []
    refused = runtime.counts.rejected['stamp backwards']
    outputs, now = feed(runtime, arm, 300, now)
    assert runtime.counts.rejected['stamp backwards'] == refused + 1  # the arm's first, only
    commands = [o for o in outputs if not o.stop]
    assert runtime.phase == Phase.RUNNING and len(commands) >= 200, runtime.status()
    # started from the arm's pose, not from the stray sample's
    np.testing.assert_allclose(commands[0].state['error'], 0.0, atol=1e-9)
    np.testing.assert_allclose(commands[0].state['q_ref'], arm.q, atol=0.05)


def test_the_start_velocity_is_a_line_through_the_last_samples_or_none():
    """Fitted over the last samples, so that one stray sample cannot make it up.

    Found in review: from the last two samples, a stray one within the speed bound gave a
    position-only law a start velocity of 56 rad/s, and a torque step to the limits.
    """
    runtime = make(law='ft_tde_ob')
    runtime.deactivate(0.0)  # samples are judged, nothing is commanded

    def send(t, q):
        runtime.on_joint_state(T0 + t, list(JOINTS), list(q), [], [], T0 + t, t)
        return runtime.intake.newest

    velocity = np.array([0.3, -0.2])
    for k in range(2):
        newest = send(k * DT, [0.1, 0.2] + velocity * k * DT)
    assert runtime.intake.start_velocity(newest) is None  # two samples are not enough
    for k in range(2, 6):
        newest = send(k * DT, [0.1, 0.2] + velocity * k * DT)
    np.testing.assert_allclose(runtime.intake.start_velocity(newest), velocity, rtol=1e-6)
    # a stray 0.03 rad off, within max_joint_speed (100 rad/s: 0.05 rad in 0.5 ms), then the arm
    stray = send(5.5 * DT, [0.13, 0.17] + velocity * 5.5 * DT)
    assert stray.stamp == T0 + 5.5 * DT  # accepted
    newest = send(6 * DT, [0.1, 0.2] + velocity * 6 * DT)
    assert runtime.intake.start_velocity(newest) is None  # not on a line: the arm taken at rest
    for k in range(7, 12):  # once the stray has left the window
        newest = send(k * DT, [0.1, 0.2] + velocity * k * DT)
    np.testing.assert_allclose(runtime.intake.start_velocity(newest), velocity, rtol=1e-6)


def test_the_last_state_sent_again_is_not_used_twice_and_is_no_fault():
    """A lockstep arm (or a driver) re-sends its state while it waits: a heartbeat."""
    runtime = make()
    arm = Arm()
    outputs, now = feed(runtime, arm, 100, 0.0)
    again = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now + 0.02)
    assert again == [] and runtime.phase == Phase.RUNNING
    assert runtime.on_tick(now + 0.021) == []  # nothing new: no second command from it
    more, _ = feed(runtime, arm, 10, now + 0.021)
    assert len(more) == 10 and not any(o.stop for o in more)
    assert dict(runtime.status()[2])['rejected: stamp repeated'] == '1'


def test_feedback_loss_stops_within_the_timeout_on_the_steady_clock():
    runtime = make(feedback_timeout=0.05, stop_hold_time=0.1)
    arm = Arm()
    _, now = feed(runtime, arm, 100, 0.0)
    assert runtime.on_watchdog(now + 0.049, 0.01) == []
    stop = runtime.on_watchdog(now + 0.051, 0.01)  # a simulation's clock stopped: no ticks
    assert len(stop) == 1 and stop[0].stop and np.all(stop[0].torque == 0.0)
    assert runtime.status()[0] == ERROR and 'feedback lost' in runtime.status()[1]
    repeats = [runtime.on_watchdog(now + 0.051 + 0.01 * k, 0.01) for k in range(1, 20)]
    assert sum(len(r) for r in repeats) == 9  # every watchdog period until the hold ends
    assert runtime.on_tick(now + 0.3) == []  # then silence: the driver holds the zero


def test_a_state_after_a_stall_longer_than_the_timeout_stops_instead_of_stepping_the_law():
    # the controller's process stalled (no tick, no watchdog) while the arm ran on under the
    # held torque: the first state after the stall finds the gap, as the watchdog would have
    runtime = make(feedback_timeout=0.05, stop_hold_time=0.1, start_blend_time=0.2)
    arm = Arm()
    _, now = feed(runtime, arm, 100, 0.0)
    for _ in range(300):  # 0.3 s of the arm under its last torque, unseen
        arm.step()
    stop = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now + 0.3)
    assert len(stop) == 1 and stop[0].stop and np.all(stop[0].torque == 0.0)
    assert runtime.phase == Phase.STOPPED and 'feedback lost' in runtime.status()[1]
    assert 'no accepted joint state for 0.300 s' in runtime.stop_reason
    # after the hold it resumes from the arm's pose, with no torque step
    arm.torque = np.zeros(2)
    resumed, _ = feed(runtime, arm, 400, now + 0.3)
    torque = torques(resumed)
    assert len(torque) and not any(o.stop for o in resumed[-300:])
    assert np.abs(torque[0]).max() < 0.2 * np.abs(torque).max()


def test_the_reference_clock_runs_on_through_a_stop():
    runtime = make(
        law='tdc', **{'reference.type': 'sine'}, start_blend_time=0.1, stop_hold_time=0.05
    )
    arm = Arm(q=(0.0, 0.0))
    outputs, now = feed(runtime, arm, 500, 0.0)
    runtime.on_watchdog(now + 1.0, 0.01)  # feedback lost
    arm.t += 1.0
    resumed, now = feed(runtime, arm, 300, now + 1.0)
    # the sine is where it would have been (t = 1.5 s + 0.3 s), not restarted at t = 0
    last = resumed[-1].state
    t = arm.t - (T0 + DT)
    np.testing.assert_allclose(last['q_ref'], np.sin(2 * np.pi * t), atol=1e-9)


def test_a_runtime_gain_change_keeps_the_reference_and_the_torque_continuous():
    runtime = make(law='tdc', **{'reference.type': 'sine'}, start_blend_time=0.5)
    arm = Arm(q=(0.0, 0.0))
    before, now = feed(runtime, arm, 1500, 0.0)
    change(runtime, law='tdc', **{'reference.type': 'sine', 'tdc.kp': [400.0], 'tdc.kd': [40.0]})
    after, now = feed(runtime, arm, 1500, now)
    steps = np.abs(np.diff(torques(before[-200:] + after), axis=0)).max(axis=0)
    typical = np.abs(np.diff(torques(before[-200:]), axis=0)).max(axis=0)
    assert np.all(steps <= 3.0 * typical + 0.5), (steps, typical)
    q_ref = np.array([o.state['q_ref'] for o in before[-10:] + after[:10]])
    assert np.abs(np.diff(q_ref, axis=0)).max() < 0.01  # no step: the clock ran on
    assert runtime.config.law_kwargs['kp'].tolist() == [400.0, 400.0]
    # ...and a change of law, and of reference, too
    change(runtime, law='ft_tde', **{'reference.type': 'hold'})
    switched, now = feed(runtime, arm, 1500, now)
    assert not any(o.stop for o in switched)
    steps = np.abs(np.diff(torques(after[-5:] + switched), axis=0)).max()
    assert steps < 10.0, steps


def test_position_limits_stop_and_block_the_start():
    runtime = make(**{'position_limits.lower': [-1.0], 'position_limits.upper': [1.0]})
    arm = Arm(q=(0.999, 0.0))
    feed(runtime, arm, 10, 0.0)
    arm.step()
    arm.q = np.array([1.0005, 0.0])  # within the speed bound, beyond the limit
    out = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=0.02)
    assert out and out[0].stop and 'outside position limits' in runtime.status()[1]


def test_torques_keep_to_the_rate_and_effort_limits():
    runtime = make(law='tdc', max_torque_rate=[100.0, 50.0], effort_limits=[4.0, 3.0])
    arm = Arm(q=(0.3, -0.2))
    outputs, _ = feed(runtime, arm, 500, 0.0)
    tau = torques(outputs)
    assert np.all(np.abs(tau) <= [4.0, 3.0])
    assert np.all(np.abs(np.diff(tau, axis=0)) <= np.array([100.0, 50.0]) * DT + 1e-12)
    assert np.abs(tau[0]).max() <= 0.1 + 1e-12  # from zero


def test_deactivate_sends_zero_and_shutdown_only_if_commanding():
    runtime = make()
    arm = Arm()
    feed(runtime, arm, 5, 0.0)
    out = runtime.deactivate(1.0)
    assert len(out) == 1 and out[0].stop and np.all(out[0].torque == 0.0)
    assert runtime.phase == Phase.INACTIVE and runtime.status()[0] == OK
    assert feed(runtime, arm, 5, 2.0)[0] == []  # after the hold: silence, whatever comes
    assert runtime.shutdown(3.0, 'signal') == []  # nothing was commanded since the zero
    runtime.activate(4.0)
    feed(runtime, arm, 5, 4.0)
    assert runtime.shutdown(5.0, 'signal')[0].stop


def test_configure_needs_effort_limits_and_checks_a5_on_the_paper_arm():
    def checks(**values):
        checked = controller_schema().validate(values)
        return start_checks(build_config(checked), supervision_from(checked, 2))

    with pytest.raises(ParameterError, match='effort_limits: not set'):
        checks()
    with pytest.raises(ParameterError, match='effort_limits'):
        checks(effort_limits=[math.inf])
    assert 'unlimited' in checks(allow_unlimited_effort=True)[0]
    assert checks(effort_limits=[10.0], nominal_model='paper_two_link') == []  # M-bar: 0.361
    (warning,) = checks(
        effort_limits=[10.0], nominal_model='paper_two_link', inertia_bar=[25.0, 25.0]
    )
    assert '(A5)' in warning
    assert checks(effort_limits=[10.0], inertia_bar=[25.0, 25.0]) == []  # arm not known
    with pytest.raises(ParameterError, match='position_limits.lower must be below'):
        checks(**{'position_limits.lower': [1.0], 'position_limits.upper': [0.0]})


def test_configure_warns_when_a_constant_m_bar_makes_tde_diverge_on_a_urdf_arm(three_joint_urdf):
    def checks(**values):
        values = {
            'effort_limits': [50.0],
            'joints': ['j1', 'j2', 'j3'],
            'nominal_model': 'urdf',
            'urdf': three_joint_urdf,
            **values,
        }
        checked = controller_schema().validate(values)
        return start_checks(build_config(checked), supervision_from(checked, 3))

    (warning,) = checks(inertia_bar=[100.0, 100.0, 100.0])  # 100x and more the arm's inertia
    assert warning.startswith('inertia_bar makes TDE diverge on the URDF arm: the error map of')
    assert 'of 500 sampled configurations' in warning and 'ftde check-mbar' in warning
    assert checks(**{'tde.inertia': 'model'}) == []  # M-bar(q) = M(q): (A5) holds everywhere
    from ftde_control.analysis.mbar import TdeLoop, propose_mbar, sample_configurations

    urdf = {'joints': ['j1', 'j2', 'j3'], 'nominal_model': 'urdf', 'urdf': three_joint_urdf}
    model = build_config({**urdf, 'law': 'fidc'}).nominal_model
    # M(0) is what one would try first: the arm folds, and elsewhere its inertia is 6x smaller
    q0 = np.zeros(3)
    (warning,) = checks(inertia_bar=model.mass_matrix(q0).ravel().tolist(), law='ft_tde')
    assert 'spectral radius' in warning
    # what check-mbar proposes for the same sample (worst radius 0.78 for ft_tde): no warning
    samples = sample_configurations(model, 500, seed=0)
    proposal = propose_mbar(model, samples, loop=TdeLoop('ft_tde'))
    assert proposal.worst.stable
    assert checks(inertia_bar=proposal.inertia_bar.ravel().tolist(), law='ft_tde') == []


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
)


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


class ReportingArm(Arm):
    """The test arm, reporting the effort it applies (as ``use_measured_effort`` expects)."""

    def __init__(self, q=(0.3, -0.2), applies=True):
        super().__init__(q)
        self.applies = applies

    def state(self):
        return {**super().state(), 'efforts': self.torque.tolist()}


def feed_reporting(runtime, arm, steps, now):
    """As :func:`feed`, but an arm that does not apply the commands keeps zero torque."""
    outputs = []
    for _ in range(steps):
        arm.step()
        now += DT
        out = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now)
        out += runtime.on_tick(now)
        for output in out:
            if arm.applies:
                arm.torque = output.torque
        outputs += out
    return outputs, now


def test_an_arm_that_applies_and_reports_the_commands_runs_without_a_stop():
    runtime = make(use_measured_effort=True, **{'reference.type': 'sine'})
    arm = ReportingArm()
    outputs, _ = feed_reporting(runtime, arm, 3000, 0.0)
    assert len(outputs) == 3000 and not any(o.stop for o in outputs)
    assert np.abs(torques(outputs)).max() > 0.05 * 300.0  # beyond the tolerance: checked


def test_commands_that_do_not_reach_the_arm_stop_it_safely_and_say_why():
    """The arm reports zero effort while the controller commands: a command path down.

    Seen over DDS: a restarted arm_sim that never received the commands while the controller's
    torque sat at its 1500 N m limit, with diagnostics "OK tracking".
    """
    runtime = make(
        use_measured_effort=True,
        stop_hold_time=0.05,
        start_blend_time=0.2,
        **{'reference.type': 'sine'},
    )
    arm = ReportingArm(applies=False)
    outputs, now = feed_reporting(runtime, arm, 2000, 0.0)
    stopped = [o.stop for o in outputs]
    starts = [i for i in range(1, len(outputs)) if stopped[i - 1] and not stopped[i]]
    stops = [i for i in range(1, len(outputs)) if stopped[i] and not stopped[i - 1]]
    errors = [text for level, text in runtime.take_events() if level == 'error']
    assert errors and all('the arm does not apply the commands' in text for text in errors)
    assert len(errors) == len(stops) >= 5, (len(errors), len(stops))
    # each try commands until its torque leaves the 15 N m tolerance, then 0.05 s more (at
    # 1 kHz); then zero torque for the hold, and a fresh start from the pose
    tries = [stop - start for start, stop in zip([0] + starts, stops)]
    assert max(tries) <= 200, tries
    assert all(np.all(o.torque == 0.0) for o in outputs if o.stop)


def _renewals(runtime, arm, steps, now):
    """Feed ``steps`` samples one at a time; return the stop count at each renewal request.

    Each request must come with the stop's zero torque, in the same call's outputs (the node
    publishes those on both writers).
    """
    asked = []
    for _ in range(steps):
        outputs, now = feed_reporting(runtime, arm, 1, now)
        if runtime.take_command_writer_renewal():
            assert outputs and outputs[0].stop and not np.any(outputs[0].torque), outputs
            asked.append(runtime.counts.stops)
    return asked, now


def test_starts_of_which_nothing_reached_the_arm_ask_for_a_new_command_writer_backing_off():
    """A request at the 1st, 4th, 16th, ... such start in a row, not at every one.

    Over DDS a restarted arm_sim was seen to get nothing, start after start, from a command
    writer that DDS reported matched with it; a new writer delivers.
    """
    runtime = make(
        use_measured_effort=True,
        stop_hold_time=0.05,
        start_blend_time=0.2,
        **{'reference.type': 'sine'},
    )
    arm = ReportingArm(applies=False)
    asked, now = _renewals(runtime, arm, 5000, 0.0)
    stops = runtime.counts.stops
    assert stops >= 16 and asked == [1, 4, 16], (asked, stops)
    # the arm applies the commands again: no request while it does; a later fault asks again
    arm.applies = True
    asked, now = _renewals(runtime, arm, 2000, now)
    assert asked == [] and runtime.phase == Phase.RUNNING
    arm.applies = False
    arm.torque = np.zeros(2)
    stops = runtime.counts.stops
    asked, now = _renewals(runtime, arm, 300, now)
    # the stop of the start that had worked asks nothing; the next, of which the arm applies
    # nothing, asks
    assert asked and asked[0] == stops + 2, (asked, stops)
    # and so does the first such start after a deactivation and activation
    runtime.deactivate(now)
    runtime.activate(now)
    stops = runtime.counts.stops
    asked, now = _renewals(runtime, arm, 300, now)
    assert asked and asked[0] == stops + 1, (asked, stops)


def test_a_fault_after_commands_were_applied_asks_for_no_new_writer():
    """A path that worked in this start is no writer that never delivered: the stop alone."""
    runtime = make(use_measured_effort=True, stop_hold_time=10.0, **{'reference.type': 'sine'})
    arm = ReportingArm()
    _, now = feed_reporting(runtime, arm, 1000, 0.0)
    arm.applies = False  # the arm goes on reporting the last torque it applied
    asked, now = _renewals(runtime, arm, 1000, now)
    assert runtime.phase == Phase.STOPPED, runtime.status()
    assert 'the arm does not apply the commands' in runtime.stop_reason
    assert asked == []


def test_without_the_check_such_commands_wind_up_to_the_limits():
    runtime = make(
        use_measured_effort=True, effort_mismatch_timeout=0.0, **{'reference.type': 'sine'}
    )
    arm = ReportingArm(applies=False)
    outputs, _ = feed_reporting(runtime, arm, 2000, 0.0)
    assert not any(o.stop for o in outputs)
    at_limit = np.abs(torques(outputs)).max(axis=1) >= 300.0
    assert at_limit[-1000:].all()  # for ever at the limit, "OK tracking"
    assert runtime.status()[:2] == (OK, 'tracking')


def _first_applied_torque(runtime, path_up_after):
    """Start against an arm whose command path comes up ``path_up_after`` steps late.

    Returns the torque the arm gets first (N m), and the runtime's outputs.
    """
    arm = ReportingArm(applies=False)
    outputs, now = feed_reporting(runtime, arm, path_up_after, 0.0)
    arm.applies = True
    later, _ = feed_reporting(runtime, arm, 1000, now)
    return np.abs(later[0].torque).max(), outputs + later


def test_a_command_path_that_comes_up_late_gets_no_torque_risen_meanwhile():
    """Until the arm reports a command applied, the torque stays within twice the tolerance.

    Seen over DDS: a restarted arm whose command reader was matched 80 ms after its states
    reached the controller got 1100 N m at once (limit 1500), its controller having raised the
    torque for an arm that did not move. The tolerance here is 0.05 of 300 N m.
    """
    values = dict(use_measured_effort=True, start_blend_time=0.2, **{'reference.type': 'sine'})
    first, outputs = _first_applied_torque(make(**values), path_up_after=80)
    assert first <= 2.0 * 0.05 * 300.0 + 1e-9, first
    assert not any(o.stop for o in outputs)
    # once the arm applies them, the bound is gone: the sine takes more than it
    assert np.abs(torques(outputs[-500:])).max() > 2.0 * 0.05 * 300.0
    # without the check (and so without the bound) the arm gets the torque risen meanwhile
    unchecked, _ = _first_applied_torque(make(**values, effort_mismatch_timeout=0.0), 80)
    assert unchecked > 3.0 * first, (unchecked, first)


class LateArm(Arm):
    """The test arm with inertia 1 kg m^2 (M-bar 1.5: (A5) holds in lockstep), commanded late.

    The torque that answers a sample acts from the next sample on, one period late: a driver
    that writes each command at its next cycle (ros2_control's read, update, write).
    """

    def step(self):
        ddq = self.torque / 1.0 - np.array([3.0, 1.0])
        self.dq = self.dq + DT * ddq
        self.q = self.q + DT * self.dq
        self.t += DT


def run_late(runtime, steps):
    arm, now, answers, outputs = LateArm(), 0.0, [np.zeros(2), np.zeros(2)], []
    for _ in range(steps):
        arm.torque = answers[-2]  # the answer to the sample before the last
        arm.step()
        now += DT
        out = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now)
        out += runtime.on_tick(now)
        answers.append(out[-1].torque if out else answers[-1])
        outputs += out
    errors = np.array([o.state['error'] for o in outputs if o.state is not None])
    return outputs, float(np.sqrt(np.mean(errors[-1000:] ** 2)))


@pytest.mark.parametrize('law', ['tdc', 'ft_tde'])
def test_command_delay_gives_tde_the_torque_that_acted_on_a_late_arm(law):
    """docs/live_loop.md: without it FT-TDE and TDC diverge on commands one period late."""
    sine = {'reference.type': 'sine', 'reference.amplitude': [0.3, 0.3]}
    told, rms_told = run_late(make(law=law, command_delay=DT, **sine), 3000)
    untold, rms_untold = run_late(make(law=law, **sine), 3000)
    assert not any(o.stop for o in told) and rms_told < 1e-3, rms_told
    assert np.abs(torques(told)).max() < 50.0
    assert rms_untold > 10 * rms_told and np.abs(torques(untold)).max() == 300.0


def _answered(runtime, arm, period, seconds, tick_period=None):
    """Feed ``arm``'s states every ``period`` s (ticks every ``tick_period`` s, or none).

    Returns how many states were answered on arrival, and how many commands there were.
    """
    now, next_tick = 0.0, 0.0
    on_arrival = commands = 0
    for _ in range(int(round(seconds / period))):
        now += period
        arm.t += period
        out = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=now)
        on_arrival += bool(out)
        commands += len(out)
        while tick_period is not None and next_tick <= now:
            commands += len(runtime.on_tick(next_tick))
            next_tick += tick_period
    return on_arrival, commands


def test_an_arm_no_faster_than_the_rate_is_answered_on_arrival_without_ticks():
    """States at 500 Hz, the controller at 1 kHz, its ticks late or drifting (here: none).

    Each state is answered when it arrives: waiting for the next tick cost up to a period.
    """
    runtime = make(**{'rate_hz': 1000.0, 'reference.type': 'hold'})
    on_arrival, _ = _answered(runtime, Arm(), 2e-3, 0.2)
    assert on_arrival == 100


def test_an_arm_faster_than_the_rate_is_still_decimated_to_it():
    """States at 4 kHz: the law runs at ``rate_hz`` (1 kHz), at the ticks."""
    runtime = make(**{'rate_hz': 1000.0, 'reference.type': 'hold'})
    _, commands = _answered(runtime, Arm(), 2.5e-4, 0.2, tick_period=1e-3)
    assert abs(commands - 200) <= 2  # a tick every ms, and the first state at once
