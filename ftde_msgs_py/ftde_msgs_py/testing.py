# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""What the three packages' tests share: DDS fixtures, and the lint checks ``colcon test`` runs.

A package's ``test/conftest.py`` imports the fixtures it uses (``from ftde_msgs_py.testing
import domain_id, ...``): a private ROS domain per test and a spin helper. Its
``test/test_lint.py`` calls :func:`ruff_problems` and :func:`missing_licence_headers` on the
package's folder, as ROS 2 packages run ament_flake8, ament_pep257 and ament_copyright.
"""

import ctypes
import ctypes.util
import os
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
def ros_context(domain_id):
    """Give one test an initialised rclpy context on its private domain, shut down after it.

    The domain is the test's ``domain_id``: nodes it starts (``node_process`` of
    :mod:`ftde_control.testing`) share it.
    """
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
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


#: where Fast DDS keeps its shared-memory ports, and the semaphores that guard them
SHM_FOLDER = Path('/dev/shm')


def _mapped_shm_inodes() -> set:
    """Inodes of the files under /dev/shm that a live process has open or mapped.

    By inode, not name: glibc creates a named semaphore under a temporary name and links it
    to its own after mapping it, so its creator's maps name the temporary one.
    """
    inodes = set()
    for pid in filter(str.isdigit, os.listdir('/proc')):
        try:
            for line in Path(f'/proc/{pid}/maps').read_text().splitlines():
                fields = line.split(maxsplit=5)
                if len(fields) == 6 and fields[5].startswith('/dev/shm/'):
                    inodes.add(int(fields[4]))
            for fd in os.listdir(f'/proc/{pid}/fd'):
                if os.readlink(f'/proc/{pid}/fd/{fd}').startswith('/dev/shm/'):
                    inodes.add(os.stat(f'/proc/{pid}/fd/{fd}').st_ino)
        except OSError:
            continue  # ended meanwhile, or another user's
    return inodes


def release_stale_fastdds_locks(folder: Path = SHM_FOLDER) -> List[str]:
    """Remove Fast DDS shared-memory port mutexes left locked by processes that died.

    A process killed (SIGKILL) while it holds a port's mutex (a named semaphore; one that was
    SIGSTOPped in the middle of a push is the likely case) leaves it locked for good, and every
    participant created after it that opens the port hangs in its creation (seen: all of a
    ``make test`` run's later nodes, in rclpy's ``Node()``). A mutex at 0 that no live process
    maps has no owner that could release it; it is removed with its port's files when no live
    process maps those either, as ``fastdds shm clean`` removes a dead port. Returns the paths
    removed.
    """
    libc = ctypes.CDLL(ctypes.util.find_library('c') or 'libc.so.6', use_errno=True)
    libc.sem_open.restype = ctypes.c_void_p
    libc.sem_open.argtypes = [ctypes.c_char_p, ctypes.c_int]
    libc.sem_getvalue.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_int)]
    libc.sem_close.argtypes = [ctypes.c_void_p]
    mapped = _mapped_shm_inodes()

    def unused(path: Path) -> bool:
        try:
            return path.stat().st_ino not in mapped
        except FileNotFoundError:
            return False

    removed = []
    for path in sorted(folder.glob('sem.fastrtps_*_mutex')):
        if not unused(path):
            continue
        semaphore = libc.sem_open(('/' + path.name[len('sem.') :]).encode(), 0)
        if not semaphore:
            continue  # removed meanwhile
        value = ctypes.c_int(1)
        libc.sem_getvalue(semaphore, ctypes.byref(value))
        libc.sem_close(semaphore)
        if value.value > 0:
            continue  # free: nothing waits for it
        port = path.name[len('sem.') : -len('_mutex')]
        for stale in (path, folder / port, folder / f'{port}_el'):
            if unused(stale):
                stale.unlink()
                removed.append(str(stale))
    return removed
