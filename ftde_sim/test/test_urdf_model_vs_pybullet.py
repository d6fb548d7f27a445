# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""UrdfModel (pinocchio) against PyBullet's own dynamics of the same URDF, and holding an arm up.

Two independent implementations of the rigid-body algorithms read the same file: their M(q),
G(q) and inverse dynamics agree to rounding on the KUKA iiwa of ``pybullet_data`` (7 joints,
z up) and on the shipped Table 1 arm (continuous joints). A PyBullet iiwa under gravity
−9.81 ẑ then holds still under the torque G(q) that UrdfModel computes.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pybullet
import pytest

from ftde_control.models import STANDARD_GRAVITY, UrdfModel
from ftde_sim.plants import PybulletArm, shipped_urdf

# pybullet_data is the data package of the pybullet distribution (declared); it is located by
# its spec rather than imported, because test_dependencies.py maps one module per distribution
IIWA = Path(importlib.util.find_spec('pybullet_data').origin).parent / 'kuka_iiwa' / 'model.urdf'


class PybulletDynamics:
    """PyBullet's inverse dynamics and mass matrix of a fixed-base URDF, in its own client."""

    def __init__(self, urdf, gravity):
        self.client = pybullet.connect(pybullet.DIRECT)
        self.robot = pybullet.loadURDF(
            str(urdf),
            useFixedBase=True,
            flags=pybullet.URDF_USE_INERTIA_FROM_FILE,  # as PybulletArm: the URDF's inertias
            physicsClientId=self.client,
        )
        pybullet.setGravity(*gravity, physicsClientId=self.client)

    def mass_matrix(self, q):
        return np.array(
            pybullet.calculateMassMatrix(self.robot, list(q), physicsClientId=self.client)
        )

    def inverse_dynamics(self, q, dq, ddq):
        return np.array(
            pybullet.calculateInverseDynamics(
                self.robot, list(q), list(dq), list(ddq), physicsClientId=self.client
            )
        )

    def close(self):
        pybullet.disconnect(self.client)


def _compare(model, reference, lower, upper, count=50, seed=11):
    rng = np.random.default_rng(seed)
    n = model.n_joints
    zero = [0.0] * n
    for _ in range(count):
        q = rng.uniform(lower, upper)
        dq, ddq = rng.uniform(-3.0, 3.0, n), rng.uniform(-10.0, 10.0, n)
        np.testing.assert_allclose(
            model.mass_matrix(q), reference.mass_matrix(q.tolist()), rtol=1e-9, atol=1e-9
        )
        np.testing.assert_allclose(
            model.gravity_torque(q),
            reference.inverse_dynamics(q.tolist(), zero, zero),
            rtol=1e-9,
            atol=1e-9,
        )
        np.testing.assert_allclose(
            model.inverse_dynamics(q, dq, ddq),
            reference.inverse_dynamics(q.tolist(), dq.tolist(), ddq.tolist()),
            rtol=1e-9,
            atol=1e-9,
        )


def test_iiwa_m_g_and_inverse_dynamics_agree_with_pybullet():
    model = UrdfModel.from_urdf(IIWA)  # z up: STANDARD_GRAVITY
    assert model.joint_names == tuple(f'lbr_iiwa_joint_{i}' for i in range(1, 8))
    np.testing.assert_array_equal(model.effort_limits, [300.0] * 7)
    lower, upper = model.position_limits
    reference = PybulletDynamics(IIWA, STANDARD_GRAVITY)
    try:
        _compare(model, reference, lower, upper)
        # the arm pulls on its joints: G is not trivially zero where it is compared
        assert np.abs(model.gravity_torque(0.5 * upper)).max() > 10.0
    finally:
        reference.close()


@pytest.mark.parametrize('gravity', [(0.0, 0.0, 0.0), (0.0, -9.81, 0.0), (1.0, -2.0, -9.81)])
def test_the_shipped_arm_agrees_with_pybullet(gravity):
    model = UrdfModel.from_urdf(shipped_urdf(), gravity=gravity)
    reference = PybulletDynamics(shipped_urdf(), gravity)
    try:
        _compare(model, reference, [-np.pi, -np.pi], [np.pi, np.pi])
    finally:
        reference.close()


