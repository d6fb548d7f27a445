# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The paper's claims, checked on the analytic plant, and an n = 3 arm."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ftde_control.analysis import compute_metrics, simulate
from ftde_control.core import FtHinfGains, SineReference, make_controller, paper_reference
from ftde_sim.plants import paper_two_link_plant
from ftde_sim.reproduce import run_paper_scenario


@pytest.fixture(scope='module')
def paper_runs():
    records, _ = run_paper_scenario(('ft_tde', 'ft_tde_ob', 'fidc'), duration=5.0, rate_hz=1000.0)
    return records, {law: compute_metrics(r, FtHinfGains(2)) for law, r in records.items()}


def test_ft_tde_responds_within_0_3_s(paper_runs):
    _, metrics = paper_runs
    assert metrics['ft_tde']['response_time_s'] < 0.3


def test_ft_tde_steady_error_below_fidc(paper_runs):
    _, metrics = paper_runs
    ft, fidc = (
        metrics['ft_tde']['steady_max_abs_error_rad'],
        metrics['fidc']['steady_max_abs_error_rad'],
    )
    assert all(a < b for a, b in zip(ft, fidc))


def test_ft_tde_ob_faster_than_fidc(paper_runs):
    _, metrics = paper_runs
    assert metrics['ft_tde_ob']['response_time_s'] < metrics['fidc']['response_time_s']


def test_output_feedback_tracks_worse_than_state_feedback_but_converges(paper_runs):
    # the paper: "the tracking errors [of FT-TDE-OB] are more than other controllers"
    _, metrics = paper_runs
    ob, ft = metrics['ft_tde_ob']['rms_error_rad'], metrics['ft_tde']['rms_error_rad']
    assert all(a > b for a, b in zip(ob, ft))
    assert max(metrics['ft_tde_ob']['steady_max_abs_error_rad']) < 1e-3


@pytest.mark.parametrize('law, measured', [('ft_tde', 1.301e-3), ('ft_tde_ob', 4.273e-4)])
def test_l2_gain_bound_holds_with_the_measured_margin(paper_runs, law, measured):
    # (19) holds if the ratio is <= 1, but at ~1e-3 that alone would pass almost any change.
    # The run is a deterministic fixed-step simulation, so the ratio is pinned to 2 %: it moves
    # by +20 % when M-bar's first entry goes from 7.5 to 8.0, by x2.5 when L1 goes from 20 to 18,
    # and (with w-tilde in the denominator) down when TDE estimates worse. Rounding differences
    # (another CPU) are far below 2 %; NUMBA_DISABLE_JIT=1 gives the same digits.
    _, metrics = paper_runs
    ratio = metrics[law]['dissipation_ratio']
    assert 0.0 < ratio <= 1.0
    assert ratio == pytest.approx(measured, rel=0.02)


def test_tde_estimate_tracks_true_uncertainty(paper_runs):
    """ŵ_k estimates w over the previous period: compare with the true w one sample earlier."""
    records, _ = paper_runs
    record = records['ft_tde']
    after = (record.t >= 0.5)[1:]
    w_true, w_hat = record.w_true[:-1][after], record.w_hat[1:][after]
    scale = np.abs(w_true).max(axis=0)
    assert np.all(scale > 1.0)  # w is far from zero on this trajectory: the check has teeth
    assert np.all(np.abs(w_hat - w_true).max(axis=0) < 0.02 * scale)


def test_observer_velocity_tracks_true_velocity(paper_runs):
    records, _ = paper_runs
    record = records['ft_tde_ob']
    after = record.t >= 0.5
    error = np.abs(record.velocity_estimate[after] - record.dq[after]).max()
    assert error < 0.01 * np.abs(record.dq[after]).max()


def test_ft_tde_ob_converges_at_200_hz():
    plant = paper_two_link_plant()
    record = simulate(
        make_controller('ft_tde_ob', 2, design_period=5e-3), plant, paper_reference(2), 3.0, 200.0
    )
    metrics = compute_metrics(record)
    assert metrics['response_time_s'] is not None and metrics['response_time_s'] < 1.0
    assert max(metrics['steady_max_abs_error_rad']) < 0.01


class ThreeJointArm:
    """A 3-joint test arm with configuration-dependent inertia, velocity coupling and gravity.

    It is not one of the library's models on purpose: TDE must not care what the arm is.
    """

    n_joints = 3

    def __init__(self):
        self.time = 0.0
        self.state = np.array([0.3, -0.2, 0.1, 0.0, 0.0, 0.0])

    @staticmethod
    def mass_matrix(q):
        c1, c2 = math.cos(q[1]), math.cos(q[2])
        return np.array(
            [
                [6.0 + 1.5 * c1, 0.8 * c1, 0.2 * c2],
                [0.8 * c1, 4.0 + 0.5 * c2, 0.3 * c2],
                [0.2 * c2, 0.3 * c2, 2.0],
            ]
        )

    @staticmethod
    def bias(q, dq):
        return 0.4 * np.sin(q) * dq**2 + 0.3 * dq + 3.0 * np.cos(q) + np.array([0.5, -0.3, 0.2])

    @property
    def position(self):
        return self.state[:3].copy()

    @property
    def velocity(self):
        return self.state[3:].copy()

    def acceleration(self, tau):
        q, dq = self.state[:3], self.state[3:]
        return np.linalg.solve(self.mass_matrix(q), tau - self.bias(q, dq))

    def step(self, tau, dt):
        def rhs(_t, s):
            return np.concatenate(
                [s[3:], np.linalg.solve(self.mass_matrix(s[:3]), tau - self.bias(s[:3], s[3:]))]
            )

        start_acceleration = self.acceleration(tau)
        self.state = solve_ivp(rhs, (0.0, dt), self.state, rtol=1e-9, atol=1e-11).y[:, -1]
        self.time += dt
        return start_acceleration


@pytest.mark.parametrize('law', ['ft_tde', 'ft_tde_ob', 'tdc', 'fidc'])
def test_three_joint_arm_tracks(law):
    from ftde_control.core import configuration_grid, tde_contraction

    inertia_bar = np.diag([5.0, 3.5, 1.8])
    grid = configuration_grid([-np.pi] * 3, [np.pi] * 3, 9)
    assert tde_contraction(ThreeJointArm.mass_matrix, inertia_bar, grid) < 1.0  # (A5) for this arm

    class NominalModel:  # FIDC's belief: 10 % off, no coupling terms
        n_joints = 3

        def mass_matrix(self, q):
            return 0.9 * ThreeJointArm.mass_matrix(q)

        def coriolis_vector(self, q, dq):
            return np.zeros(3)

        def gravity_vector(self, q):
            return 2.7 * np.cos(q)

    params = {'fidc': dict(model=NominalModel())}.get(law, dict(inertia_bar=inertia_bar))
    reference = SineReference(3, amplitude=[0.5, 0.4, 0.3], frequency_hz=[0.5, 0.7, 0.9])
    record = simulate(make_controller(law, 3, **params), ThreeJointArm(), reference, 2.0, 1000.0)
    metrics = compute_metrics(record, FtHinfGains(3), steady_from=1.5)
    assert metrics['response_time_s'] is not None and metrics['response_time_s'] < 1.5
    assert max(metrics['steady_max_abs_error_rad']) < 0.01
