# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Schemas declared on real nodes (over DDS): types, descriptors, start-up and runtime checks."""

import math

import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.exceptions import ParameterUninitializedException
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter

from ftde_control.nodes.controller import ControllerNode
from ftde_control.nodes.parameters import descriptor
from ftde_control.nodes.recorder import RecorderNode
from ftde_control.parameters import (
    ParameterTypeError,
    ParameterValueError,
    node_schema,
    parse_schema,
)


@pytest.fixture
def controller(ros_context):
    node = ControllerNode(context=ros_context)
    yield node
    node.destroy_node()


#: what a controller needs to configure (and so to autostart)
LIMITS = {'effort_limits': [100.0]}


@pytest.fixture
def active_controller(ros_context):
    node = ControllerNode(
        context=ros_context,
        parameter_overrides=[Parameter(name, value=value) for name, value in LIMITS.items()],
    )
    assert node.lifecycle_state == 'active'
    yield node
    node.destroy_node()


def test_parameters_are_declared_with_their_real_types_and_descriptors(controller):
    assert controller.get_parameter('rate_hz').type_ == Parameter.Type.DOUBLE
    assert controller.get_parameter('joints').type_ == Parameter.Type.STRING_ARRAY
    assert controller.get_parameter('use_measured_effort').type_ == Parameter.Type.BOOL
    rate = controller.describe_parameter('rate_hz')
    assert (
        rate.read_only and rate.type == ParameterType.PARAMETER_DOUBLE and not rate.dynamic_typing
    )
    assert rate.description == 'control rate, Hz'
    assert rate.additional_constraints == '> 0.0, <= 20000.0'
    assert not controller.describe_parameter('ft.xi').read_only
    for name in controller.parameters.schema.parameters:
        assert not controller.describe_parameter(name).dynamic_typing, name


def test_optional_parameters_are_declared_with_their_type_only(controller):
    assert controller.parameters['inertia_bar'] is None
    assert controller.describe_parameter('inertia_bar').type == ParameterType.PARAMETER_DOUBLE_ARRAY
    with pytest.raises(ParameterUninitializedException):
        controller.get_parameter('tde.filter_time_constant')
    config = controller.config  # the law's default
    assert config.tde.filter_time_constant == config.spec.default_tde_filter_time_constant
    # ...and can be set later, with their type
    result = controller.set_parameters([Parameter('tde.filter_time_constant', value=0.01)])[0]
    assert result.successful, result.reason
    assert controller.parameters['tde.filter_time_constant'] == 0.01


def test_inclusive_bounds_become_ros_ranges():
    schema = parse_schema(
        {
            'node': {
                'a': {'type': 'double', 'default_value': 0.0, 'validation': {'gt_eq': [0.0]}},
                'b': {'type': 'double', 'default_value': 1.0, 'validation': {'gt': [0.0]}},
                'c': {'type': 'int', 'default_value': 1, 'validation': {'gt': [0], 'lt_eq': [9]}},
                'd': {'type': 'double', 'default_value': 0.5, 'validation': {'bounds': [0, 1]}},
            }
        }
    )
    a = descriptor(schema['a']).floating_point_range[0]
    assert a.from_value == 0.0 and a.to_value == math.inf
    assert not descriptor(schema['b']).floating_point_range  # ROS ranges include their ends
    c = descriptor(schema['c']).integer_range[0]
    assert (c.from_value, c.to_value) == (1, 9)  # an int's > 0 is >= 1
    d = descriptor(schema['d']).floating_point_range[0]
    assert (d.from_value, d.to_value) == (0.0, 1.0)


def test_integer_overrides_for_doubles_are_doubles(ros_context):
    node = ControllerNode(
        context=ros_context,
        parameter_overrides=[
            Parameter('rate_hz', value=500),
            Parameter('ft.l1', value=[20, 30]),
            Parameter('effort_limits', value=[100, 50]),
        ],
    )
    try:
        assert node.get_parameter('rate_hz').type_ == Parameter.Type.DOUBLE
        assert node.get_parameter('rate_hz').value == 500.0 and node.config.rate_hz == 500.0
        assert list(node.get_parameter('ft.l1').value) == [20.0, 30.0]
        assert node.get_parameter('effort_limits').type_ == Parameter.Type.DOUBLE_ARRAY
    finally:
        node.destroy_node()


