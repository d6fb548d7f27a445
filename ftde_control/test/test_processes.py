# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A node started with ends_with_parent does not outlive its parent, even a SIGKILLed one."""

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith('linux'), reason='prctl is Linux')


def _running(pid: int) -> bool:
    """Tell whether ``pid`` runs (a zombie waiting for its reaper does not)."""
    try:
        fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    except FileNotFoundError:
        return False
    return fields[0] != 'Z'


def test_the_child_of_a_killed_parent_gets_sigterm():
    # the parent starts a child in a session of its own (as the bench and ftde demo start
    # their nodes), tells its pid, then dies by SIGKILL: no handler of its own can run
    parent = textwrap.dedent(
        """
        import os, signal, subprocess, sys
        from ftde_control.processes import ends_with_parent
        child = subprocess.Popen(
            [sys.executable, '-c', 'import time; time.sleep(120)'],
            stdout=subprocess.DEVNULL,  # not the test's pipes, which it would hold open
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            preexec_fn=ends_with_parent(),
        )
        print(child.pid, flush=True)
        os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    run = subprocess.run([sys.executable, '-c', parent], capture_output=True, text=True, timeout=60)
    assert run.returncode == -9, run.stderr
    child = int(run.stdout.split()[0])
    deadline = time.monotonic() + 30.0
    while _running(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    alive = _running(child)
    if alive:
        os.kill(child, 9)
    assert not alive, 'the child ran on after its parent died'


def test_without_it_the_child_runs_on():
    """The control: the same parent without the preexec_fn leaves its child running."""
    parent = textwrap.dedent(
        """
        import os, signal, subprocess, sys
        child = subprocess.Popen(
            [sys.executable, '-c', 'import time; time.sleep(120)'],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        print(child.pid, flush=True)
        os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    run = subprocess.run([sys.executable, '-c', parent], capture_output=True, text=True, timeout=60)
    child = int(run.stdout.split()[0])
    time.sleep(1.0)
    try:
        assert _running(child)
    finally:
        os.kill(child, 9)
