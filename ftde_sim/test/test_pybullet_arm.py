# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The PyBullet arm: real torque control, M against eq. (23), (A5) for its M̄, gravity vectors."""

import math
from pathlib import Path

import numpy as np
import pytest

from ftde_control.analysis import compute_metrics, simulate
from ftde_control.core import (
    PAPER_TWO_LINK_INERTIA_BAR,
    configuration_grid,
    make_controller,
    paper_reference,
    tde_contraction,
)
from ftde_control.models import STANDARD_GRAVITY, TABLE1_ACTUAL, TwoLinkModel
from ftde_control.parameters import ParameterValueError
from ftde_sim.arm_sim_node import planar_gravity
from ftde_sim.demo import INERTIA_BAR
from ftde_sim.plants import PaperDisturbance, PlantError, PybulletArm, shipped_urdf
from ftde_sim.plants.actuators import ActuatorDynamics
from ftde_sim.plants.pybullet_arm import PAPER_ARM_GRAVITY


@pytest.fixture
def arm():
    plant = PybulletArm()
    yield plant
    plant.close()


def test_mass_matrix_is_eq_23_plus_j2_on_the_first_row(arm):
    """A rigid link 2 with inertia J2 adds it to m11, m12 and m22; eq. (23) adds it to m22 only."""
    model = TwoLinkModel(TABLE1_ACTUAL)
    for q2 in (-2.0, 0.0, 0.7):
        q = np.array([0.3, q2])
        expected = model.mass_matrix(q) + TABLE1_ACTUAL.J2 * np.array([[1.0, 1.0], [1.0, 0.0]])
        np.testing.assert_allclose(arm.mass_matrix(q), expected, rtol=1e-9)


def test_torque_control_is_real_and_undamped(arm):
    """Zero torque from rest stays at rest; a torque accelerates as M⁻¹τ predicts (no damping)."""
    arm.reset(np.array([0.2, 0.2]))
    for _ in range(100):
        arm.step(np.zeros(2), 1e-3)
    np.testing.assert_allclose(arm.velocity, 0.0, atol=1e-12)
    tau = np.array([2.0, -1.0])
    expected = np.linalg.solve(arm.mass_matrix(arm.position), tau)
    np.testing.assert_allclose(arm.acceleration(tau), expected, rtol=1e-9)
    arm.step(tau, 1e-3)
    np.testing.assert_allclose(arm.velocity / 1e-3, expected, rtol=0.02)


def test_free_spin_conserves_momentum_energy_without_damping(arm):
    arm.reset(np.array([0.0, 0.0]), np.array([1.0, 0.0]))
    for _ in range(1000):
        arm.step(np.zeros(2), 1e-3)
    energy = 0.5 * arm.velocity @ arm.mass_matrix(arm.position) @ arm.velocity
    assert energy == pytest.approx(0.5 * arm.mass_matrix(np.zeros(2))[0, 0], rel=1e-3)


def test_a5_paper_m_bar_fails_on_pybullet_and_the_demo_m_bar_holds(arm):
    grid = configuration_grid([0.0, -np.pi], [0.0, np.pi], 73)
    assert tde_contraction(arm.mass_matrix, PAPER_TWO_LINK_INERTIA_BAR, grid) == pytest.approx(
        2.22, abs=0.01
    )
    demo_m_bar = np.array(INERTIA_BAR['pybullet']).reshape(2, 2)
    assert tde_contraction(arm.mass_matrix, demo_m_bar, grid) == pytest.approx(0.273, abs=0.005)


def test_ft_tde_ob_tracks_on_pybullet_with_the_paper_disturbance():
    arm = PybulletArm(disturbance=PaperDisturbance())
    try:
        arm.reset(np.array([0.2, 0.2]))
        controller = make_controller(
            'ft_tde_ob', 2, inertia_bar=np.array(INERTIA_BAR['pybullet']).reshape(2, 2)
        )
        metrics = compute_metrics(simulate(controller, arm, paper_reference(2), 3.0))
    finally:
        arm.close()
    assert metrics['response_time_s'] < 0.3
    assert max(metrics['steady_max_abs_error_rad']) < 1e-3


