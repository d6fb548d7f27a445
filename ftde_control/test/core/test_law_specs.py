# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The law registry: every law built from its spec, make_controller through it, error fields."""

import math
import pickle

import numpy as np
import pytest

from ftde_control.core import (
    LAWS,
    EffortLimits,
    FidcGains,
    FtHinfGains,
    LawSpec,
    ObserverGains,
    ParameterError,
    PdGains,
    SineReference,
    TdeParams,
    law_spec,
    make_controller,
)
from ftde_control.core.linalg import ConfigurationInertia
from ftde_control.core.params import inertia_matrix, joint_vector
from ftde_control.core.references import HoldReference, MultiSineReference
from ftde_control.models import TABLE1_NOMINAL, TwoLinkModel

MODEL = TwoLinkModel(TABLE1_NOMINAL)
Z = np.zeros(2)


def _model_for(spec):
    return MODEL if spec.needs_model else None


@pytest.mark.parametrize('name', list(LAWS))
def test_every_law_builds_from_its_spec_with_the_defaults(name):
    spec = LAWS[name]
    assert isinstance(spec, LawSpec) and spec.name == name and law_spec(name) is spec
    controller = spec.build(2, model=_model_for(spec))
    assert type(controller) is spec.controller and controller.name == name
    assert controller.needs_velocity == spec.needs_velocity
    assert isinstance(controller.gains, spec.gains)
    controller.reset(0.0, Z)
    dq = Z if spec.needs_velocity else None
    torque = controller.step(1e-3, np.array([0.1, -0.1]), q_ref=Z, dq_ref=Z, ddq_ref=Z, dq=dq)
    assert np.all(np.isfinite(torque))


def test_the_registry_says_what_each_law_is():
    groups = {name: spec.parameter_groups for name, spec in LAWS.items()}
    assert groups == {
        'ft_tde': ('inertia_bar', 'tde', 'ft'),
        'ft_tde_ob': ('inertia_bar', 'tde', 'ft', 'observer'),
        'fidc': ('fidc',),
        'tdc': ('inertia_bar', 'tde', 'tdc'),
    }
    assert [name for name, spec in LAWS.items() if not spec.needs_velocity] == ['ft_tde_ob']
    assert [name for name, spec in LAWS.items() if spec.needs_model] == ['fidc']
    assert {name: spec.default_tde_filter_time_constant for name, spec in LAWS.items()} == {
        'ft_tde': 0.0,
        'ft_tde_ob': 4e-3,
        'fidc': None,
        'tdc': 0.0,
    }
    assert all(spec.description for spec in LAWS.values())
    with pytest.raises(TypeError):
        LAWS['pid'] = LAWS['tdc']  # read-only


def test_the_defaults_are_read_from_the_dataclasses():
    ob = LAWS['ft_tde_ob'].defaults()
    gains = FtHinfGains(1)
    assert ob['ft']['l1'] == gains.l1[0] and ob['ft']['xi'] == gains.xi
    assert dict(ob['observer']) == {'h1': 1.0, 'h2': 1.0, 'epsilon': 1e-3}
    assert dict(ob['tde']) == {'inertia_bar': None, 'filter_time_constant': 4e-3}
    assert LAWS['fidc'].defaults()['fidc']['beta2'] is None  # derived from beta1
    assert dict(LAWS['tdc'].defaults()['tdc']) == {'kp': PdGains(1).kp[0], 'kd': PdGains(1).kd[0]}


def test_the_fields_of_a_law_name_their_groups():
    spec = LAWS['ft_tde_ob']
    assert spec.group_of('l0') == 'ft' and spec.group_of('h1') == 'observer'
    assert spec.group_of('filter_time_constant') == 'tde'
    assert spec.group_of('inertia_bar') == 'inertia_bar'
    assert spec.group_of('kp') is None and LAWS['tdc'].group_of('kp') == 'tdc'
    for spec in LAWS.values():  # distinct within a law, so that fields name one parameter
        names = [n for group in spec.parameter_sets for n in spec.group_fields(group)]
        assert len(names) == len(set(names)), spec.name


