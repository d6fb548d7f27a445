# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A controller computer: ftde_msgs_py and ftde_control with their declared dependencies only.

The test builds a venv holding exactly the distributions that the two packages declare
(package.xml and setup.py, closed over their own requirements) — files linked from this venv,
so no download — installs the two packages into it with pip (not editable: console scripts in
``lib/<package>``, config files in ``share/``), and checks that pybullet, numba and ftde_sim are
not importable there. With the installed executables, the controller, recorder and player run
over real DDS, and ``ftde analyze`` and ``ftde rerun`` work on the sample bag; ``ftde demo``
says which package it needs.
"""

import importlib.metadata as metadata
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pytest
from packaging.requirements import Requirement

from ftde_msgs_py import topics
from ftde_msgs_py.bag import read_messages
from ftde_msgs_py.testing import private_domain

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ('ftde_msgs_py', 'ftde_control')
SIMULATOR = ('pybullet', 'numba', 'llvmlite', 'ftde-sim', 'ftde_sim')
#: what an rclpy process needs beyond its imports: the bootstrap that sets LD_LIBRARY_PATH for
#: the ROS wheels, and one RMW implementation (ros-jazzy-rclpy[fastrtps] in requirements.txt)
RUNTIME = ('ros-wheels-bootstrapper', 'ros-rmw-fastrtps-cpp')
#: what pip needs to build the two packages (ament_python: setuptools, with wheel)
BUILD = ('wheel',)
#: rosdep key -> distribution, where the distribution's files do not name the module at their top
#: level: pin installs pinocchio under cmeel.prefix/ (its .pth puts that on sys.path)
DISTRIBUTION_OF_KEY = {'pinocchio': 'pin'}
#: rosdep keys a package declares that no distribution provides here and that it runs without:
#: control_msgs, which make venv colcon-builds (third_party/control_msgs) for the action server
OPTIONAL_KEYS = {'control_msgs'}


def _canonical(name: str) -> str:
    return name.lower().replace('_', '-')


def declared_distributions(package: str) -> set:
    """Return the distributions that provide what ``package`` declares for running."""
    root = ElementTree.parse(REPO / package / 'package.xml').getroot()
    keys = {element.text for element in root.iter('exec_depend')}
    providers = metadata.packages_distributions()
    names = set()
    for key in keys - set(PACKAGES) - OPTIONAL_KEYS:
        module = key.removeprefix('python3-')
        found = providers.get(module) or providers.get(key)
        if not found and key in DISTRIBUTION_OF_KEY:
            found = [DISTRIBUTION_OF_KEY[key]]
        assert found, f'{package} declares {key}, which nothing installed here provides'
        names.update(found)
    return names


def requirement_closure(roots) -> set:
    """``roots`` and everything they require (no extras), as installed distributions."""
    seen, todo = set(), [_canonical(r) for r in roots]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        for text in metadata.distribution(name).requires or []:
            requirement = Requirement(text)
            if requirement.marker is None or requirement.marker.evaluate({'extra': ''}):
                todo.append(_canonical(requirement.name))
    return seen


def link_distribution(name: str, prefix: Path) -> None:
    """Symlink every file of an installed distribution into the venv at ``prefix``."""
    for file in metadata.distribution(name).files or []:
        source = Path(metadata.distribution(name).locate_file(file)).resolve()
        if not source.is_file():
            continue
        relative = source.relative_to(Path(sys.prefix).resolve())
        target = prefix / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        if not target.exists():
            target.symlink_to(source)


@pytest.fixture(scope='module')
def controller_venv(tmp_path_factory):
    prefix = tmp_path_factory.mktemp('controller_computer') / 'venv'
    subprocess.run([sys.executable, '-m', 'venv', str(prefix)], check=True, timeout=300)
    roots = set(RUNTIME) | set(BUILD)
    for package in PACKAGES:
        roots |= declared_distributions(package)
    distributions = requirement_closure(roots)
    assert not distributions & set(SIMULATOR), distributions & set(SIMULATOR)
    for name in sorted(distributions):
        link_distribution(name, prefix)
    # from copies: pip builds a package in its folder (setuptools' build/), which would leave
    # build/ in the repository and race a second test run building the same package
    sources = prefix.parent / 'sources'
    shutil.copytree(REPO / 'config', sources / 'config')  # setup.py installs ../config's files
    for package in PACKAGES:
        shutil.copytree(
            REPO / package,
            sources / package,
            ignore=shutil.ignore_patterns('build', '*.egg-info', '__pycache__', 'test'),
        )
    install = subprocess.run(
        [str(prefix / 'bin' / 'python'), '-m', 'pip', 'install', '--quiet', '--no-deps']
        + ['--no-index', '--no-build-isolation', '--disable-pip-version-check']
        + [str(sources / package) for package in PACKAGES],
        capture_output=True,
        text=True,
        timeout=600,
        env=_env(0),
        cwd=prefix,
    )
    assert install.returncode == 0, install.stdout[-3000:] + install.stderr[-3000:]
    return prefix


def _executable(venv: Path, name: str) -> str:
    """Return the path of an executable that pip installed (colcon's lib/<package>: test_colcon)."""
    path = venv / 'bin' / name
    assert path.is_file(), f'pip did not install {path}'
    return str(path)


def _env(domain_id: int) -> dict:
    env = {
        key: value
        for key, value in os.environ.items()
        if key not in ('LD_LIBRARY_PATH', '_ROS_WHEELS_BOOTSTRAP_COMPLETE', 'PYTHONPATH')
    }
    env['ROS_DOMAIN_ID'] = str(domain_id)
    return env


def _run(venv: Path, executable, *args, timeout=120, **kwargs):
    """Run an installed executable of ftde_control (``None``: the venv's python)."""
    command = str(venv / 'bin' / 'python') if executable is None else _executable(venv, executable)
    with private_domain() as claim:
        return subprocess.run(
            [command, *args],
            capture_output=True,
            text=True,
            timeout=timeout,
            env=_env(claim.domain_id),
            cwd=venv,  # not the repository, whose folders would be importable as namespace packages
            **kwargs,
        )


def test_the_simulator_is_not_there(controller_venv):
    probe = (
        'import importlib.util as u, json; '
        'print(json.dumps({m: u.find_spec(m) is not None for m in '
        '["pybullet", "numba", "ftde_sim", "ftde_control", "rclpy", "numpy"]}))'
    )
    result = _run(controller_venv, None, '-c', probe)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == (
        '{"pybullet": false, "numba": false, "ftde_sim": false, '
        '"ftde_control": true, "rclpy": true, "numpy": true}'
    )


def test_analyze_and_rerun_the_sample_bag(controller_venv, tmp_path):
    bag = REPO / 'bags' / 'paper_pybullet_1s'
    params = REPO / 'bags' / 'paper_pybullet_1s.params.yaml'
    analyze = _run(controller_venv, 'ftde', 'analyze', str(bag), '--out', str(tmp_path / 'a'))
    assert analyze.returncode == 0, analyze.stderr
    assert (tmp_path / 'a' / 'metrics.json').is_file()
    rerun = _run(
        controller_venv,
        'ftde',
        'rerun',
        str(bag),
        '--params',
        str(params),
        '--out',
        str(tmp_path / 'r'),
    )
    assert rerun.returncode == 0, rerun.stderr
    assert 'max |recomputed - recorded| = 0 / 0 N·m' in rerun.stdout


def test_simulator_commands_name_the_package_they_need(controller_venv):
    for command in ('demo', 'reproduce'):
        result = _run(controller_venv, 'ftde', command, '--out', 'x')
        assert result.returncode == 2
        assert 'needs the simulator package ftde_sim' in result.stderr


def _start(node_process, venv: Path, name: str, *ros_args: str):
    """Start an executable that pip installed into ``venv``, in the venv's environment."""
    return node_process.command(
        [_executable(venv, name), '--ros-args', *ros_args],
        name=name,
        env=_env(node_process.domain),
        cwd=venv,
    )


def test_player_feeds_the_controller_and_the_recorder_records_it(
    controller_venv, tmp_path, node_process
):
    """Play the sample bag's joint states into a controller; record its commands."""
    recorded = tmp_path / 'commands'
    recorder = _start(
        node_process,
        controller_venv,
        'recorder',
        '-p',
        f'output:={recorded}',
        '-p',
        f'topics:=[{topics.EFFORT_COMMANDS}]',
    )
    controller = _start(
        node_process,
        controller_venv,
        'controller',
        '--params-file',  # as installed from config/ by ftde_control's setup.py
        str(controller_venv / 'share' / 'ftde_control' / 'config' / 'controller_pybullet.yaml'),
    )
    player = _start(
        node_process,
        controller_venv,
        'player',
        '-p',
        f'bag:={REPO / "bags" / "paper_pybullet_1s"}',
        '-p',
        f'topics:=[{topics.JOINT_STATES}]',
        '-p',
        'rate:=0.5',  # 2 s of wall time for the 1 s bag: a busy machine keeps up
        '-p',
        # the controller subscribed: a fixed 3 s of discovery was once not enough beside
        # make test-under-load's load (the controller got none of the states)
        'wait_for_subscribers:=1',
    )
    try:
        player_code = player.wait(120)
    finally:
        controller_code = controller.stop(timeout=30.0, strict=True)
        recorder_code = recorder.stop(timeout=30.0, strict=True)
    player_out = player.log  # the logs hold stdout and stderr both
    controller_err, recorder_err = controller.log, recorder.log
    assert player_code == 0, player_out
    assert controller_code == 0, controller_err
    assert recorder_code == 0, recorder_err
    commands = list(read_messages(recorded))
    # 1000 joint states at 500 Hz: the 1 kHz controller answers each new one it sees (about all
    # of them on an idle machine; a busy one merges some), so a few hundred show it is commanding
    assert len(commands) > 200, (len(commands), controller_err[-2000:])
    # without control_msgs the controller serves no action, and says so once
    assert controller_err.count('control_msgs is not importable') == 1, controller_err[-2000:]
