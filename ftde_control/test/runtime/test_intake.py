# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""SampleIntake: joint states read, gated, limited and counted; the newest kept for the law.

The tests moved from test_runtime.py drive it through ControllerRuntime; the direct tests
below construct the stage alone.
"""

import math

import numpy as np
from arms import DT, JOINTS, T0, Arm, feed, make

from ftde_control.runtime import OK, REJECT_REASONS, WARN, Phase, SampleIntake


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


def test_position_limits_stop_and_block_the_start():
    runtime = make(**{'position_limits.lower': [-1.0], 'position_limits.upper': [1.0]})
    arm = Arm(q=(0.999, 0.0))
    feed(runtime, arm, 10, 0.0)
    arm.step()
    arm.q = np.array([1.0005, 0.0])  # within the speed bound, beyond the limit
    out = runtime.on_joint_state(**arm.state(), now_ros=arm.t, now=0.02)
    assert out and out[0].stop and 'outside position limits' in runtime.status()[1]


# -- SampleIntake alone ------------------------------------------------------------------------
def intake(lower=None, upper=None, use_measured_effort=False, max_joint_speed=100.0):
    return SampleIntake(JOINTS, max_joint_speed, lower, upper, use_measured_effort)


def judge(stage, stamp, positions, velocities=(0.0, 0.0), names=JOINTS, **kwargs):
    """Judge a state at ROS time T0 (steady time 0) by the stage; returns what it accepted."""
    options = dict(now_ros=T0, now=0.0, needs_velocity=True, waiting=False, efforts=[])
    options.update(kwargs)
    efforts = options.pop('efforts')
    return stage.judge(stamp, list(names), list(positions), list(velocities), efforts, **options)


def test_intake_counts_each_refusal_under_its_reason_and_keeps_the_last_accepted_sample():
    stage = intake()
    first = judge(stage, T0, [0.1, 0.2])
    assert first is not None and stage.newest is first and stage.pending is first
    refused = {
        'missing joint': dict(stamp=T0 + DT, positions=[0.1], velocities=[0.0], names=['joint1']),
        'duplicated joint': dict(stamp=T0 + DT, positions=[0.1, 0.1], names=['joint1', 'joint1']),
        'wrong length': dict(stamp=T0 + DT, positions=[0.1]),
        'not finite': dict(stamp=T0 + DT, positions=[0.1, math.nan]),
        'no velocity': dict(stamp=T0 + DT, positions=[0.1, 0.2], velocities=[]),
        'stamp zero': dict(stamp=0.0, positions=[0.1, 0.2]),
        'stamp in the future': dict(stamp=T0 + 100.0, positions=[0.1, 0.2]),
        'stamp repeated': dict(stamp=T0, positions=[0.1, 0.25]),
        'stamp backwards': dict(stamp=T0 - 0.5, positions=[0.1, 0.2]),
        'position jump': dict(stamp=T0 + DT, positions=[1.1, 0.2]),
    }
    for count, (reason, state) in enumerate(refused.items(), start=1):
        assert judge(stage, **state) is None, reason
        assert stage.rejected[reason] == 1, (reason, stage.rejected)
        assert sum(stage.rejected.values()) == count
        assert stage.last_refusal.startswith(reason), (reason, stage.last_refusal)
        # nothing refused replaces the sample the law is to use
        assert stage.newest is first and stage.pending is first, reason
    assert stage.accepted == 1 and set(stage.rejected) == set(REJECT_REASONS)
    # a position-only law needs no velocities: the same state without them is accepted
    assert judge(stage, T0 + DT, [0.1, 0.2], velocities=[], needs_velocity=False) is not None


def test_intake_refuses_a_sample_outside_the_position_limits_naming_the_joint():
    stage = intake(lower=np.array([-1.0, -2.0]), upper=np.array([1.0, 2.0]))
    first = judge(stage, T0, [1.0, -2.0])  # on the limits: within them
    assert first is not None
    assert judge(stage, T0 + DT, [1.0, -2.05]) is None  # within the speed bound, below
    assert stage.rejected['outside position limits'] == 1
    assert stage.last_refusal == 'outside position limits: joint2 at -2.05 rad, limits [-2, 2]'
    assert stage.newest is first and stage.accepted == 1
    # one-sided limits: no upper bound
    stage = intake(lower=np.array([-1.0, -1.0]))
    assert judge(stage, T0, [50.0, -0.95]) is not None
    assert judge(stage, T0 + DT, [50.0, -1.01]) is None
    assert stage.rejected['outside position limits'] == 1


def test_intake_keeps_only_the_newest_sample_between_ticks():
    stage = intake()
    samples = [judge(stage, T0 + k * DT, [0.1 + 0.01 * k, 0.2]) for k in range(5)]
    assert all(s is not None for s in samples) and stage.accepted == 5
    # a flood between two ticks: the law gets the newest alone
    assert stage.pending is samples[-1] and stage.newest is samples[-1]
    assert stage.pending.stamp == T0 + 4 * DT
    np.testing.assert_array_equal(stage.pending.q, [0.14, 0.2])
    stage.pending = None  # the tick used it (as ControllerRuntime does)
    assert judge(stage, T0 + 4 * DT, [0.14, 0.2]) is None  # the newest sent again
    assert stage.resent and stage.pending is None and stage.newest is samples[-1]
    assert judge(stage, T0 + 4 * DT, [0.15, 0.2]) is None  # the same stamp, another pose
    assert not stage.resent and stage.rejected['stamp repeated'] == 2


def test_intake_while_waiting_judges_the_next_sample_against_one_that_contradicted_the_last():
    for waiting in (False, True):
        stage = intake()
        assert judge(stage, T0 + 0.010, [0.1, 0.2]) is not None
        assert judge(stage, T0 + 0.005, [0.1, 0.2], waiting=waiting) is None  # backwards
        assert stage.rejected['stamp backwards'] == 1
        later = judge(stage, T0 + 0.006, [0.1, 0.2], waiting=waiting)
        # not commanding: the gate restarted from the contradicting sample, which the next
        # one follows; commanding, it is still judged against the last accepted one
        assert (later is not None) == waiting, waiting
        assert stage.pending is (later if waiting else stage.newest)


def test_intake_forget_starts_afresh_and_the_start_velocity_needs_fresh_samples():
    stage = intake()
    for k in range(5):
        newest = judge(
            stage, T0 + k * DT, [0.1 + 0.3 * k * DT, 0.2], velocities=[], needs_velocity=False
        )
    np.testing.assert_allclose(stage.start_velocity(newest), [0.3, 0.0], atol=1e-9)
    stage.forget()
    assert stage.newest is None and stage.pending is None
    # the gate forgot the last stamp (an older one is accepted), and the history: one sample
    # gives no start velocity
    older = judge(stage, T0 - 1.0, [0.1, 0.2], velocities=[], needs_velocity=False)
    assert older is not None and stage.start_velocity(older) is None
    # a measured velocity is the start velocity, whatever the history
    measured = judge(stage, T0 - 1.0 + DT, [0.1, 0.2], velocities=[0.5, -0.5])
    np.testing.assert_array_equal(stage.start_velocity(measured), [0.5, -0.5])


def test_intake_reads_efforts_only_for_the_applied_effort_check():
    reported = dict(efforts=[1.5, -2.5])
    assert judge(intake(), T0, [0.1, 0.2], **reported).effort is None
    sample = judge(intake(use_measured_effort=True), T0, [0.1, 0.2], **reported)
    np.testing.assert_array_equal(sample.effort, [1.5, -2.5])
    assert judge(intake(use_measured_effort=True), T0, [0.1, 0.2]).effort is None  # none sent


def test_intake_reconfigure_takes_the_new_speed_bound_from_the_next_sample():
    stage = intake(max_joint_speed=100.0)
    assert judge(stage, T0, [0.0, 0.0]) is not None
    assert judge(stage, T0 + DT, [0.05, 0.0]) is not None  # 50 rad/s: within 100
    stage.reconfigure(10.0, None, np.array([0.05, 1.0]))
    assert judge(stage, T0 + 2 * DT, [0.1, 0.0]) is None  # 50 rad/s: beyond 10
    assert stage.rejected['position jump'] == 1
    assert judge(stage, T0 + 3 * DT, [0.055, 0.0]) is None  # within 10 rad/s, above 0.05 rad
    assert stage.rejected['outside position limits'] == 1
    assert judge(stage, T0 + 4 * DT, [0.05, 0.0]) is not None
