# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The analytic two-link plant: eq. (23) values, physics, and integration accuracy."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ftde_control.models import TABLE1_ACTUAL, TwoLinkModel, TwoLinkParameters
from ftde_sim.plants import (
    NO_DISTURBANCE,
    PaperDisturbance,
    PlantError,
    TwoLinkPlant,
    paper_two_link_plant,
)


def test_free_motion_conserves_kinetic_energy():
    """With τ = 0, no disturbance, no gravity, ½ q̇ᵀ M q̇ is constant iff C is consistent with M."""
    plant = TwoLinkPlant(TABLE1_ACTUAL, NO_DISTURBANCE)
    plant.reset(np.array([0.1, 0.4]), np.array([2.0, -3.0]))
    model = plant.model

    def energy():
        return 0.5 * plant.velocity @ model.mass_matrix(plant.position) @ plant.velocity

    start = energy()
    for _ in range(2000):
        plant.step(np.zeros(2), 1e-3)
    assert energy() == pytest.approx(start, rel=1e-9)


def test_rk4_matches_dop853_under_held_torque():
    """Piecewise-constant torque for 1 s: compiled RK4 against scipy on the pure-Python model."""
    plant = paper_two_link_plant()
    model, disturbance = plant.model, PaperDisturbance()
    rng = np.random.default_rng(3)
    torques = rng.uniform(-20.0, 20.0, size=(1000, 2))
    state = np.array([0.2, 0.2, 0.0, 0.0])
    for tau in torques:

        def rhs(_t, s, tau=tau):
            f = tau + np.array([disturbance(s[0], s[2]), disturbance(s[1], s[3])])
            return [s[2], s[3], *model.forward_dynamics(s[:2], s[2:], f)]

        state = solve_ivp(rhs, (0.0, 1e-3), state, method='DOP853', rtol=1e-12, atol=1e-13).y[:, -1]
        plant.step(tau, 1e-3)
    np.testing.assert_allclose(plant.position, state[:2], atol=1e-9)
    np.testing.assert_allclose(plant.velocity, state[2:], atol=1e-8)


def test_integration_is_independent_of_the_step_split():
    a, b = paper_two_link_plant(), paper_two_link_plant()
    tau = np.array([3.0, -1.0])
    a.step(tau, 1e-2)
    for _ in range(10):
        b.step(tau, 1e-3)
    np.testing.assert_allclose(a.position, b.position, atol=1e-10)
    assert a.time == pytest.approx(b.time)


def test_paper_disturbance_values():
    d = PaperDisturbance()
    assert d(0.5, 2.0) == pytest.approx(0.5 * 4.0 + 0.2 * 0.5 + 0.1)
    plant = paper_two_link_plant()
    np.testing.assert_allclose(plant.disturbance(), [0.2 * 0.2 + 0.1] * 2)


def test_acceleration_solves_the_dynamics():
    plant = paper_two_link_plant(gravity=9.81)
    tau = np.array([5.0, 1.0])
    q, dq = plant.position, plant.velocity
    model = plant.model
    expected = np.linalg.solve(
        model.mass_matrix(q),
        tau + plant.disturbance() - model.coriolis_vector(q, dq) - model.gravity_vector(q),
    )
    np.testing.assert_allclose(plant.acceleration(tau), expected)


def test_invalid_inputs_are_refused():
    plant = paper_two_link_plant()
    with pytest.raises(PlantError, match='torque'):
        plant.step(np.array([np.nan, 0.0]), 1e-3)
    with pytest.raises(PlantError, match='dt'):
        plant.step(np.zeros(2), 0.0)
    with pytest.raises(PlantError):
        plant.reset(np.zeros(3), np.zeros(2))
    np.testing.assert_array_equal(plant.position, [0.2, 0.2])  # nothing changed


def test_closed_loop_result_does_not_depend_on_the_integration_step():
    """The plant's accuracy is set by max_step, not by the controller: 1 ms vs 0.1 ms substeps."""
    from ftde_control.analysis import simulate
    from ftde_control.core import make_controller, paper_reference

    runs = [
        simulate(
            make_controller('ft_tde', 2), paper_two_link_plant(max_step=h), paper_reference(2), 2.0
        )
        for h in (1e-3, 1e-4)
    ]
    np.testing.assert_allclose(runs[0].q, runs[1].q, atol=1e-9)


def test_divergence_is_an_error_and_keeps_the_last_good_state():
    plant = paper_two_link_plant()
    with pytest.raises(PlantError, match='diverged'):
        for _ in range(100000):  # a large constant torque with τ_d ∝ q̇² escapes in finite time
            good_position, good_time = plant.position, plant.time
            plant.step(np.array([1e4, 1e4]), 1e-3)
    np.testing.assert_array_equal(plant.position, good_position)
    assert plant.time == good_time and np.all(np.isfinite(plant.position))