def test_a_params_file_is_validated_and_coerced_like_overrides(ros_context, tmp_path):
    params = tmp_path / 'params.yaml'
    params.write_text(
        'controller:\n  ros__parameters:\n    rate_hz: 250\n    ft: {l1: [10, 10]}\n'
        '    use_sim_time: false\n'
    )
    node = ControllerNode(
        context=ros_context, cli_args=['--ros-args', '--params-file', str(params)]
    )
    try:
        assert node.config.rate_hz == 250.0
        assert list(node.config.gains.l1) == [10.0, 10.0]
    finally:
        node.destroy_node()
    params.write_text('controller:\n  ros__parameters:\n    ft: {xi: fast}\n')
    with pytest.raises(ParameterTypeError, match="'ft.xi' expects a double, got a string: 'fast'"):
        ControllerNode(context=ros_context, cli_args=['--ros-args', '--params-file', str(params)])


@pytest.mark.parametrize(
    'name, value, words',
    [
        ('ft.xi', 'fast', "'ft.xi' expects a double, got a string"),
        ('joints', 'joint1', "'joints' expects a string_array, got a string"),
        ('use_measured_effort', 1, "'use_measured_effort' expects a bool, got an int"),
        ('ft.l1', [20.0, 'x'], None),  # rclpy refuses a mixed list before any node exists
    ],
)
def test_a_wrong_type_at_start_up_names_the_parameter_and_the_type(ros_context, name, value, words):
    if words is None:
        with pytest.raises(TypeError):
            Parameter(name, value=value)
        return
    with pytest.raises(ParameterTypeError, match=words) as error:
        ControllerNode(context=ros_context, parameter_overrides=[Parameter(name, value=value)])
    assert error.value.name == name


def test_an_invalid_value_at_start_up_names_the_parameter(ros_context):
    with pytest.raises(ParameterValueError, match=r"'rate_hz' \(double\) = 0.0: must be > 0.0"):
        ControllerNode(context=ros_context, parameter_overrides=[Parameter('rate_hz', value=0.0)])
    with pytest.raises(ParameterValueError, match="'ft.l1'.*must have 1 or len"):
        ControllerNode(
            context=ros_context, parameter_overrides=[Parameter('ft.l1', value=[1.0, 2.0, 3.0])]
        )


@pytest.mark.parametrize('name, value', [('joints', ['a', 'b']), ('rate_hz', 500.0)])
def test_read_only_parameters_cannot_be_set_at_runtime(controller, name, value):
    before = controller.get_parameter(name).value
    result = controller.set_parameters([Parameter(name, value=value)])[0]
    assert not result.successful and 'read-only' in result.reason
    assert controller.get_parameter(name).value == before


@pytest.mark.parametrize(
    'name, value, words',
    [
        ('ft.xi', 1.5, "'ft.xi' (double) = 1.5: must be < 1.0"),
        ('law', 'pid', "'law' (string) = 'pid': must be one of ft_tde | ft_tde_ob | fidc | tdc"),
        ('effort_limits', [1.0, 2.0, 3.0], 'must have 1 or len(joints) values, has 3'),
        ('effort_limits', [0.0], 'must be each > 0.0'),
        ('ft.lambda1', 2.0, 'lambda1**2/2'),  # the library's theorem condition, via build_config
    ],
)
def test_a_runtime_change_that_fails_validation_is_refused_with_the_reason(
    active_controller, name, value, words
):
    controller = active_controller
    runtime, config = controller.runtime, controller.runtime.config
    result = controller.set_parameters([Parameter(name, value=value)])[0]
    assert not result.successful and words in result.reason, result.reason
    assert controller.parameters.values == node_schema('controller').validate(LIMITS)
    controller._on_tick()
    assert controller.runtime is runtime and runtime.config is config  # nothing changed


