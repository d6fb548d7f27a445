# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The control laws: hand-computed values, calling convention, and input handling."""

import math

import numpy as np
import pytest

from ftde_control.core import (
    PAPER_TWO_LINK_INERTIA_BAR,
    FtHinfGains,
    FtHinfLaw,
    InputError,
    SampleTimeError,
    StateError,
    ft_hinf_acceleration,
    sig,
    sig_derivative,
)
from ftde_control.core import make_controller as _make_controller
from ftde_control.models import TABLE1_NOMINAL, TwoLinkModel

LAWS = ('ft_tde', 'ft_tde_ob', 'fidc', 'tdc')


def make_controller(law, n, **params):
    """Build a law with the library's factory, giving FIDC the paper's nominal model."""
    if law == 'fidc':
        params.setdefault('model', TwoLinkModel(TABLE1_NOMINAL))
    return _make_controller(law, n, **params)


def _hand_v(
    x1, x2, l0=1.0, l1=20.0, l2=50.0, xi=0.8, zeta=1e-3, delta=1e-3, gamma=1.0, lambda2=1.0
):
    """Eq. (11) for one joint, written out with math only."""
    sig = lambda x: math.copysign(abs(x) ** xi, x)  # noqa: E731
    rho1 = -l0 * x1 - l1 * sig(x1)
    eta1 = x2 - rho1
    base = abs(x1) if abs(x1) >= zeta else delta
    rho1_dot = -l0 * x2 - l1 * xi * base ** (xi - 1.0) * x2
    return -l2 * sig(eta1) - x1 - (1.0 / (2.0 * gamma**2) + lambda2**2 / 2.0) * eta1 + rho1_dot


def test_ft_hinf_acceleration_matches_hand_computation():
    x1 = np.array([0.5, -2e-4])
    x2 = np.array([-1.0, 0.3])
    v = ft_hinf_acceleration(FtHinfGains(2), x1, x2)
    np.testing.assert_allclose(v, [_hand_v(0.5, -1.0), _hand_v(-2e-4, 0.3)], rtol=1e-12)
    # one value fully by hand: x1 = 0.5, x2 = -1 with the paper's gains
    assert v[0] == pytest.approx(-340.17 - 0.5 - 10.98698 + 19.37917, rel=1e-4)


def test_ft_tde_first_step_is_m_bar_times_law():
    controller = make_controller('ft_tde', 2)
    q = np.array([0.2, 0.2])
    controller.reset(0.0, q)
    q_ref, dq_ref, ddq_ref = np.zeros(2), np.array([2 * math.pi] * 2), np.array([0.5, -0.5])
    tau = controller.step(0.0, q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=np.zeros(2))
    v = np.array([_hand_v(0.2, -2 * math.pi)] * 2)
    np.testing.assert_allclose(tau, PAPER_TWO_LINK_INERTIA_BAR @ (ddq_ref + v), rtol=1e-12)  # ŵ = 0


def test_ft_tde_second_step_uses_tde_with_measured_period():
    controller = make_controller('ft_tde', 2)
    controller.reset(0.0, np.zeros(2))
    z = np.zeros(2)
    tau0 = controller.step(0.0, z, q_ref=z, dq_ref=z, ddq_ref=z, dq=z)
    dq1 = np.array([0.01, -0.02])
    dt = 0.0013  # irregular period: the law must use it
    controller.step(dt, z, q_ref=z, dq_ref=z, ddq_ref=z, dq=dq1)
    expected_w = dq1 / dt - np.linalg.solve(PAPER_TWO_LINK_INERTIA_BAR, tau0)
    np.testing.assert_allclose(controller.uncertainty_estimate, expected_w, rtol=1e-12)


def test_tdc_is_pd_plus_tde():
    controller = make_controller('tdc', 2, kp=4.0, kd=3.0, inertia_bar=2.0)
    controller.reset(0.0, np.zeros(2))
    tau = controller.step(
        0.0,
        np.array([0.1, 0.0]),
        q_ref=np.zeros(2),
        dq_ref=np.zeros(2),
        ddq_ref=np.array([1.0, 1.0]),
        dq=np.array([0.0, 0.2]),
    )
    np.testing.assert_allclose(
        tau, 2.0 * (np.array([1.0, 1.0]) - 4.0 * np.array([0.1, 0.0]) - 3.0 * np.array([0.0, 0.2]))
    )


