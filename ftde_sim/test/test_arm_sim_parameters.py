# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The arm_sim node's schema: its config file is its rendering; the node declares it (over DDS)."""

from pathlib import Path

import pytest
from rclpy.exceptions import ParameterUninitializedException
from rclpy.parameter import Parameter

from ftde_control.config import controller_schema
from ftde_control.parameters import (
    ParameterTypeError,
    ParameterValueError,
    node_schema,
    read_parameter_file,
    render_parameter_file,
    split_header,
)
from ftde_sim.arm_sim_node import BACKENDS, MODES, ArmSimNode
from ftde_sim.demo import write_params
from ftde_sim.parameters import arm_sim_schema, driver_arm_schema

CONFIG = Path(__file__).resolve().parents[2] / 'config'


def test_the_config_file_is_the_rendering_of_its_values():
    """Regenerate with ``python -m ftde_control.parameters config <schema> --values F --out F``."""
    text = (CONFIG / 'arm_sim.yaml').read_text()
    header, _ = split_header(text)
    values = read_parameter_file(CONFIG / 'arm_sim.yaml', 'arm_sim')
    assert render_parameter_file(arm_sim_schema(), values, header) == text


def test_the_nodes_backends_and_modes_are_the_schemas():
    schema = arm_sim_schema()
    assert schema['backend'].validation[0].args[0] == list(BACKENDS)
    assert schema['mode'].validation[0].args[0] == list(MODES)


def test_no_sentinels_not_set_means_the_shipped_arm_and_forever():
    schema = arm_sim_schema()
    for name in ('urdf', 'duration'):
        assert schema[name].default is None and not schema[name].required
    assert schema.validate({})['urdf'] is None
    with pytest.raises(ParameterValueError, match="'duration' \\(double\\) = 0.0: must be > 0.0"):
        schema.validate({'duration': 0.0})


@pytest.mark.parametrize('backend', ['pybullet', 'analytic'])
@pytest.mark.parametrize('mode', ['lockstep', 'realtime'])
def test_the_demos_parameter_file_is_valid_for_every_node(tmp_path, backend, mode):
    path = write_params(tmp_path, backend, 'ft_tde_ob', 5.0, mode, tmp_path / 'bag')
    schemas = {
        'arm_sim': arm_sim_schema(),
        'controller': controller_schema(),
        'recorder': node_schema('recorder'),
    }
    for node, schema in schemas.items():
        values = read_parameter_file(path, node)  # nested groups flattened, as ROS reads them
        values.pop('use_sim_time')
        schema.validate(values)


def test_the_node_declares_the_schema_read_only(ros_context):
    node = ArmSimNode(
        context=ros_context,
        parameter_overrides=[
            Parameter('backend', value='analytic'),
            Parameter('rate_hz', value=500),
        ],
    )
    try:
        assert node.period == pytest.approx(2e-3)
        assert node.get_parameter('rate_hz').type_ == Parameter.Type.DOUBLE
        assert all(node.describe_parameter(spec.name).read_only for spec in arm_sim_schema())
        with pytest.raises(ParameterUninitializedException):
            node.get_parameter('duration')
        assert node.duration == 0.0  # not set: until stopped
        result = node.set_parameters([Parameter('gravity', value=9.81)])[0]
        assert not result.successful and 'read-only' in result.reason
    finally:
        node.destroy_node()


@pytest.mark.parametrize(
    'name, value, error, words',
    [
        ('backend', 'mujoco', ParameterValueError, 'must be one of pybullet | analytic'),
        ('initial_positions', [0.1], ParameterValueError, 'must have len(joints) values, has 1'),
        ('gravity', 'down', ParameterTypeError, "'gravity' expects a double_array, got a string"),
        ('gravity', [0.0, -9.81], ParameterValueError, 'must have 3 values, has 2'),
        ('gravity', [1.0, -9.81, 0.0], ParameterValueError, 'analytic arm takes gravity along -y'),
        ('urdf', '', ParameterValueError, "'urdf' (string) = '': is empty"),
        ('rotor_inertia', [-0.1], ParameterValueError, 'must be each >= 0.0'),
        ('viscous_friction', [0.5, 0.5, 0.5], ParameterValueError, 'must have 1 or len(joints)'),
        ('coulomb_friction', [2.0, -0.5], ParameterValueError, 'must be each >= 0.0'),
        # it publishes /clock: waiting for it, it never stepped (nor said why)
        ('use_sim_time', True, ParameterValueError, 'arm_sim is the clock'),
    ],
)
def test_bad_values_are_errors_naming_the_parameter(ros_context, name, value, error, words):
    with pytest.raises(error) as raised:
        ArmSimNode(
            context=ros_context,
            parameter_overrides=[
                Parameter('backend', value='analytic'),
                Parameter(name, value=value),
            ],
        )
    assert words in str(raised.value) and raised.value.name == name


@pytest.mark.parametrize(
    'schema', [arm_sim_schema(), driver_arm_schema()], ids=['arm_sim', 'driver']
)
def test_the_drives_dynamics_are_none_by_default_and_per_joint_or_one_for_all(schema):
    defaults = schema.validate({})
    for name in ('rotor_inertia', 'viscous_friction', 'coulomb_friction'):
        assert defaults[name] == [0.0]
        assert schema.validate({name: [0.1, 0.02]})[name] == [0.1, 0.02]
        with pytest.raises(ParameterValueError, match=f"'{name}' .*must be each >= 0.0"):
            schema.validate({name: [0.1, -0.02]})
        with pytest.raises(ParameterValueError, match='must have 1 or len\\(joints\\) values'):
            schema.validate({name: [0.1, 0.2, 0.3]})


def test_the_node_gives_its_plant_the_drives_dynamics(ros_context):
    node = ArmSimNode(
        context=ros_context,
        parameter_overrides=[
            Parameter('backend', value='analytic'),
            Parameter('rotor_inertia', value=[0.1, 0.02]),
            Parameter('viscous_friction', value=[0.5]),
            Parameter('coulomb_friction', value=[2.0, 0.5]),
        ],
    )
    try:
        actuators = node.plant.actuators
        assert actuators.rotor_inertia == (0.1, 0.02)
        assert actuators.viscous_friction == (0.5, 0.5)
        assert actuators.coulomb_friction == (2.0, 0.5)
    finally:
        node.destroy_node()
