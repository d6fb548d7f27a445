# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""High-gain observer: stable discretization at any period, convergence, TDE-loop stability."""

import math

import numpy as np
import pytest

from ftde_control.core import (
    HighGainObserver,
    ObserverGains,
    observer_correction_gains,
    observer_tde_error_matrix,
    observer_tde_spectral_radius,
)


def _track_sine(rate_hz, gains=ObserverGains(), duration=0.5, input_known=True):
    """Observe q = sin(2πt) from q(0) with a wrong initial velocity; |velocity error| over time."""
    dt = 1.0 / rate_hz
    omega = 2.0 * math.pi
    observer = HighGainObserver(gains, 1)
    observer.reset(np.array([0.0]), np.array([omega + 1.0]))  # 1 rad/s wrong
    errors = []
    steps = int(round(duration * rate_hz))
    for k in range(1, steps + 1):
        t_previous, t = (k - 1) * dt, k * dt
        # mean acceleration over the period, as a held torque produces
        u = (
            np.array([omega * (math.cos(omega * t) - math.cos(omega * t_previous)) / dt])
            if input_known
            else np.zeros(1)
        )
        position, velocity = observer.propose(dt, np.array([math.sin(omega * t)]), u=u)
        observer.accept(position, velocity)
        errors.append(abs(velocity[0] - omega * math.cos(omega * t)))
    return np.array(errors)


@pytest.mark.parametrize('rate_hz', [1000.0, 200.0])
def test_velocity_error_converges_with_known_input(rate_hz):
    errors = _track_sine(rate_hz)  # starts 1 rad/s off
    assert errors[0] < 1.0
    assert errors[int(0.1 * rate_hz) :].max() < 1e-3


@pytest.mark.parametrize('rate_hz', [1000.0, 200.0])
def test_velocity_error_stays_small_without_input(rate_hz):
    # Without u the observer still tracks, with an error of order ε²·q⃛-ish: bounded and small.
    errors = _track_sine(rate_hz, input_known=False)
    assert errors[int(0.1 * rate_hz) :].max() < 0.1


def test_error_poles_are_the_mapped_continuous_poles():
    gains = ObserverGains()
    for dt in (1e-4, 1e-3, 5e-3):
        k1, k2 = observer_correction_gains(gains, dt)
        error_map = (np.eye(2) - np.array([[k1], [k2]]) @ np.array([[1.0, 0.0]])) @ np.array(
            [[1.0, dt], [0.0, 1.0]]
        )
        np.testing.assert_allclose(
            np.sort_complex(np.linalg.eigvals(error_map)),
            np.sort_complex(np.exp(gains.continuous_poles * dt)),
            atol=1e-12,
        )


@pytest.mark.parametrize(
    'h1, h2', [(1.0, 1.0), (2.0, 1.0), (3.0, 1.0)]
)  # complex, repeated, real poles
def test_gains_tend_to_continuous_observer_as_dt_vanishes(h1, h2):
    gains = ObserverGains(h1=h1, h2=h2)
    dt = 1e-7
    k1, k2 = observer_correction_gains(gains, dt)
    assert k1 / dt == pytest.approx(h1 / gains.epsilon, rel=1e-3)
    assert k2 / dt == pytest.approx(h2 / gains.epsilon**2, rel=1e-3)


def test_explicit_euler_would_sit_on_the_stability_boundary():
    # the reason for the exact discretization: |1 + λ dt| = 1 with the paper's gains at 1 kHz
    poles = ObserverGains().continuous_poles
    assert np.abs(1.0 + poles * 1e-3) == pytest.approx([1.0, 1.0])
    assert np.all(np.abs(np.exp(poles * 1e-3)) < 0.61)


def test_unfiltered_tde_through_observer_diverges_at_1khz():
    # DESIGN.md: h1·L = ε puts the continuous loop on the Routh boundary; discretely it is unstable
    assert observer_tde_spectral_radius(ObserverGains(), 0.0, 1e-3) > 1.0


@pytest.mark.parametrize('dt', np.logspace(-5, -1, 25))
def test_default_filtered_loop_is_stable_at_every_period(dt):
    assert observer_tde_spectral_radius(ObserverGains(), 4e-3, dt) < 1.0


def test_loop_radius_at_1khz_matches_documented_value():
    assert observer_tde_spectral_radius(ObserverGains(), 4e-3, 1e-3) == pytest.approx(
        0.752, abs=1e-3
    )


def test_error_matrix_predicts_simulated_loop():
    """The 3×3 map is the real loop: simulate observer + TDE on a constant-w double integrator."""
    from ftde_control.core import TdeParams, TimeDelayEstimator

    gains, dt, w = ObserverGains(), 1e-3, 3.0
    observer = HighGainObserver(gains, 1)
    observer.reset(np.array([0.1]), np.array([0.0]))  # position error 0.1 rad, w unknown
    estimator = TimeDelayEstimator(TdeParams(1, inertia_bar=1.0, filter_time_constant=4e-3))
    q, v, u_known = 0.0, 0.0, 0.0
    error = np.array([0.0 - 0.1, 0.0, w])
    matrix = observer_tde_error_matrix(gains, 4e-3, dt)
    for _ in range(20):
        q, v = q + dt * v + 0.5 * dt * dt * (u_known + w), v + dt * (u_known + w)
        previous_velocity = observer.velocity
        position, velocity = observer.propose(
            dt, np.array([q]), u=np.array([u_known]) + estimator.estimate
        )
        w_hat = estimator.propose_from_velocity(
            dt, velocity=velocity, previous_velocity=previous_velocity
        )
        observer.accept(position, velocity)
        estimator.accept(w_hat, np.array([u_known]), [q])
        error = matrix @ error
        np.testing.assert_allclose(
            [q - position[0], v - velocity[0], w - w_hat[0]], error, atol=1e-9
        )


def test_cached_gains_are_the_gains_of_each_measured_period():
    """Periods that differ in the last bits (as t_k − t_{k−1} do) each get their own exact gains."""
    gains = ObserverGains()
    cached, fresh = HighGainObserver(gains, 1), HighGainObserver(gains, 1)
    times = (np.arange(200) * 1e-3).tolist() + [
        0.25,
        0.2513,
        0.2531,
    ]  # irregular periods at the end
    for t_previous, t in zip(times, times[1:]):
        dt = t - t_previous
        q = [math.sin(t)]
        position, velocity = cached.propose(dt, q, u=[0.0])
        cached.accept(position, velocity)
        fresh._gains_by_period.clear()  # recompute every time
        assert (position, velocity) == fresh.propose(dt, q, u=[0.0])
        fresh.accept(position, velocity)
    assert len(cached._gains_by_period) <= 64


def test_the_input_is_keyword_only():
    """The measured position and the input (both (n,)) cannot trade places unnoticed."""
    observer = HighGainObserver(ObserverGains(), 1)
    with pytest.raises(TypeError):
        observer.propose(1e-3, [0.0], [1.0])
    assert observer.propose(1e-3, [0.0], u=[0.0]) == ([0.0], [0.0])
