# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The sample gate and the blended start: hand-made cases and arbitrary sequences."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from ftde_control.core import HoldReference, ParameterError, SineReference
from ftde_control.core.supervision import (
    QUINTIC_PEAK_SPEED,
    RELATIVE_REASONS,
    AppliedEffortMonitor,
    BlendedReference,
    RejectReason,
    SampleChecks,
    SampleGate,
    blend_duration,
    quintic,
)

CHECKS = SampleChecks(max_joint_speed=10.0, max_future=0.5)


def gate():
    return SampleGate(CHECKS, 2)


def test_quintic_rises_from_rest_to_rest_and_its_derivatives_are_its_own():
    duration = 0.8
    assert quintic(-0.1, duration) == (0.0, 0.0, 0.0)
    assert quintic(duration, duration) == (1.0, 0.0, 0.0)
    assert quintic(2.0, duration) == (1.0, 0.0, 0.0)
    s_mid, ds_mid, dds_mid = quintic(0.5 * duration, duration)
    assert s_mid == pytest.approx(0.5) and dds_mid == pytest.approx(0.0, abs=1e-12)
    assert ds_mid == pytest.approx(QUINTIC_PEAK_SPEED / duration)  # its peak, at the middle
    h = 1e-6
    for t in np.linspace(0.05, 0.75, 8):
        s_minus, ds_minus, _ = quintic(t - h, duration)
        s_plus, ds_plus, _ = quintic(t + h, duration)
        _, ds, dds = quintic(t, duration)
        assert ds == pytest.approx((s_plus - s_minus) / (2 * h), rel=1e-6)
        assert dds == pytest.approx((ds_plus - ds_minus) / (2 * h), rel=1e-5, abs=1e-6)


@pytest.mark.parametrize(
    'stamp, q, dq, reason',
    [
        (1.0, [math.nan, 0.0], None, RejectReason.NOT_FINITE),
        (1.0, [0.0, math.inf], None, RejectReason.NOT_FINITE),
        (1.0, [0.0, 0.0], [0.0, math.nan], RejectReason.NOT_FINITE),
        (math.nan, [0.0, 0.0], None, RejectReason.NOT_FINITE),
        (0.0, [0.0, 0.0], None, RejectReason.STAMP_ZERO),
        (12.0, [0.0, 0.0], None, RejectReason.STAMP_FUTURE),
    ],
)
def test_a_first_sample_is_refused_for_its_own_faults(stamp, q, dq, reason):
    sample_gate = gate()
    assert sample_gate.check(stamp, q, now=10.0, dq=dq) is reason
    assert sample_gate.rejected[reason] == 1 and sample_gate.accepted == 0


@pytest.mark.parametrize(
    'stamp, q, reason',
    [
        (1.0, [0.0, 0.0], RejectReason.STAMP_REPEATED),
        (0.999, [0.0, 0.0], RejectReason.STAMP_BACKWARDS),
        (1.001, [0.5, 0.0], RejectReason.POSITION_JUMP),  # 500 rad/s
        (1.001, [0.0, -0.02], RejectReason.POSITION_JUMP),  # 20 rad/s
        (1.001, [0.009, -0.009], None),  # 9 rad/s: possible
        (2.0, [5.0, 0.0], None),  # 5 rad/s over a second
    ],
)
def test_later_samples_are_judged_against_the_last_accepted_one(stamp, q, reason):
    sample_gate = gate()
    assert sample_gate.check(1.0, [0.0, 0.0], now=1.0) is None
    assert sample_gate.check(stamp, q, now=2.0) is reason


def test_a_refused_sample_does_not_become_the_reference():
    sample_gate = gate()
    sample_gate.check(1.0, [0.0, 0.0], now=1.0)
    assert sample_gate.check(1.001, [3.0, 0.0], now=1.001) is RejectReason.POSITION_JUMP
    assert sample_gate.check(1.002, [0.01, 0.0], now=1.002) is None  # judged against 1.0, [0, 0]


def test_reset_lets_a_clock_that_jumped_back_start_afresh():
    sample_gate = gate()
    sample_gate.check(100.0, [0.0, 0.0], now=100.0)
    assert sample_gate.check(1.0, [1.0, 1.0], now=1.0) is RejectReason.STAMP_BACKWARDS
    sample_gate.reset()
    assert sample_gate.check(1.0, [1.0, 1.0], now=1.0) is None
    assert 'stamp backwards 1' in sample_gate.summary() and 'accepted 2' in sample_gate.summary()


