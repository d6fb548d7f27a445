# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The packages as a ROS user gets them: colcon build, colcon test, and ros2 run's lookup."""

import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ('ftde_msgs_py', 'ftde_sim', 'ftde_control')
EXECUTABLES = {
    'ftde_control': ('controller', 'recorder', 'player', 'ftde'),
    'ftde_sim': ('arm_sim',),
}


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    root = tmp_path_factory.mktemp('ws')
    for package in PACKAGES:
        shutil.copytree(
            REPO / package,
            root / 'src' / package,
            ignore=shutil.ignore_patterns('*.egg-info', '__pycache__'),
        )
    shutil.copytree(REPO / 'config', root / 'src' / 'config')  # setup.py installs ../config
    for name in ('ruff.toml', 'pytest.ini'):  # the repository's settings, found from src/<pkg>
        shutil.copy(REPO / name, root / 'src' / name)
    colcon = Path(sys.executable).parent / 'colcon'
    result = subprocess.run(
        [str(colcon), 'build'], cwd=root, capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return root


def test_build_installs_executables_config_and_urdf(workspace):
    install = workspace / 'install'
    for package, names in EXECUTABLES.items():
        for name in names:
            assert os.access(install / package / 'lib' / package / name, os.X_OK), (
                f'{package}/{name}'
            )
    assert (
        install / 'ftde_control' / 'share' / 'ftde_control' / 'config' / 'controller.yaml'
    ).is_file()
    assert (install / 'ftde_sim' / 'share' / 'ftde_sim' / 'launch' / 'demo.launch.py').is_file()
    assert (install / 'ftde_sim' / 'share' / 'ftde_sim' / 'urdf' / 'two_link.urdf').is_file()
    for package in PACKAGES:
        assert (
            install / package / 'share' / 'ament_index' / 'resource_index' / 'packages' / package
        ).is_file()


def test_installed_controller_runs_like_ros2_run(workspace, domain_id, node_process):
    """Resolve lib/<pkg>/<exe> through the ament index, as `ros2 run` does."""
    install = workspace / 'install'
    prefixes = os.pathsep.join(str(install / p) for p in PACKAGES)
    env = {**os.environ, 'AMENT_PREFIX_PATH': prefixes, 'ROS_DOMAIN_ID': str(domain_id)}
    locate = (
        'from ament_index_python.packages import get_package_prefix; '
        'print(get_package_prefix("ftde_control"))'
    )
    prefix = subprocess.run(
        [sys.executable, '-c', locate], env=env, capture_output=True, text=True, timeout=60
    )
    assert prefix.returncode == 0, prefix.stderr
    executable = Path(prefix.stdout.strip()) / 'lib' / 'ftde_control' / 'controller'
    config = install / 'ftde_control' / 'share' / 'ftde_control' / 'config' / 'controller.yaml'
    process = node_process.command(
        [str(executable), '--ros-args', '--params-file', str(config)], name='controller', env=env
    )
    try:
        returncode = process.wait(4)
    except subprocess.TimeoutExpired:  # SIGINT: the Jazzy shutdown path
        returncode = process.stop(signal.SIGINT, timeout=10.0, strict=True)
    log = process.log  # its stdout and stderr
    assert returncode == 0, log
    assert 'ft_tde_ob on joints' in log


def test_colcon_test_runs_a_packages_own_tests_and_lint(workspace, domain_id):
    """`colcon test` finds the package's test/ folder: its tests and its lint checks run."""
    colcon = Path(sys.executable).parent / 'colcon'
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    env['ROS_DOMAIN_ID'] = str(domain_id)
    result = subprocess.run(
        [
            str(colcon),
            'test',
            '--packages-select',
            'ftde_msgs_py',
            '--event-handlers',
            'console_direct-',
        ],
        cwd=workspace,
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    summary = subprocess.run(
        [str(colcon), 'test-result', '--all', '--verbose'],
        cwd=workspace,
        capture_output=True,
        text=True,
        timeout=60,
    )
    counts = re.search(r'(\d+) tests, (\d+) errors, (\d+) failures, (\d+) skipped', summary.stdout)
    assert counts, summary.stdout + summary.stderr
    tests, errors, failures, _ = map(int, counts.groups())
    assert tests >= 10 and errors == 0 and failures == 0, summary.stdout
    junit = (workspace / 'build' / 'ftde_msgs_py' / 'pytest.xml').read_text()
    assert (
        'test_ruff_finds_no_problem' in junit and 'test_round_trip' in junit or 'test_bags' in junit
    )