def test_fidc_is_eq_24_on_the_nominal_model():
    controller = make_controller('fidc', 2)
    q, dq = np.array([0.3, -0.4]), np.array([0.5, 1.0])
    q_ref, dq_ref, ddq_ref = np.array([0.2, -0.2]), np.array([0.1, 0.2]), np.array([1.0, 2.0])
    controller.reset(0.0, q)
    tau = controller.step(0.0, q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=dq)
    model = TwoLinkModel(TABLE1_NOMINAL)
    e, de = q - q_ref, dq - dq_ref  # FIDC inlines Sig^β: the building block is the definition
    acceleration = ddq_ref - 100.0 * sig(e, 0.7) - 50.0 * sig(de, 2 * 0.7 / 1.7)
    np.testing.assert_allclose(
        tau, model.mass_matrix(q) @ acceleration + model.coriolis_vector(q, dq)
    )


def test_ob_output_ignores_velocity_entirely():
    rng = np.random.default_rng(0)
    a, b = make_controller('ft_tde_ob', 2), make_controller('ft_tde_ob', 2)
    for c in (a, b):
        c.reset(0.0, np.array([0.2, 0.2]))
    for k in range(50):
        t = k * 1e-3
        q = np.array([0.2 + 0.01 * k, 0.2 - 0.005 * k])
        reference = dict(q_ref=np.sin([t, t]), dq_ref=np.cos([t, t]), ddq_ref=-np.sin([t, t]))
        np.testing.assert_array_equal(
            a.step(t, q, **reference, dq=rng.normal(size=2) * 1e3), b.step(t, q, **reference)
        )


@pytest.mark.parametrize('law', LAWS)
def test_step_before_reset_is_a_state_error(law):
    with pytest.raises(StateError, match='reset'):
        z = np.zeros(2)
        make_controller(law, 2).step(0.0, z, q_ref=z, dq_ref=z, ddq_ref=z, dq=z)


@pytest.mark.parametrize('law', LAWS)
def test_time_must_advance(law):
    controller = make_controller(law, 2)
    controller.reset(1.0, np.zeros(2))
    z = np.zeros(2)
    zeros = dict(q_ref=z, dq_ref=z, ddq_ref=z, dq=z)
    controller.step(1.0, z, **zeros)  # first step at the reset time is allowed
    with pytest.raises(SampleTimeError):
        controller.step(1.0, z, **zeros)
    with pytest.raises(SampleTimeError):
        controller.step(0.5, z, **zeros)


@pytest.mark.parametrize('law', ('ft_tde', 'fidc', 'tdc'))
def test_state_feedback_laws_need_velocity(law):
    controller = make_controller(law, 2)
    controller.reset(0.0, np.zeros(2))
    with pytest.raises(InputError, match='dq'):
        z = np.zeros(2)
        controller.step(0.0, z, q_ref=z, dq_ref=z, ddq_ref=z)


@pytest.mark.parametrize('law', LAWS)
def test_wrong_shape_is_an_input_error(law):
    controller = make_controller(law, 2)
    controller.reset(0.0, np.zeros(2))
    with pytest.raises(InputError, match='shape'):
        z = np.zeros(2)
        controller.step(0.0, np.zeros(3), q_ref=z, dq_ref=z, ddq_ref=z, dq=z)


