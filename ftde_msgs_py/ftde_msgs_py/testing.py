# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""What the three packages' tests share: DDS fixtures, and the lint checks ``colcon test`` runs.

A package's ``test/conftest.py`` imports the fixtures it uses (``from ftde_msgs_py.testing
import domain_id, ...``): a private ROS domain per test and a spin helper. Its
``test/test_lint.py`` calls :func:`ruff_problems` and :func:`missing_licence_headers` on the
package's folder, as ROS 2 packages run ament_flake8, ament_pep257 and ament_copyright.
"""

import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import List

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor

from .domains import DomainClaim, claim_domain_id


def private_domain() -> DomainClaim:
    """Claim a ROS domain no other ftde process on this machine uses (:mod:`.domains`).

    The claim holds until it is released (it is a context manager) or the process exits.
    """
    return claim_domain_id()


@pytest.fixture
def domain_id():
    """Give one test a private ROS_DOMAIN_ID, claimed for the test's duration."""
    with private_domain() as claim:
        yield claim.domain_id


@pytest.fixture
def ros_context():
    """Give one test an initialised rclpy context on a private domain, shut down after it."""
    with private_domain() as claim:
        context = Context()
        rclpy.init(context=context, domain_id=claim.domain_id)
        yield context
        rclpy.try_shutdown(context=context)


def _spin_until(executor: SingleThreadedExecutor, condition, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
    return condition()


@pytest.fixture
def spin_until():
    """``spin_until(executor, condition, timeout)``: spin until ``condition()`` or the timeout."""
    return _spin_until


#: the two lines every source file of the project starts with (after a shebang or XML prolog)
LICENCE_LINES = (
    'SPDX-FileCopyrightText: 2026 ftde developers',
    'SPDX-License-Identifier: Apache-2.0',
)
LICENSED_SUFFIXES = ('.py', '.yaml', '.xml', '.urdf', '.cfg')


def ruff_problems(folder: Path) -> List[str]:
    """``ruff check`` and ``ruff format --check`` of ``folder`` (the repository's ruff.toml).

    Returns:
        One line per problem; empty when the folder is clean.
    """
    ruff = shutil.which('ruff', path=str(Path(sys.executable).parent)) or shutil.which('ruff')
    if ruff is None:
        return ['ruff is not installed (a test dependency: pip install ruff)']
    folder = Path(folder).resolve()
    if not any((parent / 'ruff.toml').is_file() for parent in (folder, *folder.parents)):
        # ruff's own defaults (88 columns, double quotes) would flag every file
        return [f'no ruff.toml above {folder}: build the packages from the ftde repository']
    problems = []
    for command in (['check', '--quiet', '--output-format', 'concise'], ['format', '--check']):
        result = subprocess.run(
            [ruff, *command, str(folder)], capture_output=True, text=True, timeout=120
        )
        if result.returncode != 0:
            problems += [line for line in (result.stdout + result.stderr).splitlines() if line]
    return problems


def missing_licence_headers(folder: Path) -> List[str]:
    """Source files under ``folder`` whose first lines lack the SPDX licence lines."""
    missing = []
    for path in sorted(folder.rglob('*')):
        if path.suffix not in LICENSED_SUFFIXES or not path.is_file():
            continue
        if {'build', 'install', 'log', '__pycache__'} & set(path.parts) or '.egg-info' in str(path):
            continue
        head = '\n'.join(path.read_text(errors='replace').splitlines()[:5])
        if not all(line in head for line in LICENCE_LINES):
            missing.append(str(path))
    return missing
