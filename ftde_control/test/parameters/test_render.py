# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Markdown tables and commented parameter files from a schema; the shipped files are renderings."""

import textwrap
from pathlib import Path

import pytest
import yaml

from ftde_control.parameters import (
    ParameterTypeError,
    UnknownParameterError,
    node_schema,
    parse_schema,
    read_parameter_file,
    render_help,
    render_markdown,
    render_parameter_file,
    split_header,
)
from ftde_control.parameters.__main__ import main
from ftde_msgs_py import topics

CONFIG = Path(__file__).resolve().parents[3] / 'config'
#: the shipped parameter files of ftde_control's nodes (arm_sim.yaml: ftde_sim's tests)
FILES = {
    'controller.yaml': 'controller',
    'controller_pybullet.yaml': 'controller',
    'controller_real_arm.yaml': 'controller',
    'controller_ros2_control.yaml': 'controller',
    'recorder.yaml': 'recorder',
}

SCHEMA = parse_schema(
    yaml.safe_load(
        textwrap.dedent(
            """
            node:
              rate: {type: double, default_value: 1.0, read_only: true, description: the rate | Hz,
                     validation: {gt: [0.0]}}
              out: {type: string, description: 'where; not set, <somewhere>'}
              a:
                b:
                  gain: {type: double_array, default_value: [1.0], description: gains}
                c: {type: string, default_value: x, validation: {one_of: [[x, y]]}}
              topics: {type: string_array, default_value: [t], description: topics}
            """
        )
    ),
    'test.yaml',
)


def test_help_lists_every_parameter_with_type_default_constraints_and_description():
    assert render_help(SCHEMA).splitlines() == [
        'parameters (--ros-args -p NAME:=VALUE, or --params-file FILE):',
        '  rate (double, default 1.0, read-only; > 0.0)',
        '      the rate | Hz',
        '  out (string, not set)',
        '      where; not set, <somewhere>',
        '  a.b.gain (double_array, default [1.0])',
        '      gains',
        '  a.c (string, default x; one of x | y)',
        '  topics (string_array, default [t])',
        '      topics',
    ]


def test_help_says_required_once_and_wraps_to_the_width():
    schema = parse_schema(
        {'node': {'bag': {'type': 'string', 'required': True, 'description': 'the bag ' * 8}}},
        'test.yaml',
    )
    lines = render_help(schema, width=40).splitlines()
    assert lines[1] == '  bag (string, required)'
    assert all(len(line) <= 40 for line in lines[1:]) and len(lines) > 3
    assert all(line.startswith(' ' * 6) for line in lines[2:])


def test_markdown_table_has_every_parameter_with_type_default_and_constraints():
    text = render_markdown(SCHEMA)
    lines = text.splitlines()
    assert lines[0] == '## node'
    assert lines[2] == '| Parameter | Type | Default | Read-only | Constraints | Description |'
    assert lines[4] == '| `rate` | double | `1.0` | yes | > 0.0 | the rate \\| Hz |'
    assert lines[5] == '| `out` | string | *not set* |  |  | where; not set, \\<somewhere> |'
    assert lines[6] == '| `a.b.gain` | double_array | `[1.0]` |  |  | gains |'
    assert lines[7] == '| `a.c` | string | `x` |  | one of x \\| y |  |'
    assert len(lines) == 4 + len(SCHEMA)


def test_parameter_file_nests_groups_comments_values_and_converts():
    text = render_parameter_file(SCHEMA, {'a.c': 'y', 'rate': 2, 'a.b.gain': [1, 2]}, '# head\n')
    assert text == textwrap.dedent(
        """\
        # head
        node:
          ros__parameters:
            # the rate | Hz (double, read-only, > 0.0)
            rate: 2.0
            a:
              b:
                # gains (double_array)
                gain: [1.0, 2.0]
              # (string, one of x | y)
              c: y
        """
    )
    assert yaml.safe_load(text)['node']['ros__parameters']['a'] == {
        'b': {'gain': [1.0, 2.0]},
        'c': 'y',
    }


def test_parameter_file_wraps_long_lines_and_lists():
    many = [f'/topic_number_{k}' for k in range(10)]
    text = render_parameter_file(SCHEMA, {'topics': many})
    assert max(len(line) for line in text.splitlines()) <= 100
    assert '    - /topic_number_9\n' in text
    assert yaml.safe_load(text)['node']['ros__parameters']['topics'] == many


def test_parameter_file_refuses_what_the_schema_refuses():
    with pytest.raises(UnknownParameterError):
        render_parameter_file(SCHEMA, {'nope': 1})
    with pytest.raises(ParameterTypeError, match="'rate' expects a double"):
        render_parameter_file(SCHEMA, {'rate': 'x'})


def test_strings_are_quoted_where_yaml_needs_it():
    text = render_parameter_file(SCHEMA, {'out': 'true', 'topics': ['a, b', '']})
    assert yaml.safe_load(text)['node']['ros__parameters'] == {
        'out': 'true',
        'topics': ['a, b', ''],
    }


@pytest.mark.parametrize('name', sorted(FILES))
def test_shipped_parameter_files_are_the_rendering_of_their_values(name):
    """Regenerate with ``python -m ftde_control.parameters config NODE --values F --out F``."""
    text = (CONFIG / name).read_text()
    header, _ = split_header(text)
    schema = node_schema(FILES[name])
    assert (
        render_parameter_file(schema, read_parameter_file(CONFIG / name, schema.node), header)
        == text
    )


def test_the_recorders_default_topics_are_the_topics_modules():
    assert node_schema('recorder')['topics'].default == list(topics.RECORDED_BY_DEFAULT)


def test_command_line_writes_both_renderings(tmp_path, capsys):
    values = tmp_path / 'values.yaml'
    values.write_text('# mine\nrecorder:\n  ros__parameters:\n    compression: lz4\n')
    assert main(['config', 'recorder', '--values', str(values), '--out', str(values)]) == 0
    assert values.read_text().startswith('# mine\nrecorder:\n  ros__parameters:\n    # chunk')
    assert main(['markdown', 'recorder', 'player']) == 0
    out = capsys.readouterr().out
    assert '## recorder' in out and '## player' in out and '| `bag` | string | *required*' in out
    values.write_text('recorder:\n  ros__parameters:\n    compression: 7z\n')
    assert main(['config', 'recorder', '--values', str(values)]) == 2
    assert "'compression' (string) = '7z'" in capsys.readouterr().err