def test_a_valid_runtime_change_reaches_the_running_law_and_integers_are_doubles(
    active_controller,
):
    controller = active_controller
    runtime = controller.runtime
    result = controller.set_parameters([Parameter('ft.gamma', value=2)])[0]
    assert result.successful, result.reason
    assert controller.get_parameter('ft.gamma').value == 2.0
    assert controller.get_parameter('ft.gamma').type_ == Parameter.Type.DOUBLE
    assert controller.parameters['ft.gamma'] == 2.0
    controller._on_tick()
    # not restarted: the running law cross-fades into the new one (ftde_control.runtime)
    assert controller.runtime is runtime and runtime.config.gains.gamma == 2.0


@pytest.mark.parametrize('value', [[math.nan, math.nan], [math.nan], [100.0, math.nan]])
def test_nan_effort_limits_are_refused_at_start_up_and_at_runtime(
    ros_context, active_controller, value
):
    result = active_controller.set_parameters([Parameter('effort_limits', value=value)])[0]
    assert not result.successful and 'effort_limits' in result.reason
    limits = active_controller.runtime.config.effort_limits.array
    assert limits.tolist() == [100.0, 100.0]
    with pytest.raises(ParameterValueError, match='effort_limits'):
        ControllerNode(
            context=ros_context, parameter_overrides=[Parameter('effort_limits', value=value)]
        )


def test_without_effort_limits_configure_fails_unless_unlimited_effort_is_allowed(ros_context):
    refused = ControllerNode(context=ros_context)
    try:
        assert refused.lifecycle_state == 'unconfigured' and refused.runtime is None
        assert 'effort_limits: not set' in refused.autostart_error
    finally:
        refused.destroy_node()
    allowed = ControllerNode(
        context=ros_context,
        parameter_overrides=[Parameter('allow_unlimited_effort', value=True)],
    )
    try:
        assert allowed.lifecycle_state == 'active' and allowed.autostart_error is None
        # while configured, no change may take the limits away
        result = allowed.set_parameters([Parameter('allow_unlimited_effort', value=False)])[0]
        assert not result.successful and 'effort_limits' in result.reason
    finally:
        allowed.destroy_node()


def test_autostart_false_waits_unconfigured_for_its_transitions(ros_context):
    node = ControllerNode(
        context=ros_context,
        parameter_overrides=[
            Parameter('autostart', value=False),
            Parameter('effort_limits', value=[10.0]),
        ],
    )
    try:
        assert node.lifecycle_state == 'unconfigured' and node.autostart_error is None
        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
        assert node.lifecycle_state == 'inactive' and node.runtime.phase.value == 'inactive'
        assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
        assert node.runtime.phase.value == 'waiting'
        assert node.trigger_deactivate() == TransitionCallbackReturn.SUCCESS
        assert node.trigger_cleanup() == TransitionCallbackReturn.SUCCESS
        assert node.lifecycle_state == 'unconfigured' and node.runtime is None
    finally:
        node.destroy_node()


def test_a_wrong_type_at_runtime_is_refused_by_ros(controller):
    result = controller.set_parameters([Parameter('ft.xi', value='fast')])[0]
    assert not result.successful and 'DOUBLE' in result.reason


def test_other_nodes_declare_their_schemas(ros_context, tmp_path):
    recorder = RecorderNode(
        context=ros_context, parameter_overrides=[Parameter('output', value=str(tmp_path / 'b'))]
    )
    try:
        assert recorder.describe_parameter('compression').read_only
        assert recorder.describe_parameter('chunk_size').integer_range[0].from_value == 1024
        with pytest.raises(ParameterUninitializedException):
            recorder.get_parameter('max_bag_size')  # not set: no split
    finally:
        recorder.close()
        recorder.destroy_node()
    with pytest.raises(ParameterValueError, match=r"'compression' \(string\) = '7z'"):
        RecorderNode(
            context=ros_context, parameter_overrides=[Parameter('compression', value='7z')]
        )
