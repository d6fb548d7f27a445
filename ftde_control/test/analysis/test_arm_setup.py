# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The parameter file of ``ftde setup`` from a URDF, without the simulator (arm_setup).

The M̄ here is M(q0) of the model, standing in for check-mbar's (ftde_sim's tests run the check
itself); every other value comes from the URDF, the options, the templates or the schema.
"""

from pathlib import Path

import numpy as np
import pytest

from ftde_control.analysis.arm_setup import (
    CONTINUOUS_LIMIT,
    FEEDBACK_TIMEOUT_PERIODS,
    REAL_ARM_SETTINGS,
    MbarCheckSummary,
    SetupRequest,
    arm_values,
    load_setup_file,
    setup_file,
)
from ftde_control.config import controller_parameters
from ftde_control.core.errors import ParameterError
from ftde_control.models import UrdfModel
from ftde_control.parameters import split_header
from ftde_control.realtime import LOOP_PRIORITY

TEMPLATE = Path(__file__).resolve().parents[3] / 'config' / 'controller_ros2_control.yaml'
#: the URDF's limits (conftest): effort 80, 60, 40 N m; position ±2.5 rad; velocity 3 rad/s
EFFORT = [80.0, 60.0, 40.0]


def _model(tmp_path, text):
    path = tmp_path / 'arm.urdf'
    path.write_text(text)
    return UrdfModel.from_urdf(path), path


@pytest.fixture
def urdf_text(three_joint_urdf):
    """Give the text of conftest's three-joint arm."""
    return Path(three_joint_urdf).read_text()


def _summary(model, q0, verified=True):
    return MbarCheckSummary(
        inertia_bar=model.mass_matrix(q0),
        filter_time_constant=0.004,
        samples=100,
        half_width=0.3,
        worst_radius=0.8,
        margin=0.05,
        armature=None,
        loop='live loop',
        verified=verified,
        max_error=2e-4,
        saturated_share=0.0,
    )


def _write(tmp_path, model, request, summary):
    out = tmp_path / 'arm.yaml'
    out.write_text(setup_file(model, request, summary))
    return out


def test_the_file_holds_the_urdfs_values_and_configures_as_the_controller_does(tmp_path, urdf_text):
    model, urdf = _model(tmp_path, urdf_text)
    q0 = (0.1, -0.2, 0.3)
    request = SetupRequest(urdf=urdf, rate_hz=500.0, q0=q0, q0_given=True, effort_scale=0.5)
    summary = _summary(model, q0)
    loaded = load_setup_file(_write(tmp_path, model, request, summary))
    v = loaded.values
    assert loaded.warnings == ()
    assert loaded.config.joints == ('j1', 'j2', 'j3') and v['law'] == 'ft_tde_ob'
    assert v['effort_limits'] == [0.5 * e for e in EFFORT]
    assert v['position_limits.lower'] == [-2.45] * 3 and v['position_limits.upper'] == [2.45] * 3
    assert v['max_joint_speed'] == 3.0
    assert v['feedback_timeout'] == pytest.approx(FEEDBACK_TIMEOUT_PERIODS / 500.0)
    assert v['command_delay'] == pytest.approx(1.0 / 500.0) and v['use_measured_effort'] is False
    assert v['thread_priority'] == LOOP_PRIORITY and v['rate_hz'] == 500.0
    np.testing.assert_allclose(
        loaded.config.tde.inertia_bar, summary.inertia_bar, rtol=1e-5, atol=1e-9
    )
    assert loaded.config.tde.filter_time_constant == 0.004
    # the gains: the schema's, one value for every joint
    assert v['ft.l0'] == [1.0] and v['ft.l1'] == [20.0] and v['ft.l2'] == [50.0]
    for name, value in REAL_ARM_SETTINGS.items():
        assert v[name] == value, name


def test_its_real_arm_settings_are_the_ros2_control_templates():
    template = controller_parameters(TEMPLATE)
    for name, value in REAL_ARM_SETTINGS.items():
        assert template[name] == value, name
    # and at the template's 1 kHz, the values setup derives from the rate are the template's
    assert template['thread_priority'] == LOOP_PRIORITY
    assert template['feedback_timeout'] == pytest.approx(FEEDBACK_TIMEOUT_PERIODS / 1000.0)
    assert template['command_delay'] == pytest.approx(1.0 / 1000.0)
    assert template['use_measured_effort'] is False and template['law'] == 'ft_tde_ob'


