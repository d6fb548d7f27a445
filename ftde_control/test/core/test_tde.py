# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""TDE: the estimate derived from (2)–(4), against hand values and a known plant.

The estimator proposes from two velocities, as the laws call it; ``_mean`` feeds it a given
mean acceleration a over dt as the velocities (0, a·dt).
"""

import math

import numpy as np
import pytest

from ftde_control.core import TdeParams, TimeDelayEstimator


def _mean(estimator, mean_acceleration, dt, applied_torque=None):
    """Propose ŵ for a mean acceleration (n, rad/s²) over dt: velocities 0 and a·dt."""
    velocity = [a * dt for a in mean_acceleration]
    return estimator.propose_from_velocity(
        dt,
        velocity=velocity,
        previous_velocity=[0.0] * len(velocity),
        applied_torque=applied_torque,
    )


def test_estimate_is_mean_acceleration_minus_normalized_previous_torque():
    estimator = TimeDelayEstimator(TdeParams(2, inertia_bar=[2.0, 4.0]))
    estimator.accept(np.zeros(2), torque=np.array([2.0, 4.0]))  # M̄⁻¹τ = (1, 1)
    np.testing.assert_allclose(_mean(estimator, [3.0, -1.0], dt=1e-3), [2.0, -2.0])


def test_propose_is_pure_until_accept():
    estimator = TimeDelayEstimator(TdeParams(2, inertia_bar=1.0, filter_time_constant=1e-3))
    _mean(estimator, [5.0, 5.0], 1e-3)
    np.testing.assert_array_equal(estimator.estimate, [0.0, 0.0])


def test_low_pass_is_exactly_discretized():
    estimator = TimeDelayEstimator(TdeParams(2, inertia_bar=1.0, filter_time_constant=2e-3))
    beta = 1.0 - math.exp(-0.5)  # dt / T_w = 1 ms / 2 ms
    np.testing.assert_allclose(_mean(estimator, [2.0, -4.0], 1e-3), beta * np.array([2.0, -4.0]))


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
        w_hat = estimator.propose_from_velocity(
            dt, velocity=new_velocity.tolist(), previous_velocity=velocity.tolist()
        )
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
    np.testing.assert_allclose(_mean(estimator, [1.0, 2.0], 1e-3), [1.0, 2.0], rtol=1e-12)


@pytest.mark.parametrize('dt', [1e-3, 5e-3])
def test_estimate_uses_given_period(dt):
    estimator = TimeDelayEstimator(TdeParams(1, inertia_bar=1.0, filter_time_constant=1e-2))
    expected = (1.0 - math.exp(-dt / 1e-2)) * 1.0
    assert _mean(estimator, [1.0], dt)[0] == pytest.approx(expected)


@pytest.mark.parametrize('time_constant', [0.0, 4e-3])
def test_the_estimate_is_eq_5_on_the_mean_acceleration_of_two_velocities(time_constant):
    """Hand formula: ŵ = ŵ⁻ + β (ā − M̄⁻¹τ − ŵ⁻), ā = (q̇ − q̇⁻)/dt, β = 1 without the filter."""
    inertia_bar = np.array([[3.0, 0.5], [0.5, 2.0]])
    estimator = TimeDelayEstimator(
        TdeParams(2, inertia_bar=inertia_bar, filter_time_constant=time_constant)
    )
    previous_estimate = np.array([0.3, -0.1])
    estimator.accept(previous_estimate, torque=[2.0, 4.0])
    velocity, previous, dt = np.array([0.012, -0.4]), np.array([0.01, -0.39]), 1.3e-3
    beta = 1.0 if time_constant == 0.0 else 1.0 - math.exp(-dt / time_constant)
    for applied in (None, [1.0, -1.0]):
        torque = np.array([2.0, 4.0] if applied is None else applied)
        raw = (velocity - previous) / dt - np.linalg.solve(inertia_bar, torque)
        np.testing.assert_allclose(
            estimator.propose_from_velocity(
                dt,
                velocity=velocity.tolist(),
                previous_velocity=previous.tolist(),
                applied_torque=applied,
            ),
            previous_estimate + beta * (raw - previous_estimate),
            rtol=1e-13,
        )


def test_the_velocities_are_keyword_only():
    """Two (n,) velocities cannot trade places unnoticed: positional vectors are refused."""
    estimator = TimeDelayEstimator(TdeParams(1, inertia_bar=1.0))
    with pytest.raises(TypeError):
        estimator.propose_from_velocity(1e-3, [1.0], [0.0])
    assert estimator.propose_from_velocity(1e-3, previous_velocity=[0.0], velocity=[1e-3]) == [
        pytest.approx(1.0)
    ]
