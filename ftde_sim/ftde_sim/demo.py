# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde demo``: the paper's tracking task as three ROS 2 processes over real DDS.

Starts ``recorder``, ``controller`` and ``arm_sim`` as separate processes on a
``ROS_DOMAIN_ID`` where no other node is seen, runs the scenario for ``--duration`` simulated
seconds, stops every process with SIGINT and reaps it, then analyses the bag (the metrics of
``ftde reproduce``, from the recording). Exits non-zero if tracking did not converge or any
node failed.

The nodes run in sessions of their own, so a Ctrl-C in the terminal reaches ``ftde demo``
alone; SIGINT or SIGTERM to it stops the run: it sends the nodes SIGINT, kills what has not
exited within :data:`STOP_TIMEOUT_S`, reaps them and raises :class:`DemoInterrupted` (the
command exits 130 or 143). Each node's pid is printed when it starts.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import threading
import time
from pathlib import Path
from typing import Dict, Iterator, List, Optional

import numpy as np
import yaml

from ftde_control.processes import find_executable, pick_domain_id
from ftde_msgs_py import topics
from ftde_msgs_py.domains import DomainClaim, DomainClaimError, claim_domain_id

#: M̄ per backend. The PyBullet arm's M(q) is not eq. (23)'s (link 2's inertia J2 also enters
#: m11 and m12), and the paper arm's default M̄ violates (A5) on it (‖I − M⁻¹M̄‖ = 2.2): this full
#: M̄ gives 0.27 over the workspace (ftde_sim/test/test_pybullet_arm.py checks both numbers).
INERTIA_BAR = {'analytic': [7.5, 0.0, 0.0, 6.5], 'pybullet': [12.0, 5.5, 5.5, 5.5]}


#: seconds the nodes get to exit after SIGINT when the demo is stopped, before SIGKILL
STOP_TIMEOUT_S = 5.0


class DemoError(RuntimeError):
    """The demo could not run (an executable missing, a node failing to start)."""


class DemoInterrupted(DemoError):
    """The demo was stopped by SIGINT or SIGTERM; its nodes have been stopped and reaped."""

    def __init__(self, signum: int) -> None:
        """Record the signal; :attr:`exit_code` is the shell's convention, 128 + its number."""
        self.signum = signum
        self.exit_code = 128 + signum
        super().__init__(f'stopped by {signal.Signals(signum).name}; its nodes were stopped')


