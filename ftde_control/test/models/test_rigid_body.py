# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""UrdfModel (pinocchio) on small URDFs written here, against closed forms; FIDC runs on it.

Two fixtures: a z-up lift-and-two-link arm (a prismatic joint along z, two revolute joints
about y, a fixed tool) whose gravity torque and some inertias are known by hand, and the
planar Table 1 arm with continuous joints (the shipped ``two_link.urdf``, copied: ftde_control's
tests do not import ftde_sim), whose M(q) and G(q) have a closed form.
"""

import math

import numpy as np
import pytest

from ftde_control.core import InputError, ParameterError, RigidBodyModel, make_controller
from ftde_control.core.stability import tde_contraction
from ftde_control.models import (
    STANDARD_GRAVITY,
    MissingJointError,
    TwoLinkModel,
    TwoLinkParameters,
    UrdfModel,
    UrdfModelError,
)

G = 9.81


def _link(name, mass, com, inertia):
    ixx, iyy, izz = inertia
    return f"""
  <link name="{name}">
    <inertial>
      <origin xyz="{com}"/>
      <mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/>
    </inertial>
  </link>"""


def _joint(name, kind, parent, child, origin, axis, limit=''):
    return f"""
  <joint name="{name}" type="{kind}">
    <parent link="{parent}"/>
    <child link="{child}"/>
    <origin xyz="{origin}"/>
    <axis xyz="{axis}"/>{limit}
  </joint>"""


#: the lift arm: masses (kg), centres of mass along the links (m), link lengths (m)
M0, M1, M2, M3, MT = 5.0, 2.0, 1.5, 1.0, 0.5
C2, L2, C3, CT = 0.3, 0.5, 0.2, 0.4
I2Y, I3Y, ITY = 0.02, 0.01, 0.003
LIFT_ARM = (
    '<?xml version="1.0"?>\n<robot name="lift_arm">'
    + _link('base', M0, '0 0 0.05', (0.1, 0.1, 0.1))
    + _link('carriage', M1, '0 0 0', (0.01, 0.01, 0.01))
    + _link('upper', M2, f'{C2} 0 0', (0.001, I2Y, 0.02))
    + _link('fore', M3, f'{C3} 0 0', (0.001, I3Y, 0.01))
    + _link('tool', MT, f'{CT} 0 0', (0.001, ITY, 0.003))
    + _joint(
        'lift',
        'prismatic',
        'base',
        'carriage',
        '0 0 0.1',
        '0 0 1',
        '\n    <limit effort="400" lower="0.0" upper="0.6" velocity="0.5"/>',
    )
    + _joint(
        'shoulder',
        'revolute',
        'carriage',
        'upper',
        '0 0 0.2',
        '0 1 0',
        '\n    <limit effort="150" lower="-2.0" upper="2.5" velocity="2.0"/>',
    )
    + _joint(
        'elbow',
        'revolute',
        'upper',
        'fore',
        f'{L2} 0 0',
        '0 1 0',
        '\n    <limit effort="60" lower="-2.6" upper="2.6" velocity="3.0"/>',
    )
    + '\n  <joint name="tool_mount" type="fixed">\n    <parent link="fore"/>\n'
    '    <child link="tool"/>\n    <origin xyz="0 0 0"/>\n  </joint>' + '\n</robot>\n'
)

#: the planar Table 1 arm: links along x, joint axes z (ftde_sim/urdf/two_link.urdf)
TWO_LINK = (
    '<?xml version="1.0"?>\n<robot name="two_link">'
    + _link('base_link', 0, '0 0 0', (0, 0, 0))
    + _link('link1', 0.5, '1.0 0 0', (2.5, 2.5, 5.0))
    + _link('link2', 1.5, '0.8 0 0', (2.5, 2.5, 5.0))
    + _joint('joint1', 'continuous', 'base_link', 'link1', '0 0 0', '0 0 1')
    + _joint('joint2', 'continuous', 'link1', 'link2', '1.0 0 0', '0 0 1')
    + '\n</robot>\n'
)


@pytest.fixture
def lift_arm_urdf(tmp_path):
    path = tmp_path / 'lift_arm.urdf'
    path.write_text(LIFT_ARM)
    return path


@pytest.fixture
def two_link_urdf(tmp_path):
    path = tmp_path / 'two_link.urdf'
    path.write_text(TWO_LINK)
    return path


def _states(n, count=20, seed=3):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng.uniform(-2.0, 2.0, n), rng.uniform(-3.0, 3.0, n), rng.uniform(-5.0, 5.0, n)


def test_joints_limits_and_gravity_are_read_from_the_urdf(lift_arm_urdf):
    model = UrdfModel.from_urdf(lift_arm_urdf)
    assert model.joint_names == ('lift', 'shoulder', 'elbow')  # movable ones, tree order
    assert model.n_joints == 3
    np.testing.assert_array_equal(model.effort_limits, [400.0, 150.0, 60.0])
    np.testing.assert_array_equal(model.velocity_limits, [0.5, 2.0, 3.0])
    lower, upper = model.position_limits
    np.testing.assert_array_equal(lower, [0.0, -2.0, -2.6])
    np.testing.assert_array_equal(upper, [0.6, 2.5, 2.6])
    np.testing.assert_array_equal(model.gravity, STANDARD_GRAVITY)
    assert STANDARD_GRAVITY == (0.0, 0.0, -9.81)
    assert isinstance(model, RigidBodyModel)
    with pytest.raises(ValueError):
        model.effort_limits[0] = 1.0  # read-only arrays


def test_gravity_torque_of_a_z_up_arm_holds_it_up(lift_arm_urdf):
    model = UrdfModel.from_urdf(lift_arm_urdf)
    arm = M1 + M2 + M3 + MT  # what the lift carries (the base is fixed)
    # arm straight out along +x: links pull down (-z), i.e. about +y; holding takes -y torque
    elbow = -G * (M3 * C3 + MT * CT)
    shoulder = -G * (M2 * C2 + (M3 + MT) * L2) + elbow
    np.testing.assert_allclose(
        model.gravity_torque(np.zeros(3)), [G * arm, shoulder, elbow], rtol=1e-12
    )
    # shoulder +pi/2 about y turns x into -z: the arm hangs, only the lift holds weight
    np.testing.assert_allclose(
        model.gravity_torque([0.3, math.pi / 2, 0.0]), [G * arm, 0.0, 0.0], atol=1e-12
    )
    # gravity is the argument: reversed, so is G; zero, no G
    up = UrdfModel.from_urdf(lift_arm_urdf, gravity=(0.0, 0.0, 9.81))
    np.testing.assert_allclose(
        up.gravity_torque([0.1, 0.4, -0.7]), -model.gravity_torque([0.1, 0.4, -0.7])
    )
    off = UrdfModel.from_urdf(lift_arm_urdf, gravity=np.zeros(3))
    np.testing.assert_array_equal(off.gravity_torque([0.1, 0.4, -0.7]), np.zeros(3))
    # G is the torque that holds still: the inverse dynamics at rest
    np.testing.assert_array_equal(
        model.inverse_dynamics([0.1, 0.4, -0.7], np.zeros(3), np.zeros(3)),
        model.gravity_torque([0.1, 0.4, -0.7]),
    )


def test_mass_matrix_is_symmetric_positive_definite_with_known_entries(lift_arm_urdf):
    model = UrdfModel.from_urdf(lift_arm_urdf)
    for q, _, _ in _states(3):
        mass = model.mass_matrix(q)
        assert mass.shape == (3, 3)
        np.testing.assert_array_equal(mass, mass.T)
        assert np.linalg.eigvalsh(mass).min() > 0.0
        # the lift moves everything it carries, whatever the pose
        assert mass[0, 0] == pytest.approx(M1 + M2 + M3 + MT, rel=1e-12)
        # the elbow moves the forearm and the tool about y (parallel axis theorem)
        elbow = I3Y + M3 * C3**2 + ITY + MT * CT**2
        assert mass[2, 2] == pytest.approx(elbow, rel=1e-12)


@pytest.mark.parametrize('joints', [None, ['elbow', 'shoulder']])
def test_results_are_new_arrays_not_views_of_pinocchios_workspace(lift_arm_urdf, joints):
    model = UrdfModel.from_urdf(lift_arm_urdf, joints)
    n = model.n_joints
    calls = (
        lambda q: model.mass_matrix(q),
        lambda q: model.gravity_torque(q),
        lambda q: model.coriolis_times_velocity(q, np.ones(n)),
        lambda q: model.inverse_dynamics(q, np.ones(n), np.ones(n)),
        lambda q: model.forward_dynamics(q, np.ones(n), np.ones(n)),
    )
    for call in calls:
        first = call(np.full(n, 0.1))
        kept = first.copy()
        call(np.full(n, 1.3))  # another state: the first result must not change
        np.testing.assert_array_equal(first, kept)


def test_inverse_dynamics_is_m_ddq_plus_c_dq_plus_g(lift_arm_urdf):
    model = UrdfModel.from_urdf(lift_arm_urdf)
    for q, dq, ddq in _states(3):
        expected = (
            model.mass_matrix(q) @ ddq
            + model.coriolis_times_velocity(q, dq)
            + model.gravity_torque(q)
        )
        torque = model.inverse_dynamics(q, dq, ddq)
        assert torque.shape == (3,)
        np.testing.assert_allclose(torque, expected, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(model.forward_dynamics(q, dq, torque), ddq, rtol=1e-10)
        # C q̇ is quadratic in q̇ and has no gravity in it
        np.testing.assert_allclose(
            model.coriolis_times_velocity(q, 2.0 * dq),
            4.0 * model.coriolis_times_velocity(q, dq),
            rtol=1e-12,
            atol=1e-12,
        )
    np.testing.assert_array_equal(
        model.coriolis_times_velocity(np.ones(3), np.zeros(3)), np.zeros(3)
    )


def test_protocol_names_are_the_same_methods(lift_arm_urdf):
    model = UrdfModel.from_urdf(lift_arm_urdf)
    q, dq = np.array([0.2, -0.4, 1.1]), np.array([0.5, 1.0, -2.0])
    np.testing.assert_array_equal(
        model.coriolis_vector(q, dq), model.coriolis_times_velocity(q, dq)
    )
    np.testing.assert_array_equal(model.gravity_vector(q), model.gravity_torque(q))


def test_continuous_joints_take_angles_and_match_the_closed_form(two_link_urdf):
    """The Table 1 URDF: link 2's izz enters m11 and m12 too, unlike eq. (23)'s J2."""
    model = UrdfModel.from_urdf(two_link_urdf, gravity=(0.0, -G, 0.0))
    assert model.joint_names == ('joint1', 'joint2')
    np.testing.assert_array_equal(model.effort_limits, [np.inf, np.inf])  # no <limit>
    np.testing.assert_array_equal(model.position_limits[0], [-np.inf, -np.inf])
    np.testing.assert_array_equal(model.position_limits[1], [np.inf, np.inf])
    m1, m2, r1, r2, i1, i2 = 0.5, 1.5, 1.0, 0.8, 5.0, 5.0
    # eq. (23) with the URDF's rigid links: J1 = izz1 + izz2 on m11, izz2 on m12 and m22
    planar = TwoLinkModel(TwoLinkParameters(r1=r1, r2=r2, J1=i1, J2=i2, m1=m1, m2=m2, gravity=G))
    for q, dq, ddq in _states(2):
        c2 = math.cos(q[1])
        expected = [
            [
                i1 + i2 + m1 * r1**2 + m2 * (r1**2 + r2**2 + 2 * r1 * r2 * c2),
                i2 + m2 * (r2**2 + r1 * r2 * c2),
            ],
            [i2 + m2 * (r2**2 + r1 * r2 * c2), i2 + m2 * r2**2],
        ]
        np.testing.assert_allclose(model.mass_matrix(q), expected, rtol=1e-12)
        # gravity along -y of the x-y plane, as eq. (23)'s point masses: the same G and C q̇
        np.testing.assert_allclose(
            model.gravity_torque(q), planar.gravity_vector(q), rtol=1e-12, atol=1e-12
        )
        np.testing.assert_allclose(
            model.coriolis_times_velocity(q, dq),
            planar.coriolis_vector(q, dq),
            rtol=1e-12,
            atol=1e-12,
        )
        # an angle beyond pi is the same pose
        np.testing.assert_allclose(
            model.mass_matrix(q + 2 * math.pi), model.mass_matrix(q), rtol=1e-12
        )


def test_selected_joints_in_any_order_the_others_locked_at_zero(lift_arm_urdf):
    full = UrdfModel.from_urdf(lift_arm_urdf)
    model = UrdfModel.from_urdf(lift_arm_urdf, ['elbow', 'lift'])
    assert model.joint_names == ('elbow', 'lift') and model.n_joints == 2
    np.testing.assert_array_equal(model.effort_limits, [60.0, 400.0])
    np.testing.assert_array_equal(model.position_limits[0], [-2.6, 0.0])
    index = [2, 0]  # elbow, lift in the full arm; the shoulder is held at 0
    for q, dq, ddq in _states(2):
        q_full, dq_full, ddq_full = np.zeros(3), np.zeros(3), np.zeros(3)
        q_full[index], dq_full[index], ddq_full[index] = q, dq, ddq
        np.testing.assert_allclose(
            model.mass_matrix(q), full.mass_matrix(q_full)[np.ix_(index, index)], rtol=1e-12
        )
        np.testing.assert_allclose(
            model.gravity_torque(q), full.gravity_torque(q_full)[index], rtol=1e-12, atol=1e-12
        )
        # with the shoulder locked, its reaction is not a joint torque: the kept rows are equal
        np.testing.assert_allclose(
            model.inverse_dynamics(q, dq, ddq),
            full.inverse_dynamics(q_full, dq_full, ddq_full)[index],
            rtol=1e-12,
            atol=1e-12,
        )


def test_a_missing_joint_is_an_error_naming_it_and_the_joints_there(lift_arm_urdf):
    with pytest.raises(MissingJointError) as raised:
        UrdfModel.from_urdf(lift_arm_urdf, ['shoulder', 'wrist'])
    error = raised.value
    assert error.missing == ('wrist',)
    assert error.available == ('lift', 'shoulder', 'elbow')
    assert "no movable joint 'wrist'" in str(error)
    assert "['lift', 'shoulder', 'elbow']" in str(error) and str(lift_arm_urdf) in str(error)
    assert isinstance(error, UrdfModelError) and isinstance(error, ParameterError)
    with pytest.raises(MissingJointError, match="'tool_mount'"):  # a fixed joint is not movable
        UrdfModel.from_urdf(lift_arm_urdf, ['tool_mount'])


@pytest.mark.parametrize(
    'joints, gravity, words',
    [
        ([], STANDARD_GRAVITY, 'select at least one joint'),
        (['lift', 'lift'], STANDARD_GRAVITY, 'unique'),
        (None, (0.0, -9.81), 'gravity must be 3 finite values'),
        (None, (0.0, 0.0, math.nan), 'gravity must be 3 finite values'),
    ],
)
def test_bad_selections_and_gravity_are_errors(lift_arm_urdf, joints, gravity, words):
    with pytest.raises(UrdfModelError, match=words):
        UrdfModel.from_urdf(lift_arm_urdf, joints, gravity=gravity)


def test_unreadable_urdfs_are_errors(tmp_path):
    with pytest.raises(UrdfModelError, match='URDF not found'):
        UrdfModel.from_urdf(tmp_path / 'none.urdf')
    broken = tmp_path / 'broken.urdf'
    broken.write_text('<robot name="x"><link name="a"></robot>')
    with pytest.raises(UrdfModelError, match='pinocchio cannot read'):
        UrdfModel.from_urdf(broken)


def test_vectors_of_the_wrong_length_are_refused(lift_arm_urdf):
    model = UrdfModel.from_urdf(lift_arm_urdf, ['shoulder', 'elbow'])
    with pytest.raises(InputError, match=r'q must have shape \(2,\)'):
        model.mass_matrix(np.zeros(3))
    with pytest.raises(InputError, match=r'ddq must have shape \(2,\)'):
        model.inverse_dynamics(np.zeros(2), np.zeros(2), np.zeros(1))


def test_fidc_runs_on_n_joints_with_it(lift_arm_urdf):
    model = UrdfModel.from_urdf(lift_arm_urdf)
    controller = make_controller('fidc', 3, model=model)
    q, dq, ddq = np.array([0.2, 0.3, -0.5]), np.array([0.1, -0.2, 0.3]), np.array([1.0, -2.0, 0.5])
    controller.reset(0.0, q, dq)
    # on the reference the bracket of (24) is q̈_d: τ is the model's inverse dynamics
    torque = controller.step(1e-3, q, q_ref=q, dq_ref=dq, ddq_ref=ddq, dq=dq)
    np.testing.assert_allclose(torque, model.inverse_dynamics(q, dq, ddq), rtol=1e-14)
    floats = controller.step_floats(
        2e-3, q.tolist(), q_ref=q.tolist(), dq_ref=dq.tolist(), ddq_ref=ddq.tolist(), dq=dq.tolist()
    )
    # numpy's float64 scalars from the model's array: floats (a subclass), N·m
    assert len(floats) == 3 and all(isinstance(value, float) for value in floats)
    np.testing.assert_allclose(floats, torque, rtol=1e-14)
    # and (A5) is checked from its mass matrix: M̄ = M(0) is exact at q = 0
    zero = np.zeros(3)
    assert tde_contraction(model.mass_matrix, model.mass_matrix(zero), [zero]) < 1e-12


def test_the_urdfs_joint_damping_and_friction_are_read(tmp_path):
    """``<dynamics damping friction>`` per joint; 0 where the URDF gives none."""
    head, tail = TWO_LINK.rsplit('</joint>', 1)
    path = tmp_path / 'damped.urdf'
    path.write_text(head + '<dynamics damping="0.7" friction="1.5"/></joint>' + tail)
    model = UrdfModel.from_urdf(path)
    np.testing.assert_array_equal(model.damping, [0.0, 0.7])
    np.testing.assert_array_equal(model.friction, [0.0, 1.5])
    reordered = UrdfModel.from_urdf(path, ['joint2', 'joint1'])
    np.testing.assert_array_equal(reordered.damping, [0.7, 0.0])
    with pytest.raises(ValueError):
        model.damping[0] = 1.0  # read-only arrays
