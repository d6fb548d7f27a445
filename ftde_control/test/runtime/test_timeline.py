# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""ReferenceTimeline: the reference clock, the blends from the measured pose, cross-fades.

The tests moved from test_runtime.py drive it through ControllerRuntime; the direct tests
below construct the stage alone.
"""

import numpy as np
import pytest
from arms import DT, JOINTS, T0, Arm, change, feed, make, torques

from ftde_control.core.references import SineReference
from ftde_control.runtime import Phase, ReferenceTimeline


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


# -- ReferenceTimeline alone -------------------------------------------------------------------
SINE = SineReference(2, amplitude=0.5, frequency_hz=1.0)


def timeline(start_blend_time=0.2, change_blend_time=0.5, max_joint_speed=100.0):
    said = []
    stage = ReferenceTimeline(
        2, start_blend_time, change_blend_time, max_joint_speed, lambda *line: said.append(line)
    )
    return stage, said


def run(stage, t0, seconds):
    """Sample ``stage`` at 1 kHz from stamp ``t0``, recording each command; returns the rows."""
    rows = []
    for k in range(int(round(seconds / DT)) + 1):
        t = t0 + k * DT
        tau, (q_ref, dq_ref, ddq_ref) = stage.sample(t)
        stage.commanded(t, tau, q_ref)
        rows.append((tau, q_ref, dq_ref, ddq_ref))
    return rows


def assert_continuous(rows):
    """Each step of q_d and q̇_d is what their derivatives make it, within a period's curvature."""
    tau = np.array([r[0] for r in rows])
    q, dq, ddq = (np.array([r[i] for r in rows]) for i in (1, 2, 3))
    np.testing.assert_allclose(
        np.diff(q, axis=0), (dq[1:] + dq[:-1]) / 2 * np.diff(tau)[:, None], atol=1e-5
    )
    np.testing.assert_allclose(
        np.diff(dq, axis=0), (ddq[1:] + ddq[:-1]) / 2 * np.diff(tau)[:, None], atol=2e-3
    )


def test_timeline_blend_starts_at_the_pose_at_rest_and_joins_the_target_continuously():
    stage, said = timeline(start_blend_time=0.2)
    stage.reset(SINE)
    q0 = np.array([0.3, -0.2])
    assert not stage.start(T0, q0, None)  # a start, not a resume
    rows = run(stage, T0, 0.4)
    tau, q_ref, dq_ref, _ = rows[0]
    assert tau == 0.0
    np.testing.assert_allclose(q_ref, q0, atol=1e-15)
    np.testing.assert_allclose(dq_ref, 0.0, atol=1e-15)
    assert_continuous(rows)
    for tau, q_ref, dq_ref, ddq_ref in rows[201:]:  # after start_blend_time: the target
        for mine, target in zip((q_ref, dq_ref, ddq_ref), SINE.sample(tau)):
            np.testing.assert_allclose(mine, target, atol=1e-12)
    assert said == []  # nothing stretched


def test_timeline_blend_from_a_moving_arm_starts_at_its_velocity():
    stage, _ = timeline(start_blend_time=0.2)
    stage.reset(None)  # hold: the pose at the start
    q0, dq0 = np.array([0.3, -0.2]), np.array([1.0, -0.5])
    stage.start(T0, q0, dq0)
    rows = run(stage, T0, 0.3)
    np.testing.assert_allclose(rows[0][1], q0, atol=1e-15)
    np.testing.assert_allclose(rows[0][2], dq0, atol=1e-12)
    assert_continuous(rows)
    np.testing.assert_allclose(rows[-1][1], q0, atol=1e-12)  # back on the held pose, at rest
    np.testing.assert_allclose(rows[-1][2], 0.0, atol=1e-12)


def test_timeline_stretches_a_blend_over_a_wide_gap_to_half_the_speed_bound_and_says_so():
    stage, said = timeline(start_blend_time=2.0, max_joint_speed=100.0)
    stage.reset(SINE)
    stage.start(T0, np.array([150.0, -0.2]), None)
    ((level, text),) = said
    assert level == 'info' and 'takes 5.62 s, not 2' in text, text
    rows = run(stage, T0, 6.0)
    speeds = np.abs(np.array([r[2] for r in rows]))
    assert 45.0 < speeds.max() < 0.5 * 100.0 + 2.0 * np.pi * 0.5  # half the bound, and the sine's
    assert_continuous(rows)
    np.testing.assert_allclose(rows[-1][1], SINE.sample(6.0)[0], atol=1e-12)


