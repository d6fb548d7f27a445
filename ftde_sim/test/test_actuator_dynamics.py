# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The stand-in arms' drives: rotor inertia and viscous and Coulomb friction in both plants."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from ftde_control.models import TABLE1_ACTUAL
from ftde_sim.plants import (
    NO_DISTURBANCE,
    ActuatorDynamics,
    PlantError,
    PybulletArm,
    TwoLinkPlant,
)

Q0 = np.array([0.3, 0.5])


def _analytic(**actuators):
    plant = TwoLinkPlant(
        TABLE1_ACTUAL, NO_DISTURBANCE, actuators=ActuatorDynamics.per_joint(2, **actuators)
    )
    plant.reset(Q0, np.zeros(2))
    return plant


def _pybullet(**actuators):
    arm = PybulletArm(actuators=ActuatorDynamics.per_joint(2, **actuators))
    arm.reset(Q0, np.zeros(2))
    return arm


def _mass(plant):
    if isinstance(plant, TwoLinkPlant):
        return plant.model.mass_matrix(plant.position)
    return plant.mass_matrix(plant.position)


BUILDERS = {'analytic': _analytic, 'pybullet': _pybullet}


@pytest.fixture(params=sorted(BUILDERS))
def build(request):
    made = []

    def builder(**actuators):
        plant = BUILDERS[request.param](**actuators)
        made.append(plant)
        return plant

    yield builder
    for plant in made:
        getattr(plant, 'close', lambda: None)()


@pytest.mark.parametrize('joint', [0, 1])
def test_rotor_inertia_adds_to_the_diagonal_of_m(build, joint):
    rotor = [0.0, 0.0]
    rotor[joint] = 5.0  # the Table 1 arm's M(q) is 6-15 kg m^2
    plant = build(rotor_inertia=rotor)
    tau = np.array([3.0, -1.5])
    expected = np.linalg.solve(_mass(plant) + np.diag(rotor), tau)  # at rest: no C q̇
    np.testing.assert_allclose(plant.step(tau, 1e-3), expected, rtol=1e-9)
    rigid = np.linalg.solve(_mass(plant), tau)
    assert np.max(np.abs(expected - rigid)) > 0.1 * np.max(np.abs(rigid))  # a real change
    # and the motion follows: the velocity after a short step is that acceleration's
    plant.reset(Q0, np.zeros(2))
    plant.step(tau, 1e-4)
    np.testing.assert_allclose(plant.velocity / 1e-4, expected, rtol=1e-2)


def test_viscous_friction_decays_a_free_joints_velocity_at_its_rate(build):
    # joint 2 alone (joint 1 held still by an inertia so large it barely moves)
    rotor, b = [1e6, 0.0], 5.0
    plant = build(rotor_inertia=rotor, viscous_friction=[0.0, b])
    plant.reset(Q0, np.array([0.0, 1.0]))
    m22 = _mass(plant)[1, 1] + rotor[1]
    duration = 1.0
    for _ in range(1000):
        plant.step(np.zeros(2), duration / 1000)
    expected = math.exp(-b / m22 * duration)
    assert expected < 0.6  # decays noticeably
    assert plant.velocity[1] == pytest.approx(expected, rel=0.02)


def test_coulomb_friction_holds_below_its_level_and_slides_above_it(build):
    fc = 5.0
    plant = build(coulomb_friction=[fc, fc])
    for _ in range(200):
        plant.step(np.array([0.8 * fc, -0.8 * fc]), 1e-3)
    np.testing.assert_allclose(plant.position, Q0, atol=1e-9)
    np.testing.assert_allclose(plant.velocity, 0.0, atol=1e-9)
    for _ in range(200):
        plant.step(np.array([1.5 * fc, 0.0]), 1e-3)
    assert plant.position[0] - Q0[0] > 1e-3  # slides, pushed by 0.5 f_c net
    # and a sliding joint comes to rest without chattering: once the push ends it stops,
    # and stays at rest, velocity exactly zero
    speeds = []
    for _ in range(400):
        plant.step(np.zeros(2), 1e-3)
        speeds.append(plant.velocity.copy())
    speeds = np.array(speeds)
    np.testing.assert_allclose(speeds[-100:], 0.0, atol=1e-9)
    assert np.all(np.diff(np.sign(speeds[:, 0][np.abs(speeds[:, 0]) > 1e-9])) == 0)


def test_pybullets_viscous_friction_is_implicit_so_no_damping_is_too_stiff():
    # b h / M ≈ 20 at 1 ms: an explicit -b dq would flip the velocity's sign and grow
    arm = _pybullet(viscous_friction=[1e5])
    try:
        arm.reset(Q0, np.array([1.0, -1.0]))
        speeds = []
        for _ in range(20):
            arm.step(np.zeros(2), 1e-3)
            speeds.append(arm.velocity.copy())
        speeds = np.abs(np.array(speeds))
        assert np.all(np.diff(speeds, axis=0) <= 1e-12) and speeds[-1].max() < 1e-6
    finally:
        arm.close()


