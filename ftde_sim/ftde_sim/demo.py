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
import importlib.util
import json
import shutil
import signal
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np
import yaml

from ftde_control.processes import NodeProcess, pick_domain_id, stop_all
from ftde_control.realtime import LOOP_PRIORITY
from ftde_msgs_py import topics
from ftde_msgs_py.domains import DomainClaim, DomainClaimError, claim_domain_id

from .progress import ACK_TIMEOUT_S, FINISHED, PROGRESS

#: M̄ per backend. The PyBullet arm's M(q) is not eq. (23)'s (link 2's inertia J2 also enters
#: m11 and m12), and the paper arm's default M̄ violates (A5) on it (‖I − M⁻¹M̄‖ = 2.2): this full
#: M̄ gives 0.27 over the workspace (ftde_sim/test/test_pybullet_arm.py checks both numbers).
INERTIA_BAR = {'analytic': [7.5, 0.0, 0.0, 6.5], 'pybullet': [12.0, 5.5, 5.5, 5.5]}


#: seconds the nodes get to exit after SIGINT when the demo is stopped, before SIGKILL
STOP_TIMEOUT_S = 5.0
#: seconds a node gets to exit after SIGINT at the end of a run, before SIGKILL
NODE_STOP_TIMEOUT_S = 10.0
#: the same for the recorder, which stops last: beside make test-under-load's load one that
#: had closed its bag (metadata.yaml written) had not exited 10 s after SIGINT, once in 118
#: demos; where it was held up after that is not known (its log ended before the close then;
#: it now says "recorder closed" once the bag is closed)
RECORDER_STOP_TIMEOUT_S = 30.0
#: s without a joint state after which the controller stops, in lockstep. The loop waits for
#: its slowest subscriber: beside make test-under-load's load a recorder held it up for more
#: than 2 s, twice in 54 demos (the controller stopped safely, and the bag missed its ~/state
#: from there: "the bag misses samples"). A dead arm is still found, 10 s later.
LOCKSTEP_FEEDBACK_TIMEOUT_S = 10.0

#: the URDF arms' task: q_d = q0 + a sin(pi t + i pi/4) per joint i (0-based), a = 0.3 rad where
#: the joint's range allows it (:func:`urdf_arm`), reached from the measured pose over the
#: controller's start blend
URDF_AMPLITUDE_RAD = 0.3
URDF_FREQUENCY_HZ = 0.5
URDF_START_BLEND_S = 0.5
#: gravity of a URDF arm, m/s², in its (z-up) root frame
URDF_GRAVITY = (0.0, 0.0, -9.81)
#: the window of a URDF arm's settled figures (max |e|, share of samples at a torque limit), s
SETTLED_FROM_S = 0.5
#: margin passed to :func:`ftde_control.analysis.mbar.propose_mbar`
MBAR_MARGIN = 0.1
#: configurations :func:`_proposed_mbar` samples for the proposal
MBAR_SAMPLES = 200


def pybullet_data_urdf(relative: str) -> Path:
    """Return a URDF of the ``pybullet_data`` package (located, not imported; it may not exist).

    Raises:
        DemoError: ``pybullet_data`` is not installed.
    """
    spec = importlib.util.find_spec('pybullet_data')
    if spec is None or spec.origin is None:
        raise DemoError('pybullet_data (of the pybullet distribution) is not installed')
    return Path(spec.origin).parent / relative


#: ``ftde demo --robot NAME``: URDFs of pybullet_data, by name
ROBOTS = {'iiwa': 'kuka_iiwa/model.urdf'}


