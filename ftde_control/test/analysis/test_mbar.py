# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The M̄ analysis: (A5) by hand, the TDE error map against the core's own TDE, sampling, proposals.

Pure: the paper's two-link model, a constant-inertia model and a small URDF written here
(ftde_control's tests import neither ftde_sim nor pybullet).
"""

import inspect
import math

import numpy as np
import pytest
import yaml

from ftde_control.analysis.mbar import (
    ArmatureModel,
    TdeLoop,
    a5_norm,
    propose_mbar,
    sample_configurations,
    work_configuration,
    worst_case,
    yaml_snippet,
)
from ftde_control.config import controller_schema
from ftde_control.core import HighGainObserver, ObserverGains, ParameterError, TdeParams
from ftde_control.core.stability import tde_contraction
from ftde_control.core.tde import TimeDelayEstimator
from ftde_control.models import TABLE1_ACTUAL, TwoLinkModel, UrdfModel

DT = 1e-3


class ConstantInertia:
    """A model whose M(q) is one constant matrix (the TDE map is then exactly linear)."""

    def __init__(self, mass, limits=None):
        self.mass = np.asarray(mass, dtype=float)
        self.n_joints = self.mass.shape[0]
        if limits is not None:
            self.position_limits = limits

    def mass_matrix(self, q):
        return self.mass


URDF = """<?xml version="1.0"?>
<robot name="small">
  <link name="base"><inertial><mass value="1"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="upper"><inertial><origin xyz="0.3 0 0"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial></link>
  <link name="fore"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 1 0"/><limit effort="100" lower="-1.0" upper="2.0" velocity="2"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.6 0 0"/><axis xyz="0 1 0"/></joint>
</robot>
"""


@pytest.fixture
def small_arm(tmp_path):
    path = tmp_path / 'small.urdf'
    path.write_text(URDF)
    return UrdfModel.from_urdf(path)


def test_a5_norm_and_radius_of_a_diagonal_case_by_hand():
    model = ConstantInertia(np.diag([2.0, 4.0]))
    # I − M⁻¹M̄ = diag(1 − 1/2, 1 − 1/4): norm 0.75; eigenvalues of M⁻¹M̄ 0.25 and 0.5
    point = a5_norm(model, [1.0, 1.0], np.zeros(2), TdeLoop(law='ft_tde'))
    np.testing.assert_allclose(point.norm, [0.75])
    np.testing.assert_allclose(point.ratio_min, [0.25])
    np.testing.assert_allclose(point.ratio_max, [0.5])
    np.testing.assert_allclose(point.spectral_radius, [0.75])  # β = 1: |1 − λ|, the paper's E
    filtered = TdeLoop(law='ft_tde', filter_time_constant=2e-3)
    beta = 1.0 - math.exp(-0.5)
    assert filtered.beta == pytest.approx(beta)
    radius = a5_norm(model, np.diag([1.0, 1.0]), np.zeros(2), filtered).spectral_radius
    np.testing.assert_allclose(radius, [1.0 - 0.25 * beta])


def test_a5_norm_is_the_cores_tde_contraction_on_the_two_link_arm():
    model = TwoLinkModel(TABLE1_ACTUAL)
    samples = sample_configurations(model, 200, seed=3)
    worst = worst_case(model, [7.5, 6.5], samples)
    assert worst.norm == pytest.approx(tde_contraction(model.mass_matrix, [7.5, 6.5], samples))
    assert any(np.array_equal(worst.radius_configuration, q) for q in samples)


def test_the_mode_decomposition_equals_the_whole_error_map():
    mass = np.array([[2.0, 0.7], [0.7, 1.0]])
    inertia_bar = np.array([[1.2, 0.1], [0.1, 0.6]])
    for loop in (TdeLoop(), TdeLoop(law='ft_tde'), TdeLoop(law='tdc', filter_time_constant=3e-3)):
        whole = np.max(np.abs(np.linalg.eigvals(loop.error_matrix(mass, inertia_bar))))
        point = a5_norm(ConstantInertia(mass), inertia_bar, np.zeros(2), loop)
        assert point.spectral_radius[0] == pytest.approx(whole, rel=1e-9)


def _accept(tde, w_hat, torque, q):
    """``TimeDelayEstimator.accept``; newer cores also take the configuration of the torque."""
    if 'q' in inspect.signature(tde.accept).parameters:
        return tde.accept(w_hat, torque, q)
    return tde.accept(w_hat, torque)


def _decay_rate(errors):
    """Per-step decay of an error norm sequence, from its envelope over two windows."""
    norms = np.linalg.norm(np.array(errors), axis=1)
    early, late = norms[40:60].max(), norms[140:160].max()
    return (late / early) ** (1.0 / 100.0)


MASS = np.array([[2.0, 0.5], [0.5, 1.0]])
INERTIA_BAR = np.eye(2)
BIAS = np.array([3.0, -1.0])  # N = C q̇ + G − τ_d, held constant (N·m)
COMMAND = np.array([0.5, -0.2])  # the bracket b = q̈_d + v, held constant (rad/s²)


def test_ft_tde_radius_is_the_decay_of_the_cores_tde_in_closed_loop():
    """The core's TimeDelayEstimator on a plant M q̈ + N = τ under τ = M̄ (b − ŵ), exact velocity."""
    loop = TdeLoop(law='ft_tde', filter_time_constant=2e-3)
    tde = TimeDelayEstimator(TdeParams(2, INERTIA_BAR, loop.time_constant))
    ratio = np.linalg.solve(MASS, INERTIA_BAR)
    d = (ratio - np.eye(2)) @ COMMAND - np.linalg.solve(MASS, BIAS)
    target = np.linalg.solve(ratio, d)  # the ŵ that cancels the uncertainty
    velocity, errors = np.zeros(2), []
    previous = velocity.tolist()
    for k in range(200):
        if k > 0:
            w_hat = tde.propose_from_velocity(DT, velocity=velocity, previous_velocity=previous)
        else:
            w_hat = tde.estimate_list
        torque = INERTIA_BAR @ (COMMAND - np.array(w_hat))
        _accept(tde, w_hat, torque.tolist(), [0.0, 0.0])
        errors.append(np.array(w_hat) - target)
        previous = velocity.tolist()
        velocity = velocity + DT * np.linalg.solve(MASS, torque - BIAS)
    predicted = a5_norm(ConstantInertia(MASS), INERTIA_BAR, np.zeros(2), loop).spectral_radius[0]
    assert 0.5 < predicted < 0.95
    assert _decay_rate(errors) == pytest.approx(predicted, abs=0.01)


def test_ft_tde_ob_radius_is_the_decay_of_the_cores_observer_and_tde():
    """The core's observer + filtered TDE, wired as FtTdeObController, on positions only."""
    loop = TdeLoop()  # ft_tde_ob, 1 kHz, T_w = 4 ms, the paper's observer
    gains = ObserverGains()
    observer = HighGainObserver(gains, 2)
    tde = TimeDelayEstimator(TdeParams(2, INERTIA_BAR, loop.time_constant))
    ratio = np.linalg.solve(MASS, INERTIA_BAR)
    d = (ratio - np.eye(2)) @ COMMAND - np.linalg.solve(MASS, BIAS)
    target = np.linalg.solve(ratio, d)
    q, dq = np.zeros(2), np.zeros(2)
    observer.reset(q.tolist())
    observer_input, errors = [0.0, 0.0], []
    for k in range(200):
        if k > 0:
            position, velocity = observer.propose(DT, q.tolist(), u=observer_input)
            w_hat = tde.propose_from_velocity(
                DT, velocity=velocity, previous_velocity=observer.velocity_list
            )
            observer.accept(position, velocity)
        else:
            w_hat = tde.estimate_list
        torque = INERTIA_BAR @ (COMMAND - np.array(w_hat))
        normalized = _accept(tde, w_hat, torque.tolist(), q.tolist())
        observer_input = [a + b for a, b in zip(normalized, w_hat)]
        errors.append(np.array(w_hat) - target)
        acceleration = np.linalg.solve(MASS, torque - BIAS)  # held over the period: exact ZOH
        q = q + DT * dq + 0.5 * DT * DT * acceleration
        dq = dq + DT * acceleration
    predicted = a5_norm(ConstantInertia(MASS), INERTIA_BAR, np.zeros(2), loop).spectral_radius[0]
    assert 0.5 < predicted < 0.99
    assert _decay_rate(errors) == pytest.approx(predicted, abs=0.01)


def test_ft_tde_ob_tolerates_a_band_of_inertia_ratios():
    radius = TdeLoop().mode_radius(np.array([0.05, 1.0, 3.0, 6.0]))
    assert radius[1] == pytest.approx(0.75, abs=0.01)  # λ = 1: core/observer.py's 0.75
    assert radius[0] < 1.0 and radius[2] < 1.0 and radius[3] > 1.0
    assert radius[1] < radius[0] and radius[1] < radius[2]


def test_samples_lie_within_the_limits_and_repeat_by_seed(small_arm):
    samples = sample_configurations(small_arm, 3000, seed=7)
    assert samples.shape == (3000, 2)
    assert np.all(samples[:, 0] >= -1.0) and np.all(samples[:, 0] <= 2.0)
    assert np.all(np.abs(samples[:, 1]) <= math.pi)  # continuous elbow: [−π, π]
    assert samples[:, 0].min() < -0.95 and samples[:, 0].max() > 1.95  # uniform, not a grid
    assert len(np.unique(samples[:, 0])) == 3000
    np.testing.assert_array_equal(samples, sample_configurations(small_arm, 3000, seed=7))
    assert not np.array_equal(samples, sample_configurations(small_arm, 3000, seed=8))
    box = sample_configurations(small_arm, 500, seed=1, center=[1.9, 0.0], half_width=0.5)
    assert np.all(box[:, 0] >= 1.4) and np.all(box[:, 0] <= 2.0)
    assert np.all(np.abs(box[:, 1]) <= 0.5)
    two_link = sample_configurations(TwoLinkModel(TABLE1_ACTUAL), 100, seed=0)  # no limits
    assert np.all(np.abs(two_link) <= math.pi)


def test_sampling_refuses_bad_counts_and_boxes(small_arm):
    with pytest.raises(ParameterError, match='count'):
        sample_configurations(small_arm, 0)
    with pytest.raises(ParameterError, match='half_width'):
        sample_configurations(small_arm, 10, half_width=0.0)
    with pytest.raises(ParameterError, match='outside'):
        sample_configurations(small_arm, 10, center=[5.0, 0.0], half_width=0.1)


def test_a_work_pose_centres_the_sampled_box(small_arm):
    q0 = work_configuration(small_arm, [1.2, -2.5])
    box = sample_configurations(small_arm, 2000, seed=3, center=q0, half_width=0.3)
    np.testing.assert_allclose(box.mean(axis=0), q0, atol=0.02)  # uniform in q0 ± 0.3
    np.testing.assert_allclose(box.min(axis=0), q0 - 0.3, atol=0.01)
    np.testing.assert_allclose(box.max(axis=0), q0 + 0.3, atol=0.01)


def test_a_work_pose_outside_the_limits_or_of_the_wrong_length_is_refused(small_arm):
    with pytest.raises(ParameterError, match='--q0: shoulder = 2.5 rad is outside'):
        work_configuration(small_arm, [2.5, 0.0], name='--q0')
    with pytest.raises(ParameterError, match='--q0 takes 2 values'):
        work_configuration(small_arm, [0.0], name='--q0')
    with pytest.raises(ParameterError, match='not finite'):
        work_configuration(small_arm, [0.0, math.nan])
    np.testing.assert_array_equal(work_configuration(small_arm, [2.0, 9.0]), [2.0, 9.0])


def test_armature_is_added_to_the_diagonal_of_the_mass_matrix(small_arm):
    armature = [0.4, 0.05]
    model = ArmatureModel(small_arm, armature)
    q = np.array([0.3, -1.1])
    np.testing.assert_allclose(model.mass_matrix(q), small_arm.mass_matrix(q) + np.diag(armature))
    assert model.n_joints == 2 and model.joint_names == small_arm.joint_names
    np.testing.assert_array_equal(model.position_limits[0], small_arm.position_limits[0])
    for bad in ([0.1], [0.1, -0.01], [0.1, math.inf]):
        with pytest.raises(ParameterError, match='armature'):
            ArmatureModel(small_arm, bad)


def test_the_proposal_with_armature_is_larger_by_the_scaled_armature(small_arm):
    """At one configuration the best M̄ is c M(q): with armature, c (M(q) + diag(armature))."""
    q = np.array([[0.4, 0.8]])
    armature = np.array([0.3, 0.1])
    plain = propose_mbar(small_arm, q)
    with_armature = propose_mbar(ArmatureModel(small_arm, armature), q)
    scale = plain.inertia_bar[0, 0] / small_arm.mass_matrix(q[0])[0, 0]
    np.testing.assert_allclose(plain.inertia_bar, scale * small_arm.mass_matrix(q[0]), rtol=1e-4)
    np.testing.assert_allclose(
        with_armature.inertia_bar - plain.inertia_bar, scale * np.diag(armature), atol=1e-4
    )
    # and the radius is taken with the armature: the plain proposal is worse on that arm
    loaded = ArmatureModel(small_arm, armature)
    assert worst_case(loaded, plain.inertia_bar, q).spectral_radius > (
        with_armature.worst.spectral_radius + 1e-3
    )


def _assert_spd(matrix):
    np.testing.assert_allclose(matrix, matrix.T)
    assert np.all(np.linalg.eigvalsh(matrix) > 0.0)


def test_proposal_on_the_two_link_arm_is_spd_and_no_worse_than_a_known_good_mbar():
    model = TwoLinkModel(TABLE1_ACTUAL)
    samples = sample_configurations(model, 500, seed=0)
    known_good = worst_case(model, [7.5, 6.5], samples)  # docs/design.md: (A5) 0.361
    assert known_good.norm < 1.0 and known_good.stable
    proposal = propose_mbar(model, samples)
    _assert_spd(proposal.inertia_bar)
    assert np.all(proposal.diagonal > 0.0)
    assert proposal.worst.stable and proposal.meets_margin
    assert proposal.worst.spectral_radius <= known_good.spectral_radius + 1e-6
    assert proposal.worst.spectral_radius <= proposal.diagonal_worst.spectral_radius + 1e-6


def test_proposal_on_a_urdf_arm_and_its_snippet_passes_the_controller_schema(small_arm):
    samples = sample_configurations(small_arm, 800, seed=2)
    proposal = propose_mbar(small_arm, samples, margin=0.05)
    _assert_spd(proposal.inertia_bar)
    assert proposal.worst.spectral_radius < 1.0
    text = yaml_snippet(
        proposal,
        small_arm.joint_names,
        'ft_tde_ob',
        1000.0,
        effort_limits=[100.0, 50.0],
        parameters={'ft.xi': 0.9},
    )
    values = yaml.safe_load(text)['controller']['ros__parameters']
    np.testing.assert_allclose(
        np.reshape(values['inertia_bar'], (2, 2)), proposal.inertia_bar, rtol=1e-5
    )
    flat = {
        'law': values['law'],
        'joints': values['joints'],
        'rate_hz': values['rate_hz'],
        'inertia_bar': values['inertia_bar'],
        'effort_limits': values['effort_limits'],
        'tde.filter_time_constant': values['tde']['filter_time_constant'],
        'ft.xi': values['ft']['xi'],
    }
    validated = controller_schema().validate(flat)
    assert validated['inertia_bar'] == values['inertia_bar']
    assert validated['joints'] == ['shoulder', 'elbow']


def test_bad_arguments_raise_parameter_errors(small_arm):
    with pytest.raises(ParameterError, match='no TDE'):
        TdeLoop(law='fidc')
    with pytest.raises(ParameterError, match='margin'):
        propose_mbar(small_arm, np.zeros((3, 2)), margin=1.0)
    with pytest.raises(ParameterError):
        a5_norm(small_arm, [[1.0, 2.0], [2.0, 1.0]], np.zeros(2))  # not positive definite
