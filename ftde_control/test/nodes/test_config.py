# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller node's configuration, without ROS: defaults, files in config/, errors."""

import math
from pathlib import Path

import numpy as np
import pytest

from ftde_control.config import (
    COMMON_PARAMETERS,
    REFERENCE_LIBRARY_NAMES,
    REFERENCE_PARAMETERS,
    _naming_parameters,
    build_config,
    controller_parameters,
    controller_schema,
    parameter_name,
    used_parameters,
)
from ftde_control.core import LAWS, PAPER_TWO_LINK_INERTIA_BAR, FidcGains, ParameterError

CONFIG = Path(__file__).resolve().parents[3] / 'config'


def _controller_params(name):
    return controller_parameters(CONFIG / name)


def test_defaults_are_the_paper_arm():
    config = build_config({})
    assert (
        config.law == 'ft_tde_ob'
        and config.joints == ('joint1', 'joint2')
        and config.rate_hz == 1000.0
    )
    assert config.make_controller().name == 'ft_tde_ob'


def missing_parameters(params):
    """Parameters that the file's law and reference read, have a default, and it leaves out."""
    schema = controller_schema()
    values = schema.validate(params)
    return [
        name
        for name in used_parameters(values['law'], values['reference.type'])
        if name not in params and schema[name].default is not None
    ]


@pytest.mark.parametrize('name', ['controller.yaml', 'controller_pybullet.yaml'])
def test_shipped_files_are_valid_and_complete(name):
    # every value is the schema's, and the file states every value its law and reference read
    # (only optional ones, whose "not set" is meant, may be left out): no silent defaults
    params = _controller_params(name)
    assert set(params) <= set(controller_schema().parameters)
    assert missing_parameters(params) == []
    config = build_config(params)
    assert config.reference_type == 'sine'


def test_the_completeness_check_can_fail():
    params = _controller_params('controller.yaml')
    del params['ft.zeta'], params['reference.phase']
    assert missing_parameters(params) == ['ft.zeta', 'reference.phase']
    # another law reads other parameters
    assert 'fidc.kp' in missing_parameters({**params, 'law': 'fidc'})
    assert 'ft.xi' not in missing_parameters({**params, 'law': 'fidc'})


def test_paper_file_states_the_defaults():
    from_file = build_config(_controller_params('controller.yaml'))
    defaults = build_config({})
    for key in ('xi', 'gamma'):
        assert getattr(from_file.gains, key) == getattr(defaults.gains, key)
    assert from_file.observer == defaults.observer
    np.testing.assert_array_equal(from_file.tde.inertia_bar, np.diag([7.5, 6.5]))


@pytest.mark.parametrize(
    'values, words',
    [
        ({'law': 'pid'}, 'law'),
        ({'ft.xi': 1.2}, 'xi'),
        ({'joints': ['a', 'a']}, 'joints'),
        ({'rate_hz': 0.0}, 'rate_hz'),
        ({'feedback_timeout': 0.0}, 'feedback_timeout'),
        ({'inertia_bar': [1.0, 2.0, 3.0]}, 'inertia_bar'),
        ({'effort_limits': [1.0, 0.0]}, 'effort_limits'),
        ({'ft.l1': [1.0, 2.0, 3.0]}, 'ft.l1'),
        ({'reference.type': 'spiral'}, 'reference.type'),
        ({'tde.filter_time_constant': 0.0}, 'unstable'),
        ({'tde.filter_time_constant': -1.0}, 'tde.filter_time_constant'),  # no sentinel
        ({'effort_limits': [0.0]}, 'effort_limits'),  # no sentinel: leave it out for unlimited
        ({'ft.xi': 'fast'}, "'ft.xi' expects a double"),
        ({'joints': 'joint1'}, "'joints' expects a string_array"),
        ({'no_such': 1}, 'unknown parameter'),
        ({'ft.lambda1': 2.0}, 'lambda1'),  # the library's theorem condition, min(l0) >= 2
        ({'law': 'fidc', 'joints': ['a', 'b', 'c']}, 'two-link'),
        ({'command_delay': -0.001}, 'command_delay'),
        ({'command_delay': math.inf}, 'command delay must be finite'),
    ],
)
def test_invalid_values_are_named(values, words):
    with pytest.raises(ParameterError, match=words):
        build_config(values)


def test_integer_values_are_accepted_like_floats():
    config = build_config({'rate_hz': 500, 'ft.l1': [20, 20], 'effort_limits': [100, 100]})
    assert config.rate_hz == 500.0
    np.testing.assert_array_equal(config.effort_limits.array, [100.0, 100.0])