def test_bad_urdf_and_joint_names_are_plant_errors(tmp_path):
    with pytest.raises(PlantError, match='not found'):
        PybulletArm(tmp_path / 'missing.urdf')
    with pytest.raises(PlantError, match='elbow'):
        PybulletArm(joint_names=['joint1', 'elbow'])


def _run(arm, steps=2000, seed=0):
    """Positions, velocities and accelerations under random torques from q = (0.2, 0.2)."""
    rng = np.random.default_rng(seed)
    arm.reset(np.array([0.2, 0.2]))
    rows = []
    for _ in range(steps):
        acceleration = arm.step(rng.normal(0.0, 50.0, 2), 1e-3)
        rows.append(np.concatenate([arm.position, arm.velocity, acceleration]))
    arm.close()
    return np.array(rows)


def test_gravity_is_a_vector_none_for_the_shipped_arm_and_z_down_for_a_urdf(tmp_path):
    arm = PybulletArm()
    np.testing.assert_array_equal(arm.gravity, PAPER_ARM_GRAVITY)
    assert PAPER_ARM_GRAVITY == (0.0, 0.0, 0.0)
    arm.close()
    arm = PybulletArm(shipped_urdf())  # a URDF given, even this one: z up
    np.testing.assert_array_equal(arm.gravity, STANDARD_GRAVITY)
    arm.close()
    for bad in (9.81, (0.0, -9.81), (0.0, float('nan'), 0.0)):
        with pytest.raises(PlantError, match='gravity must be 3 finite values'):
            PybulletArm(gravity=bad)


def test_gravity_along_the_joint_axes_leaves_the_shipped_arm_bit_identical():
    """The Table 1 arm moves in the x-y plane about z: -9.81 z is horizontal, exactly."""
    horizontal = _run(PybulletArm(disturbance=PaperDisturbance()))
    z_down = _run(PybulletArm(gravity=STANDARD_GRAVITY, disturbance=PaperDisturbance()))
    np.testing.assert_array_equal(z_down, horizontal)
    vertical = _run(PybulletArm(gravity=(0.0, -9.81, 0.0), disturbance=PaperDisturbance()))
    assert np.abs(vertical - horizontal).max() > 1e-3


@pytest.mark.parametrize(
    'gravity, g',
    [(None, 0.0), ([0.0, 0.0, 0.0], 0.0), ([0.0, 0.0, -9.81], 0.0), ([0.0, -9.81, 0.0], 9.81)],
)
def test_the_analytic_arm_takes_the_planes_component(gravity, g):
    value = planar_gravity(gravity)
    assert value == g and math.copysign(1.0, value) == 1.0  # never -0.0


@pytest.mark.parametrize('gravity', [[1.0, -9.81, 0.0], [0.0, 9.81, 0.0]])
def test_the_analytic_arm_refuses_gravity_outside_its_model(gravity):
    with pytest.raises(ParameterValueError, match='analytic arm takes gravity along -y') as raised:
        planar_gravity(gravity)
    assert raised.value.name == 'gravity'


THREE_LINK_URDF = (
    """<?xml version="1.0"?>
<robot name="three_link">
  <link name="base"><inertial><mass value="0"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
"""
    + ''.join(
        f"""
  <link name="l{i}"><inertial><origin xyz="0.5 0 0"/><mass value="1.0"/>
    <inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="1.0"/></inertial></link>
  <joint name="j{i}" type="revolute">
    <parent link="{'base' if i == 0 else f'l{i - 1}'}"/><child link="l{i}"/>
    <origin xyz="{0.0 if i == 0 else 0.5} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
    <dynamics damping="0" friction="0"/></joint>"""
        for i in range(3)
    )
    + '\n</robot>\n'
)


