# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde tune-mbar``'s input checks (exit 2, one line) and its plan, before any ROS."""

from pathlib import Path

import numpy as np
import pytest

from ftde_control.cli import main
from ftde_control.parameters import node_schema, read_parameter_file, render_parameter_file
from ftde_control.tuning.live import TuneOptions, make_plan
from ftde_control.tuning.search import SearchSettings

REPO = Path(__file__).resolve().parents[3]
TEMPLATE = REPO / 'config' / 'controller_ros2_control.yaml'


def _file(tmp_path, **changes):
    values = read_parameter_file(TEMPLATE, 'controller')
    values.update({'joints': ['a', 'b']})
    values.update({k.replace('__', '.'): v for k, v in changes.items()})
    values = {k: v for k, v in values.items() if v is not None}
    path = tmp_path / 'arm.yaml'
    path.write_text(render_parameter_file(node_schema('controller'), values))
    return path


@pytest.mark.parametrize(
    'changes, options, message',
    [
        ({}, ['--amplitude', '0.15'], 'envelope of at least twice'),
        ({}, ['--max-time', '5'], 'at least 2 are needed'),
        ({}, ['--margin', '1.5'], 'margin must be in (0, 1]'),
        ({}, ['--ratio', '1'], 'ratio must be a finite number > 1'),
        ({'effort_limits': None}, [], 'effort_limits must be set'),
        ({'law': 'fidc', 'nominal_model': 'paper_two_link'}, [], 'has no TDE'),
        ({'ft__l0': [0.1]}, [], 'l0'),
    ],
)
def test_bad_input_is_one_line_and_exit_2_before_the_arm_is_touched(
    tmp_path, capsys, changes, options, message
):
    path = _file(tmp_path, **changes)
    text = path.read_text()
    assert main(['tune-mbar', '--params', str(path), *options]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1, err
    assert path.read_text() == text and not (tmp_path / 'arm.yaml.bak').exists()


def test_a_missing_file_is_exit_2(tmp_path, capsys):
    assert main(['tune-mbar', '--params', str(tmp_path / 'none.yaml')]) == 2
    err = capsys.readouterr().err
    assert 'none.yaml' in err and len(err.strip().splitlines()) == 1


def test_the_plan_keeps_the_files_m_bar_form_and_fits_the_time_budget(tmp_path):
    full = make_plan(TuneOptions(_file(tmp_path)))  # the template's 2x2 M-bar
    np.testing.assert_allclose(full.inertia_bar, [[0.5, 0.0], [0.0, 0.2]])
    assert not full.as_diagonal
    np.testing.assert_allclose(full.mbar(np.array([2.0, 0.5])), [1.0, 0.0, 0.0, 0.1])
    assert full.arm_time(full.settings.max_steps) <= 60.0
    diagonal = make_plan(
        TuneOptions(
            _file(tmp_path, inertia_bar=[2.0, 1.0], change_blend_time=1.0),
            max_time=30.0,
            settings=SearchSettings(max_steps=50),
        )
    )
    assert diagonal.as_diagonal
    np.testing.assert_allclose(diagonal.mbar(np.array([0.5, 2.0])), [1.0, 2.0])
    # 30 s: the 3 s start blend, 1 s of settling for the check, steps of 1 + 0.1 + 2 s
    assert diagonal.step_time == pytest.approx(3.1)
    assert diagonal.settings.max_steps == 6
    assert diagonal.arm_time(diagonal.settings.max_steps) <= 30.0
