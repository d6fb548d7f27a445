# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Parameter validation: every invalid value is refused with a message naming it."""

import numpy as np
import pytest

from ftde_control.core import (
    EffortLimits,
    FidcGains,
    FtHinfGains,
    ObserverGains,
    ParameterError,
    TdeParams,
    make_controller,
)


def test_paper_defaults():
    gains = FtHinfGains(2)
    assert gains.xi == 0.8 and gains.gamma == 1.0 and gains.lambda1 == 1.0 and gains.lambda2 == 1.0
    np.testing.assert_array_equal(gains.l0, [1.0, 1.0])
    np.testing.assert_array_equal(gains.l1, [20.0, 20.0])
    np.testing.assert_array_equal(gains.l2, [50.0, 50.0])
    assert gains.eta_gain == pytest.approx(1.0)  # 1/(2·1²) + 1²/2
    observer = ObserverGains()
    assert (observer.h1, observer.h2, observer.epsilon) == (1.0, 1.0, 1e-3)
    fidc = FidcGains(2)
    np.testing.assert_array_equal(fidc.kp, [100.0, 100.0])
    np.testing.assert_array_equal(fidc.kd, [50.0, 50.0])
    assert fidc.beta1 == 0.7
    assert fidc.beta2 == pytest.approx(0.82, abs=0.005)


@pytest.mark.parametrize(
    'kwargs, words',
    [
        (dict(xi=0.0), 'xi'),
        (dict(xi=1.0), 'xi'),
        (dict(xi=1.5), 'xi'),
        (dict(gamma=0.0), 'gamma'),
        (dict(gamma=-1.0), 'gamma'),
        (dict(gamma=float('nan')), 'gamma'),
        (dict(l1=[20.0, -1.0]), 'l1'),
        (dict(l2=0.0), 'l2'),
        (dict(l0=[1.0, 1.0, 1.0]), 'l0'),
        (dict(lambda1=2.0), 'lambda1**2/2'),  # l0 = 1 < 2²/2
        (dict(lambda2=0.0), 'lambda2'),
        (dict(zeta=0.0), 'zeta'),
        (dict(delta=-1.0), 'delta'),
    ],
)
def test_ft_gains_refuse_invalid_values(kwargs, words):
    with pytest.raises(ParameterError, match=words.replace('*', r'\*')):
        FtHinfGains(2, **kwargs)


def test_theorem_condition_boundary_is_accepted():
    FtHinfGains(2, l0=2.0, lambda1=2.0)  # l0 = λ1²/2 exactly


@pytest.mark.parametrize('h1, h2', [(0.0, 1.0), (-1.0, 1.0), (1.0, 0.0), (1.0, -2.0)])
def test_observer_requires_hurwitz(h1, h2):
    with pytest.raises(ParameterError, match='Hurwitz'):
        ObserverGains(h1=h1, h2=h2)


def test_observer_requires_positive_epsilon():
    with pytest.raises(ParameterError, match='epsilon'):
        ObserverGains(epsilon=0.0)


@pytest.mark.parametrize(
    'inertia_bar, words',
    [
        ([[1.0, 2.0], [0.0, 1.0]], 'symmetric'),
        ([[1.0, 2.0], [2.0, 1.0]], 'positive definite'),
        (-1.0, 'positive definite'),
        ([1.0, 2.0, 3.0], 'entries'),
        (np.eye(3), '2x2'),
    ],
)
def test_inertia_bar_must_be_spd_of_right_size(inertia_bar, words):
    with pytest.raises(ParameterError, match=words):
        TdeParams(2, inertia_bar)


def test_inertia_bar_forms_scalar_diagonal_matrix():
    np.testing.assert_array_equal(TdeParams(2, 3.0).inertia_bar, 3.0 * np.eye(2))
    np.testing.assert_array_equal(TdeParams(2, [1.0, 2.0]).inertia_bar, np.diag([1.0, 2.0]))
    with pytest.raises(ParameterError, match='inertia_bar'):
        TdeParams(3)  # no default beyond the paper's arm


def test_negative_filter_time_constant_refused():
    with pytest.raises(ParameterError, match='filter_time_constant'):
        TdeParams(2, filter_time_constant=-1e-3)


def test_fidc_exponents_checked():
    with pytest.raises(ParameterError, match='beta1'):
        FidcGains(2, beta1=1.2)
    with pytest.raises(ParameterError, match='beta2'):
        FidcGains(2, beta2=0.0)


def test_effort_limits_positive():
    with pytest.raises(ParameterError, match='effort_limits'):
        EffortLimits(2, [10.0, 0.0])
    assert np.all(np.isinf(EffortLimits(2).array))


