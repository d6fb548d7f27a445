# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The schema loader without ROS: types, defaults, optional values, validators, errors."""

import array
import textwrap

import pytest
import yaml

from ftde_control.core.errors import ParameterError
from ftde_control.parameters import (
    NODES,
    ParameterTypeError,
    ParameterValueError,
    SchemaError,
    UnknownParameterError,
    load_schema,
    node_schema,
    parse_schema,
)


def schema_of(text: str):
    return parse_schema(yaml.safe_load(textwrap.dedent(text)), 'test.yaml')


SAMPLE = """
node:
  flag: {type: bool, default_value: true, description: a switch}
  count: {type: int, default_value: 3, validation: {gt_eq: [0]}}
  rate: {type: double, default_value: 500, read_only: true, validation: {gt: [0.0]}}
  name: {type: string, default_value: a, validation: {one_of: [[a, b]]}}
  path: {type: string, required: true, validation: {not_empty: []}}
  joints:
    type: string_array
    default_value: [j1, j2]
    validation: {not_empty: [], unique: [], element_not_empty: []}
  group:
    gains: {type: double_array, default_value: [1], validation: {per_joint: [joints], gt: [0]}}
    limit: {type: double, description: 'not set, unlimited'}
    start: {type: double_array, default_value: [0.0, 0.0], validation: {size_of: [joints]}}
    matrix: {type: double_array, validation: {per_joint_matrix: [joints]}}
    bits: {type: bool_array, default_value: [true]}
    ids: {type: int_array, default_value: [1, 2], validation: {fixed_size: [2], bounds: [0, 9]}}
"""


@pytest.fixture
def sample():
    return schema_of(SAMPLE)


def test_types_defaults_and_order(sample):
    assert sample.node == 'node' and list(sample.parameters)[:3] == ['flag', 'count', 'rate']
    assert sample['group.gains'].type == 'double_array' and sample['group.gains'].is_array
    values = sample.validate({'path': 'p'})
    assert values == {
        'flag': True,
        'count': 3,
        'rate': 500.0,
        'name': 'a',
        'path': 'p',
        'joints': ['j1', 'j2'],
        'group.gains': [1.0],
        'group.limit': None,
        'group.start': [0.0, 0.0],
        'group.matrix': None,
        'group.bits': [True],
        'group.ids': [1, 2],
    }
    assert isinstance(values['rate'], float) and isinstance(values['group.gains'][0], float)
    assert sample['rate'].read_only and not sample['count'].read_only
    assert sample['flag'].description == 'a switch'


def test_defaults_are_copies(sample):
    sample.validate({'path': 'p'})['joints'].append('j3')
    assert sample.validate({'path': 'p'})['joints'] == ['j1', 'j2']


def test_optional_values_are_not_set_until_given(sample):
    assert sample['group.limit'].default is None and not sample['group.limit'].required
    assert sample.validate({'path': 'p'})['group.limit'] is None
    assert sample.validate({'path': 'p', 'group.limit': 2})['group.limit'] == 2.0
    assert sample.validate({'path': 'p', 'group.limit': None})['group.limit'] is None


def test_a_required_value_must_be_given(sample):
    with pytest.raises(ParameterValueError, match=r"'path' \(string\) is required") as error:
        sample.validate({})
    assert error.value.name == 'path' and error.value.value is None
    assert sample.validate({}, require=False)['path'] is None


@pytest.mark.parametrize(
    'name, value, expected',
    [
        ('rate', 7, 7.0),
        ('group.gains', [1, 2], [1.0, 2.0]),
        ('group.gains', (1.5, 2), [1.5, 2.0]),
        ('group.gains', array.array('d', [1.0, 2.0]), [1.0, 2.0]),
        ('count', 4, 4),
        ('joints', ('a', 'b'), ['a', 'b']),
    ],
)
def test_integers_are_doubles_and_sequences_are_lists(sample, name, value, expected):
    converted = sample.validate({'path': 'p', name: value})[name]
    assert converted == expected and type(converted) is type(expected)


