# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Every executable of ftde_sim answers ``--help`` with its usage and exits, starting nothing.

The usage lists every parameter (of the node's schema, where it has one) and ends with examples.
Nothing may start: no file in the working directory, no ROS log, no output on stderr, no
PyBullet banner (``arm_sim --help`` used to start the simulated arm).
"""

import os
import subprocess
from importlib.metadata import distribution

import pytest

from ftde_control.processes import find_executable
from ftde_sim.parameters import arm_sim_schema, driver_arm_schema

#: each console script of the package and the names of its parameters
EXECUTABLES = {
    'arm_sim': [spec.name for spec in arm_sim_schema()],
    'driver_arm': [spec.name for spec in driver_arm_schema()],
    'bench_echo': ['answer', 'joints', 'state_decimation'],  # declared by the node, no schema
}
#: s for an executable to print its usage; one that starts its node instead is stopped then
HELP_TIMEOUT_S = 30.0


def _help(executable, flag, tmp_path, domain_id):
    """Run ``executable flag`` in an empty folder, its ROS logs sent to another; returns it all."""
    cwd = tmp_path / 'cwd'
    cwd.mkdir()
    env = {
        **os.environ,
        'ROS_DOMAIN_ID': str(domain_id),
        'ROS_HOME': str(tmp_path / 'ros_home'),
        'ROS_LOG_DIR': str(tmp_path / 'ros_log'),
    }
    try:
        result = subprocess.run(
            [find_executable('ftde_sim', executable), flag],
            capture_output=True,
            text=True,
            timeout=HELP_TIMEOUT_S,
            cwd=cwd,
            env=env,
        )
    except subprocess.TimeoutExpired as expired:
        pytest.fail(f'{executable} {flag} still ran after {HELP_TIMEOUT_S:g} s: {expired.stdout}')
    return result, sorted(path.name for path in tmp_path.rglob('*') if path != cwd)


def test_every_console_script_of_the_package_is_checked():
    scripts = {
        entry.name
        for entry in distribution('ftde_sim').entry_points
        if entry.group == 'console_scripts'
    }
    assert scripts == set(EXECUTABLES)


@pytest.mark.parametrize('flag', ['--help', '-h'])
@pytest.mark.parametrize('executable', sorted(EXECUTABLES))
def test_help_prints_usage_parameters_and_examples_and_starts_nothing(
    executable, flag, tmp_path, domain_id
):
    result, written = _help(executable, flag, tmp_path, domain_id)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith(f'usage: ros2 run ftde_sim {executable}'), result.stdout
    assert written == [], f'{executable} {flag} wrote {written}'
    assert result.stderr == ''
    missing = [  # a schema's entry (render_help), or bench_echo's -p NAME:= in its text
        name
        for name in EXECUTABLES[executable]
        if f'\n  {name} (' not in result.stdout and f'-p {name}:=' not in result.stdout
    ]
    assert missing == [], result.stdout
    examples = result.stdout.split('\nexamples:\n', 1)[-1].splitlines()
    assert '\nexamples:\n' in result.stdout and examples, result.stdout
    assert all(line.startswith('  ') and executable in line for line in examples)