def test_any_urdf_three_joints_with_gravity(tmp_path):
    """A URDF the project does not ship: three joints, gravity -y in the plane, FT-TDE-OB tracks."""
    from ftde_control.core import SineReference

    urdf = tmp_path / 'three_link.urdf'
    urdf.write_text(THREE_LINK_URDF)
    arm = PybulletArm(urdf, gravity=(0.0, -9.81, 0.0))
    try:
        assert arm.joint_names == ('j0', 'j1', 'j2')
        arm.reset(np.array([0.3, -0.2, 0.1]))
        grid = configuration_grid([0.0, -1.5, -1.5], [0.0, 1.5, 1.5], 9)
        # a coupled arm needs a full M̄ (its diagonal alone gives ‖I − M⁻¹M̄‖ = 5); 0.6·M(0): 0.80
        inertia_bar = 0.6 * arm.mass_matrix(np.zeros(3))
        assert tde_contraction(arm.mass_matrix, inertia_bar, grid) < 1.0  # (A5) for this arm
        reference = SineReference(3, amplitude=[0.4, 0.3, 0.2], frequency_hz=[0.5, 0.7, 0.9])
        metrics = compute_metrics(
            simulate(make_controller('ft_tde_ob', 3, inertia_bar=inertia_bar), arm, reference, 2.0),
            steady_from=1.0,
        )
    finally:
        arm.close()
    assert metrics['response_time_s'] < 0.5
    assert max(metrics['steady_max_abs_error_rad']) < 1e-3


def test_pybullet_config_file_and_demo_use_the_same_m_bar():
    from ftde_control.config import controller_parameters

    config = Path(__file__).resolve().parents[2] / 'config' / 'controller_pybullet.yaml'
    assert controller_parameters(config)['inertia_bar'] == INERTIA_BAR['pybullet']


def test_armature_and_friction_act_as_a_real_arms():
    """Rotor inertia adds to M's diagonal; viscous and dry friction stop the arm, no chatter."""
    armature = np.array([3.0, 1.0])
    plain = PybulletArm()
    loaded = PybulletArm(actuators=ActuatorDynamics.per_joint(2, rotor_inertia=armature.tolist()))
    try:
        for arm in (plain, loaded):
            arm.reset(np.array([0.2, 0.5]))
        tau = np.array([2.0, -1.0])
        mass = plain.mass_matrix(plain.position)
        expected = np.linalg.solve(mass + np.diag(armature), tau)
        np.testing.assert_allclose(loaded.acceleration(tau), expected, rtol=1e-9)
        loaded.step(tau, 1e-3)
        np.testing.assert_allclose(loaded.velocity / 1e-3, expected, rtol=0.02)
        plain.step(tau, 1e-3)  # the rigid bodies alone are faster
        assert np.all(np.abs(plain.velocity) > 1.2 * np.abs(loaded.velocity))
    finally:
        plain.close()
        loaded.close()
    damped = PybulletArm(
        actuators=ActuatorDynamics.per_joint(2, viscous_friction=[5.0], coulomb_friction=[20.0])
    )
    try:
        damped.reset(np.array([0.0, 0.0]), np.array([1.0, -1.0]))
        speeds = []
        for _ in range(3000):
            damped.step(np.zeros(2), 1e-3)
            speeds.append(np.abs(damped.velocity).max())
        assert speeds[500] < 0.5 and speeds[-1] < 1e-9  # slowed, stopped and stays stopped
        damped.reset(np.array([0.0, 0.0]))
        damped.step(np.array([5.0, -5.0]), 1e-3)  # below the dry friction: no motion
        np.testing.assert_allclose(damped.velocity, 0.0, atol=1e-9)
        with pytest.raises(PlantError, match='rotor_inertia'):
            ActuatorDynamics.per_joint(2, rotor_inertia=[0.1, -1.0])
    finally:
        damped.close()
