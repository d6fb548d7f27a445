# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""TDE: the estimate derived from (2)–(4), against hand values and a known plant."""

import math

import numpy as np
import pytest

from ftde_control.core import TdeParams, TimeDelayEstimator


def test_estimate_is_mean_acceleration_minus_normalized_previous_torque():
    estimator = TimeDelayEstimator(TdeParams(2, inertia_bar=[2.0, 4.0]))
    estimator.accept(np.zeros(2), torque=np.array([2.0, 4.0]))  # M̄⁻¹τ = (1, 1)
    np.testing.assert_allclose(estimator.propose(np.array([3.0, -1.0]), dt=1e-3), [2.0, -2.0])


def test_propose_is_pure_until_accept():
    estimator = TimeDelayEstimator(TdeParams(2, inertia_bar=1.0, filter_time_constant=1e-3))
    estimator.propose(np.array([5.0, 5.0]), 1e-3)
    np.testing.assert_array_equal(estimator.estimate, [0.0, 0.0])


def test_low_pass_is_exactly_discretized():
    estimator = TimeDelayEstimator(TdeParams(2, inertia_bar=1.0, filter_time_constant=2e-3))
    beta = 1.0 - math.exp(-0.5)  # dt / T_w = 1 ms / 2 ms
    np.testing.assert_allclose(
        estimator.propose(np.array([2.0, -4.0]), 1e-3), beta * np.array([2.0, -4.0])
    )


def test_constant_uncertainty_is_recovered_exactly_on_a_linear_plant():
    """Plant M q̈ = τ + d with constant M ≠ M̄ and constant d: w = q̈ − M̄⁻¹τ.

    The TDE of eq. (5) as printed would subtract q̈_d as well; the derived one has no bias.
    """
    mass = np.diag([3.0, 5.0])
    d = np.array([0.7, -1.3])
    inertia_bar = np.diag([2.0, 4.0])
    estimator = TimeDelayEstimator(TdeParams(2, inertia_bar=inertia_bar))
    dt = 1e-3
    velocity = np.zeros(2)
    torque = np.array([1.0, 2.0])
    for _ in range(5):
        acceleration = np.linalg.solve(mass, torque + d)
        new_velocity = velocity + dt * acceleration
        w_hat = estimator.propose((new_velocity - velocity) / dt, dt)
        estimator.accept(w_hat, torque)
        velocity = new_velocity
    np.testing.assert_allclose(
        w_hat, acceleration - np.linalg.solve(inertia_bar, torque), rtol=1e-9
    )


def test_reset_forgets_history():
    estimator = TimeDelayEstimator(TdeParams(2, inertia_bar=1.0))
    estimator.accept(np.ones(2), np.ones(2))
    estimator.reset()
    np.testing.assert_array_equal(estimator.estimate, [0.0, 0.0])
    np.testing.assert_array_equal(estimator.propose(np.array([1.0, 2.0]), 1e-3), [1.0, 2.0])


@pytest.mark.parametrize('dt', [1e-3, 5e-3])
def test_estimate_uses_given_period(dt):
    estimator = TimeDelayEstimator(TdeParams(1, inertia_bar=1.0, filter_time_constant=1e-2))
    expected = (1.0 - math.exp(-dt / 1e-2)) * 1.0
    assert estimator.propose(np.array([1.0]), dt)[0] == pytest.approx(expected)


@pytest.mark.parametrize('time_constant', [0.0, 4e-3])
def test_propose_from_velocity_is_propose_on_the_mean_acceleration(time_constant):
    estimator = TimeDelayEstimator(
        TdeParams(2, inertia_bar=[[3.0, 0.5], [0.5, 2.0]], filter_time_constant=time_constant)
    )
    estimator.accept([0.3, -0.1], torque=[2.0, 4.0])
    velocity, previous, dt = [0.012, -0.4], [0.01, -0.39], 1.3e-3
    mean_acceleration = [(v - v0) / dt for v, v0 in zip(velocity, previous)]
    for applied in (None, [1.0, -1.0]):
        np.testing.assert_allclose(
            estimator.propose_from_velocity(velocity, previous, dt, applied),
            estimator.propose(mean_acceleration, dt, applied),
            rtol=1e-13,
        )