def test_timeline_resume_continues_the_clock_and_blends_even_after_an_unblended_start():
    stage, said = timeline(start_blend_time=0.0, change_blend_time=0.5)
    stage.reset(SINE)
    q0 = np.array([0.3, -0.2])
    stage.start(T0, q0, None)
    rows = run(stage, T0, 0.1)
    np.testing.assert_allclose(rows[0][1], SINE.sample(0.0)[0])  # the paper's start: no blend
    stage.stop()
    q1 = np.array([0.4, 0.1])
    assert stage.start(T0 + 1.0, q1, None)  # a resume
    rows = run(stage, T0 + 1.0, 0.6)
    assert rows[0][0] == pytest.approx(1.0)  # the clock ran on through the stop
    np.testing.assert_allclose(rows[0][1], q1, atol=1e-12)  # from the pose, over 0.5 s
    assert_continuous(rows)
    np.testing.assert_allclose(rows[-1][1], SINE.sample(rows[-1][0])[0], atol=1e-12)
    # a clock that jumped back (a driver restarted): the reference continues from the stop
    stage.stop()
    stage.start(T0 - 50.0, q1, None)
    tau, _ = stage.sample(T0 - 50.0)
    assert tau == pytest.approx(1.6)
    # an activation starts a new clock at its first sample
    stage.reset(SINE)
    assert not stage.start(T0 + 7.0, q1, None)
    assert stage.sample(T0 + 7.0)[0] == 0.0


def test_timeline_cross_fades_a_changed_target_without_a_step():
    stage, said = timeline(start_blend_time=0.1, change_blend_time=0.5)
    stage.reset(SINE)
    stage.start(T0, np.zeros(2), None)
    before = run(stage, T0, 0.3)
    shifted = SineReference(2, amplitude=0.5, frequency_hz=1.0, offset=0.2)
    stage.retarget(shifted, running=True)
    assert said == [('info', 'reference parameters changed: cross-fading')]
    assert not stage.cross_fading  # from the next command on
    after = run(stage, T0 + 0.301, 0.2)
    assert stage.cross_fading
    after += run(stage, T0 + 0.502, 0.5)
    assert not stage.cross_fading and said[1:] == []
    np.testing.assert_allclose(after[0][1], SINE.sample(after[0][0])[0], atol=1e-12)
    assert_continuous(before + after)
    for tau, q_ref, _, _ in after[500:]:  # after change_blend_time: the new target
        np.testing.assert_allclose(q_ref, shifted.sample(tau)[0], atol=1e-12)
    # to hold: where the reference is at the change
    stage.retarget(None, running=True)
    held = run(stage, T0 + 1.002, 0.6)
    assert_continuous(after + held)
    np.testing.assert_allclose(held[-1][1], after[-1][1], atol=1e-12)


def test_timeline_takes_a_target_changed_while_not_running_at_the_next_start():
    stage, said = timeline(start_blend_time=0.1)
    stage.reset(None)
    stage.start(T0, np.array([0.3, -0.2]), None)
    run(stage, T0, 0.05)
    stage.stop()
    no = np.zeros((1, 2))
    assert stage.set_trajectory(np.array([0.1]), no, no, no) == 'trajectory ignored: not commanding'
    stage.retarget(SINE, running=False)
    assert said == []  # nothing to fade: the resume blends into it
    stage.start(T0 + 1.0, np.array([0.3, -0.2]), None)
    rows = run(stage, T0 + 1.0, 0.2)
    np.testing.assert_allclose(rows[-1][1], SINE.sample(rows[-1][0])[0], atol=1e-12)


def test_a_reference_changed_just_before_a_stop_is_the_one_resumed_onto():
    values = dict(stop_hold_time=0.05, start_blend_time=0.2)
    runtime = make(**values)  # hold
    arm = Arm(q=(0.0, 0.0))
    _, now = feed(runtime, arm, 100, 0.0)
    change(runtime, **values, **{'reference.type': 'sine', 'reference.amplitude': [0.5, 0.5]})
    # the next state is refused: a stop before any command on the changed reference
    stop = runtime.on_joint_state(arm.t + DT, list(JOINTS), [2, 2], [0, 0], [], arm.t + DT, now)
    assert stop and stop[0].stop
    arm.torque = np.zeros(2)
    outputs, now = feed(runtime, arm, 2000, now)
    assert runtime.phase == Phase.RUNNING and runtime.config.reference_type == 'sine'
    late = outputs[-1].state  # 1.9 s after the resume: on the configured sine
    sine = 0.5 * np.sin(2 * np.pi * (arm.t - T0 - DT))
    np.testing.assert_allclose(late['q_ref'], sine, atol=1e-6)