@pytest.mark.parametrize('law', LAWS)
@pytest.mark.parametrize('bad_input', ['q', 'q_ref', 'dq_ref', 'ddq_ref'])
def test_non_finite_input_raises_and_loses_nothing(law, bad_input):
    twin, victim = make_controller(law, 2), make_controller(law, 2)
    for c in (twin, victim):
        c.reset(0.0, np.array([0.2, 0.2]))
    sequence = [(k * 1e-3, np.array([0.2, 0.2]) + 0.001 * k) for k in range(5)]
    for t, q in sequence[:3]:
        args = dict(
            q=q, q_ref=np.zeros(2), dq_ref=np.ones(2), ddq_ref=np.zeros(2), dq=np.full(2, 0.1 * t)
        )
        np.testing.assert_array_equal(twin.step(t, **args), victim.step(t, **args))
    t, q = sequence[3]
    good = dict(
        q=q, q_ref=np.zeros(2), dq_ref=np.ones(2), ddq_ref=np.zeros(2), dq=np.full(2, 0.1 * t)
    )
    bad = dict(good, **{bad_input: np.array([np.nan, 0.0])})
    with pytest.raises(InputError, match=bad_input):
        victim.step(t, **bad)
    np.testing.assert_array_equal(twin.step(t, **good), victim.step(t, **good))


@pytest.mark.parametrize('law', LAWS)
def test_effort_limits_bound_the_torque(law):
    controller = make_controller(law, 2, effort_limits=[5.0, 7.0])
    controller.reset(0.0, np.array([0.2, 0.2]))
    z = np.zeros(2)
    tau = controller.step(
        0.0, np.array([0.2, 0.2]), q_ref=z, dq_ref=np.full(2, 6.0), ddq_ref=z, dq=z
    )
    assert np.all(np.abs(tau) <= [5.0, 7.0])
    assert np.any(np.abs(controller.unlimited_torque) > [5.0, 7.0])  # the limit really acted


def test_tde_sees_the_limited_torque():
    """ŵ must be computed from the torque actually applied, not the unlimited one."""
    controller = make_controller('ft_tde', 2, effort_limits=1.0)
    z = np.zeros(2)
    controller.reset(0.0, z)
    tau0 = controller.step(0.0, np.array([0.2, 0.2]), q_ref=z, dq_ref=z, ddq_ref=z, dq=z)
    controller.step(1e-3, np.array([0.2, 0.2]), q_ref=z, dq_ref=z, ddq_ref=z, dq=z)
    np.testing.assert_allclose(
        controller.uncertainty_estimate, -np.linalg.solve(PAPER_TWO_LINK_INERTIA_BAR, tau0)
    )
    assert np.all(np.abs(tau0) == 1.0)


@pytest.mark.parametrize('law', LAWS)
def test_non_finite_time_is_an_input_error(law):
    controller = make_controller(law, 2)
    controller.reset(0.0, np.zeros(2))
    with pytest.raises(InputError, match='time'):
        z = np.zeros(2)
        controller.step(float('nan'), z, q_ref=z, dq_ref=z, ddq_ref=z, dq=z)


def test_observer_follows_a_first_step_taken_after_the_reset_time():
    """The observer propagates over the gap between reset and the first step (no torque yet)."""
    controller = make_controller('ft_tde_ob', 2)
    controller.reset(0.0, np.zeros(2))
    z = np.zeros(2)
    controller.step(0.01, np.array([0.001, -0.001]), q_ref=z, dq_ref=z, ddq_ref=z)
    np.testing.assert_array_equal(controller.uncertainty_estimate, [0.0, 0.0])  # no TDE history yet
    assert controller.velocity_estimate[0] > 0.0 > controller.velocity_estimate[1]


_FOUR_JOINT_GAINS = dict(
    l0=[1.0, 2.0, 1.5, 1.0],
    l1=[20.0, 5.0, 10.0, 30.0],
    l2=[50.0, 40.0, 10.0, 5.0],
    zeta=1e-3,
    delta=2e-3,
)


def _eq11_from_the_array_building_blocks(gains, x1, x2):
    """V of eq. (11) written with the array forms sig and sig_derivative, term by term."""
    rho1 = -gains.l0 * x1 - gains.l1 * sig(x1, gains.xi)  # (8)
    eta1 = x2 - rho1
    rho1_dot = -gains.l0 * x2 - gains.l1 * sig_derivative(
        x1, x2, gains.xi, gains.zeta, gains.delta
    )  # (20)
    return -gains.l2 * sig(eta1, gains.xi) - x1 - gains.eta_gain * eta1 + rho1_dot


