# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The command schedule: TDE (eq. 5) given the torque that acted when commands arrive late.

The closed-loop checks run on a double integrator ``m q̈ = τ`` per joint with m = M̄: there the
uncertainty w = q̈ − M̄⁻¹τ is exactly zero, and the mean acceleration over a period is exactly
the time average of the acting torque over m, so a TDE that knows which torque acted must
estimate ŵ = 0 to rounding, and one that assumes the last command acted must not.
"""

import math

import numpy as np
import pytest

from ftde_control.core import InputError, ParameterError, SineReference, make_controller
from ftde_control.core.tde import CommandSchedule

PERIOD = 1e-3
MASS = 2.0  # kg·m², both joints; the laws' M̄ is set equal to it
TDE_LAWS = ('ft_tde', 'ft_tde_ob', 'tdc')


def _controller(law):
    params = {'inertia_bar': MASS}
    if law == 'ft_tde_ob':
        params['design_period'] = PERIOD
    return make_controller(law, 2, **params)


def _run_on_double_integrator(controller, delay_periods, told_delay, steps=200):
    """Step the law every PERIOD; each torque acts ``delay_periods``·PERIOD after its sample.

    The plant is integrated exactly (piecewise-constant torque). ``told_delay`` (s) is passed
    to ``set_command_delay`` before the run, or not at all if ``None``.
    Returns (torques (steps, 2), TDE estimates ŵ (steps, 2)).
    """
    reference = SineReference(2, amplitude=0.3, frequency_hz=2.0)
    q, dq = np.array([0.05, -0.05]), np.zeros(2)
    if told_delay is not None:
        controller.set_command_delay(told_delay)
    controller.reset(0.0, q)
    pending = []  # (arrival time, torque)
    acting = np.zeros(2)
    torques, estimates = [], []
    t = 0.0
    for k in range(steps):
        sample = k * PERIOD
        while pending and pending[0][0] < sample:  # arrivals before the sample, in order
            arrival, torque = pending.pop(0)
            span = arrival - t
            if span > 0.0:
                q, dq = q + dq * span + 0.5 * acting / MASS * span**2, dq + acting / MASS * span
                t = arrival
            acting = torque
        span = sample - t
        if span > 0.0:
            q, dq = q + dq * span + 0.5 * acting / MASS * span**2, dq + acting / MASS * span
            t = sample
        q_ref, dq_ref, ddq_ref = reference.sample(sample)
        torque = controller.step(sample, q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=dq)
        torques.append(torque)
        estimates.append(controller.uncertainty_estimate)
        pending.append(((k + delay_periods) * PERIOD, torque))
    return np.array(torques), np.array(estimates)


# -- the schedule itself, against hand values ------------------------------------------------


def test_a_command_arriving_mid_period_is_averaged_with_the_one_it_replaces():
    schedule = CommandSchedule(2)
    schedule.add(0.0, [4.0, -2.0])  # acts from 0
    schedule.add(0.0003, [10.0, 8.0])  # arrives 0.3 ms into [0, 1 ms]
    np.testing.assert_allclose(schedule.acted(0.0, 0.001), [0.3 * 4 + 0.7 * 10, 0.3 * -2 + 0.7 * 8])


def test_before_any_command_the_arm_holds_zero_torque():
    schedule = CommandSchedule(1)
    schedule.add(0.0015, [6.0])  # more than a period late: nothing of it acts in [0, 1 ms]
    assert schedule.acted(0.0, 0.001) == [0.0]
    np.testing.assert_allclose(schedule.acted(0.001, 0.002), [3.0])


def test_the_command_that_arrives_last_is_the_one_applied():
    schedule = CommandSchedule(1)
    schedule.add(0.0008, [1.0])  # sent first, arrives late
    schedule.add(0.0002, [5.0])  # sent second, arrives early and is then overwritten
    np.testing.assert_allclose(schedule.acted(0.0, 0.001), [0.6 * 5.0 + 0.2 * 1.0])


def test_the_last_command_acting_throughout_is_reported_as_nothing_to_correct():
    schedule = CommandSchedule(1)
    schedule.add(0.0, [3.0])
    assert schedule.acted(0.0, 0.001) is None  # what TDE assumes anyway
    schedule.add(0.002, [4.0])
    assert schedule.acted(0.001, 0.002) == [3.0]  # an older command, returned unrounded


def test_a_measured_torque_replaces_the_last_piece_of_the_period():
    schedule = CommandSchedule(1)
    schedule.add(0.0, [2.0])
    schedule.add(0.0004, [9.0])  # but the arm reports 2.0: this command was lost
    np.testing.assert_allclose(schedule.acted(0.0, 0.001, measured=[2.0]), [2.0])
    np.testing.assert_allclose(schedule.acted(0.0, 0.001, measured=[7.0]), [0.4 * 2 + 0.6 * 7])


def test_retiming_moves_only_the_last_command():
    schedule = CommandSchedule(1)
    schedule.add(0.0, [1.0])
    schedule.add(0.0, [5.0])
    schedule.retime_last(0.0005)
    np.testing.assert_allclose(schedule.acted(0.0, 0.001), [0.5 * 1.0 + 0.5 * 5.0])


def test_forgetting_keeps_the_command_still_acting():
    schedule = CommandSchedule(1)
    for k, torque in enumerate([1.0, 2.0, 3.0]):
        schedule.add(k * 0.001 + 0.0005, [torque])
    schedule.forget_before(0.002)  # 2.0 acts at 2 ms, 3.0 from 2.5 ms
    np.testing.assert_allclose(schedule.acted(0.002, 0.003), [0.5 * 2.0 + 0.5 * 3.0])


# -- the laws with a command delay -----------------------------------------------------------


@pytest.mark.parametrize('law', TDE_LAWS + ('fidc',))
def test_a_zero_delay_changes_no_torque_to_the_bit(law):
    if law == 'fidc':
        from ftde_control.models import TABLE1_NOMINAL, TwoLinkModel

        def build():
            return make_controller(law, 2, model=TwoLinkModel(TABLE1_NOMINAL))
    else:

        def build():
            return _controller(law)

    lockstep, _ = _run_on_double_integrator(build(), 0.0, None, steps=50)
    told_zero, _ = _run_on_double_integrator(build(), 0.0, 0.0, steps=50)
    np.testing.assert_array_equal(told_zero, lockstep)


@pytest.mark.parametrize('law', ('ft_tde', 'tdc'))
@pytest.mark.parametrize('delay_periods', (0.3, 1.0, 1.6))
def test_told_the_delay_tde_sees_no_uncertainty_where_there_is_none(law, delay_periods):
    _, estimates = _run_on_double_integrator(
        _controller(law), delay_periods, delay_periods * PERIOD
    )
    scale = np.abs(_run_on_double_integrator(_controller(law), 0.0, None)[0]).max() / MASS
    # w = 0 exactly; ŵ is the mean acceleration minus M̄⁻¹·(torque that acted): rounding only
    assert np.abs(estimates).max() <= 1e-6 * scale


@pytest.mark.parametrize('law', ('ft_tde', 'tdc'))
def test_not_told_the_delay_tde_mistakes_the_late_torque_for_uncertainty(law):
    # bounded run (the loop diverges): the first 30 steps, before the torque grows large
    torques, estimates = _run_on_double_integrator(_controller(law), 1.0, None, steps=30)
    steps = np.abs(np.diff(torques, axis=0)).max() / MASS
    assert np.abs(estimates).max() > 0.5 * steps  # ŵ holds τ_{k−1} − τ_{k−2}, not zero


@pytest.mark.parametrize('law', ('ft_tde', 'tdc'))
def test_a_one_period_delay_diverges_untold_and_converges_told(law):
    untold, _ = _run_on_double_integrator(_controller(law), 1.0, None, steps=400)
    told, _ = _run_on_double_integrator(_controller(law), 1.0, PERIOD, steps=400)
    lockstep, _ = _run_on_double_integrator(_controller(law), 0.0, None, steps=400)
    assert np.abs(untold[-50:]).max() > 100.0 * np.abs(lockstep[-50:]).max()
    assert np.abs(told[-50:]).max() < 2.0 * np.abs(lockstep[-50:]).max()


def test_the_observer_law_is_given_the_torque_that_acted_too():
    """OB's observer (21) predicts with u = M̄⁻¹τ + ŵ held over the period.

    Given the mean torque that acted, its velocity prediction is exact, its position prediction
    not quite (a torque that changes mid-period moves q differently from its mean): ŵ is not
    zero, but several times smaller than when it assumes the last command (measured: 7×).
    """
    told = _run_on_double_integrator(_controller('ft_tde_ob'), 0.5, 0.5 * PERIOD)[1]
    untold = _run_on_double_integrator(_controller('ft_tde_ob'), 0.5, None)[1]
    assert np.abs(told).max() < 0.3 * np.abs(untold).max()


@pytest.mark.parametrize('bad', (-1e-4, math.nan, math.inf, 'soon', None))
def test_an_invalid_delay_is_a_parameter_error(bad):
    law = _controller('ft_tde')
    with pytest.raises(ParameterError):
        law.set_command_delay(bad)
    assert law.command_delay is None


def test_setting_the_delay_after_a_step_retimes_that_steps_torque():
    """Measured after publishing: the delay of the command just returned."""
    per_step = _controller('tdc')
    per_step.set_command_delay(0.0)
    constant = _controller('tdc')
    constant.set_command_delay(0.4 * PERIOD)
    reference = SineReference(2, amplitude=0.3, frequency_hz=2.0)
    for law in (per_step, constant):
        law.reset(0.0, [0.0, 0.0])
    q = np.zeros(2)
    results = []
    for k in range(3):
        q_ref, dq_ref, ddq_ref = reference.sample(k * PERIOD)
        row = []
        for law in (per_step, constant):
            row.append(law.step(k * PERIOD, q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=q))
        per_step.set_command_delay(0.4 * PERIOD)  # the same delay, learned after each step
        results.append(row)
        q = q + 1e-4
    for with_retiming, with_constant in results:
        np.testing.assert_array_equal(with_retiming, with_constant)


def test_a_delay_set_mid_run_assumes_the_last_torque_acted_until_now():
    law = _controller('ft_tde')
    law.reset(0.0, [0.0, 0.0])
    zeros = np.zeros(2)
    first = law.step(0.0, [0.01, 0.0], q_ref=zeros, dq_ref=zeros, ddq_ref=zeros, dq=zeros)
    law.set_command_delay(0.5 * PERIOD)
    average = law._schedule.acted(0.0, PERIOD)
    np.testing.assert_allclose(average, first)  # held before, and retimed to act at 0.5 ms


def test_a_refused_step_leaves_the_schedule_as_it_was():
    law = _controller('ft_tde')
    law.set_command_delay(0.5 * PERIOD)
    law.reset(0.0, [0.0, 0.0])
    zeros = np.zeros(2)
    law.step(0.0, [0.01, 0.0], q_ref=zeros, dq_ref=zeros, ddq_ref=zeros, dq=zeros)
    before = list(law._schedule._entries)
    with pytest.raises(InputError):
        law.step(PERIOD, [math.nan, 0.0], q_ref=zeros, dq_ref=zeros, ddq_ref=zeros, dq=zeros)
    assert law._schedule._entries == before


def test_reset_starts_the_schedule_afresh_and_keeps_the_delay():
    law = _controller('ft_tde')
    law.set_command_delay(0.5 * PERIOD)
    _run_on_double_integrator(law, 0.5, None, steps=5)  # None: keep the delay set above
    law.reset(1.0, [0.0, 0.0])
    assert law.command_delay == 0.5 * PERIOD
    law._schedule.add(1.0 + 0.5 * PERIOD, [4.0, 4.0])
    # the old run's commands are gone: zero torque, then the new one from half the period
    np.testing.assert_allclose(law._schedule.acted(1.0, 1.0 + PERIOD), [2.0, 2.0])


def test_the_torque_actually_sent_replaces_the_one_returned():
    law = _controller('tdc')
    law.set_command_delay(0.0)
    law.reset(0.0, [0.0, 0.0])
    zeros = np.zeros(2)
    law.step(0.0, [0.01, 0.0], q_ref=zeros, dq_ref=zeros, ddq_ref=zeros, dq=zeros)
    law.set_command_delay(0.5 * PERIOD, sent_torque=[3.0, -1.0])  # e.g. rate-limited
    np.testing.assert_allclose(law._schedule.acted(0.0, PERIOD), [1.5, -0.5])


@pytest.mark.parametrize('sent', ([1.0], [math.nan, 0.0]))
def test_a_malformed_sent_torque_is_an_input_error_and_changes_nothing(sent):
    law = _controller('tdc')
    with pytest.raises(InputError):
        law.set_command_delay(1e-4, sent_torque=sent)
    assert law.command_delay is None