def test_reference_generators():
    hold = build_config({'reference.type': 'hold', 'reference.offset': [0.5, -0.5]}).reference
    np.testing.assert_array_equal(hold.sample(3.0)[0], [0.5, -0.5])
    multi = build_config(
        {
            'reference.type': 'multisine',
            'reference.components_amplitude': [0.1, 0.2],
            'reference.components_frequency_hz': [1.0, 2.0],
        }
    ).reference
    q, dq, _ = multi.sample(0.125)
    np.testing.assert_allclose(q, 0.1 * np.sin(2 * np.pi * 0.125) + 0.2 * np.sin(4 * np.pi * 0.125))
    assert dq[0] == pytest.approx(
        0.1 * 2 * np.pi * np.cos(np.pi / 4) + 0.2 * 4 * np.pi * np.cos(np.pi / 2)
    )
    assert build_config({'reference.type': 'topic'}).reference is None


def test_optional_parameters_not_set_take_the_library_defaults():
    config = build_config({})
    assert config.effort_limits.limits is None  # unlimited
    np.testing.assert_array_equal(config.tde.inertia_bar, PAPER_TWO_LINK_INERTIA_BAR)
    assert config.tde.filter_time_constant == LAWS['ft_tde_ob'].default_tde_filter_time_constant
    assert build_config({'law': 'tdc'}).tde.filter_time_constant == 0.0
    assert build_config({'law': 'fidc'}).gains.beta2 == FidcGains(2).beta2  # 2 beta1/(beta1 + 1)
    given = build_config({'tde.filter_time_constant': 0.01, 'effort_limits': [50.0]})
    assert given.tde.filter_time_constant == 0.01
    np.testing.assert_array_equal(given.effort_limits.array, [50.0, 50.0])


@pytest.mark.parametrize('law', sorted(LAWS))
def test_the_config_holds_the_typed_parameter_sets_of_its_law(law):
    config = build_config({'law': law})
    spec = config.spec
    assert spec is LAWS[law] and isinstance(config.gains, spec.gains)
    assert (config.tde is not None) == spec.uses_tde
    assert (config.observer is not None) == spec.uses_observer
    controller = config.make_controller()
    assert isinstance(controller, spec.controller)
    assert controller.needs_velocity == spec.needs_velocity


def test_the_law_signature_changes_with_the_law_and_only_then():
    base = build_config({}).law_signature()
    assert build_config({}).law_signature() == base
    assert build_config({'reference.type': 'sine'}).law_signature() == base
    for change in ({'ft.l1': [10.0]}, {'observer.h1': 2.0}, {'effort_limits': [50.0]}):
        assert build_config(change).law_signature() != base, change


def test_every_law_and_reference_the_schema_allows_is_built():
    schema = controller_schema()
    laws = schema['law'].validation[0].args[0]
    references = schema['reference.type'].validation[0].args[0]
    for law in laws:
        for reference in references:
            config = build_config({'law': law, 'reference.type': reference})
            assert config.law == law and config.reference_type == reference
            assert set(used_parameters(law, reference)) <= set(schema.parameters)


INF, NAN = float('inf'), float('nan')
SINE = {'reference.type': 'sine'}