def test_the_law_is_eq_11_composed_of_sig_and_sig_derivative():
    """FtHinfLaw (and ft_hinf_acceleration, which applies it) against the paper's composition."""
    gains = FtHinfGains(4, **_FOUR_JOINT_GAINS)
    law = FtHinfLaw(gains)
    rng = np.random.default_rng(7)
    samples = [(rng.normal(scale=scale, size=4), rng.normal(size=4)) for scale in (1e-5, 1e-3, 1)]
    # on and either side of the band edge |x1| = ζ of eq. (20), and at x1 = 0
    samples.append((np.array([1e-3, -1e-3, np.nextafter(1e-3, 0.0), 0.0]), np.ones(4)))
    samples.append((np.array([0.3, -2e-4, 1e-3, 0.0]), np.array([-1.0, 0.5, 2.0, 0.1])))
    for x1, x2 in samples:
        expected = _eq11_from_the_array_building_blocks(gains, x1, x2)
        np.testing.assert_allclose(law(x1.tolist(), x2.tolist()), expected, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ft_hinf_acceleration(gains, x1, x2), expected, rtol=1e-12)


def test_ft_hinf_acceleration_checks_the_joint_axis():
    with pytest.raises(InputError, match=r'\(\.\.\., 2\)'):
        ft_hinf_acceleration(FtHinfGains(2), np.zeros(3), np.zeros(3))
    # x2 broadcasts against x1
    np.testing.assert_array_equal(
        ft_hinf_acceleration(FtHinfGains(2), np.zeros((5, 2)), 0.0), np.zeros((5, 2))
    )


def test_ft_hinf_acceleration_evaluates_a_whole_record_at_once():
    """Samples on a leading axis, e.g. a run's (N, n) errors: each row is the law's v."""
    gains = FtHinfGains(2)
    rng = np.random.default_rng(3)
    x1, x2 = rng.normal(scale=0.01, size=(50, 2)), rng.normal(size=(50, 2))
    v = ft_hinf_acceleration(gains, x1, x2)
    assert v.shape == (50, 2)
    law = FtHinfLaw(gains)
    np.testing.assert_allclose(
        v, [law(a.tolist(), b.tolist()) for a, b in zip(x1, x2)], rtol=1e-12, atol=1e-12
    )


@pytest.mark.parametrize('law', ['ft_tde', 'ft_tde_ob'])
def test_the_first_torque_is_m_bar_times_the_defined_law(law):
    """τ = M̄ (q̈_d + v − ŵ) with ŵ = 0 and v = ft_hinf_acceleration (eqs. 12 and 22)."""
    inertia_bar = np.array([[3.0, 0.5], [0.5, 2.0]])
    controller = make_controller(law, 2, inertia_bar=inertia_bar)
    q, dq = np.array([0.2, -0.1]), np.array([0.3, 0.4])
    reference = dict(q_ref=np.array([0.1, 0.0]), dq_ref=np.array([1.0, -1.0]), ddq_ref=np.ones(2))
    controller.reset(0.0, q, dq)  # the observer starts at the measured state
    tau = controller.step(0.0, q, **reference, dq=dq)
    v = ft_hinf_acceleration(FtHinfGains(2), q - reference['q_ref'], dq - reference['dq_ref'])
    np.testing.assert_allclose(tau, inertia_bar @ (reference['ddq_ref'] + v), rtol=1e-12)


def test_full_inertia_bar_is_applied_as_a_matrix():
    inertia_bar = np.array([[3.0, 0.5], [0.5, 2.0]])
    controller = make_controller('tdc', 2, kp=1.0, kd=1.0, inertia_bar=inertia_bar)
    controller.reset(0.0, np.zeros(2))
    z = np.zeros(2)
    tau = controller.step(0.0, z, q_ref=z, dq_ref=z, ddq_ref=np.array([1.0, -2.0]), dq=z)
    np.testing.assert_allclose(tau, inertia_bar @ np.array([1.0, -2.0]))