def test_step_returns_the_acceleration_at_its_start():
    plant = paper_two_link_plant()
    tau = np.array([4.0, -2.0])
    expected = plant.acceleration(tau)
    np.testing.assert_array_equal(plant.step(tau, 1e-3), expected)


def test_step_floats_is_step_on_lists():
    arrays, floats = paper_two_link_plant(gravity=9.81), paper_two_link_plant(gravity=9.81)
    rng = np.random.default_rng(5)
    for tau in rng.uniform(-20.0, 20.0, size=(50, 2)):
        start_acceleration = arrays.step(tau, 1.5e-3)  # two substeps
        q, dq, got = floats.step_floats(tau.tolist(), 1.5e-3)
        assert all(type(x) is float for x in q + dq + got)
        np.testing.assert_array_equal(got, start_acceleration)
        np.testing.assert_array_equal(q, arrays.position)
        np.testing.assert_array_equal(dq, arrays.velocity)
    with pytest.raises(PlantError, match='torque'):
        floats.step_floats([math.inf, 0.0], 1e-3)


_INTERPRETED_RUN = """
import json, types, numpy as np
from ftde_sim.plants import paper_two_link_plant, two_link
assert isinstance(two_link._rk4_held_torque, types.FunctionType)  # really interpreted
plant = paper_two_link_plant(gravity=9.81)
torques = np.random.default_rng(11).uniform(-30, 30, (500, 2))
accelerations = [plant.step(tau, 1e-3).tolist() for tau in torques]
print(json.dumps({'q': plant.position.tolist(), 'dq': plant.velocity.tolist(), 'a': accelerations}))
"""


def test_the_compiled_arm_is_the_same_python_run_interpreted():
    """The numba kernels are plain Python: with NUMBA_DISABLE_JIT they run as such and agree."""
    import json
    import os
    import subprocess
    import sys

    result = subprocess.run(
        [sys.executable, '-c', _INTERPRETED_RUN],
        env={**os.environ, 'NUMBA_DISABLE_JIT': '1'},
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    interpreted = json.loads(result.stdout)
    from ftde_sim.plants import two_link

    assert hasattr(two_link._rk4_held_torque, 'signatures')  # and here compiled
    plant = paper_two_link_plant(gravity=9.81)
    accelerations = [
        plant.step(tau, 1e-3) for tau in np.random.default_rng(11).uniform(-30, 30, (500, 2))
    ]
    np.testing.assert_allclose(accelerations, interpreted['a'], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(plant.position, interpreted['q'], rtol=1e-12)
    np.testing.assert_allclose(plant.velocity, interpreted['dq'], rtol=1e-12)


def test_plant_integrates_the_controller_packages_model():
    """The compiled kernels and ftde_control's pure-Python eq. (23) give the same q̈."""
    parameters = TwoLinkParameters(**{**TABLE1_ACTUAL.__dict__, 'gravity': 9.81})
    plant = TwoLinkPlant(parameters, NO_DISTURBANCE)
    model = TwoLinkModel(parameters)
    rng = np.random.default_rng(5)
    for q, dq, tau in zip(
        rng.uniform(-3, 3, (50, 2)), rng.uniform(-5, 5, (50, 2)), rng.uniform(-50, 50, (50, 2))
    ):
        plant.reset(q, dq)
        np.testing.assert_allclose(
            plant.acceleration(tau), model.forward_dynamics(q, dq, tau), rtol=1e-13, atol=1e-12
        )


def test_the_kernel_and_paper_disturbance_share_one_definition_of_tau_d():
    """τ_d = a q̇² + b q + c is add_disturbance, in the RK4 kernel and in PaperDisturbance."""
    from ftde_sim.plants.two_link import _forward_dynamics, add_disturbance

    disturbance = PaperDisturbance(0.7, -0.3, 0.05)
    coefficients = disturbance.coefficients
    assert coefficients == (0.7, -0.3, 0.05)
    plant = TwoLinkPlant(TABLE1_ACTUAL, disturbance)
    rng = np.random.default_rng(8)
    for q, dq, tau in zip(
        rng.uniform(-3, 3, (20, 2)), rng.uniform(-5, 5, (20, 2)), rng.uniform(-50, 50, (20, 2))
    ):
        (q1, q2), (dq1, dq2), (tau1, tau2) = q.tolist(), dq.tolist(), tau.tolist()
        assert disturbance(q1, dq1) == add_disturbance(coefficients, 0.0, q1, dq1)
        assert disturbance(q1, dq1) == 0.7 * dq1 * dq1 - 0.3 * q1 + 0.05
        plant.reset(q, dq)
        start_acceleration = plant.step_floats([tau1, tau2], 1e-3)[2]
        assert start_acceleration == list(
            _forward_dynamics(
                plant.model.constants,
                q1,
                q2,
                dq1,
                dq2,
                add_disturbance(coefficients, tau1, q1, dq1),
                add_disturbance(coefficients, tau2, q2, dq2),
            )
        )