@pytest.mark.parametrize(
    'limits, expected',
    [
        (None, [np.inf, np.inf, np.inf]),
        (5.0, [5.0, 5.0, 5.0]),
        (np.inf, [np.inf, np.inf, np.inf]),
        ([10.0, None, 2.0], [10.0, np.inf, 2.0]),
        ((None, None, 2.0), [np.inf, np.inf, 2.0]),
        ([10.0, np.inf, 2.0], [10.0, np.inf, 2.0]),
        (np.array([10.0, np.inf, 2.0]), [10.0, np.inf, 2.0]),
        (np.array([10.0, None, 2.0], dtype=object), [10.0, np.inf, 2.0]),
    ],
)
def test_effort_limits_none_or_inf_is_unlimited_on_that_joint(limits, expected):
    array = EffortLimits(3, limits).array
    np.testing.assert_array_equal(array, expected)
    assert array.dtype == np.float64 and not array.flags.writeable


@pytest.mark.parametrize(
    'limits, words',
    [
        ([10.0, np.nan, 2.0], 'NaN'),
        (np.nan, 'NaN'),
        ([10.0, -np.inf, 2.0], '> 0'),
        ([10.0, -1.0, 2.0], '> 0'),
        ([10.0, 2.0], '3 entries'),
        ([10.0, 'a', 2.0], 'number'),
    ],
)
def test_effort_limits_refuse_nan_and_non_positive_values(limits, words):
    with pytest.raises(ParameterError, match=f'effort_limits.*{words}'):
        EffortLimits(3, limits)


def test_a_joint_without_limit_is_not_clamped():
    controller = make_controller('tdc', 2, effort_limits=[1.0, None], inertia_bar=1.0)
    controller.reset(0.0, np.zeros(2))
    z = np.zeros(2)
    tau = controller.step(0.0, np.array([1.0, 1.0]), q_ref=z, dq_ref=z, ddq_ref=z, dq=z)
    np.testing.assert_array_equal(tau, [-1.0, controller.unlimited_torque[1]])
    assert controller.unlimited_torque[1] == -100.0  # kp e on the unlimited joint


def test_n_joints_must_be_positive_integer():
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ParameterError, match='n_joints'):
            FtHinfGains(bad)


def test_make_controller_refuses_unknown_law_and_parameter():
    with pytest.raises(ParameterError, match='unknown law'):
        make_controller('pid', 2)
    with pytest.raises(ParameterError, match='does not take'):
        make_controller('ft_tde', 2, h1=1.0)  # observer gain on a state-feedback law
    with pytest.raises(ParameterError, match='model'):
        make_controller('fidc', 2)  # model-based: no silent default arm


def test_make_controller_refuses_unstable_observer_tde_loop():
    # the paper's gains with an unfiltered TDE sit on the boundary and diverge at 1 kHz
    with pytest.raises(ParameterError, match='unstable'):
        make_controller('ft_tde_ob', 2, tde_filter_time_constant=0.0)


def test_parameter_error_is_a_value_error():
    assert issubclass(ParameterError, ValueError)


@pytest.mark.parametrize(
    'make, words',
    [
        (lambda: FtHinfGains(2, xi='a'), 'xi must be a number'),
        (lambda: FidcGains(2, beta1=None), 'beta1 must be a number'),
        (lambda: TdeParams(2, filter_time_constant='x'), 'filter_time_constant must be a number'),
        (lambda: ObserverGains(h1='x'), 'h1 must be a number'),
    ],
)
def test_a_value_that_is_not_a_number_is_a_parameter_error(make, words):
    with pytest.raises(ParameterError, match=words):
        make()


def test_parameter_sets_keep_their_dataclass_fields_and_replace():
    """Written-out __init__s (typed stored values) keep the dataclass interface."""
    import dataclasses

    assert [f.name for f in dataclasses.fields(FtHinfGains)] == [
        'n_joints',
        'xi',
        'l0',
        'l1',
        'l2',
        'gamma',
        'lambda1',
        'lambda2',
        'zeta',
        'delta',
    ]
    gains = dataclasses.replace(FtHinfGains(2, l1=[10.0, 30.0]), xi=0.6)
    assert gains.xi == 0.6
    np.testing.assert_array_equal(gains.l1, [10.0, 30.0])
    assert not gains.l1.flags.writeable
    tde = dataclasses.replace(TdeParams(2), filter_time_constant=1e-3)
    np.testing.assert_array_equal(tde.inertia_bar, np.diag([7.5, 6.5]))
    with pytest.raises(dataclasses.FrozenInstanceError):
        gains.xi = 0.5
