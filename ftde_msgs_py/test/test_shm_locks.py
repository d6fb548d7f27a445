# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""release_stale_fastdds_locks: a port mutex locked by a dead process goes; no other does."""

import os
import subprocess
import sys

from ftde_msgs_py.testing import SHM_FOLDER, release_stale_fastdds_locks

#: a child that creates a named semaphore of value 1, takes it, and dies or sleeps holding it
HOLDER = r"""
import ctypes, ctypes.util, os, sys, time
libc = ctypes.CDLL(ctypes.util.find_library('c'), use_errno=True)
libc.sem_open.restype = ctypes.c_void_p
libc.sem_open.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_uint, ctypes.c_uint]
libc.sem_wait.argtypes = [ctypes.c_void_p]
semaphore = libc.sem_open(('/' + sys.argv[1]).encode(), os.O_CREAT, 0o644, 1)
assert semaphore, ctypes.get_errno()
if sys.argv[2] != 'free':
    assert libc.sem_wait(semaphore) == 0
print('holding', flush=True)
if sys.argv[2] == 'dies':
    os._exit(0)  # as a SIGKILL: nothing released
time.sleep(60)
"""


def _hold(name: str, how: str) -> subprocess.Popen:
    child = subprocess.Popen(
        [sys.executable, '-c', HOLDER, name, how], stdout=subprocess.PIPE, text=True
    )
    assert child.stdout is not None and child.stdout.readline().strip() == 'holding'
    return child


def test_only_a_mutex_locked_by_a_dead_process_is_removed_with_its_port():
    tag = f'ftdetest{os.getpid()}'
    names = {how: f'fastrtps_port_{tag}_{how}' for how in ('dies', 'lives', 'free')}
    (SHM_FOLDER / names['dies']).write_bytes(b'')  # the dead port's segment, unmapped
    children = {how: _hold(f'{name}_mutex', how) for how, name in names.items()}
    try:
        children['dies'].wait(10)
        children['free'].terminate()
        children['free'].wait(10)
        removed = release_stale_fastdds_locks()
        assert str(SHM_FOLDER / f'sem.{names["dies"]}_mutex') in removed, removed
        assert str(SHM_FOLDER / names['dies']) in removed, removed
        assert not any(tag in path and 'dies' not in path for path in removed), removed
        assert (SHM_FOLDER / f'sem.{names["lives"]}_mutex').exists()  # its owner may release it
        assert (SHM_FOLDER / f'sem.{names["free"]}_mutex').exists()  # nobody waits for it
    finally:
        children['lives'].terminate()
        children['lives'].wait(10)
        for path in SHM_FOLDER.glob(f'*{tag}*'):
            path.unlink()
