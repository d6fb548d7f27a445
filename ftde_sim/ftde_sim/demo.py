# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde demo``: the paper's tracking task as three ROS 2 processes over real DDS.

Starts ``recorder``, ``controller`` and ``arm_sim`` as separate processes on a
``ROS_DOMAIN_ID`` where no other node is seen, runs the scenario for ``--duration`` simulated
seconds, stops every process with SIGINT and reaps it, then analyses the bag (the metrics of
``ftde reproduce``, from the recording). Exits non-zero if tracking did not converge or any
node failed.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import threading
import time
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np
import yaml

from ftde_control.processes import find_executable, pick_domain_id
from ftde_msgs_py import topics

#: M̄ per backend. The PyBullet arm's M(q) is not eq. (23)'s (link 2's inertia J2 also enters
#: m11 and m12), and the paper arm's default M̄ violates (A5) on it (‖I − M⁻¹M̄‖ = 2.2): this full
#: M̄ gives 0.27 over the workspace (ftde_sim/test/test_pybullet_arm.py checks both numbers).
INERTIA_BAR = {'analytic': [7.5, 0.0, 0.0, 6.5], 'pybullet': [12.0, 5.5, 5.5, 5.5]}


class DemoError(RuntimeError):
    """The demo could not run (an executable missing, a node failing to start)."""


def write_params(out: Path, backend: str, law: str, duration: float, mode: str, bag: Path) -> Path:
    """Write the parameter file all three nodes read (kept next to the bag: a record of the run)."""
    params = {
        'arm_sim': {
            'ros__parameters': {
                'backend': backend,
                'mode': mode,
                'duration': duration,
                'rate_hz': 1000.0,
                'initial_positions': [0.2, 0.2],
                'disturbance': True,
                'wait_for_subscribers': 2,
                'start_delay': 0.5,
                'use_sim_time': False,
            }
        },
        # arm_sim reports the torque it applied in JointState.effort: in realtime mode commands
        # can arrive a period late, and TDE must know what acted (config.py, use_measured_effort)
        'controller': {
            'ros__parameters': {
                'law': law,
                'rate_hz': 1000.0,
                'inertia_bar': INERTIA_BAR[backend],
                'use_measured_effort': True,
                'use_sim_time': True,
            }
        },
        'recorder': {'ros__parameters': {'output': str(bag), 'use_sim_time': True}},
    }
    path = out / 'params.yaml'
    path.write_text(yaml.safe_dump(params, sort_keys=False))
    return path


class _Process:
    """A node as a child process: stderr to its log, stdout to the log and to ``lines``."""

    def __init__(self, name: str, argv: List[str], env: Dict[str, str], log: Path) -> None:
        self.name = name
        self.log_path = log
        self._log = open(log, 'w')
        self.lines: List[str] = []
        self.proc = subprocess.Popen(
            argv,
            env=env,
            stdout=subprocess.PIPE,
            stderr=self._log,
            text=True,
            start_new_session=True,
        )
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None  # stdout=PIPE
        for line in self.proc.stdout:
            self.lines.append(line.rstrip('\n'))
            self._log.write(line)
            self._log.flush()

    def stop(self, timeout: float = 10.0) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._reader.join(timeout=2.0)
        self._log.close()
        return self.proc.returncode


def run_demo(
    out: Path,
    backend: str = 'pybullet',
    law: str = 'ft_tde_ob',
    duration: float = 5.0,
    mode: str = 'lockstep',
    domain_id: Optional[int] = None,
    show_progress: bool = True,
) -> dict:
    """Run the three nodes, analyse the bag; returns a summary with metrics and exit codes."""
    from ftde_control.analysis.bags import load_run
    from ftde_control.analysis.metrics import compute_metrics
    from ftde_control.analysis.plots import overview_figure, plt

    out.mkdir(parents=True, exist_ok=True)
    bag = out / 'bag'
    if bag.exists():
        shutil.rmtree(bag)
    params = write_params(out, backend, law, duration, mode, bag)
    domain = domain_id if domain_id is not None else pick_domain_id()
    env = {**os.environ, 'ROS_DOMAIN_ID': str(domain), 'PYTHONUNBUFFERED': '1'}
    args = ['--ros-args', '--params-file', str(params)]
    processes: Dict[str, _Process] = {}
    codes: Dict[str, int] = {}
    started = time.monotonic()
    try:
        processes['recorder'] = _Process(
            'recorder',
            [find_executable('ftde_control', 'recorder')] + args,
            env,
            out / 'recorder.log',
        )
        _wait_for(processes['recorder'], 'recorder ready', 20.0)
        processes['controller'] = _Process(
            'controller',
            [find_executable('ftde_control', 'controller')] + args,
            env,
            out / 'controller.log',
        )
        # the simulation starts only once the recorder sees the controller's topics (nothing lost)
        for topic in (topics.EFFORT_COMMANDS, topics.CONTROLLER_STATE_RESOLVED):
            _wait_for(processes['recorder'], f'recorder matched {topic}', 20.0)
        processes['arm_sim'] = _Process(
            'arm_sim', [find_executable('ftde_sim', 'arm_sim')] + args, env, out / 'arm_sim.log'
        )
        deadline = time.monotonic() + 120.0 + 60.0 * duration
        last = ''
        while processes['arm_sim'].proc.poll() is None:
            if time.monotonic() > deadline:
                raise DemoError(f'simulation did not finish within {deadline - started:.0f} s')
            for name in ('controller', 'recorder'):
                if processes[name].proc.poll() is not None:
                    raise DemoError(
                        f'{name} exited early with code {processes[name].proc.returncode}; '
                        f'see {processes[name].log_path}'
                    )
            progress = next(
                (
                    line
                    for line in reversed(processes['arm_sim'].lines)
                    if line.startswith('progress')
                ),
                '',
            )
            if show_progress and progress != last:
                print(
                    f'\r[domain {domain}] {backend}/{law}/{mode}: {progress[9:]}',
                    end='',
                    flush=True,
                )
                last = progress
            time.sleep(0.1)
        if show_progress:
            print()
    finally:
        for name in ('arm_sim', 'controller', 'recorder'):
            if name in processes:
                codes[name] = processes[name].stop()
    record = load_run(bag, np.array(INERTIA_BAR[backend]).reshape(2, 2), law=law)
    metrics = compute_metrics(record)
    expected = int(round(duration * 1000.0))
    # in lockstep every step is a sample from t = 0; in realtime the arm starts on its own clock
    complete = bool(mode == 'realtime' or (record.t[0] == 0.0 and record.t.size == expected))
    summary = {
        'backend': backend,
        'law': law,
        'mode': mode,
        'duration_s': duration,
        'ros_domain_id': domain,
        'wall_s': time.monotonic() - started,
        'exit_codes': codes,
        'samples': int(record.t.size),
        'recording_complete': complete,
        'metrics': metrics,
    }
    (out / 'metrics.json').write_text(json.dumps(summary, indent=2) + '\n')
    title = f'ftde demo: {backend} arm, {law}, {mode}, {duration:g} s, from the bag {bag}'
    figure = overview_figure([record], title)
    figure.savefig(out / 'overview.png', dpi=110)
    plt.close(figure)
    return summary


def _wait_for(process: _Process, text: str, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while not any(text in line for line in process.lines):
        if process.proc.poll() is not None:
            raise DemoError(
                f'{process.name} exited with code {process.proc.returncode}; see {process.log_path}'
            )
        if time.monotonic() > deadline:
            raise DemoError(f'{process.name} did not start within {timeout:g} s')
        time.sleep(0.05)
