# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``inertia_bar`` written into a controller parameter file, the rest of it intact."""

from pathlib import Path

import pytest

from ftde_control.core.errors import ParameterError
from ftde_control.parameters import node_schema, read_parameter_file, render_parameter_file
from ftde_control.tuning.param_file import updated_text, write_inertia_bar

REPO = Path(__file__).resolve().parents[3]
TEMPLATE = REPO / 'config' / 'controller_ros2_control.yaml'

HAND_WRITTEN = """\
# my arm
controller:
  ros__parameters:
    joints: [a, b]   # a comment the rewrite keeps
    effort_limits: [10.0]
    inertia_bar:
      - 1.0
      - 0.0
      - 0.0
      - 2.0
    ft:
      l1: [20.0]   # and this one
"""


def test_a_rendered_file_is_rendered_again_with_its_comments_and_header(tmp_path):
    path = tmp_path / 'arm.yaml'
    path.write_text(TEMPLATE.read_text())
    before = read_parameter_file(path, 'controller')
    backup = write_inertia_bar(path, [0.61234567, 0.0, 0.0, 0.25])
    after = read_parameter_file(path, 'controller')
    assert after == {**before, 'inertia_bar': [0.612346, 0.0, 0.0, 0.25]}
    assert backup == tmp_path / 'arm.yaml.bak' and backup.read_text() == TEMPLATE.read_text()
    old, new = TEMPLATE.read_text().splitlines(), path.read_text().splitlines()
    changed = [(a, b) for a, b in zip(old, new) if a != b]
    assert len(old) == len(new)
    assert changed == [
        ('    inertia_bar: [0.5, 0.0, 0.0, 0.2]', '    inertia_bar: [0.612346, 0.0, 0.0, 0.25]')
    ]
    header = TEMPLATE.read_text().split('controller:')[0]
    assert path.read_text().startswith(header)
    values = read_parameter_file(path, 'controller')
    assert render_parameter_file(node_schema('controller'), values, header) == path.read_text()


def test_a_hand_written_file_has_its_one_entry_rewritten(tmp_path):
    out = updated_text(HAND_WRITTEN, [1.5, 0.1, 0.1, 2.5])
    assert out == HAND_WRITTEN.replace(
        '    inertia_bar:\n      - 1.0\n      - 0.0\n      - 0.0\n      - 2.0\n',
        '    inertia_bar: [1.5, 0.1, 0.1, 2.5]\n',
    )
    flow = out.replace('[1.5, 0.1, 0.1, 2.5]', '[1.0, 2.0]')
    assert updated_text(flow, [3.0, 4.0]) == flow.replace('[1.0, 2.0]', '[3.0, 4.0]')


def test_a_file_without_the_entry_gets_it_under_ros_parameters():
    without = HAND_WRITTEN.replace(
        '    inertia_bar:\n      - 1.0\n      - 0.0\n      - 0.0\n      - 2.0\n', ''
    )
    out = updated_text(without, [1.5, 2.5])
    assert out.splitlines()[3] == '    inertia_bar: [1.5, 2.5]'
    assert out.replace('    inertia_bar: [1.5, 2.5]\n', '') == without


@pytest.mark.parametrize(
    'text, values, match',
    [
        ('controller:\n  not_ros_parameters: {}\n', [1.0], 'ros__parameters'),
        ('[1, 2', [1.0], 'ros__parameters'),
        (HAND_WRITTEN, [1.0, float('nan')], 'not finite'),
        # an entry the line rewrite cannot reach (in a nested group): refused, not half-done
        (
            'controller:\n  ros__parameters:\n    ft: {l1: [2.0]}\n    inertia_bar: {a: 1}\n',
            [1.0, 2.0],
            'would change',
        ),
    ],
)
def test_what_cannot_be_rewritten_cleanly_is_refused(text, values, match):
    with pytest.raises(ParameterError, match=match):
        updated_text(text, values)


def test_nothing_is_written_when_the_rewrite_is_refused(tmp_path):
    path = tmp_path / 'bad.yaml'
    path.write_text('controller:\n  nothing: {}\n')
    with pytest.raises(ParameterError):
        write_inertia_bar(path, [1.0])
    assert path.read_text() == 'controller:\n  nothing: {}\n'
    assert not (tmp_path / 'bad.yaml.bak').exists()