@pytest.mark.parametrize(
    'values, prefix',
    [
        # the law's parameters, by the library's field names (l0, lambda1, ...)
        ({'ft.l0': [0.1]}, 'ft.l0, ft.lambda1: min(l0) = 0.1 violates the theorem condition'),
        ({'ft.lambda1': 2.0}, 'ft.l0, ft.lambda1: min(l0) = 1.0 violates'),
        ({'ft.l1': [INF]}, 'ft.l1: l1 must be finite'),
        ({'ft.gamma': INF}, 'ft.gamma: gamma must be finite'),
        ({'observer.epsilon': INF}, 'observer.epsilon: epsilon must be finite'),
        (
            {'tde.filter_time_constant': 0.0},
            'rate_hz, tde.filter_time_constant, observer.h1, observer.epsilon: '
            'observer/TDE loop is unstable at design_period = 0.001 s',
        ),
        (
            {'tde.filter_time_constant': INF},
            'tde.filter_time_constant: filter_time_constant must be finite',
        ),
        ({'inertia_bar': [1.0, 2.0, 3.0, 4.0]}, 'inertia_bar: inertia_bar must be symmetric'),
        ({'joints': ['a', 'b', 'c']}, 'inertia_bar: inertia_bar (M̄) has a default only'),
        ({'law': 'fidc', 'fidc.kp': [INF]}, 'fidc.kp: kp must be finite'),
        ({'law': 'tdc', 'tdc.kd': [1.0, INF]}, 'tdc.kd: kd must be finite'),
        ({'law': 'fidc', 'joints': ['a', 'b', 'c']}, 'law, nominal_model: fidc is model-based'),
        # the reference's, by its argument names (amplitudes, frequencies_hz, position, ...)
        (
            {
                'reference.type': 'multisine',
                'reference.components_amplitude': [0.1, 0.2],
                'reference.components_frequency_hz': [1.0],
            },
            'reference.components_amplitude, reference.components_frequency_hz: '
            'amplitudes, frequencies_hz and phases must have the same, non-zero length',
        ),
        (
            {'reference.type': 'multisine', 'reference.components_frequency_hz': [1.0, INF, 2.0]},
            'reference.components_amplitude, reference.components_frequency_hz: '
            'amplitudes, frequencies_hz and phases must be finite',
        ),
        ({'reference.type': 'multisine', 'reference.offset': [INF]}, 'reference.offset: offset'),
        ({**SINE, 'reference.amplitude': [NAN]}, 'reference.amplitude: amplitude must be finite'),
        ({**SINE, 'reference.frequency_hz': [INF]}, 'reference.frequency_hz: frequency_hz must'),
        ({**SINE, 'reference.phase': [0.0, INF]}, 'reference.phase: phase must be finite'),
        ({**SINE, 'reference.offset': [INF]}, 'reference.offset: offset must be finite'),
        ({'reference.type': 'hold', 'reference.offset': [INF]}, 'reference.offset: position'),
    ],
)
def test_library_errors_lead_with_the_ros_parameters(values, prefix):
    with pytest.raises(ParameterError) as raised:
        build_config(values)
    message = str(raised.value)
    assert message.startswith(prefix), message
    cause = raised.value.__cause__
    if cause is not None:  # the library's message is kept whole after the names
        assert message.endswith(f': {cause}')


def test_every_parameter_given_to_the_library_has_its_library_name():
    """Each law's fields name schema parameters, and each parameter it reads is a field's."""
    schema = controller_schema()
    # read by build_config itself, not a field: the choice of M-bar(q) and its model
    chosen = {'tde.inertia'}
    for law, spec in LAWS.items():
        fields = [name for group in spec.parameter_sets for name in spec.group_fields(group)]
        mapped = {parameter_name(spec, name) for name in fields}
        assert mapped <= set(schema.parameters), (law, sorted(mapped - set(schema.parameters)))
        assert len(mapped) == len(fields), law  # one parameter per field
        read = {name for name in schema.parameters if name.split('.')[0] in spec.parameter_groups}
        named = mapped | set(COMMON_PARAMETERS.values()) | chosen
        assert read <= named, (law, sorted(read - named))
    assert set(COMMON_PARAMETERS.values()) <= set(schema.parameters)
    for reference, names in REFERENCE_PARAMETERS.items():
        mapped = set(REFERENCE_LIBRARY_NAMES[reference].values())
        assert {f'reference.{name}' for name in names} <= mapped, reference


def test_an_error_naming_no_known_field_is_led_by_the_fallback():
    names = {'l0': 'ft.l0'}.get
    error = _naming_parameters(ParameterError('something else'), names, ['law'])
    assert str(error) == 'law: something else' and error.fields == ('law',)
    unknown = _naming_parameters(ParameterError('x', fields=('no_such',)), names, ['law'])
    assert str(unknown) == 'law: x'
    repeated = ParameterError('l0 and l0 again', fields=('l0', 'l0'))
    assert str(_naming_parameters(repeated, names, ['law'])) == 'ft.l0: l0 and l0 again'
    # the fields, not the words of the message, say what it is about
    assert str(_naming_parameters(ParameterError('l0'), names, ['law'])) == 'law: l0'


def test_the_errors_of_build_config_carry_the_ros_parameters_as_fields():
    with pytest.raises(ParameterError) as raised:
        build_config({'ft.lambda1': 2.0})
    assert raised.value.fields == ('ft.l0', 'ft.lambda1')
    assert raised.value.__cause__.fields == ('l0', 'lambda1')