@dataclass(frozen=True)
class UrdfArm:
    """A URDF arm's demo: the file, the joints and what the nodes are given for them.

    Attributes:
        name: for titles and messages (``iiwa``, or the file's name).
        urdf: the file.
        joints: the actuated joints, in command order.
        initial_positions: q0, rad (within the URDF's limits, the sine's range too).
        amplitude: the sine's amplitude per joint, rad.
        phase: the sine's phase per joint, rad.
        effort_limits: the URDF's ``<limit effort>`` per joint, N m.
        inertia_bar: M-bar, n*n values, row-major.
        mbar_source: where M-bar came from (``propose_mbar`` or ``M(q0)``).
    """

    name: str
    urdf: Path
    joints: Tuple[str, ...]
    initial_positions: Tuple[float, ...]
    amplitude: Tuple[float, ...]
    phase: Tuple[float, ...]
    effort_limits: Tuple[float, ...]
    inertia_bar: Tuple[float, ...]
    mbar_source: str


def _proposed_mbar(
    model: Any, q0: np.ndarray, half_width: Optional[float] = None
) -> Tuple[np.ndarray, str]:
    """Return M-bar (n, n) for ``model`` and where it came from.

    :func:`ftde_control.analysis.mbar.propose_mbar` over configurations sampled in the box
    ``q0 ± half_width`` (the region the task moves in; ``None``, the whole joint range) if that
    module is importable, else the full M(q0): a constant M-bar = M(q0) made FT-TDE-OB converge
    on the iiwa at 1 kHz (0.13 s, <= 3.5e-5 rad), where a diagonal one diverged
    (docs/design.md).
    """
    try:
        # another change adds the module: until then mypy finds none (hence the ignore)
        from ftde_control.analysis.mbar import (  # type: ignore[import-untyped,unused-ignore]
            propose_mbar,
            sample_configurations,
        )
    except ImportError:
        return np.asarray(model.mass_matrix(q0), dtype=float), 'M(q0)'
    if half_width is None:
        samples = sample_configurations(model, MBAR_SAMPLES, 0)
    else:
        samples = sample_configurations(
            model, MBAR_SAMPLES, 0, center=q0, half_width=float(half_width)
        )
    proposal = propose_mbar(model, samples, MBAR_MARGIN)
    m_bar = np.asarray(getattr(proposal, 'inertia_bar', proposal), dtype=float)
    n = model.n_joints
    if m_bar.shape != (n, n) or not np.all(np.isfinite(m_bar)):
        raise DemoError(f'propose_mbar gave no finite {n}x{n} M-bar: {m_bar!r}')
    return m_bar, 'propose_mbar'


def urdf_arm(urdf: Path, joints: Optional[Sequence[str]] = None, name: str = '') -> UrdfArm:
    """Build the demo of a URDF arm: ``joints`` (default its revolute ones) under gravity.

    The URDF's other movable joints (a gripper's, one left out of ``joints``) are held where
    they start (:class:`~ftde_sim.plants.PybulletArm`).

    q0 is 0 clipped into each joint's range less the sine's amplitude and a margin; the
    amplitude is :data:`URDF_AMPLITUDE_RAD`, or a fifth of a joint's range where that is less.

    Raises:
        DemoError: the file is missing or unreadable, a joint is not the URDF's, or a joint
            has no effort limit.
    """
    from ftde_control.models import UrdfModel, UrdfModelError

    if joints is None:  # an arm's joints: the revolute ones (a gripper's prismatic are held)
        kinds = _joint_types(urdf) if Path(urdf).is_file() else {}
        joints = [j for j, kind in kinds.items() if kind in ('revolute', 'continuous')] or None
    try:
        model = UrdfModel.from_urdf(urdf, joints, gravity=URDF_GRAVITY)
    except UrdfModelError as error:
        raise DemoError(str(error)) from None
    lower, upper = (np.asarray(limit, dtype=float) for limit in model.position_limits)
    span = upper - lower
    amplitude = np.minimum(URDF_AMPLITUDE_RAD, 0.2 * span)
    margin = np.minimum(0.1, 0.1 * span)
    low, high = lower + amplitude + margin, upper - amplitude - margin
    q0 = np.where(low <= high, np.clip(0.0, low, high), 0.5 * (lower + upper))
    effort = np.asarray(model.effort_limits, dtype=float)
    bad = [j for j, limit in zip(model.joint_names, effort) if not np.isfinite(limit) or limit <= 0]
    if bad:
        raise DemoError(f'{urdf}: joints {bad} have no <limit effort> (N m); the demo needs one')
    m_bar, source = _proposed_mbar(model, q0, float(np.max(amplitude + margin)))
    n = model.n_joints
    return UrdfArm(
        name=name or urdf.name,
        urdf=Path(urdf).resolve(),  # the nodes may not share the caller's directory
        joints=tuple(model.joint_names),
        initial_positions=tuple(float(v) for v in q0),
        amplitude=tuple(float(v) for v in amplitude),
        phase=tuple(float(i * np.pi / 4.0) for i in range(n)),
        effort_limits=tuple(float(v) for v in effort),
        inertia_bar=tuple(float(v) for v in m_bar.reshape(-1)),
        mbar_source=source,
    )