@pytest.mark.parametrize('law', ['ft_tde', 'ft_tde_ob', 'tdc'])
def test_applied_torque_equal_to_the_command_changes_nothing(law):
    a, b = make_controller(law, 2), make_controller(law, 2)
    for c in (a, b):
        c.reset(0.0, np.array([0.2, 0.2]))
    previous = None
    for k in range(20):
        t = k * 1e-3
        q = np.array([0.2 + 0.001 * k, 0.2])
        args = dict(
            q_ref=np.zeros(2), dq_ref=np.ones(2), ddq_ref=np.zeros(2), dq=np.full(2, 0.01 * k)
        )
        tau_a = a.step(t, q, **args)
        tau_b = b.step(
            t, q, **args, applied_torque=previous if previous is not None else np.zeros(2)
        )
        np.testing.assert_array_equal(tau_a, tau_b)
        previous = tau_b


def test_applied_torque_is_what_tde_subtracts():
    controller = make_controller('ft_tde', 2)
    z = np.zeros(2)
    controller.reset(0.0, z)
    controller.step(0.0, z, q_ref=z, dq_ref=z, ddq_ref=z, dq=z)
    applied = np.array([3.0, -4.0])  # not what the law returned: e.g. a late command
    dq1 = np.array([0.01, 0.02])
    controller.step(1e-3, z, q_ref=z, dq_ref=z, ddq_ref=z, dq=dq1, applied_torque=applied)
    np.testing.assert_allclose(
        controller.uncertainty_estimate,
        dq1 / 1e-3 - np.linalg.solve(PAPER_TWO_LINK_INERTIA_BAR, applied),
    )


def _paper_like_inputs(k, n=2):
    """Sample k of a sine-tracking run: t, q and the keyword vectors, as lists of floats."""
    t = k * 1e-3
    q = [0.2 + 0.01 * math.sin(3.0 * t + j) for j in range(n)]
    vectors = dict(
        q_ref=[math.sin(2 * math.pi * t)] * n,
        dq_ref=[2 * math.pi * math.cos(2 * math.pi * t)] * n,
        ddq_ref=[-((2 * math.pi) ** 2) * math.sin(2 * math.pi * t)] * n,
        dq=[0.03 * math.cos(3.0 * t + j) for j in range(n)],
    )
    return t, q, vectors


@pytest.mark.parametrize('law', LAWS)
def test_step_floats_is_step_on_lists(law):
    arrays, floats = (
        make_controller(law, 2, effort_limits=300.0),
        make_controller(law, 2, effort_limits=300.0),
    )
    for c in (arrays, floats):
        c.reset(0.0, np.array([0.2, 0.2]))
    for k in range(50):
        t, q, vectors = _paper_like_inputs(k)
        expected = arrays.step(
            t, np.array(q), **{name: np.array(value) for name, value in vectors.items()}
        )
        got = floats.step_floats(t, q, **vectors)
        assert type(got) is list
        np.testing.assert_array_equal(got, expected)
        assert floats.uncertainty_estimate_list == arrays.uncertainty_estimate.tolist()
        assert floats.velocity_estimate_list == arrays.velocity_estimate.tolist()


_LONG_Q_REF = ('q_ref', lambda q_ref: q_ref + [0.0], "every vector must have 2 values.*'q_ref': 3")
_NAN_DQ = ('dq', lambda dq: [math.nan, 0.0], 'non-finite input dq')


@pytest.mark.parametrize('law', LAWS)
def test_step_floats_keeps_nothing_of_the_callers_buffers(law):
    fresh, reused = make_controller(law, 2), make_controller(law, 2)
    buffers = {name: [0.0, 0.0] for name in ('q', 'q_ref', 'dq_ref', 'ddq_ref', 'dq')}
    for c in (fresh, reused):
        c.reset(0.0, np.array([0.2, 0.2]))
    for k in range(10):
        t, q, vectors = _paper_like_inputs(k)
        for name, vector in dict(vectors, q=q).items():
            buffers[name][:] = vector  # a caller that refills the same lists every sample
        refilled = {name: buffer for name, buffer in buffers.items() if name != 'q'}
        assert reused.step_floats(t, buffers['q'], **refilled) == fresh.step_floats(
            t, list(q), **{name: list(value) for name, value in vectors.items()}
        )
        for buffer in buffers.values():
            buffer[:] = [math.nan, math.nan]