def test_restart_from_judges_the_next_sample_against_a_refused_one_without_accepting_it():
    sample_gate = gate()
    sample_gate.check(100.0, [0.0, 0.0], now=100.0)  # a stray sample, far ahead
    assert sample_gate.check(1.0, [1.0, 1.0], now=100.0) is RejectReason.STAMP_BACKWARDS
    sample_gate.restart_from(1.0, [1.0, 1.0])
    assert sample_gate.accepted == 1  # not accepted, not counted
    assert sample_gate.check(1.0, [1.0, 1.0], now=100.0) is RejectReason.STAMP_REPEATED
    assert sample_gate.check(1.001, [3.0, 1.0], now=100.0) is RejectReason.POSITION_JUMP
    assert sample_gate.check(1.001, [1.001, 1.0], now=100.0) is None
    assert RELATIVE_REASONS == {RejectReason.STAMP_BACKWARDS, RejectReason.POSITION_JUMP}


def test_a_zero_stamp_is_the_true_time_only_at_a_simulations_start():
    """Sim time starts at 0, so a simulator's first sample is stamped 0; a wall clock's is not."""
    assert gate().check(0.0, [0.0, 0.0], now=0.0) is None  # sim time 0, before the first /clock
    assert gate().check(0.0, [0.0, 0.0], now=0.4) is None
    assert gate().check(0.0, [0.0, 0.0], now=1.7e9) is RejectReason.STAMP_ZERO


def test_checks_are_validated():
    with pytest.raises(ParameterError, match='max_joint_speed'):
        SampleChecks(max_joint_speed=0.0)
    with pytest.raises(ParameterError, match='max_future'):
        SampleChecks(max_future=math.nan)


samples = st.tuples(
    st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.just(0.0)),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=2, max_size=2),
)


@settings(max_examples=300, deadline=None)
@given(st.lists(samples, max_size=40))
# positions so far apart that their difference overflows to inf: a jump, and no warning
@example([(1.0, [1.5e308, 0.0]), (1.5, [-1.5e308, 0.0])])
def test_what_the_gate_lets_through_is_finite_advancing_and_physical(sequence):
    sample_gate = gate()
    accepted = []
    for stamp, q in sequence:
        if sample_gate.check(stamp, q, now=1e9) is None:
            accepted.append((stamp, np.array(q)))
    for (t0, q0), (t1, q1) in zip(accepted, accepted[1:]):
        assert math.isfinite(t1) and t1 > t0 and t1 != 0.0
        assert np.all(np.abs(q1 - q0) <= CHECKS.max_joint_speed * (t1 - t0) + CHECKS.jump_tolerance)
    assert all(np.all(np.isfinite(q)) for _, q in accepted)
    assert sample_gate.accepted + sum(sample_gate.rejected.values()) == len(sequence)


def test_blend_starts_at_the_measured_pose_at_rest_and_joins_the_target():
    target = SineReference(2, amplitude=1.0, frequency_hz=1.0)  # moves at 2π rad/s at t = 0
    q0 = np.array([0.3, -0.2])
    blend = BlendedReference(target, q0, duration=0.5)
    q, dq, ddq = blend.sample(0.0)
    np.testing.assert_allclose(q, q0)
    np.testing.assert_allclose(dq, 0.0, atol=1e-12)
    np.testing.assert_allclose(ddq, 0.0, atol=1e-12)
    for t in (0.5, 0.7):
        for got, want in zip(blend.sample(t), target.sample(t)):
            np.testing.assert_allclose(got, want)