def _joint_types(urdf: Path) -> Dict[str, str]:
    """Map each top-level ``<joint>`` of the URDF to its ``type`` (not a transmission's)."""
    import xml.etree.ElementTree as ElementTree

    try:
        root = ElementTree.parse(urdf).getroot()
    except ElementTree.ParseError as error:
        raise DemoError(f'{urdf} is not XML: {error}') from None
    return {j.get('name', ''): j.get('type', '') for j in root.findall('joint')}


def robot_arm(robot: str, joints: Optional[Sequence[str]] = None) -> UrdfArm:
    """Return the demo of a named arm of :data:`ROBOTS` (a URDF of pybullet_data)."""
    if robot not in ROBOTS:
        raise DemoError(f'unknown robot {robot!r}; known: {", ".join(sorted(ROBOTS))}')
    return urdf_arm(pybullet_data_urdf(ROBOTS[robot]), joints, name=robot)


def settled_figures(record: Any, effort_limits: Sequence[float], start: float) -> Dict[str, Any]:
    """Return a run's settled figures: max |e| and the share of samples at a torque limit.

    Per joint max |e| for t >= ``start`` (s after the first sample), and the share of those
    samples with any joint's torque at its limit (within 1e-9 relative).
    """
    window = record.t - record.t[0] >= start - 1e-9
    if not np.any(window):
        return {'from_s': start, 'max_abs_error_rad': None, 'at_torque_limit_fraction': None}
    limits = np.asarray(effort_limits, dtype=float)
    at_limit = np.any(np.abs(record.torque[window]) >= limits * (1.0 - 1e-9), axis=1)
    return {
        'from_s': start,
        'max_abs_error_rad': np.abs(record.error[window]).max(axis=0).tolist(),
        'at_torque_limit_fraction': float(np.mean(at_limit)),
    }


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


def write_params(
    out: Path,
    backend: str,
    law: str,
    duration: float,
    mode: str,
    bag: Path,
    arm: Optional[UrdfArm] = None,
) -> Path:
    """Write the parameter file all three nodes read (kept next to the bag: a record of the run).

    With ``arm``, the nodes run that URDF arm (PyBullet) under gravity instead of the paper's.
    """
    params = _paper_params(backend, law, duration, mode, bag)
    if arm is not None:
        _use_urdf_arm(params, arm)
    path = out / 'params.yaml'
    path.write_text(yaml.safe_dump(params, sort_keys=False))
    return path


def _use_urdf_arm(params: Dict[str, Any], arm: UrdfArm) -> None:
    """Turn the paper's parameters into those of ``arm`` (the rest, lockstep and all, stays)."""
    n = len(arm.joints)
    params['arm_sim']['ros__parameters'].update(
        {
            'urdf': str(arm.urdf),
            'joints': list(arm.joints),
            'initial_positions': list(arm.initial_positions),
            'gravity': list(URDF_GRAVITY),
            # the paper's tau_d = 0.5 dq^2 + 0.2 q + 0.1 N m is sized for its arm (inertias of
            # kg m^2): on the iiwa's wrist (about 0.01 kg m^2) its dq^2 runs away and FT-TDE-OB
            # diverged within 0.4 s; without it the unknown dynamics are gravity, Coriolis and the
            # error of a constant M-bar
            'disturbance': False,
            # arm_sim ignores a command beyond one limit for all joints; the controller clips
            # each joint to its own, which are all at most this
            'effort_limit': max(arm.effort_limits),
        }
    )
    controller = params['controller']['ros__parameters']
    controller.update(
        {
            'joints': list(arm.joints),
            'inertia_bar': list(arm.inertia_bar),
            'effort_limits': list(arm.effort_limits),
            'allow_unlimited_effort': False,
            'start_blend_time': URDF_START_BLEND_S,
            'reference': {
                'type': 'sine',
                'amplitude': list(arm.amplitude),
                'frequency_hz': [URDF_FREQUENCY_HZ] * n,
                'offset': list(arm.initial_positions),
                'phase': list(arm.phase),
            },
        }
    )