# ft_tde_ob ignores dq, so a non-finite dq is no error for it
# (test_ob_output_ignores_velocity_entirely)
@pytest.mark.parametrize(
    'law, name, corrupt, message',
    [(law, *_LONG_Q_REF) for law in LAWS] + [(law, *_NAN_DQ) for law in LAWS if law != 'ft_tde_ob'],
)
def test_step_floats_refuses_bad_input_and_loses_nothing(law, name, corrupt, message):
    twin, victim = make_controller(law, 2), make_controller(law, 2)
    for c in (twin, victim):
        c.reset(0.0, np.array([0.2, 0.2]))
        t, q, vectors = _paper_like_inputs(0)
        c.step_floats(t, q, **vectors)
    t, q, vectors = _paper_like_inputs(1)
    bad = dict(vectors, **{name: corrupt(vectors[name])})
    with pytest.raises(InputError, match=message):
        victim.step_floats(t, q, **bad)
    assert victim.step_floats(t, q, **vectors) == twin.step_floats(t, q, **vectors)


def test_fidc_uses_a_models_inverse_dynamics_and_agrees_with_composing_m_c_g():
    class ComposedOnly:
        """The same model without the inverse_dynamics fast path."""

        n_joints = 2

        def __init__(self, model):
            self.mass_matrix, self.coriolis_vector = model.mass_matrix, model.coriolis_vector
            self.gravity_vector = model.gravity_vector

    from ftde_control.models import TwoLinkParameters

    model = TwoLinkModel(TwoLinkParameters(**{**TABLE1_NOMINAL.__dict__, 'gravity': 9.81}))
    fast, composed = (
        _make_controller('fidc', 2, model=model),
        _make_controller('fidc', 2, model=ComposedOnly(model)),
    )
    for c in (fast, composed):
        c.reset(0.0, np.array([0.2, 0.2]))
    for k in range(20):
        t, q, vectors = _paper_like_inputs(k)
        np.testing.assert_allclose(
            fast.step_floats(t, q, **vectors),
            composed.step_floats(t, q, **vectors),
            rtol=1e-13,
            atol=1e-12,
        )


@pytest.mark.parametrize('dtype', ['>f8', np.float32, np.int64])
def test_arrays_of_other_dtypes_give_the_torque_of_float64(dtype):
    """The checked fast path is for native float64; byte-swapped, float32, int arrays convert."""
    vectors = dict(q_ref=np.array([1.0, -2.0]), dq_ref=np.array([0.0, 1.0]), ddq_ref=np.zeros(2))
    torques = []
    for convert in (lambda a: a, lambda a: a.astype(dtype)):
        controller = make_controller('ft_tde', 2)
        controller.reset(0.0, np.zeros(2))
        converted = {key: convert(value) for key, value in vectors.items()}
        torques.append(controller.step(0.0, convert(np.zeros(2)), **converted, dq=np.zeros(2)))
    np.testing.assert_array_equal(torques[0], torques[1])


def test_finite_torques_whose_sum_overflows_are_returned():
    """The finiteness check sums the torque first; an overflowing sum is checked entry by entry."""
    controller = make_controller('tdc', 2, kp=1e308, kd=1.0, inertia_bar=[1.0, 1.0])
    controller.reset(0.0, np.array([-1.0, -1.0]))
    zeros = np.zeros(2)
    tau = controller.step(0.0, -np.ones(2), q_ref=zeros, dq_ref=zeros, ddq_ref=zeros, dq=zeros)
    assert np.all(np.isfinite(tau)) and not math.isfinite(sum(tau.tolist()))
