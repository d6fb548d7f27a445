# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""`ftde check-mbar` as a user runs it, on the KUKA iiwa of pybullet_data (7 coupled joints).

The proposal for the region the arm works in is verified in closed loop in PyBullet
(FT-TDE-OB, 1 kHz, gravity, 300 N·m limits) and meets the goal; a bad joint name exits 2;
the snippet is a controller parameter file its schema accepts.
"""

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from ftde_control.config import controller_schema

FTDE = Path(sys.executable).parent / 'ftde'
# located by its spec, not imported (see test_urdf_model_vs_pybullet.py)
IIWA = Path(importlib.util.find_spec('pybullet_data').origin).parent / 'kuka_iiwa' / 'model.urdf'
JOINTS = [f'lbr_iiwa_joint_{i}' for i in range(1, 8)]


def _run(*args, timeout=120):
    return subprocess.run(
        [str(FTDE), 'check-mbar', '--urdf', str(IIWA), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


@pytest.fixture(scope='module')
def checked(tmp_path_factory):
    out = tmp_path_factory.mktemp('check_mbar') / 'snippet.yaml'
    result = _run('--samples', '600', '--half-width', '0.6', '--out', str(out))
    return result, out


def _error_rows(stdout, section):
    """Return the per-joint rows (max |e|, RMS) printed under the verification line ``section``."""
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(section + ':'))
    rows = {}
    for line in lines[start + 2 : start + 2 + len(JOINTS)]:
        name, peak, rms = line.split()
        rows[name] = (float(peak), float(rms))
    return rows, lines[start + 2 + len(JOINTS)]


def test_the_proposal_meets_the_goal_in_closed_loop(checked):
    result, _ = checked
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'sample: 600 configurations' in result.stdout
    assert 'proposed, full: meets the goal' in result.stdout
    rows, saturation = _error_rows(result.stdout, 'proposed, full')
    assert set(rows) == set(JOINTS)
    assert all(peak <= 1e-3 for peak, _ in rows.values()), rows
    share = float(saturation.split(':')[1].split('%')[0])
    assert share <= 1.0
    diagonal, _ = _error_rows(result.stdout, 'best diagonal')  # verified for comparison
    assert max(peak for peak, _ in diagonal.values()) > 5 * max(peak for peak, _ in rows.values())


def test_it_reports_both_metrics_for_the_full_and_the_diagonal_mbar(checked):
    result, _ = checked
    table = {
        line[:16].strip(): line[16:].split()
        for line in result.stdout.splitlines()
        if line.startswith(('proposed, full ', 'best diagonal '))
    }
    full_norm, full_radius = float(table['proposed, full'][0]), float(table['proposed, full'][1])
    diagonal_radius = float(table['best diagonal'][1])
    assert full_radius < 1.0 and full_norm > 1.0  # stable although (A5) as a norm fails
    assert full_radius < diagonal_radius


def test_the_snippet_is_a_parameter_file_the_controller_schema_accepts(checked):
    _, out = checked
    values = yaml.safe_load(out.read_text())['controller']['ros__parameters']
    assert values['joints'] == JOINTS and values['law'] == 'ft_tde_ob'
    matrix = np.reshape(values['inertia_bar'], (7, 7))
    np.testing.assert_allclose(matrix, matrix.T)
    assert np.all(np.linalg.eigvalsh(matrix) > 0.0)
    flat = {key: values[key] for key in ('law', 'joints', 'rate_hz', 'inertia_bar')}
    flat['effort_limits'] = values['effort_limits']
    flat['tde.filter_time_constant'] = values['tde']['filter_time_constant']
    validated = controller_schema().validate(flat)
    assert validated['inertia_bar'] == values['inertia_bar']


def test_a_given_mbar_is_checked_without_verification():
    diagonal = ['0.5'] * 7
    result = _run('--samples', '200', '--mbar', *diagonal, '--no-verify')
    assert result.returncode == 0, result.stderr
    assert any(line.startswith('given ') for line in result.stdout.splitlines())
    assert 'closed loop in PyBullet' not in result.stdout
    assert 'inertia_bar:' in result.stdout  # the snippet, on stdout


def test_a_bad_joint_name_exits_2_with_the_message():
    result = _run('--joints', 'lbr_iiwa_joint_1', 'no_such_joint', '--no-verify', timeout=60)
    assert result.returncode == 2
    assert "no movable joint 'no_such_joint'" in result.stderr
    assert 'Traceback' not in result.stderr


def test_a_missing_urdf_and_a_wrong_mbar_size_exit_2():
    missing = subprocess.run(
        [str(FTDE), 'check-mbar', '--urdf', '/no/such/arm.urdf', '--no-verify'],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert missing.returncode == 2 and 'URDF not found' in missing.stderr
    wrong = _run('--mbar', '1', '2', '3', '--no-verify', timeout=60)
    assert wrong.returncode == 2 and '--mbar takes 7 values' in wrong.stderr
    assert 'Traceback' not in missing.stderr + wrong.stderr


#: a work pose of the iiwa away from the middle of its limits, and a rotor inertia per joint
WORK_POSE = ['0', '0.5', '0', '-1', '0', '0.5', '0']
ARMATURE = ['0.5', '0.5', '0.3', '0.3', '0.1', '0.05', '0.05']


def _worst_configurations(stdout):
    """Return the configurations printed as a worst norm or radius, (k, 7), rad."""
    found = []
    for line in stdout.splitlines():
        for part in line.split('at q = ')[1:]:
            found.append([float(x) for x in part.split(']')[0].strip('[').split(',')])
    return np.array(found)


def test_q0_centres_the_region_and_armature_is_on_the_model_and_the_live_arm():
    result = _run(
        '--samples', '300', '--q0', *WORK_POSE, '--half-width', '0.3',
        '--armature', *ARMATURE, '--live-loop',
    )  # fmt: skip
    assert result.returncode == 0, result.stdout + result.stderr
    assert (
        'centre q0 = [0, 0.5, 0, -1, 0, 0.5, 0] rad (--q0), half-width 0.3 rad, armature '
        '[0.5, 0.5, 0.3, 0.3, 0.1, 0.05, 0.05] kg m^2' in result.stdout
    )
    worst = _worst_configurations(result.stdout)
    assert worst.shape == (4, 7)
    assert np.all(np.abs(worst - np.array(WORK_POSE, dtype=float)) <= 0.3 + 1e-9)
    assert 'q0 = [0, 0.5, 0, -1, 0, 0.5, 0], a <= 0.3 rad' in result.stdout  # verified there
    assert 'loop: as live: each torque one period late, TDE told so (command_delay)' in (
        result.stdout
    )
    assert 'damping [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5] N m s/rad' in result.stdout  # the URDF's
    assert 'proposed, full: meets the goal' in result.stdout
    # the proposal is for M(q) + armature: its diagonal is larger than the one without
    plain = _run('--samples', '300', '--q0', *WORK_POSE, '--half-width', '0.3', '--no-verify')
    assert plain.returncode == 0, plain.stderr

    def diagonal(stdout):
        values = yaml.safe_load(stdout[stdout.index('controller:') :])
        matrix = np.reshape(values['controller']['ros__parameters']['inertia_bar'], (7, 7))
        return np.diag(matrix)

    added = diagonal(result.stdout) - diagonal(plain.stdout)
    assert np.all(added > 0.3 * np.array(ARMATURE, dtype=float)), added


def test_a_q0_outside_the_limits_or_of_the_wrong_count_exits_2_in_one_line():
    outside = _run('--q0', '0', '3', '0', '0', '0', '0', '0', '--no-verify', timeout=60)
    assert outside.returncode == 2
    errors = [line for line in outside.stderr.splitlines() if 'check-mbar' in line]
    assert errors == [
        'ftde check-mbar: --q0: lbr_iiwa_joint_2 = 3 rad is outside its limits [-2.0944, 2.0944]'
    ]
    short = _run('--q0', '0', '0', '--no-verify', timeout=60)
    assert short.returncode == 2
    assert 'ftde check-mbar: --q0 takes 7 values (one per joint), got 2' in short.stderr
    armature = _run('--armature', '0.1', '0.1', '--no-verify', timeout=60)
    assert armature.returncode == 2
    assert '--armature takes 1 value (every joint) or 7' in armature.stderr
    negative = _run('--armature', *(['0'] * 6), '-0.1', '--no-verify', timeout=60)
    assert negative.returncode == 2
    assert "argument --armature: must be a finite number >= 0, got '-0.1'" in negative.stderr
    assert 'Traceback' not in outside.stderr + short.stderr + armature.stderr + negative.stderr