@pytest.mark.parametrize(
    'name, value, expected, words',
    [
        ('rate', 'fast', 'double', "'rate' expects a double, got a string: 'fast'"),
        ('rate', True, 'double', 'got a bool'),
        ('count', 2.0, 'int', "'count' expects an int, got a double: 2.0"),
        ('count', True, 'int', 'got a bool'),
        ('flag', 1, 'bool', "'flag' expects a bool, got an int: 1"),
        ('name', 3, 'string', "'name' expects a string"),
        ('joints', 'j1', 'string_array', "'joints' expects a string_array, got a string"),
        ('group.gains', [1.0, 'x'], 'double_array', 'element 1 is a string'),
        ('group.gains', 5.0, 'double_array', 'got a double'),
        ('group.bits', [1], 'bool_array', 'element 0 is an int'),
        ('group.ids', [1.5, 2], 'int_array', 'element 0 is a double'),
    ],
)
def test_type_errors_name_the_parameter_the_type_and_the_value(
    sample, name, value, expected, words
):
    with pytest.raises(ParameterTypeError) as error:
        sample.validate({'path': 'p', name: value})
    assert words in str(error.value) and repr(value) in str(error.value)
    assert error.value.name == name and error.value.expected == expected
    assert isinstance(error.value, (ParameterError, TypeError, ValueError))


@pytest.mark.parametrize(
    'values, words',
    [
        ({'count': -1}, "'count' (int) = -1: must be >= 0"),
        ({'rate': 0.0}, "'rate' (double) = 0.0: must be > 0.0"),
        ({'name': 'c'}, "'name' (string) = 'c': must be one of a | b"),
        ({'path': ''}, "'path' (string) = '': is empty"),
        ({'joints': []}, "'joints' (string_array) = []: is empty"),
        ({'joints': ['a', 'b', 'a']}, 'must be unique; repeated: a'),
        ({'joints': ['a', '']}, 'must not contain an empty string'),
        ({'group.gains': [1.0, 2.0, 3.0]}, 'must have 1 or len(joints) values, has 3'),
        (
            {'group.gains': [1.0, -2.0]},
            "'group.gains' (double_array) = [1.0, -2.0]: must be each > 0",
        ),
        ({'group.start': [0.0]}, 'must have len(joints) values, has 1 (joints has 2 names)'),
        ({'group.matrix': [1.0, 2.0, 3.0]}, 'len(joints) or len(joints)^2 values, has 3'),
        ({'group.ids': [1, 2, 3]}, 'must have 2 values, has 3'),
        ({'group.ids': [1, 10]}, 'must be each in [0, 9]'),
    ],
)
def test_validation_errors_name_the_parameter_the_type_and_the_value(sample, values, words):
    with pytest.raises(ParameterValueError, match=None) as error:
        sample.validate({'path': 'p', **values})
    assert words in str(error.value)
    name = next(iter(values))
    assert error.value.name == name and error.value.expected == sample[name].type


def test_every_validator_accepts_what_it_should(sample):
    ok = {
        'path': 'p',
        'count': 0,
        'name': 'b',
        'joints': ['a', 'b', 'c'],
        'group.gains': [1.0],  # one for all joints
        'group.start': [0.0, 1.0, 2.0],
        'group.matrix': [1.0] * 9,
        'group.ids': [0, 9],
    }
    assert sample.validate(ok)['group.matrix'] == [1.0] * 9
    assert sample.validate({**ok, 'group.gains': [1.0, 2.0, 3.0], 'group.matrix': [1.0] * 3})


def test_unknown_names_are_refused_with_a_hint(sample):
    with pytest.raises(UnknownParameterError, match=r"'group\.gain' \(did you mean 'group\.gains'"):
        sample.validate({'path': 'p', 'group.gain': [1.0]})


def test_generate_parameter_library_spellings():
    schema = schema_of(
        """
        node:
          a: {type: int, default_value: 1, validation: {'gt<>': [0], 'lt_eq<>': [5]}}
          b: {type: string_array, default_value: [x], validation: {unique: null}}
        """
    )
    assert [v.name for v in schema['a'].validation] == ['gt', 'lt_eq']
    assert schema['b'].constraints() == ['unique']