@contextlib.contextmanager
def _stop_signals() -> Iterator[List[int]]:
    """Record SIGINT and SIGTERM in the yielded list instead of acting on them at once.

    Only the main thread can take signals; elsewhere the list stays empty.
    """
    received: List[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield received
        return
    previous = {
        signum: signal.signal(signum, lambda number, _frame: received.append(number))
        for signum in (signal.SIGINT, signal.SIGTERM)
    }
    try:
        yield received
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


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
                'gravity': [0.0, 0.0, 0.0],  # the paper's arm is horizontal
                'disturbance': True,
                'wait_for_subscribers': 2,
                'start_delay': 0.5,
                'use_sim_time': False,
            }
        },
        # arm_sim reports the torque it applied in JointState.effort: in realtime mode commands
        # can arrive a period late, and TDE must know what acted (config.py, use_measured_effort).
        # The paper's task: its sine from t = 0 (no blend from the measured pose) and no effort
        # limits (its first-sample torques are ~3.3 kN m), which a simulation may allow. In
        # lockstep the arm waits for every command and every subscriber (a stalled recorder
        # stalls the loop, losing nothing), so a pause of the whole loop on a busy machine is not
        # feedback loss: the steady-clock feedback timeout is 2 s there, not 0.1 s
        'controller': {
            'ros__parameters': {
                'law': law,
                'feedback_timeout': 2.0 if mode == 'lockstep' else 0.1,
                'rate_hz': 1000.0,
                'inertia_bar': INERTIA_BAR[backend],
                'use_measured_effort': True,
                'allow_unlimited_effort': True,
                'start_blend_time': 0.0,
                'reference': {'type': 'sine'},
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


def _stop_all(processes: List[_Process], timeout: float) -> None:
    """SIGINT every process at once, SIGKILL those still running after ``timeout``, reap all."""
    for process in processes:
        if process.proc.poll() is None:
            process.proc.send_signal(signal.SIGINT)
    deadline = time.monotonic() + timeout
    for process in processes:
        process.stop(max(0.0, deadline - time.monotonic()))


def run_demo(
    out: Path,
    backend: str = 'pybullet',
    law: str = 'ft_tde_ob',
    duration: float = 5.0,
    mode: str = 'lockstep',
    domain_id: Optional[int] = None,
    show_progress: bool = True,
) -> dict:
    """Run the three nodes, analyse the bag; returns a summary with metrics and exit codes.

    Raises:
        DemoInterrupted: SIGINT or SIGTERM arrived while the nodes ran (they are reaped).
        DemoError: a node failed to start or exited early, or the run took too long.
    """
    from ftde_control.analysis.bags import load_run
    from ftde_control.analysis.metrics import compute_metrics
    from ftde_control.analysis.plots import overview_figure, plt

    out.mkdir(parents=True, exist_ok=True)
    bag = out / 'bag'
    if bag.exists():
        shutil.rmtree(bag)
    params = write_params(out, backend, law, duration, mode, bag)
    started = time.monotonic()
    with _stop_signals() as signals:
        with _claim_domain(domain_id) as claim:  # held until the nodes are reaped
            domain = claim.domain_id
            nodes = _Nodes(out, params, domain, signals)
            nodes.check_signals()
            codes = nodes.run(f'[domain {domain}] {backend}/{law}/{mode}', duration, show_progress)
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


def _claim_domain(domain_id: Optional[int]) -> DomainClaim:
    """Claim ``domain_id``, or else a free domain (:func:`pick_domain_id`), for the run."""
    if domain_id is None:
        return pick_domain_id()  # ProcessError when none is free
    try:
        return claim_domain_id(candidates=[domain_id])
    except DomainClaimError:
        raise DemoError(f'ROS domain {domain_id} is in use by another ftde run') from None


class _Nodes:
    """The run's three node processes; its waits raise :class:`DemoInterrupted` on a signal."""

    def __init__(self, out: Path, params: Path, domain: int, signals: List[int]) -> None:
        self.out = out
        self.env = {**os.environ, 'ROS_DOMAIN_ID': str(domain), 'PYTHONUNBUFFERED': '1'}
        self.args = ['--ros-args', '--params-file', str(params)]
        self.signals = signals
        self.processes: Dict[str, _Process] = {}

    def check_signals(self) -> None:
        if self.signals:
            raise DemoInterrupted(self.signals[0])

    def start(self, package: str, name: str) -> _Process:
        argv = [find_executable(package, name)] + self.args
        process = self.processes[name] = _Process(name, argv, self.env, self.out / f'{name}.log')
        print(f'started {name}: pid {process.proc.pid}, log {process.log_path}', flush=True)
        return process

    def run(self, label: str, duration: float, show_progress: bool) -> Dict[str, int]:
        """Start the nodes, wait for the simulation to end, stop them; returns their exit codes."""
        codes: Dict[str, int] = {}
        try:
            recorder = self.start('ftde_control', 'recorder')
            self.wait_for(recorder, 'recorder ready', 20.0)
            self.start('ftde_control', 'controller')
            # the simulation starts only once the recorder sees the controller's topics
            for topic in (topics.EFFORT_COMMANDS, topics.CONTROLLER_STATE_RESOLVED):
                self.wait_for(recorder, f'recorder matched {topic}', 20.0)
            self.watch(self.start('ftde_sim', 'arm_sim'), label, duration, show_progress)
        except DemoInterrupted:
            if show_progress:
                print()
            _stop_all(list(self.processes.values()), STOP_TIMEOUT_S)
            raise
        finally:
            for name in ('arm_sim', 'controller', 'recorder'):  # the recorder last: it takes all
                if name in self.processes:
                    codes[name] = self.processes[name].stop()
        self.check_signals()  # one that came while the nodes were stopping
        return codes

    def watch(self, arm_sim: _Process, label: str, duration: float, show_progress: bool) -> None:
        """Wait for ``arm_sim`` to exit, showing its progress; fail if another node exits."""
        started = time.monotonic()
        deadline = started + 120.0 + 60.0 * duration
        last = ''
        while arm_sim.proc.poll() is None:
            self.check_signals()
            if time.monotonic() > deadline:
                raise DemoError(f'simulation did not finish within {deadline - started:.0f} s')
            for name in ('controller', 'recorder'):
                if self.processes[name].proc.poll() is not None:
                    raise DemoError(
                        f'{name} exited early with code {self.processes[name].proc.returncode}; '
                        f'see {self.processes[name].log_path}'
                    )
            progress = next(
                (line for line in reversed(arm_sim.lines) if line.startswith('progress')), ''
            )
            if show_progress and progress != last:
                print(f'\r{label}: {progress[9:]}', end='', flush=True)
                last = progress
            time.sleep(0.1)
        if show_progress:
            print()

    def wait_for(self, process: _Process, text: str, timeout: float) -> None:
        """Wait for a line containing ``text`` on the stdout of ``process``."""
        deadline = time.monotonic() + timeout
        while not any(text in line for line in process.lines):
            self.check_signals()
            if process.proc.poll() is not None:
                raise DemoError(
                    f'{process.name} exited with code {process.proc.returncode}; '
                    f'see {process.log_path}'
                )
            if time.monotonic() > deadline:
                raise DemoError(f'{process.name} did not start within {timeout:g} s')
            time.sleep(0.05)