def test_the_header_gives_every_value_a_source_and_a_checklist(tmp_path, urdf_text):
    model, urdf = _model(tmp_path, urdf_text)
    q0 = (0.0, 0.0, 0.0)
    out = _write(
        tmp_path,
        model,
        SetupRequest(urdf=urdf, rate_hz=1000.0, q0=q0, command='ftde setup --urdf arm.urdf'),
        _summary(model, q0, verified=False),
    )
    header, _ = split_header(out.read_text())
    sources = header.split('# Where each value comes from:\n')[1].split('# Check before')[0]
    entries = []  # each source with its continuation lines
    for line in sources.splitlines():
        if line.startswith('#     '):
            entries[-1] += ' ' + line.removeprefix('#     ')
        else:
            entries.append(line.removeprefix('#   '))
    named = [name for entry in entries for name in entry.split(': ')[0].split(', ')]
    assert sorted(named) == sorted(load_setup_file(out).values)  # each value, once
    assert '#   ftde setup --urdf arm.urdf' in header
    assert 'MISSES its goal' in header  # a check that missed says so where M-bar is
    assert '# Check before the arm moves:' in header and 'emergency stop' in header
    assert all(len(line) <= 100 for line in header.splitlines())


def test_a_continuous_joint_gets_no_limit_and_measured_effort_no_command_delay(tmp_path, urdf_text):
    text = urdf_text.replace(
        '<joint name="j3" type="revolute">', '<joint name="j3" type="continuous">'
    )
    model, urdf = _model(tmp_path, text)
    q0 = (0.0, 0.5, 3.0)  # beyond ±2.5 on the continuous joint
    request = SetupRequest(urdf=urdf, rate_hz=1000.0, q0=q0, measured_effort=True)
    loaded = load_setup_file(_write(tmp_path, model, request, _summary(model, q0)))
    assert loaded.values['position_limits.lower'] == [-2.45, -2.45, -CONTINUOUS_LIMIT]
    assert loaded.values['position_limits.upper'] == [2.45, 2.45, CONTINUOUS_LIMIT]
    assert loaded.values['use_measured_effort'] is True
    assert 'command_delay' not in loaded.values


@pytest.mark.parametrize(
    'change, options, message',
    [
        (('effort="60"', 'effort="0"'), {}, 'no <limit effort> for joint(s) j2'),
        (('velocity="3"', 'velocity="0"'), {}, 'no <limit velocity> for any joint'),
        ((), {'q0': (0.0, 2.48, 0.0)}, '--q0: j2 = 2.48 rad is not inside its position limits'),
        ((), {'q0': (0.0, 0.0)}, '--q0 takes 3 values'),
    ],
)
def test_what_the_file_cannot_be_written_from_is_refused_naming_it(
    tmp_path, urdf_text, change, options, message
):
    text = urdf_text.replace(*change) if change else urdf_text
    model, urdf = _model(tmp_path, text)
    request = SetupRequest(urdf=urdf, rate_hz=1000.0, **{'q0': (0.0, 0.0, 0.0), **options})
    with pytest.raises(ParameterError) as error:
        arm_values(model, request, _summary(model, (0.0, 0.0, 0.0)))
    assert message in str(error.value)


@pytest.mark.parametrize(
    'options, message',
    [
        ({'rate_hz': float('inf')}, '--rate must be a finite number > 0'),
        ({'effort_scale': 1.5}, '--effort-scale must be a finite number > 0 and <= 1'),
        ({'limit_inset': float('nan')}, '--limit-inset must be a finite number >= 0'),
        ({'max_joint_speed': 0.0}, '--max-joint-speed must be a finite number > 0'),
        ({'thread_priority': 100}, '--thread-priority must be in 0..99'),
        ({'q0': (0.0, float('nan'), 0.0)}, '--q0: every value must be finite'),
    ],
)
def test_bad_options_are_refused_when_the_request_is_built(options, message):
    values = {'urdf': Path('arm.urdf'), 'rate_hz': 1000.0, 'q0': (0.0, 0.0, 0.0), **options}
    with pytest.raises(ParameterError, match=message.replace('(', r'\(')):
        SetupRequest(**values)