def test_blend_derivatives_are_the_derivatives_of_its_position():
    blend = BlendedReference(SineReference(2, 1.0, 1.0), [0.3, -0.2], duration=0.5)
    h = 1e-6
    for t in np.linspace(0.01, 0.49, 25):
        (qm, dqm, _), (q, dq, ddq), (qp, dqp, _) = (blend.sample(t + k * h) for k in (-1, 0, 1))
        np.testing.assert_allclose(dq, (qp - qm) / (2 * h), rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(ddq, (dqp - dqm) / (2 * h), rtol=1e-5, atol=1e-4)


def test_blend_duration_is_validated():
    with pytest.raises(ParameterError, match='blend'):
        BlendedReference(SineReference(2), [0.0, 0.0], duration=0.0)


def test_a_blend_over_a_wide_gap_is_stretched_to_half_the_speed_bound():
    assert blend_duration(0.5, [0.3, -0.2], 100.0) == 0.5  # 1.2 rad/s: as configured
    stretched = blend_duration(0.5, [0.0, -152.0], 100.0)
    assert stretched == pytest.approx(1.875 * 152.0 / 50.0)
    target = SineReference(2, amplitude=1.0, frequency_hz=1.0)
    q0 = np.array([0.0, -152.0])
    blend = BlendedReference(target, q0, duration=blend_duration(0.5, -q0, 100.0))
    # the blend's own speed peaks at half the bound; the sine's 2π rad/s comes on top
    speeds = [np.abs(blend.sample(t)[1]).max() for t in np.linspace(0.0, stretched, 2001)]
    assert 49.0 < max(speeds) <= 50.0 + 2.0 * math.pi
    assert blend_duration(0.5, [], 100.0) == 0.5


def test_a_stretched_blend_fades_the_arms_velocity_over_the_shorter_time():
    dq0 = np.array([2.0, -1.0])
    hold = HoldReference(2, [0.0, 0.0])
    long = BlendedReference(hold, [0.0, 0.0], duration=5.0, dq0=dq0)
    faded = BlendedReference(hold, [0.0, 0.0], duration=5.0, dq0=dq0, velocity_duration=0.5)
    ts = np.linspace(0.0, 6.0, 6001)
    # how far each carries the reference on in the arm's direction: 0.273 T |dq0|
    assert max(long.sample(t)[0][0] for t in ts) == pytest.approx(0.273 * 5.0 * 2.0, rel=1e-3)
    assert max(faded.sample(t)[0][0] for t in ts) == pytest.approx(0.273 * 0.5 * 2.0, rel=1e-3)
    q, dq, ddq = faded.sample(0.0)  # the same start
    np.testing.assert_allclose(q, 0.0)
    np.testing.assert_allclose(dq, dq0)
    np.testing.assert_allclose(ddq, 0.0, atol=1e-12)
    target = SineReference(2, amplitude=1.0, frequency_hz=1.0)
    faded = BlendedReference(target, [0.3, -0.2], 2.0, dq0=dq0, velocity_duration=0.5)
    h = 1e-6  # the derivatives are those of q_d, across the end of the fade too
    for t in np.concatenate([np.linspace(0.01, 1.99, 23), [0.5 - 1e-3, 0.5 + 1e-3]]):
        (q_a, dq_a, _), (q_b, dq_b, _) = faded.sample(t - h), faded.sample(t + h)
        _, dq, ddq = faded.sample(t)
        np.testing.assert_allclose((q_b - q_a) / (2 * h), dq, atol=1e-6)
        np.testing.assert_allclose((dq_b - dq_a) / (2 * h), ddq, atol=1e-4)
    for t in (2.0, 2.3):
        for mine, theirs in zip(faded.sample(t), target.sample(t)):
            np.testing.assert_allclose(mine, theirs)
    same = BlendedReference(target, [0.3, -0.2], 2.0, dq0=dq0, velocity_duration=2.0)
    default = BlendedReference(target, [0.3, -0.2], 2.0, dq0=dq0)
    for t in (0.1, 0.9, 1.7):
        for mine, theirs in zip(same.sample(t), default.sample(t)):
            np.testing.assert_array_equal(mine, theirs)
    for bad in (0.0, 2.5, math.nan):
        with pytest.raises(ParameterError, match='velocity_duration'):
            BlendedReference(target, [0.0, 0.0], 2.0, dq0=dq0, velocity_duration=bad)


def test_a_blend_from_a_moving_arm_starts_at_its_velocity_and_joins_the_target():
    target = SineReference(2, amplitude=1.0, frequency_hz=1.0)
    q0, dq0 = np.array([0.3, -0.2]), np.array([-0.8, 0.5])
    blend = BlendedReference(target, q0, duration=0.5, dq0=dq0)
    q, dq, ddq = blend.sample(0.0)
    np.testing.assert_allclose(q, q0)
    np.testing.assert_allclose(dq, dq0)
    np.testing.assert_allclose(ddq, 0.0, atol=1e-12)
    for t in (0.5, 0.7):
        for mine, theirs in zip(blend.sample(t), target.sample(t)):
            np.testing.assert_allclose(mine, theirs)
    h = 1e-6  # the derivatives are those of q_d
    for t in np.linspace(0.01, 0.49, 9):
        (q_a, dq_a, _), (q_b, dq_b, _) = blend.sample(t - h), blend.sample(t + h)
        _, dq, ddq = blend.sample(t)
        np.testing.assert_allclose((q_b - q_a) / (2 * h), dq, atol=1e-6)
        np.testing.assert_allclose((dq_b - dq_a) / (2 * h), ddq, atol=1e-4)
    at_rest = BlendedReference(target, q0, 0.5, dq0=[0.0, 0.0])
    for t in (0.0, 0.1, 0.3):
        for mine, theirs in zip(at_rest.sample(t), BlendedReference(target, q0, 0.5).sample(t)):
            np.testing.assert_allclose(mine, theirs, atol=1e-12)


def test_the_effort_monitor_accepts_an_arm_that_applies_the_commands_late():
    monitor = AppliedEffortMonitor([1.0, 1.0], timeout=0.05)
    monitor.reset(np.zeros(2), 0.0)
    sent = []
    for k in range(1, 400):  # 1 kHz, a torque ramp; the arm reports the torque of 2 ms ago
        now = k * 1e-3
        torque = np.array([0.5 * k, -0.2 * k])
        reported = sent[-2] if len(sent) >= 2 else np.zeros(2)
        assert monitor.check(reported, now) is None, k
        monitor.sent(torque, now)
        sent.append(torque)


def test_only_an_effort_beyond_the_tolerance_that_matches_a_command_confirms_the_path():
    monitor = AppliedEffortMonitor([1.0, 1.0], timeout=0.05)
    monitor.reset(np.zeros(2), 0.0)
    monitor.sent([0.5, -3.0], 0.001)
    assert not monitor.confirms([0.0, 0.0])  # an arm at rest matches every small torque
    assert not monitor.confirms([0.5, 0.0])  # within the tolerance of zero: no proof
    assert not monitor.confirms([0.0, 3.0])  # beyond it, but no torque sent was 3
    assert monitor.confirms([0.0, -2.5])  # the elbow applies its -3 N m command
    assert not AppliedEffortMonitor([1.0], timeout=0.05).confirms([5.0])  # nothing sent yet


def test_the_effort_monitor_reports_an_arm_that_does_not_apply_them():
    monitor = AppliedEffortMonitor([1.0, 1.0], timeout=0.05, joint_names=['shoulder', 'elbow'])
    monitor.reset(np.zeros(2), 0.0)
    faults = []
    for k in range(1, 200):
        now = k * 1e-3
        faults.append(monitor.check([0.0, 0.0], now))  # the arm applies nothing
        monitor.sent([0.0, 2.0 + 0.1 * k], now)  # the elbow's torque rises past the tolerance
    first = next(k for k, fault in enumerate(faults, 1) if fault is not None)
    # mismatched once the zero in force left the 50 ms window (k = 51), then 50 ms more
    assert 95 <= first <= 105, first
    assert 'elbow reports 0 N m' in faults[first - 1], faults[first - 1]


def test_one_late_sample_after_a_stall_is_no_fault_but_a_lasting_mismatch_is():
    monitor = AppliedEffortMonitor([1.0], timeout=0.05)
    monitor.reset([10.0], 0.0)
    for k in range(1, 100):
        assert monitor.check([10.0], k * 1e-3) is None
        monitor.sent([10.0], k * 1e-3)
    # a 0.2 s stall: the driver's command timeout applied zero, which the first sample shows
    assert monitor.check([0.0], 0.3) is None
    monitor.sent([10.0], 0.3)
    assert monitor.check([10.0], 0.301) is None  # applied again: the count starts afresh
    # a mismatch over 0.05 s but fewer than MIN_SAMPLES samples is no fault either
    assert monitor.check([0.0], 0.40) is None
    assert monitor.check([0.0], 0.46) is None
    results = [monitor.check([0.0], 0.46 + k * 1e-3) for k in range(1, 5)]
    assert results[:2] == [None, None] and results[2] is not None  # the 5th sample in a row


@pytest.mark.parametrize(
    'arguments',
    [
        dict(tolerance=[0.0], timeout=0.1),
        dict(tolerance=[1.0], timeout=0.0),
        dict(tolerance=[math.nan], timeout=0.1),
        dict(tolerance=[1.0], timeout=0.1, window=-1.0),
    ],
)
def test_the_effort_monitor_refuses_bad_parameters(arguments):
    with pytest.raises(ParameterError):
        AppliedEffortMonitor(**arguments)