def test_sliding_coulomb_friction_decelerates_by_f_c():
    plant = _analytic(rotor_inertia=[1e6, 0.0], coulomb_friction=[0.0, 3.0])
    plant.reset(Q0, np.array([0.0, 2.0]))
    m22 = plant.model.mass_matrix(Q0)[1, 1]
    acceleration = plant.step(np.zeros(2), 1e-3)
    assert acceleration[1] == pytest.approx(-3.0 / m22, rel=1e-3)


def test_none_leaves_the_plants_as_without_them():
    plain, zero = TwoLinkPlant(), TwoLinkPlant(actuators=ActuatorDynamics.per_joint(2))
    for plant in (plain, zero):
        plant.reset(Q0, np.array([1.0, -2.0]))
    tau = np.array([4.0, 1.0])
    assert np.array_equal(plain.step(tau, 2.5e-3), zero.step(tau, 2.5e-3))
    assert np.array_equal(plain.velocity, zero.velocity)


@pytest.mark.parametrize(
    'kwargs, words',
    [
        ({'rotor_inertia': [-0.1]}, 'rotor_inertia must be finite and >= 0'),
        ({'viscous_friction': [math.inf, 0.0]}, 'viscous_friction must be finite'),
        ({'coulomb_friction': [0.1, 0.2, 0.3]}, 'coulomb_friction needs 1 or 2 values'),
    ],
)
def test_bad_values_are_plant_errors(kwargs, words):
    with pytest.raises(PlantError, match=words):
        ActuatorDynamics.per_joint(2, **kwargs)
    with pytest.raises(PlantError, match='needs 1 or 2 values'):
        PybulletArm(actuators=ActuatorDynamics(rotor_inertia=(0.1, 0.2, 0.3)))


def test_one_value_is_for_every_joint_and_the_log_line_has_units():
    actuators = ActuatorDynamics.per_joint(3, rotor_inertia=[0.1], coulomb_friction=[1, 2, 3])
    assert actuators.rotor_inertia == (0.1, 0.1, 0.1)
    assert actuators.coulomb_friction == (1.0, 2.0, 3.0)
    assert 'kg m^2' in actuators.describe() and 'N m s/rad' in actuators.describe()
    assert ActuatorDynamics().describe() == 'no rotor inertia or friction'


PYBULLET_DATA = Path(importlib.util.find_spec('pybullet_data').origin).parent
#: a 6- and a 7-joint arm of pybullet_data, under gravity (the Panda's fingers held), each
#: with a pose within its joint limits
URDF_ARMS = {
    'xarm6': (PYBULLET_DATA / 'xarm' / 'xarm6_robot.urdf', None, [0.2, 0.1, -0.5, 0.3, 0.6, -0.2]),
    'panda': (
        PYBULLET_DATA / 'franka_panda' / 'panda.urdf',
        [f'panda_joint{i}' for i in range(1, 8)],
        [0.1, -0.5, 0.2, -2.0, 0.3, 1.5, 0.8],
    ),
}


@pytest.fixture(params=sorted(URDF_ARMS))
def urdf_arm(request):
    """(urdf, joint_names, q0 rad) of a 6- or 7-joint arm of pybullet_data."""
    urdf, joints, q0 = URDF_ARMS[request.param]
    return urdf, joints, np.array(q0)


def test_urdf_arms_under_gravity_move_as_m_plus_rotor_inertia_and_hold_by_dry_friction(urdf_arm):
    urdf, joints, q0 = urdf_arm
    rigid = PybulletArm(urdf, joint_names=joints)
    n = rigid.n_joints
    rotor = np.linspace(0.1, 0.02, n)
    arm = PybulletArm(
        urdf, joint_names=joints, actuators=ActuatorDynamics.per_joint(n, rotor_inertia=rotor)
    )
    try:
        for plant in (rigid, arm):
            plant.reset(q0)
        tau = np.linspace(1.0, -0.5, n)
        mass = rigid.mass_matrix(q0)
        gravity_and_tau = tau + mass @ rigid.acceleration(np.zeros(n))  # τ − b(q): M q̈₀ = −b
        expected = np.linalg.solve(mass + np.diag(rotor), gravity_and_tau)
        np.testing.assert_allclose(arm.step(tau, 1e-4), expected, rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose(arm.velocity / 1e-4, expected, rtol=1e-3, atol=1e-6)
    finally:
        rigid.close()
        arm.close()
    # dry friction above gravity's torque holds the arm where it is, on every joint
    holding = PybulletArm(
        urdf, joint_names=joints, actuators=ActuatorDynamics.per_joint(n, coulomb_friction=[100.0])
    )
    try:
        holding.reset(q0)
        for _ in range(100):
            holding.step(np.zeros(n), 1e-3)
        np.testing.assert_allclose(holding.position, q0, atol=1e-6)
    finally:
        holding.close()