def test_build_takes_the_typed_parameter_sets():
    gains = FtHinfGains(2, l1=10.0)
    tde = TdeParams(2, [8.0, 7.0], 5e-3)
    observer = ObserverGains(h1=2.0)
    limits = EffortLimits(2, 50.0)
    built = LAWS['ft_tde_ob'].build(
        2, gains=gains, tde=tde, observer=observer, limits=limits, design_period=2e-3
    )
    assert built.gains is gains and built.observer_gains is observer
    assert built.tde.params is tde and built.effort_limits is limits
    keywords = make_controller(
        'ft_tde_ob',
        2,
        l1=10.0,
        inertia_bar=[8.0, 7.0],
        tde_filter_time_constant=5e-3,
        h1=2.0,
        effort_limits=50.0,
        design_period=2e-3,
    )
    np.testing.assert_array_equal(keywords.gains.l1, built.gains.l1)
    np.testing.assert_array_equal(keywords.inertia_bar, built.inertia_bar)
    assert keywords.observer_gains == built.observer_gains
    assert keywords.tde.params.filter_time_constant == 5e-3


def test_build_with_m_bar_of_a_model():
    inertia = ConfigurationInertia(MODEL.mass_matrix, 0.8, 2)
    controller = LAWS['tdc'].build(2, inertia=inertia)
    assert controller.tde.inertia is inertia
    np.testing.assert_allclose(controller.inertia_bar, 0.8 * MODEL.mass_matrix(Z))
    assert controller.tde.params.filter_time_constant == 0.0  # tdc's default


@pytest.mark.parametrize(
    'name, parts, fields',
    [
        ('ft_tde', {'gains': PdGains(2)}, ('gains',)),
        ('ft_tde', {'gains': FtHinfGains(3)}, ('gains',)),
        ('ft_tde', {'limits': EffortLimits(3)}, ('limits',)),
        ('ft_tde', {'observer': ObserverGains()}, ('observer',)),
        ('ft_tde', {'model': MODEL}, ('model',)),
        ('fidc', {'model': MODEL, 'tde': TdeParams(2)}, ('tde',)),
        ('fidc', {}, ('model',)),
    ],
)
def test_build_refuses_what_the_law_does_not_take(name, parts, fields):
    with pytest.raises(ParameterError) as raised:
        LAWS[name].build(2, **parts)
    assert raised.value.fields == fields


def test_make_controller_errors_are_unchanged():
    with pytest.raises(ParameterError) as raised:
        make_controller('pid', 2)
    assert str(raised.value) == (
        "unknown law 'pid'; choose one of ['fidc', 'ft_tde', 'ft_tde_ob', 'tdc']"
    )
    with pytest.raises(ParameterError) as raised:
        make_controller('ft_tde', 2, h1=1.0)
    ft = ['delta', 'gamma', 'l0', 'l1', 'l2', 'lambda1', 'lambda2', 'xi', 'zeta']
    tde = ['inertia_bar', 'inertia_model', 'inertia_scale', 'tde_filter_time_constant']
    assert str(raised.value) == (
        f"ft_tde does not take ['h1']; it takes {sorted(ft + tde + ['effort_limits'])}"
    )
    assert raised.value.fields == ('h1',)
    assert LAWS['fidc'].keywords() == ('beta1', 'beta2', 'effort_limits', 'kd', 'kp', 'model')
    with pytest.raises(ParameterError, match='fidc is model-based: pass model='):
        make_controller('fidc', 2)
    with pytest.raises(ParameterError, match='inertia_bar .* or inertia_model, not both'):
        make_controller('tdc', 2, inertia_bar=[1.0, 1.0], inertia_model=MODEL)
    with pytest.raises(ParameterError, match='inertia_scale scales an inertia_model'):
        make_controller('tdc', 2, inertia_scale=0.5)


def test_make_controller_splits_the_keywords_by_the_dataclasses_fields():
    fidc = make_controller('fidc', 2, model=MODEL, kp=[10.0, 20.0], beta1=0.5)
    assert isinstance(fidc.gains, FidcGains) and fidc.gains.kp.tolist() == [10.0, 20.0]
    assert fidc.gains.beta1 == 0.5 and fidc.gains.beta2 == pytest.approx(2 / 3)
    tdc = make_controller('tdc', 2, kd=5.0, effort_limits=[1.0, None])
    assert tdc.gains.kd.tolist() == [5.0, 5.0] and tdc.effort_limits.array[1] == math.inf