def _paper_params(backend: str, law: str, duration: float, mode: str, bag: Path) -> Dict[str, Any]:
    """Return the parameters of the paper's two-link task, per node."""
    params: Dict[str, Any] = {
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
        # feedback loss: the steady-clock feedback timeout is LOCKSTEP_FEEDBACK_TIMEOUT_S there
        'controller': {
            'ros__parameters': {
                'law': law,
                'feedback_timeout': LOCKSTEP_FEEDBACK_TIMEOUT_S if mode == 'lockstep' else 0.1,
                'rate_hz': 1000.0,
                'inertia_bar': INERTIA_BAR[backend],
                'use_measured_effort': True,
                'allow_unlimited_effort': True,
                'start_blend_time': 0.0,
                'reference': {'type': 'sine'},
                'state_decimation': 1,  # the bag's analysis reads every command's state
                'use_sim_time': True,
            }
        },
        'recorder': {'ros__parameters': {'output': str(bag), 'use_sim_time': True}},
    }
    if mode == 'realtime':  # two loops on their own clocks: both at SCHED_FIFO, as a driver's
        for node in ('arm_sim', 'controller'):
            params[node]['ros__parameters']['thread_priority'] = LOOP_PRIORITY
    return params


def run_demo(
    out: Path,
    backend: str = 'pybullet',
    law: str = 'ft_tde_ob',
    duration: float = 5.0,
    mode: str = 'lockstep',
    domain_id: Optional[int] = None,
    show_progress: bool = True,
    arm: Optional[UrdfArm] = None,
) -> dict:
    """Run the three nodes, analyse the bag; returns a summary with metrics and exit codes.

    With ``arm`` (:func:`urdf_arm`, :func:`robot_arm`) the arm is that URDF in PyBullet under
    gravity (``backend`` must be pybullet), and the summary also holds ``arm`` (its joints,
    limits, M-bar) and ``settled`` (:func:`settled_figures` from :data:`SETTLED_FROM_S`).

    Raises:
        DemoInterrupted: SIGINT or SIGTERM arrived while the nodes ran (they are reaped).
        DemoError: a node failed to start or exited early, or the run took too long.
    """
    from ftde_control.analysis.bags import load_run
    from ftde_control.analysis.metrics import compute_metrics
    from ftde_control.analysis.plots import overview_figure, plt
    from ftde_control.core.errors import ParameterError
    from ftde_msgs_py.bag import BagFormatError

    if arm is not None and backend != 'pybullet':
        raise DemoError(f'a URDF arm runs on the pybullet backend, not {backend}')
    out.mkdir(parents=True, exist_ok=True)
    bag = out / 'bag'
    if bag.exists():
        shutil.rmtree(bag)
    params = write_params(out, backend, law, duration, mode, bag, arm)
    started = time.monotonic()
    with _stop_signals() as signals:
        with _claim_domain(domain_id) as claim:  # held until the nodes are reaped
            domain = claim.domain_id
            nodes = _Nodes(out, params, domain, signals)
            nodes.check_signals()
            arm_label = backend if arm is None else arm.name
            codes = nodes.run(
                f'[domain {domain}] {arm_label}/{law}/{mode}', duration, show_progress
            )
    if arm is None:
        m_bar = np.array(INERTIA_BAR[backend]).reshape(2, 2)
    else:
        m_bar = np.array(arm.inertia_bar).reshape(len(arm.joints), len(arm.joints))
    try:
        record = load_run(bag, m_bar, law=law)
    except (BagFormatError, ParameterError) as error:  # no or too few samples: a node failed
        failed = {name: code for name, code in codes.items() if code != 0}
        logs = ', '.join(str(out / f'{name}.log') for name in failed) or 'the node logs'
        raise DemoError(f'no run to analyse in {bag} ({error}); exit codes {codes}, see {logs}')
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
    if arm is not None:
        summary['arm'] = {
            'name': arm.name,
            'urdf': str(arm.urdf),
            'joints': list(arm.joints),
            'initial_positions_rad': list(arm.initial_positions),
            'amplitude_rad': list(arm.amplitude),
            'effort_limits_nm': list(arm.effort_limits),
            'inertia_bar': list(arm.inertia_bar),
            'inertia_bar_source': arm.mbar_source,
        }
        summary['recorded_joints'] = list(record.joint_names)
        summary['settled'] = settled_figures(record, arm.effort_limits, SETTLED_FROM_S)
    (out / 'metrics.json').write_text(json.dumps(summary, indent=2) + '\n')
    arm_name = f'{backend} arm' if arm is None else f'{arm.name} ({len(arm.joints)} joints)'
    title = f'ftde demo: {arm_name}, {law}, {mode}, {duration:g} s, from the bag {bag}'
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
        self.domain = domain
        self.args = ['--params-file', str(params)]
        self.signals = signals
        self.processes: Dict[str, NodeProcess] = {}

    def check_signals(self) -> None:
        if self.signals:
            raise DemoInterrupted(self.signals[0])

    def start(self, package: str, name: str) -> NodeProcess:
        """Start a node: stdout to its log and kept (progress lines), stderr to the log."""
        process = self.processes[name] = NodeProcess(
            package,
            name,
            self.domain,
            self.out / f'{name}.log',
            ros_arguments=self.args,
            keep_lines=True,
        )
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
            arm_sim = self.start('ftde_sim', 'arm_sim')
            self.watch(arm_sim, label, duration, show_progress)
            # the simulation has ended: the controller goes first, so that it does not report
            # the arm's silence as a feedback loss; the arm, waiting for the recorder to take
            # its last states, exits by itself
            codes['controller'] = self.processes['controller'].stop(timeout=NODE_STOP_TIMEOUT_S)
            try:  # it exits by itself, or is stopped below
                arm_sim.wait(ACK_TIMEOUT_S + STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                pass
        except DemoInterrupted:
            if show_progress:
                print()
            stop_all(list(self.processes.values()), STOP_TIMEOUT_S)
            raise
        finally:
            for name in ('arm_sim', 'controller', 'recorder'):  # the recorder last: it takes all
                if name in self.processes:
                    codes[name] = self.processes[name].stop(
                        timeout=RECORDER_STOP_TIMEOUT_S
                        if name == 'recorder'
                        else NODE_STOP_TIMEOUT_S
                    )
        self.check_signals()  # one that came while the nodes were stopping
        return codes

    def watch(self, arm_sim: NodeProcess, label: str, duration: float, show_progress: bool) -> None:
        """Wait for ``arm_sim`` to end its simulation (or exit), showing its progress.

        Raises:
            DemoError: another node exited, or the simulation took too long.
        """
        started = time.monotonic()
        deadline = started + 120.0 + 60.0 * duration
        last = ''
        while arm_sim.proc.poll() is None and not any(
            line.startswith(FINISHED) for line in arm_sim.lines
        ):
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
                (line for line in reversed(arm_sim.lines) if line.startswith(PROGRESS)), ''
            )
            if show_progress and progress != last:
                print(f'\r{label}: {progress[len(PROGRESS) + 1 :]}', end='', flush=True)
                last = progress
            time.sleep(0.1)
        if show_progress:
            print()

    def wait_for(self, process: NodeProcess, text: str, timeout: float) -> None:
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
