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

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.processes import find_executable
from ftde_msgs_py.bag import read_messages
from ftde_msgs_py.conversions import time_to_seconds
from ftde_msgs_py.topics import CLOCK, EFFORT_COMMANDS, GROUND_TRUTH_RESOLVED, JOINT_STATES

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


def _times(bag: Path, topic: str, message_type) -> np.ndarray:
    """Return the distinct times (s) of a topic's messages: stamps, clocks or ``t`` entries."""
    times = []
    for _topic, _type, _time, data in read_messages(bag, [topic]):
        msg = deserialize_message(data, message_type)
        if message_type is Clock:
            times.append(time_to_seconds(msg.clock))
        elif message_type is JointState:
            times.append(time_to_seconds(msg.header.stamp))
        else:  # a labelled array (ftde_msgs_py.layouts): the time first
            times.append(msg.data[0])
    return np.unique(np.round(times, 9))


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
    summary = json.loads((out / 'metrics.json').read_text())
    assert summary['exit_codes'] == {'arm_sim': 0, 'controller': 0, 'recorder': 0}
    # every step the arm took is in the bag: 3000 steps, 3001 states and clocks (t = 0 … 3 s)
    bag, steps = out / 'bag', np.round(np.arange(3001) * 1e-3, 9)
    np.testing.assert_allclose(_times(bag, GROUND_TRUTH_RESOLVED, Float64MultiArray), steps[:-1])
    np.testing.assert_allclose(_times(bag, JOINT_STATES, JointState), steps)
    np.testing.assert_allclose(_times(bag, CLOCK, Clock), steps)
    assert len(list(read_messages(bag, [EFFORT_COMMANDS]))) >= 3000  # a step per command
    # the demo's own check, unless the controller stopped safely (it then sends no ~/state): a
    # loaded machine can pause the loop beyond its feedback_timeout, which is not the recorder's
    if 'safe stop' not in (out / 'controller.log').read_text():
        assert demo.returncode == 0, stdout + stderr
        assert summary['recording_complete'] and summary['samples'] == 3000, summary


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
