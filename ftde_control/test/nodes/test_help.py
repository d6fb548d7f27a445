# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Every executable of ftde_control answers ``--help`` with its usage and exits, starting nothing.

A node's usage lists every parameter of its schema and ends with examples; ``ftde`` (argparse)
ends with examples. Nothing may start: no bag in the working directory, no ROS log, no output
on stderr (``recorder --help`` used to start recording into ``bags/``).
"""

import os
import subprocess
from importlib.metadata import distribution

import pytest

from ftde_control.parameters import node_schema
from ftde_control.processes import find_executable

#: each console script of the package and the node of its schema (None: no schema)
EXECUTABLES = {'controller': 'controller', 'recorder': 'recorder', 'player': 'player', 'ftde': None}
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
            [find_executable('ftde_control', executable), flag],
            capture_output=True,
            text=True,
            timeout=HELP_TIMEOUT_S,
            cwd=cwd,
            env=env,
        )
    except subprocess.TimeoutExpired as expired:
        pytest.fail(f'{executable} {flag} still ran after {HELP_TIMEOUT_S:g} s: {expired.stdout}')
    return result, sorted(path.name for path in tmp_path.rglob('*') if path != cwd)


def _examples(stdout):
    """Return the lines under ``examples:`` (the end of a usage), without their indentation."""
    assert '\nexamples:\n' in stdout, stdout
    lines = stdout.split('\nexamples:\n', 1)[1].splitlines()
    assert lines and all(line.startswith('  ') for line in lines), stdout
    return [line.strip() for line in lines]


def test_every_console_script_of_the_package_is_checked():
    scripts = {
        entry.name
        for entry in distribution('ftde_control').entry_points
        if entry.group == 'console_scripts'
    }
    assert scripts == set(EXECUTABLES)


@pytest.mark.parametrize('flag', ['--help', '-h'])
@pytest.mark.parametrize('executable', sorted(EXECUTABLES))
def test_help_prints_the_usage_and_exits_0_without_starting_anything(
    executable, flag, tmp_path, domain_id
):
    result, written = _help(executable, flag, tmp_path, domain_id)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith('usage: '), result.stdout
    assert written == [], f'{executable} {flag} wrote {written}'
    assert result.stderr == ''


@pytest.mark.parametrize(
    'executable',
    [
        'controller',
        'recorder',
        'player',
    ],
)
def test_a_nodes_help_lists_every_parameter_of_its_schema_and_examples(
    executable, tmp_path, domain_id
):
    result, _ = _help(executable, '--help', tmp_path, domain_id)
    missing = [
        spec.name
        for spec in node_schema(EXECUTABLES[executable])
        if f'\n  {spec.name} ({spec.type}' not in result.stdout
    ]
    assert missing == [], result.stdout
    assert any(executable in example for example in _examples(result.stdout))


def test_ftde_help_ends_with_examples(tmp_path, domain_id):
    result, _ = _help('ftde', '--help', tmp_path, domain_id)
    assert all(example.startswith('ftde ') for example in _examples(result.stdout))
