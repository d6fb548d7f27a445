# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""TDE: the estimate derived from (2)–(4), against hand values and a known plant.

The estimator proposes from two velocities, as the laws call it; ``_mean`` feeds it a given
mean acceleration a over dt as the velocities (0, a·dt).
"""

import math

import numpy as np
import pytest

from ftde_control.core import ParameterError, TdeParams, TimeDelayEstimator, make_controller
from ftde_control.core.linalg import ConfigurationInertia
from ftde_control.models.two_link import TABLE1_ACTUAL, TABLE1_NOMINAL, TwoLinkModel

#: the configuration of a torque, where the constant M̄ does not depend on it
Q0 = [0.0, 0.0]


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
    estimator.accept(np.zeros(2), torque=np.array([2.0, 4.0]), q=Q0)  # M̄⁻¹τ = (1, 1)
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
        estimator.accept(w_hat, torque, Q0)
        velocity = new_velocity
    np.testing.assert_allclose(
        w_hat, acceleration - np.linalg.solve(inertia_bar, torque), rtol=1e-9
    )


def test_reset_forgets_history():
    estimator = TimeDelayEstimator(TdeParams(2, inertia_bar=1.0))
    estimator.accept(np.ones(2), np.ones(2), Q0)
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
    estimator.accept(previous_estimate, torque=[2.0, 4.0], q=Q0)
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


class _Counting:
    """A model whose M(q) is a fixed matrix; counts the calls."""

    def __init__(self, matrix):
        self.matrix, self.calls = np.asarray(matrix, dtype=float), 0

    def mass_matrix(self, q):
        self.calls += 1
        return self.matrix


def _loop(controller, plant_model, steps=1500, dt=1e-3):
    """Run a law on the eq. (23) arm (semi-implicit Euler, disturbance-free); return errors."""
    q, dq = np.array([0.2, 0.2]), np.zeros(2)
    controller.reset(0.0, q)
    errors, torques = [], []
    for k in range(steps):
        t = k * dt
        q_ref = np.array([np.sin(np.pi * t), 0.5 * np.sin(np.pi * t)]) + 0.2
        dq_ref = np.array([np.pi * np.cos(np.pi * t), 0.5 * np.pi * np.cos(np.pi * t)])
        ddq_ref = -(np.pi**2) * (q_ref - 0.2)
        tau = controller.step(t, q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=dq)
        errors.append(q - q_ref)
        torques.append(tau)
        ddq = np.linalg.solve(plant_model.mass_matrix(q), tau - plant_model.coriolis_vector(q, dq))
        dq = dq + dt * ddq
        q = q + dt * dq
    return np.array(errors), np.array(torques)


@pytest.mark.parametrize('law', ['ft_tde', 'ft_tde_ob', 'tdc'])
def test_a_configuration_inertia_of_a_constant_matrix_is_the_constant_inertia_bar(law):
    matrix = [[7.5, 0.4], [0.4, 6.5]]
    model = _Counting(matrix)
    plant = TwoLinkModel(TABLE1_ACTUAL)
    constant = _loop(make_controller(law, 2, inertia_bar=matrix), plant, steps=300)
    configured = _loop(make_controller(law, 2, inertia_model=model), plant, steps=300)
    np.testing.assert_allclose(configured[1], constant[1], rtol=1e-12, atol=1e-9)
    assert model.calls <= 300 + 1  # one matrix per sample (and one for M̄(0)), shared


def test_inertia_of_the_model_tracks_the_paper_arm_without_a_hand_chosen_inertia_bar():
    """M̄(q) = M_nominal(q) (Table 1's nominal model) on the actual arm: (A5) holds everywhere."""
    plant = TwoLinkModel(TABLE1_ACTUAL)
    errors, torques = _loop(
        make_controller('ft_tde_ob', 2, inertia_model=TwoLinkModel(TABLE1_NOMINAL)), plant
    )
    constant, _ = _loop(make_controller('ft_tde_ob', 2), plant)  # the paper's constant M̄
    assert np.all(np.isfinite(torques))
    steady, steady_constant = np.abs(errors[-500:]).max(), np.abs(constant[-500:]).max()
    # measured: 1.1e-7 against 1.8e-6 rad: TDE is left only what the nominal model misses
    assert steady < 1e-6 and steady < 0.5 * steady_constant, (steady, steady_constant)


def test_inertia_model_arguments_are_validated():
    with pytest.raises(ParameterError, match='not both'):
        make_controller('ft_tde', 2, inertia_bar=1.0, inertia_model=TwoLinkModel(TABLE1_NOMINAL))
    with pytest.raises(ParameterError, match='scales an inertia_model'):
        make_controller('ft_tde', 2, inertia_scale=0.5)
    with pytest.raises(ParameterError, match='mass_matrix'):
        make_controller('ft_tde', 2, inertia_model=object())
    with pytest.raises(ParameterError, match='finite and > 0'):
        ConfigurationInertia(TwoLinkModel(TABLE1_NOMINAL).mass_matrix, 0.0, 2)
    wrong = ConfigurationInertia(lambda q: np.eye(3), 1.0, 2)
    with pytest.raises(ParameterError, match='shape'):
        wrong.at([0.0, 0.0])