def test_a_urdf_nominal_model_gives_fidc_and_m_bar_of_q_on_its_joints(three_joint_urdf):
    from ftde_control.core.linalg import ConfigurationInertia
    from ftde_control.models.rigid_body import UrdfModel

    urdf = {'nominal_model': 'urdf', 'urdf': three_joint_urdf, 'joints': ['j3', 'j1', 'j2']}
    fidc = build_config({**urdf, 'law': 'fidc'})
    model = fidc.nominal_model
    assert isinstance(model, UrdfModel) and model.joint_names == ('j3', 'j1', 'j2')
    assert fidc.make_controller().n_joints == 3
    ob = build_config({**urdf, 'tde.inertia': 'model', 'tde.inertia_scale': 0.8})
    assert ob.nominal_model is model  # loaded once per file, joints and gravity
    assert ob.inertia_scale == 0.8
    controller = ob.make_controller()
    assert isinstance(controller.tde.inertia, ConfigurationInertia)
    q = np.array([0.3, -0.2, 0.5])
    np.testing.assert_allclose(controller.tde.inertia.at(q), 0.8 * model.mass_matrix(q))
    # the constant M-bar stays the default, and needs its own value on 3 joints
    with pytest.raises(ParameterError, match='inertia_bar'):
        build_config(urdf)


@pytest.mark.parametrize(
    'values, prefix',
    [
        ({'nominal_model': 'urdf', 'law': 'fidc'}, 'nominal_model, urdf: nominal_model urdf needs'),
        (
            {'nominal_model': 'urdf', 'urdf': '/no/such.urdf', 'law': 'fidc'},
            'urdf, joints: ',
        ),
        (
            {'tde.inertia': 'model'},
            'tde.inertia, nominal_model: tde.inertia model needs a nominal_model',
        ),
        (
            {'tde.inertia': 'model', 'nominal_model': 'paper_two_link', 'inertia_bar': [7.5, 6.5]},
            'inertia_bar, tde.inertia: inertia_bar is the constant M-bar',
        ),
        ({'nominal_model': 'paper_two_link', 'joints': ['a']}, 'nominal_model, joints: paper'),
    ],
)
def test_nominal_model_errors_name_their_parameters(values, prefix):
    with pytest.raises(ParameterError) as raised:
        build_config(values)
    assert str(raised.value).startswith(prefix), raised.value


def test_a_urdf_lacking_a_joint_is_named(three_joint_urdf):
    values = {'nominal_model': 'urdf', 'urdf': three_joint_urdf, 'joints': ['j1', 'wrist']}
    with pytest.raises(ParameterError, match=r'^urdf, joints: .*wrist'):
        build_config({**values, 'law': 'fidc'})


def test_the_paper_arm_with_m_bar_of_its_nominal_model():
    config = build_config({'nominal_model': 'paper_two_link', 'tde.inertia': 'model'})
    assert config.make_controller().tde.inertia.scale == 1.0


#: the real-arm templates; what a user sets for the arm: joints, limits and M-bar
REAL_ARM_TEMPLATES = ['controller_real_arm.yaml', 'controller_ros2_control.yaml']
ARM_VALUES = ('joints', 'effort_limits', 'position_limits.lower', 'position_limits.upper')


@pytest.mark.parametrize('name', REAL_ARM_TEMPLATES)
def test_a_real_arm_template_works_for_six_joints_once_joints_limits_and_mbar_are_set(name):
    from ftde_control.config.checks import start_checks
    from ftde_control.config.supervision import supervision_from

    params = _controller_params(name)
    joints = [f'arm_joint_{i}' for i in range(1, 7)]
    six = {
        **params,
        'joints': joints,
        'effort_limits': [150.0, 150.0, 150.0, 28.0, 28.0, 28.0],
        'position_limits.lower': [-6.0, -6.0, -3.0, -6.0, -6.0, -6.0],
        'position_limits.upper': [6.0, 6.0, 3.0, 6.0, 6.0, 6.0],
        'inertia_bar': [2.0, 2.0, 1.0, 0.2, 0.2, 0.1],
    }
    # the controller's own path: configure builds the law and the supervision, then checks
    config = build_config(six)
    supervision = supervision_from(six, len(config.joints))
    assert start_checks(config, supervision) == []
    assert config.joints == tuple(joints)
    assert config.gains.l1.shape == (6,) and np.all(config.gains.l1 == params['ft.l1'][0])
    assert np.array_equal(supervision.position_upper, six['position_limits.upper'])
    # every per-joint value the user does not set is one value, for any joint count
    schema = controller_schema()
    per_joint = [
        key
        for key, value in params.items()
        if any(v.name == 'per_joint' for v in schema[key].validation) and key not in ARM_VALUES
    ]
    assert per_joint and all(len(params[key]) == 1 for key in per_joint), per_joint


@pytest.mark.parametrize('name', REAL_ARM_TEMPLATES)
def test_a_real_arm_template_with_only_the_joints_changed_names_the_limits_left(name):
    params = {**_controller_params(name), 'joints': [f'j{i}' for i in range(6)]}
    with pytest.raises(ParameterError, match='effort_limits.*1 or len\\(joints\\) values'):
        build_config(params)