def _error(call):
    with pytest.raises(ParameterError) as raised:
        call()
    return raised.value


@pytest.mark.parametrize(
    'call, fields',
    [
        (lambda: FtHinfGains(0), ('n_joints',)),
        (lambda: FtHinfGains(2, xi=1.5), ('xi',)),
        (lambda: FtHinfGains(2, xi='fast'), ('xi',)),
        (lambda: FtHinfGains(2, l1=[1.0, 2.0, 3.0]), ('l1',)),
        (lambda: FtHinfGains(2, l2=math.inf), ('l2',)),
        (lambda: FtHinfGains(2, l1=-1.0), ('l1',)),
        (lambda: FtHinfGains(2, l0=object()), ('l0',)),
        (lambda: FtHinfGains(2, gamma=0.0), ('gamma',)),
        (lambda: FtHinfGains(2, l0=0.1), ('l0', 'lambda1')),  # the theorem condition
        (lambda: ObserverGains(h1=math.inf), ('h1',)),
        (lambda: ObserverGains(h2=-1.0), ('h1', 'h2')),
        (lambda: ObserverGains(epsilon=0.0), ('epsilon',)),
        (lambda: TdeParams(3), ('inertia_bar',)),
        (lambda: TdeParams(2, [1.0, 2.0, 3.0]), ('inertia_bar',)),
        (lambda: TdeParams(2, [[1.0, 2.0], [3.0, 4.0]]), ('inertia_bar',)),
        (lambda: TdeParams(2, [1.0, -1.0]), ('inertia_bar',)),
        (lambda: TdeParams(2, filter_time_constant=-1.0), ('filter_time_constant',)),
        (lambda: FidcGains(2, beta1=1.0), ('beta1',)),
        (lambda: FidcGains(2, beta2=0.0), ('beta2',)),
        (lambda: FidcGains(2, kd=[1.0, math.nan]), ('kd',)),
        (lambda: PdGains(2, kp=0.0), ('kp',)),
        (lambda: EffortLimits(2, [1.0, 0.0]), ('limits',)),
        (lambda: EffortLimits(2, math.nan), ('limits',)),
        (lambda: EffortLimits(2, [1.0, 2.0, 3.0]), ('limits',)),
        (lambda: inertia_matrix('m', np.ones((2, 3)), 2), ('m',)),
        (lambda: joint_vector('v', 'x', 2), ('v',)),
        (lambda: ConfigurationInertia(MODEL.mass_matrix, 0.0, 2), ('scale',)),
        (lambda: SineReference(2, frequency_hz=-1.0), ('frequency_hz',)),
        (lambda: HoldReference(2, [math.inf, 0.0]), ('position',)),
        (
            lambda: MultiSineReference(2, (0.1, 0.2), (1.0,)),
            ('amplitudes', 'frequencies_hz', 'phases'),
        ),
        (
            lambda: make_controller('ft_tde_ob', 2, tde_filter_time_constant=0.0),
            ('design_period', 'filter_time_constant', 'h1', 'epsilon'),
        ),
        (lambda: make_controller('ft_tde_ob', 2, design_period=0.0), ('design_period',)),
        (lambda: make_controller('tdc', 2).set_command_delay(-1.0), ('delay',)),
        (lambda: make_controller('tdc', 2, effort_limits=-1.0), ('limits',)),
    ],
)
def test_parameter_errors_name_their_fields(call, fields):
    error = _error(call)
    assert error.fields == fields, str(error)
    assert isinstance(error, ValueError)


def test_parameter_error_fields_default_and_survive_pickling():
    assert ParameterError('no field').fields == ()
    error = ParameterError('l0 is wrong', fields=('l0',))
    copy = pickle.loads(pickle.dumps(error))
    assert str(copy) == 'l0 is wrong' and copy.fields == ('l0',)
