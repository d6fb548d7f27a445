# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""`ftde demo` as a process: a stalled recorder loses nothing; SIGINT and SIGTERM reap the nodes."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict

import pytest

from ftde_control.processes import find_executable

NODES = ('recorder', 'controller', 'arm_sim')


def _start_demo(out: Path, duration: float):
    """Start `ftde demo`; return the process and the pids of its nodes, once they all run."""
    demo = subprocess.Popen(
        [find_executable('ftde_control', 'ftde'), 'demo', '--backend', 'analytic']
        + ['--duration', f'{duration:g}', '--out', str(out)],
        env={**os.environ, 'PYTHONUNBUFFERED': '1'},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    pids: Dict[str, int] = {}
    assert demo.stdout is not None
    while len(pids) < len(NODES):
        line = demo.stdout.readline()
        assert line, f'ftde demo ended before starting its nodes: {demo.communicate()[1]}'
        found = re.match(r'started (\w+): pid (\d+)', line)
        if found:
            pids[found[1]] = int(found[2])
    assert set(pids) == set(NODES)
    _wait_for_progress(out / 'arm_sim.log', demo)  # the loop runs: every node is up
    return demo, pids


def _wait_for_progress(log: Path, demo, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while 'progress' not in (log.read_text() if log.is_file() else ''):
        assert demo.poll() is None, f'ftde demo exited with {demo.returncode}'
        assert time.monotonic() < deadline, f'no progress in {log} within {timeout:g} s'
        time.sleep(0.05)


def _running(pid: int, out: Path) -> bool:
    """Tell whether ``pid`` is still a live process of this run (not a zombie, not reused)."""
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
        cmdline = Path(f'/proc/{pid}/cmdline').read_bytes()
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != 'Z' and str(out).encode() in cmdline


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='reads /proc')
def test_a_recorder_stopped_for_a_second_loses_nothing(tmp_path):
    """SIGSTOP the recorder mid-run: the writers wait for it (KEEP_ALL), the bag is complete."""
    out = tmp_path / 'stalled'
    demo, pids = _start_demo(out, 3.0)
    try:
        os.kill(pids['recorder'], signal.SIGSTOP)
        time.sleep(1.0)
        os.kill(pids['recorder'], signal.SIGCONT)
        stdout, stderr = demo.communicate(timeout=300)
    finally:
        if demo.poll() is None:
            demo.send_signal(signal.SIGINT)
            demo.communicate(timeout=30)
    assert demo.returncode == 0, stdout + stderr
    summary = json.loads((out / 'metrics.json').read_text())
    assert summary['recording_complete'] and summary['samples'] == 3000, summary
    assert summary['exit_codes'] == {'arm_sim': 0, 'controller': 0, 'recorder': 0}


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='reads /proc')
@pytest.mark.parametrize('signum', [signal.SIGTERM, signal.SIGINT])
def test_a_signal_stops_the_demo_and_every_node_of_it(tmp_path, signum):
    out = tmp_path / f'stopped_by_{signal.Signals(signum).name}'
    demo, pids = _start_demo(out, 30.0)
    try:
        demo.send_signal(signum)
        sent = time.monotonic()
        _, stderr = demo.communicate(timeout=15)
        took = time.monotonic() - sent
        left = [name for name, pid in pids.items() if _running(pid, out)]
    finally:
        for pid in pids.values():  # leave nothing behind, whatever the outcome
            if _running(pid, out):
                os.kill(pid, signal.SIGKILL)
        if demo.poll() is None:
            demo.kill()
            demo.communicate()
    assert demo.returncode == 128 + signum, stderr
    assert took < 10.0
    assert f'stopped by {signal.Signals(signum).name}' in stderr
    assert left == []
