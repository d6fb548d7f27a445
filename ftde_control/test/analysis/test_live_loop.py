# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The live (not lockstep) sampled-data loop, on a pure two-link plant written here.

Pure: the plant integrates eq. (23) with the Section 4 disturbance by RK4 on the model of
:mod:`ftde_control.models` (ftde_control's tests import neither ftde_sim nor pybullet). Runs
are 1 s long (1000 samples at 1 kHz), RMS from 0.5 s.
"""

import math

import numpy as np
import pytest

from ftde_control.analysis import simulate
from ftde_control.analysis.live_loop import LiveLoopScenario, simulate_live_loop
from ftde_control.core import ParameterError, make_controller
from ftde_control.core.references import paper_reference
from ftde_control.models import TABLE1_ACTUAL, TABLE1_NOMINAL, TwoLinkModel

PERIOD = 1e-3
DURATION = 1.0


class _TwoLinkRk4:
    """Eq. (23) plus τ_d = 0.5 q̇² + 0.2 q + 0.1 per joint, RK4 under a held torque (≤ 1 ms)."""

    n_joints = 2

    def __init__(self):
        self.model = TwoLinkModel(TABLE1_ACTUAL)
        self.time = 0.0
        self._state = [0.2, 0.2, 0.0, 0.0]

    @property
    def position(self):
        return np.array(self._state[:2])

    @property
    def velocity(self):
        return np.array(self._state[2:])

    def _derivative(self, state, torque):
        q, dq = state[:2], state[2:]
        force = [t + 0.5 * v * v + 0.2 * p + 0.1 for t, p, v in zip(torque, q, dq)]
        return dq + list(self.model.forward_dynamics(q, dq, force))

    def step(self, torque, dt):
        substeps = max(1, math.ceil(dt / 1e-3 - 1e-9))
        h = dt / substeps
        state = self._state
        start = None
        for _ in range(substeps):
            k1 = self._derivative(state, torque)
            start = k1[2:] if start is None else start
            k2 = self._derivative([s + 0.5 * h * k for s, k in zip(state, k1)], torque)
            k3 = self._derivative([s + 0.5 * h * k for s, k in zip(state, k2)], torque)
            k4 = self._derivative([s + h * k for s, k in zip(state, k3)], torque)
            state = [
                s + h / 6.0 * (a + 2.0 * b + 2.0 * c + d)
                for s, a, b, c, d in zip(state, k1, k2, k3, k4)
            ]
        if not all(map(math.isfinite, state)):
            raise ValueError('the simulation diverged')
        self._state = state
        self.time += dt
        return np.array(start)


def _controller(law):
    params = {}
    if law == 'fidc':
        params['model'] = TwoLinkModel(TABLE1_NOMINAL)
    if law == 'ft_tde_ob':
        params['design_period'] = PERIOD
    return make_controller(law, 2, **params)


def _live(law, controller=None, duration=DURATION, **timing):
    timing.setdefault('settle_time', min(0.5, duration / 2))  # short runs: a window in them
    scenario = LiveLoopScenario(period=PERIOD, duration=duration, **timing)
    controller = _controller(law) if controller is None else controller
    return simulate_live_loop(controller, _TwoLinkRk4(), paper_reference(2), scenario)


class _Recording:
    """A controller that records the applied torque it is given and the delays it is told."""

    def __init__(self, controller):
        self._controller = controller
        self.name, self.n_joints = controller.name, controller.n_joints
        self.applied, self.returned, self.delays = [], [], []

    def reset(self, t, q, dq=None):
        self._controller.reset(t, q, dq)

    def set_command_delay(self, delay):
        self.delays.append(delay)
        self._controller.set_command_delay(delay)

    def step_floats(self, t, q, **inputs):
        self.applied.append(inputs['applied_torque'])
        torque = self._controller.step_floats(t, q, **inputs)
        self.returned.append(torque)
        return torque


@pytest.mark.parametrize('law', ('ft_tde', 'ft_tde_ob', 'fidc', 'tdc'))
def test_without_jitter_delay_or_loss_it_is_the_lockstep_simulation(law):
    live = _live(law)
    record = simulate(_controller(law), _TwoLinkRk4(), paper_reference(2), DURATION, 1 / PERIOD)
    # the same samples; the plant's steps differ only in how the period is rounded (t_{k+1} − t_k
    # against 1/rate), a few 1e-19 s
    np.testing.assert_allclose(live.sample_time, record.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(live.error, record.q - record.q_ref, rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(live.torque, record.torque, rtol=1e-7, atol=1e-6)
    window = record.t >= 0.5
    expected = np.sqrt(np.mean((record.q - record.q_ref)[window] ** 2, axis=0))
    np.testing.assert_allclose(live.rms_error, expected, rtol=1e-7)
    assert not live.diverged


def test_a_one_period_delay_without_effort_feedback_is_far_worse_for_ft_tde():
    without = _live('ft_tde', command_delay=1.0)
    with_feedback = _live('ft_tde', command_delay=1.0, effort_feedback=True)
    lockstep = _live('ft_tde')
    assert not with_feedback.diverged
    assert with_feedback.rms_worst < 10.0 * lockstep.rms_worst
    assert without.diverged  # TDE cancels τ_{k−1} − τ_{k−2} as if it were uncertainty


def test_told_the_measured_delay_ft_tde_survives_a_one_period_delay_without_feedback():
    result = _live('ft_tde', command_delay=1.0, delay_compensation='measured')
    assert not result.diverged
    assert result.rms_worst < 10.0 * _live('ft_tde').rms_worst


def test_a_driver_reports_the_torque_in_force_just_before_the_sample():
    for delay, lag in ((1.0, 2), (0.5, 1)):  # a command arriving at a sample counts after it
        spy = _Recording(_controller('tdc'))
        _live('tdc', spy, command_delay=delay, effort_feedback=True, duration=0.02)
        for k in range(3, len(spy.returned)):
            np.testing.assert_array_equal(spy.applied[k], spy.returned[k - lag])


def test_the_interval_mean_report_averages_the_torques_that_acted():
    spy = _Recording(_controller('tdc'))
    _live(
        'tdc',
        spy,
        command_delay=0.25,
        effort_feedback=True,
        effort_report='interval_mean',
        duration=0.02,
    )
    for k in range(3, len(spy.returned)):
        expected = 0.25 * np.array(spy.returned[k - 2]) + 0.75 * np.array(spy.returned[k - 1])
        np.testing.assert_allclose(spy.applied[k], expected, rtol=1e-9)


def test_without_effort_feedback_the_law_is_given_no_applied_torque():
    spy = _Recording(_controller('tdc'))
    _live('tdc', spy, command_delay=0.5, duration=0.01)
    assert all(applied is None for applied in spy.applied)


def test_measured_compensation_tells_each_commands_own_delay_and_nominal_the_mean():
    spy = _Recording(_controller('ft_tde'))
    result = _live(
        'ft_tde', spy, command_delay=0.8, delay_distribution='uniform', duration=0.05, seed=3
    )
    assert spy.delays == []
    spy = _Recording(_controller('ft_tde'))
    result = _live(
        'ft_tde',
        spy,
        command_delay=0.8,
        delay_distribution='uniform',
        delay_compensation='measured',
        duration=0.05,
        seed=3,
    )
    delays = np.array(spy.delays)
    assert delays.size == result.torque.shape[0]
    assert np.all((delays >= 0.0) & (delays <= 0.8 * PERIOD)) and np.ptp(delays) > 0.4 * PERIOD
    spy = _Recording(_controller('ft_tde'))
    _live(
        'ft_tde',
        spy,
        command_delay=0.8,
        delay_distribution='uniform',
        delay_compensation='nominal',
        duration=0.05,
    )
    assert spy.delays == [pytest.approx(0.4 * PERIOD)]


def test_jitter_keeps_samples_within_bounds_and_stamps_at_publish_come_later():
    result = _live('fidc', jitter=0.4, stamp_latency=0.15, duration=0.5)
    nominal = PERIOD * np.arange(result.sample_time.size)
    offsets = (result.sample_time - nominal) / PERIOD
    assert np.all(np.abs(offsets) <= 0.4) and offsets.std() > 0.15  # uniform ±0.4: std 0.23
    latency = (result.stamp - result.sample_time) / PERIOD
    assert np.all((latency >= 0.0) & (latency <= 0.15)) and latency.max() > 0.1
    assert np.all(np.diff(result.stamp) > 0.0)


def test_lost_commands_are_about_the_given_share():
    result = _live('fidc', loss_probability=0.2)
    assert 150 <= result.commands_lost <= 250  # 1001 commands, 20 %: mean 200, std 13


def test_a_torque_beyond_the_bound_is_divergence():
    result = _live('ft_tde', divergence_torque=10.0)  # the start needs ~2 kN·m
    assert result.diverged and 'N·m' in result.divergence
    assert math.isinf(result.rms_worst) and np.isnan(result.rms_error).all()


def test_the_same_seed_gives_the_same_run_and_another_seed_another():
    timing = {'jitter': 0.2, 'command_delay': 1.0, 'delay_distribution': 'uniform'}
    first, again = _live('tdc', seed=1, **timing), _live('tdc', seed=1, **timing)
    other = _live('tdc', seed=2, **timing)
    np.testing.assert_array_equal(first.error, again.error)
    assert not np.array_equal(first.sample_time, other.sample_time)


@pytest.mark.parametrize(
    'field, value',
    [
        ('period', 0.0),
        ('duration', 1e-4),
        ('jitter', 0.5),
        ('jitter', -0.1),
        ('command_delay', -1.0),
        ('command_delay', math.nan),
        ('loss_probability', 1.0),
        ('stamp_latency', -0.1),
        ('stamp_latency', 0.7),  # with jitter 0.2: 2 j + ℓ ≥ 1, stamps could go backwards
        ('delay_distribution', 'gaussian'),
        ('effort_report', 'filtered'),
        ('delay_compensation', 'guess'),
        ('settle_time', 5.0),
        ('divergence_error', 0.0),
        ('divergence_torque', math.inf),
        ('effort_feedback', 'yes'),
        ('seed', 1.5),
        ('jitter', '0.1'),
    ],
)
def test_invalid_scenarios_are_parameter_errors(field, value):
    base = {'duration': 1.0, 'jitter': 0.2}
    with pytest.raises(ParameterError, match=field):
        LiveLoopScenario(**{**base, field: value})


def test_a_controller_for_another_arm_is_refused():
    scenario = LiveLoopScenario(duration=0.1, settle_time=0.0)
    with pytest.raises(ParameterError):
        simulate_live_loop(
            make_controller('tdc', 3, inertia_bar=1.0), _TwoLinkRk4(), None, scenario
        )
    with pytest.raises(ParameterError):
        simulate_live_loop(_controller('tdc'), _TwoLinkRk4(), paper_reference(2), {'jitter': 0.1})