def test_a_group_may_hold_a_parameter_named_type():
    schema = schema_of(
        """
        node:
          reference:
            type: {type: string, default_value: sine}
            amplitude: {type: double, default_value: 1.0}
        """
    )
    assert list(schema.parameters) == ['reference.type', 'reference.amplitude']


@pytest.mark.parametrize(
    'text, words',
    [
        ('node: {a: {type: float}}', 'type must be one of'),
        ('node: {a: {type: int, default: 1}}', "unknown key(s) ['default']"),
        ('node: {a: {type: int, default_value: 1.5}}', "'a' expects an int"),
        ('node: {a: {type: double, default_value: 0.0, validation: {gt: [0]}}}', 'must be > 0'),
        ('node: {a: {type: int, validation: {positive: []}}}', "unknown validator 'positive'"),
        ('node: {a: {type: int, validation: {unique: []}}}', 'unique applies to'),
        ('node: {a: {type: int, validation: {gt: 0}}}', 'takes a list of arguments'),
        ('node: {a: {type: int, validation: {gt: [0, 1]}}}', 'takes 1 argument(s)'),
        ('node: {a: {type: int, validation: {gt: [x]}}}', "'x' is not a valid number"),
        ('node: {a: {type: string, validation: {one_of: [a, b]}}}', 'takes 1 argument(s)'),
        ('node: {a: {type: string, validation: {one_of: [[1, 2]]}}}', 'must be a string'),
        ('node: {a: {type: double_array, validation: {per_joint: [j]}}}', "names 'j', which"),
        ('node: {a: {type: double_array, default_value: []}}', 'leave the default out'),
        ('node: {a: {type: string, required: true, default_value: x}}', 'required parameter'),
        ('node: {a: {type: int, read_only: yes please}}', 'read_only must be true or false'),
        ('node: {a: 3}', 'expected a parameter'),
        ('node: {2a: {type: int}}', 'names are letters'),
        ('a: {}\nb: {}', 'one top-level key'),
        ('[1, 2]', 'one top-level key'),
    ],
)
def test_bad_schemas_are_schema_errors_naming_the_parameter(text, words):
    with pytest.raises(SchemaError) as error:
        parse_schema(yaml.safe_load(text), 'bad.yaml')
    assert words in str(error.value) and str(error.value).startswith('bad.yaml')
    assert isinstance(error.value, ParameterError)


def test_load_schema_reads_a_file_and_refuses_bad_yaml(tmp_path):
    good = tmp_path / 'good.yaml'
    good.write_text('node:\n  a: {type: bool, default_value: false}\n')
    assert load_schema(good).validate({}) == {'a': False}
    bad = tmp_path / 'bad.yaml'
    bad.write_text('node: [unclosed\n')
    with pytest.raises(SchemaError, match='not valid YAML'):
        load_schema(bad)


@pytest.mark.parametrize('node', NODES)
def test_the_shipped_schemas_load(node):
    schema = node_schema(node)
    assert schema.node == node and len(schema) > 0
    assert all(spec.description for spec in schema)


def test_no_sentinel_defaults_in_the_shipped_schemas():
    """Not set is spelled by leaving the default out, never by a special value."""
    for node in NODES:
        for spec in node_schema(node):
            assert spec.default not in ('', -1.0, -1, ['']), spec.name
    # what sentinels meant before: -1.0 or [0.0] (library default), '' or 0 (none)
    formerly = {
        'controller': ('inertia_bar', 'tde.filter_time_constant', 'fidc.beta2', 'effort_limits'),
        'recorder': ('output', 'max_bag_size', 'max_bag_duration'),
        'player': ('topics',),
    }
    for node, names in formerly.items():
        for name in names:
            spec = node_schema(node)[name]
            assert spec.default is None and not spec.required, name
    assert node_schema('player')['bag'].required