def test_a_selection_agrees_with_pybullet_on_the_joints_it_keeps():
    """The iiwa with joints 3 and 5 locked at 0 is PyBullet's iiwa at q3 = q5 = 0."""
    kept = [0, 1, 3, 5, 6]
    model = UrdfModel.from_urdf(IIWA, [f'lbr_iiwa_joint_{i + 1}' for i in kept])
    reference = PybulletDynamics(IIWA, STANDARD_GRAVITY)
    rng = np.random.default_rng(5)
    try:
        for _ in range(10):
            q, dq, ddq = np.zeros(7), np.zeros(7), np.zeros(7)
            q[kept], dq[kept], ddq[kept] = rng.uniform(-1.5, 1.5, (3, len(kept)))
            np.testing.assert_allclose(
                model.mass_matrix(q[kept]),
                reference.mass_matrix(q)[np.ix_(kept, kept)],
                rtol=1e-9,
                atol=1e-9,
            )
            np.testing.assert_allclose(
                model.inverse_dynamics(q[kept], dq[kept], ddq[kept]),
                reference.inverse_dynamics(q, dq, ddq)[kept],
                rtol=1e-9,
                atol=1e-9,
            )
    finally:
        reference.close()


def _hold(arm, torque_of, steps=1000, dt=1e-3):
    """Run ``steps`` periods under ``torque_of(q)``; the largest drift of q (rad) from the start."""
    start = arm.position
    drift = 0.0
    for _ in range(steps):
        arm.step(torque_of(arm.position), dt)
        drift = max(drift, float(np.abs(arm.position - start).max()))
    return drift


def test_the_iiwa_holds_still_under_gravity_compensation():
    model = UrdfModel.from_urdf(IIWA)
    arm = PybulletArm(IIWA)  # a URDF given: gravity -9.81 z by default
    try:
        np.testing.assert_array_equal(arm.gravity, STANDARD_GRAVITY)
        assert arm.joint_names == model.joint_names
        q0 = np.array([0.3, 0.8, -0.4, -1.2, 0.5, 0.9, 0.0])
        arm.reset(q0)
        assert _hold(arm, model.gravity_torque) < 1e-6  # 1 s at 1 kHz
        np.testing.assert_allclose(arm.velocity, 0.0, atol=1e-6)
        # without it, the arm falls: the test can see a wrong G
        arm.reset(q0)
        assert _hold(arm, lambda q: np.zeros(7), steps=200) > 0.05
    finally:
        arm.close()


PANDA = IIWA.parent.parent / 'franka_panda' / 'panda.urdf'


@pytest.mark.parametrize(
    'urdf, joints',
    [
        # a subset, out of order: the other two joints held
        (
            IIWA,
            [
                'lbr_iiwa_joint_4',
                'lbr_iiwa_joint_2',
                'lbr_iiwa_joint_1',
                'lbr_iiwa_joint_7',
                'lbr_iiwa_joint_6',
            ],
        ),
        # the arm without its prismatic fingers
        (PANDA, [f'panda_joint{i}' for i in range(1, 8)]),
    ],
    ids=['iiwa_subset_reordered', 'panda_without_fingers'],
)
def test_the_plant_simulates_any_selection_of_joints_in_any_order(urdf, joints):
    """Its M(q) and true q̈ are those of the selected joints with the others locked at rest.

    Pinocchio's reduced model locks the others too: two implementations agree. The plant held
    every joint it was not given, so it ran; before, it passed only the selected joints to
    PyBullet's full-model calls, which crashed on a subset and mixed joints up when reordered.
    """
    if not urdf.is_file():
        pytest.skip(f'{urdf.name} is not in this pybullet_data')
    model = UrdfModel.from_urdf(urdf, joints)
    plant = PybulletArm(urdf, joint_names=joints)
    try:
        lower, upper = model.position_limits
        rng = np.random.default_rng(5)
        for _ in range(5):
            q = rng.uniform(np.maximum(lower, -2.0), np.minimum(upper, 2.0))
            dq = rng.uniform(-1.0, 1.0, model.n_joints)
            tau = rng.uniform(-20.0, 20.0, model.n_joints)
            plant.reset(q, dq)
            np.testing.assert_allclose(plant.mass_matrix(q), model.mass_matrix(q), atol=1e-9)
            expected = np.linalg.solve(
                model.mass_matrix(q),
                tau - model.coriolis_times_velocity(q, dq) - model.gravity_torque(q),
            )
            np.testing.assert_allclose(plant.acceleration(tau), expected, rtol=1e-7, atol=1e-7)
        plant.reset(q, np.zeros(model.n_joints))
        for _ in range(100):
            plant.step(model.gravity_torque(plant.position), 1e-3)  # held up, the rest held
        np.testing.assert_allclose(plant.position, q, atol=1e-3)
    finally:
        plant.close()
