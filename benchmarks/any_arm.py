# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Issue 23, item 5: FT-TDE-OB with setup's and tune-mbar's M̄ against three baselines, live.

For each stand-in arm (``--arms``: the xArm 6 and the KUKA iiwa of pybullet_data), rate
(``--rates``, 500 and 1000 Hz), effort mode (``--efforts``: ``sent``, TDE on the last command;
``measured``, the driver reports the applied effort and TDE uses it) and run (``--runs``):

1. ``ftde setup`` (a subprocess) writes the controller file for the arm, the rate and the mode
   (``--measured-effort`` for ``measured``), with the drives' rotor inertia as ``--armature``
   (a datasheet's figure; the stand-in's friction it is not told);
2. ``driver_arm`` plays the arm: the URDF in PyBullet (gravity on), plus rotor inertia on
   every joint (at least the URDF's own diagonal inertia on the wrist joints), viscous and
   Coulomb friction that no controller's model has, on its own steady clock at the rate,
   SCHED_FIFO at the priority setup writes; a fresh driver for every law, from the same pose;
3. each law tracks ``q0 + 0.1 sin(2π 0.25 t)`` on every joint, after the file's 3 s start
   blend, for 1 s + 10 s; judged over the last 10 s:

   - ``setup``: FT-TDE-OB, the file as setup wrote it (M̄ from setup alone);
   - ``tuned``: FT-TDE-OB with the M̄ ``ftde tune-mbar --params FILE`` wrote into a copy;
   - ``tdc``: the project's classic TDC (``law: tdc``, its default gains kp 100, kd 20, TDE
     with setup's M̄; velocities as the driver reports them, accelerations from their
     differences over the measured period);
   - ``tdc100`` (only when asked for): the same with kp = ω², kd = 2ω, ω = 100 rad/s, the PD
     baseline's bandwidth;
   - ``fidc``: the project's FIDC (eq. 24, default gains) on the URDF's rigid-body model
     (``nominal_model: urdf``), which has neither the rotor inertia nor the friction;
   - ``pd_g``: PD + gravity compensation from the URDF, ``τ = G(q) + Kp (q_d − q) + Kd (q̇_d −
     q̇)`` with Kp = ω² M_ii(q0), Kd = 2ω M_ii(q0), ω = 100 rad/s, on the URDF's diagonal
     inertia, with the driver's velocities. The product has no such law: it is a node of this
     script (``--pd-node``, its own process at the same priority), not a registry law, because
     it is a yardstick, not something to run an arm with (no observer, no supervision beyond
     clipping to the limits and refusing a non-finite torque).

Measures per cell: max |e| per joint (q − q_d, mrad), the share of ticks with a torque at a
limit (any joint), chatter = RMS torque step per tick over the torque's range (worst joint;
tune-mbar calls > 0.15 chatter, its ``--chatter-ratio``), safe stops (the controller's log).
``--hogs N`` runs N CPU-bound processes beside everything. Run:

    .venv/bin/python benchmarks/any_arm.py [--arms xarm6 iiwa] [--rates 500 1000]
        [--efforts sent measured] [--laws setup tuned tdc fidc pd_g] [--runs 1] [--hogs 0]
        [--json FILE]

About 2.5 min per arm, rate and mode on an idle 2-core machine.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

#: pybullet_data's folder, located by its spec (importing it prints nothing, but is not needed)
DATA = Path(importlib.util.find_spec('pybullet_data').origin).parent
AMPLITUDE = 0.1  # rad
FREQUENCY = 0.25  # Hz
TRACK_S = 10.0  # s judged, after the start blend and 1 s
SETTLE_S = 1.0
PD_OMEGA = 100.0  # rad/s, the PD + gravity baseline's bandwidth on each joint
CHATTER = 0.15  # the step ratio tune-mbar calls chatter
LAWS = ('setup', 'tuned', 'tdc', 'tdc100', 'fidc', 'pd_g')


@dataclass(frozen=True)
class StandIn:
    """One stand-in arm: a URDF of pybullet_data and the drives its model lacks.

    Attributes:
        name: short name.
        urdf: the URDF file.
        q0: rad (n,), the pose it starts at and works around.
        rotor_inertia: kg m² (n,), reflected rotor inertia, on M's diagonal.
        viscous: N m s/rad (n,).
        coulomb: N m (n,).
    """

    name: str
    urdf: Path
    q0: Tuple[float, ...]
    rotor_inertia: Tuple[float, ...]
    viscous: Tuple[float, ...]
    coulomb: Tuple[float, ...]


#: the rotor inertia is at least the URDF's own M_ii(q0) on every joint (the wrists' is
#: 1e-4-1e-2 kg m²); friction as the issue's UR5-like stand-in: 0.5 N m s/rad, 2 N m dry on
#: the big joints, 0.5 on the wrist
ARMS: Dict[str, StandIn] = {
    'xarm6': StandIn(
        'xarm6',
        DATA / 'xarm' / 'xarm6_robot.urdf',
        (0.0, -0.5, -1.0, 0.0, 1.0, 0.0),
        (0.3, 0.3, 0.2, 0.2, 0.2, 0.2),
        (0.5,) * 6,
        (2.0, 2.0, 2.0, 0.5, 0.5, 0.5),
    ),
    'iiwa': StandIn(
        'iiwa',
        DATA / 'kuka_iiwa' / 'model.urdf',
        (0.0, 0.5, 0.0, -1.0, 0.0, 0.5, 0.0),
        (0.5, 0.5, 0.3, 0.3, 0.1, 0.05, 0.05),
        (0.5,) * 7,
        (2.0, 2.0, 2.0, 2.0, 0.5, 0.5, 0.5),
    ),
}


def _words(values: Sequence[float]) -> List[str]:
    return [f'{value:g}' for value in values]


def _doubles(values: Sequence[float]) -> str:
    return '[' + ', '.join(f'{float(v)!r}' for v in values) + ']'  # doubles, as ROS parses them


def ftde() -> str:
    """Return the ``ftde`` command of this venv."""
    return str(Path(sys.executable).parent / 'ftde')


def run_setup(arm: StandIn, rate: float, measured: bool, out: Path) -> subprocess.CompletedProcess:
    """``ftde setup`` for the arm, as a user runs it; the file goes to ``out``."""
    argv = [
        ftde(), 'setup', '--urdf', str(arm.urdf), '--q0', *_words(arm.q0),
        '--armature', *_words(arm.rotor_inertia), '--rate', f'{rate:g}', '--out', str(out),
    ]  # fmt: skip
    if measured:
        argv.append('--measured-effort')
    return subprocess.run(argv, capture_output=True, text=True, timeout=600)


def driver_parameters(
    arm: StandIn, joints: Sequence[str], rate: float, measured: bool, limits: Sequence[float],
    priority: int,
) -> List[str]:  # fmt: skip
    """driver_arm's ``name:=value`` items for the stand-in."""
    return [
        f'urdf:={arm.urdf}',
        'joints:=[' + ', '.join(joints) + ']',
        f'initial_positions:={_doubles(arm.q0)}',
        f'rotor_inertia:={_doubles(arm.rotor_inertia)}',
        f'viscous_friction:={_doubles(arm.viscous)}',
        f'coulomb_friction:={_doubles(arm.coulomb)}',
        'disturbance:=false',
        f'rate_hz:={rate}',
        'brake_until_command:=true',
        f'publish_effort:={str(measured).lower()}',
        f'thread_priority:={priority}',
        # above the controller's: its own limiter decides, the driver never rejects
        f'effort_limits:={_doubles([1.1 * x for x in limits])}',
    ]


def sine_parameters(arm: StandIn) -> List[str]:
    """Return the reference override: the sine about the setup pose q0, every state."""
    return [
        'state_decimation:=1',
        'reference.type:=sine',
        f'reference.amplitude:=[{AMPLITUDE}]',
        f'reference.frequency_hz:=[{FREQUENCY}]',
        f'reference.offset:={_doubles(arm.q0)}',
    ]


def law_parameters(law: str, arm: StandIn) -> List[str]:
    """Return what a baseline law changes in setup's file."""
    if law == 'tdc':
        return ['law:=tdc']
    if law == 'tdc100':  # the PD baseline's bandwidth, in acceleration: kp = w^2, kd = 2 w
        return ['law:=tdc', f'tdc.kp:=[{PD_OMEGA**2}]', f'tdc.kd:=[{2 * PD_OMEGA}]']
    if law == 'fidc':
        return ['law:=fidc', 'nominal_model:=urdf', f'urdf:={arm.urdf}']
    return []


@dataclass
class Measure:
    """One cell's figures over the judged window.

    Attributes:
        max_error: rad (n,), max |q − q_d| per joint.
        at_limit: share of ticks with some joint's torque at its limit.
        chatter: RMS torque step per tick over the torque's range, worst joint.
        ticks: how many were judged.
        span: s judged.
    """

    max_error: np.ndarray
    at_limit: float
    chatter: float
    ticks: int
    span: float


def measure(
    t: np.ndarray, error: np.ndarray, torque: np.ndarray, limits: np.ndarray, start: float
) -> Optional[Measure]:
    """Judge (N,), (N, n), (N, n) samples from ``start`` (s, the clock of ``t``) for TRACK_S s.

    Args:
        t: s, the sample's times.
        error: rad, q − q_d.
        torque: N m, what was sent.
        limits: N m (n,), the effort limits.
        start: the first time judged.

    Returns:
        the figures, or ``None`` if fewer than two samples fall in the window (the law
        stopped before it).
    """
    judged = (t >= start) & (t <= start + TRACK_S)
    if np.count_nonzero(judged) < 2:
        return None
    e, tau = np.abs(error[judged]), torque[judged]
    steps = np.diff(tau, axis=0)
    ranges = np.ptp(tau, axis=0)
    ratio = np.sqrt(np.mean(steps**2, axis=0)) / np.where(ranges > 0, ranges, np.inf)
    limited = np.any(np.abs(tau) >= limits * (1 - 1e-6), axis=1)
    return Measure(
        max_error=e.max(axis=0),
        at_limit=float(np.mean(limited)),
        chatter=float(np.max(ratio)),
        ticks=int(judged.sum()),
        span=float(t[judged][-1] - t[judged][0]),
    )


# -- the PD + gravity baseline, a node of its own ---------------------------------------------
def pd_node(argv: Sequence[str]) -> int:
    """Run the PD + gravity node until SIGINT/SIGTERM, then write its samples (``--out``, npz).

    It answers each JointState at once: τ = G(q) + Kp (q_d − q) + Kd (q̇_d − q̇), clipped to
    the effort limits, on ``/effort_controller/commands``; a torque that is not finite is
    never sent (zero instead, and it stops). q_d: the 0.1 rad 0.25 Hz sine about q0 blended
    in from the first measured pose over ``--blend`` s (the controller's BlendedReference).
    """
    parser = argparse.ArgumentParser(prog='any_arm.py --pd-node')
    parser.add_argument('--arm', required=True, choices=sorted(ARMS))
    parser.add_argument('--joints', nargs='+', required=True)
    parser.add_argument('--limits', nargs='+', type=float, required=True)
    parser.add_argument('--blend', type=float, required=True)
    parser.add_argument('--priority', type=int, default=0)
    parser.add_argument('--out', required=True)
    args = parser.parse_args(argv)
    if args.priority:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(args.priority))  # DDS inherits
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.signals import SignalHandlerOptions
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    from ftde_control.core.references import SineReference
    from ftde_control.core.supervision import BlendedReference
    from ftde_control.models import UrdfModel
    from ftde_msgs_py import topics
    from ftde_msgs_py.conversions import JointStateReader, time_to_seconds
    from ftde_msgs_py.qos import COMMAND_QOS, FEEDBACK_QOS

    arm = ARMS[args.arm]
    model = UrdfModel.from_urdf(arm.urdf, args.joints)
    n = model.n_joints
    diagonal = np.diag(model.mass_matrix(np.array(arm.q0)))
    kp, kd = PD_OMEGA**2 * diagonal, 2.0 * PD_OMEGA * diagonal
    limits = np.broadcast_to(np.array(args.limits, dtype=float), (n,))
    target = SineReference(n, AMPLITUDE, FREQUENCY, np.array(arm.q0))
    reader = JointStateReader(args.joints)
    rows: List[np.ndarray] = []
    start: List[float] = []
    reference: List[BlendedReference] = []
    stopped = [False]

    def stop(*_):
        stopped[0] = True

    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('pd_gravity')
    publisher = node.create_publisher(Float64MultiArray, topics.EFFORT_COMMANDS, COMMAND_QOS)

    def on_state(msg: JointState) -> None:
        q, dq = reader.positions(msg), reader.velocities(msg)
        t = time_to_seconds(msg.header.stamp)
        if not reference:
            start.append(t)
            reference.append(BlendedReference(target, q, args.blend))
        q_d, dq_d, _ = reference[0].sample(t - start[0])
        torque = model.gravity_vector(q) + kp * (q_d - q) + kd * (dq_d - dq)
        if not np.all(np.isfinite(torque)):
            torque = np.zeros(n)
            stopped[0] = True
        torque = np.clip(torque, -limits, limits)
        publisher.publish(Float64MultiArray(data=torque.tolist()))
        rows.append(np.concatenate([[t - start[0]], q - q_d, torque]))

    node.create_subscription(JointState, topics.JOINT_STATES, on_state, FEEDBACK_QOS)
    executor = EventsExecutor()
    executor.add_node(node)
    while not stopped[0]:
        executor.spin_once(timeout_sec=0.1)
    publisher.publish(Float64MultiArray(data=[0.0] * n))
    data = np.array(rows) if rows else np.zeros((0, 1 + 2 * n))
    np.savez(args.out, t=data[:, 0], error=data[:, 1 : 1 + n], torque=data[:, 1 + n :])
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


# -- one cell ---------------------------------------------------------------------------------
class Session:
    """The benchmark's ROS side on one claimed domain: a node that watches, its processes."""

    def __init__(self, folder: Path) -> None:
        import rclpy
        import rclpy.node
        from rclpy.context import Context
        from rclpy.experimental import EventsExecutor

        from ftde_msgs_py.domains import claim_domain_id

        self.folder = folder
        self.claim = claim_domain_id()
        self.context = Context()
        rclpy.init(context=self.context, domain_id=self.claim.domain_id)
        self.node = rclpy.node.Node('any_arm_bench', context=self.context)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.count = 0

    def close(self) -> None:
        import rclpy

        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.claim.release()

    def spin_until(self, condition, timeout: float, processes=()) -> bool:
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            for process in processes:
                process.check()
            self.executor.spin_once(timeout_sec=0.02)
        return True

    def log(self, name: str) -> Path:
        self.count += 1
        return self.folder / f'{self.count:03d}-{name}.log'

    def driver(self, parameters: Sequence[str]):
        """Start driver_arm; return it once its first joint state arrived."""
        from sensor_msgs.msg import JointState

        from ftde_control.processes import NodeProcess
        from ftde_msgs_py import topics
        from ftde_msgs_py.qos import FEEDBACK_QOS

        seen: List[int] = []
        subscription = self.node.create_subscription(
            JointState, topics.JOINT_STATES, lambda msg: seen.append(1), FEEDBACK_QOS
        )
        driver = NodeProcess(
            'ftde_sim', 'driver_arm', self.claim, self.log('driver'), list(parameters)
        )
        try:
            if not self.spin_until(lambda: seen, 90.0, [driver]):
                raise RuntimeError(f'no joint state: {driver.describe()}')
        except BaseException:
            driver.stop()
            raise
        finally:
            self.node.destroy_subscription(subscription)
        return driver


def tune(session: Session, params: Path, driver_args: Sequence[str], max_time: float) -> Dict:
    """``ftde tune-mbar --params params`` on a fresh stand-in; its exit, time and report."""
    driver = session.driver(driver_args)
    try:
        started = time.monotonic()
        tuner = subprocess.run(
            [ftde(), 'tune-mbar', '--params', str(params), '--max-time', f'{max_time:g}'],
            env={**os.environ, 'ROS_DOMAIN_ID': str(session.claim.domain_id)},
            capture_output=True,
            text=True,
            timeout=max_time + 240,
        )
        lines = [line for line in tuner.stdout.splitlines() if not line.startswith('[')]
        return {
            'exit': tuner.returncode,
            'tuning_s': round(time.monotonic() - started, 1),
            'report': lines + tuner.stderr.splitlines()[-3:],
        }
    finally:
        driver.stop()


def track_controller(
    session: Session, params: Path, overrides: Sequence[str], driver_args: Sequence[str],
    limits: np.ndarray, blend: float,
) -> Dict:  # fmt: skip
    """Run the controller of ``params`` (+ overrides) on a fresh stand-in; judge it."""
    from std_msgs.msg import Float64MultiArray

    from ftde_control.lifecycle_client import LifecycleClient
    from ftde_control.processes import NodeProcess
    from ftde_msgs_py import topics
    from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT
    from ftde_msgs_py.qos import CONTROLLER_STATE_QOS

    states: List = []
    subscription = session.node.create_subscription(
        Float64MultiArray, topics.CONTROLLER_STATE_RESOLVED, states.append, CONTROLLER_STATE_QOS
    )
    controller = NodeProcess(
        'ftde_control', 'controller', session.claim, session.log('controller'),
        list(overrides), ros_arguments=['--params-file', str(params)],
    )  # fmt: skip
    driver = None
    try:
        with LifecycleClient('controller', 120.0, session.claim.domain_id) as client:
            client.change_state('configure')
            driver = session.driver(driver_args)
            client.change_state('activate')

        def span() -> float:
            if not states:
                return 0.0
            first = CONTROLLER_STATE_LAYOUT.split(states[0])[0]
            return CONTROLLER_STATE_LAYOUT.split(states[-1])[0] - first

        done = session.spin_until(
            lambda: span() >= blend + SETTLE_S + TRACK_S or controller.poll() is not None,
            blend + SETTLE_S + TRACK_S + 120.0,
        )
    finally:
        controller.stop(timeout=30.0)
        if driver is not None:
            driver.stop()
        session.node.destroy_subscription(subscription)
    result: Dict = {'safe_stops': controller.log.count('safe stop'), 'complete': bool(done)}
    if states:
        rows = CONTROLLER_STATE_LAYOUT.rows(states)
        result['measure'] = measure(
            rows.t, rows.field('error'), rows.field('torque'), limits, rows.t[0] + blend + SETTLE_S
        )
    if not done or result['safe_stops']:
        result['log_tail'] = controller.tail(1500)
    return result


def track_pd(
    session: Session, arm: StandIn, joints: Sequence[str], driver_args: Sequence[str],
    limits: np.ndarray, blend: float, priority: int,
) -> Dict:  # fmt: skip
    """Run the PD + gravity node on a fresh stand-in; judge it as the controller."""
    from ftde_control.processes import NodeProcess

    out = session.folder / f'pd-{session.count}.npz'
    driver = session.driver(driver_args)
    pd = NodeProcess.command(
        [
            sys.executable, __file__, '--pd-node', '--arm', arm.name, '--joints', *joints,
            '--limits', *_words(limits), '--blend', f'{blend:g}', '--priority', str(priority),
            '--out', str(out),
        ],
        session.claim, session.log('pd_g'), name='pd_g',
    )  # fmt: skip
    try:
        time.sleep(blend + SETTLE_S + TRACK_S + 8.0)  # its start, then the sine (the stamps say)
    finally:
        pd.stop(timeout=30.0)
        driver.stop()
    data = np.load(out)
    t = data['t']
    result: Dict = {'safe_stops': 0, 'complete': bool(t.size and t[-1] >= blend + 1 + TRACK_S)}
    if t.size:
        result['measure'] = measure(t, data['error'], data['torque'], limits, blend + SETTLE_S)
    return result


def one_arm_rate_mode(
    session: Session, arm: StandIn, rate: float, measured: bool, laws: Sequence[str],
    tune_time: float,
) -> List[Dict]:  # fmt: skip
    """Run setup, then every law of ``laws`` on a fresh stand-in each; a dict per law."""
    from ftde_control.parameters import read_parameter_file

    mode = 'measured' if measured else 'sent'
    base = {'arm': arm.name, 'rate_hz': rate, 'effort': mode}
    params = session.folder / f'{arm.name}_{rate:g}_{mode}.yaml'
    started = time.monotonic()
    setup = run_setup(arm, rate, measured, params)
    setup_s = round(time.monotonic() - started, 1)
    summary = [line for line in setup.stdout.splitlines() if not line.startswith(('[', 'b3'))]
    print(f'setup ({setup_s} s, exit {setup.returncode}): ' + ' | '.join(summary[-3:]), flush=True)
    if setup.returncode not in (0, 1) or not params.exists():
        return [
            {**base, 'law': law, 'error': 'setup failed: ' + setup.stderr[-500:]} for law in laws
        ]
    values = read_parameter_file(params, 'controller')
    joints = values['joints']
    n = len(joints)
    limits = np.broadcast_to(np.array(values['effort_limits'], dtype=float), (n,)).copy()
    priority = int(values['thread_priority'])
    blend = float(values['start_blend_time'])
    driver_args = driver_parameters(arm, joints, rate, measured, limits, priority)
    results = []
    tuned = None
    if 'tuned' in laws:
        tuned = params.with_name(params.stem + '_tuned.yaml')
        shutil.copy(params, tuned)
        outcome = tune(session, tuned, driver_args, tune_time)
        print('\n'.join(outcome['report'][-(n + 6) :]), flush=True)
        if outcome['exit'] != 0:
            results.append({**base, 'law': 'tuned', 'error': f'tune-mbar exit {outcome["exit"]}'})
            tuned = None
    for law in laws:
        cell = {**base, 'law': law, 'setup_exit': setup.returncode, 'setup_s': setup_s}
        if law == 'tuned' and tuned is None:
            continue
        try:
            if law == 'pd_g':
                result = track_pd(session, arm, joints, driver_args, limits, blend, priority)
            else:
                file = tuned if law == 'tuned' else params
                assert file is not None
                overrides = sine_parameters(arm) + law_parameters(law, arm)
                result = track_controller(session, file, overrides, driver_args, limits, blend)
        except RuntimeError as error:  # a process that did not start or died (ProcessError)
            cell['error'] = f'not run: {str(error).splitlines()[0][:200]}'
            print(json.dumps(cell), flush=True)
            results.append(cell)
            continue
        if law == 'tuned':
            assert tuned is not None
            cell['inertia_bar_diag_ratio'] = np.round(
                np.diag(np.reshape(read_parameter_file(tuned, 'controller')['inertia_bar'], (n, n)))
                / np.diag(np.reshape(values['inertia_bar'], (n, n))),
                3,
            ).tolist()
        found = result.pop('measure', None)
        cell.update(result)
        if found is not None:
            cell.update(
                max_error_mrad=np.round(1e3 * found.max_error, 4).tolist(),
                worst_mrad=round(1e3 * float(found.max_error.max()), 4),
                at_limit_percent=round(100 * found.at_limit, 3),
                chatter=round(found.chatter, 4),
                judged_s=round(found.span, 2),
            )
        print(json.dumps({k: v for k, v in cell.items() if k != 'log_tail'}), flush=True)
        results.append(cell)
    return results


def hogs(count: int) -> List[subprocess.Popen]:
    """``count`` CPU-bound processes at normal priority."""
    return [
        subprocess.Popen([sys.executable, '-c', 'while True: pass'], start_new_session=True)
        for _ in range(count)
    ]


def table(results: Sequence[Dict]) -> str:
    """Return the results as a markdown table."""
    lines = [
        '| arm | rate | effort | law | max \\|e\\| per joint (mrad) | worst | at limit | '
        'chatter | safe stops |',
        '|---|---|---|---|---|---|---|---|---|',
    ]
    for r in results:
        if 'worst_mrad' in r:
            joints = ' / '.join(f'{e:.2g}' if e < 10 else f'{e:.0f}' for e in r['max_error_mrad'])
            if not r.get('complete', True):  # the law stopped, or the states came too late
                joints += f' (over {r["judged_s"]:.1f} s only)'
            figures = (
                f'{joints} | {r["worst_mrad"]:.3g} | {r["at_limit_percent"]:.2f} % | '
                f'{r["chatter"]:.3f} | {r["safe_stops"]}'
            )
        else:
            figures = f'{r.get("error", "no samples")} | | | | {r.get("safe_stops", "")}'
        lines.append(
            f'| {r["arm"]} | {r["rate_hz"]:g} Hz | {r["effort"]} | {r["law"]} | {figures} |'
        )
    return '\n'.join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ['--pd-node']:
        return pd_node(argv[1:])
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--arms', nargs='+', choices=sorted(ARMS), default=['xarm6', 'iiwa'])
    parser.add_argument('--rates', type=float, nargs='+', default=[500.0, 1000.0])
    parser.add_argument(
        '--efforts', nargs='+', choices=('sent', 'measured'), default=['sent', 'measured']
    )
    parser.add_argument(
        '--laws', nargs='+', choices=LAWS, default=[law for law in LAWS if law != 'tdc100']
    )
    parser.add_argument('--runs', type=int, default=1)
    parser.add_argument('--hogs', type=int, default=0, help='CPU-bound processes beside')
    parser.add_argument('--tune-time', type=float, default=60.0, help="tune-mbar's --max-time")
    parser.add_argument('--json', help='write the results here')
    parser.add_argument('--keep', help='keep the files and logs in this folder')
    parser.add_argument(
        '--report', nargs='+', metavar='JSON', help='print the table of earlier --json files only'
    )
    args = parser.parse_args(argv)
    if args.report:
        print(table([cell for name in args.report for cell in json.loads(Path(name).read_text())]))
        return 0
    results: List[Dict] = []
    beside = hogs(args.hogs)
    started = time.monotonic()
    try:
        with TemporaryDirectory() as temporary:
            folder = Path(args.keep or temporary)
            folder.mkdir(parents=True, exist_ok=True)
            session = Session(folder)
            try:
                for run in range(args.runs):
                    for arm in args.arms:
                        for rate in args.rates:
                            for effort in args.efforts:
                                cells = one_arm_rate_mode(
                                    session, ARMS[arm], rate, effort == 'measured', args.laws,
                                    args.tune_time,
                                )  # fmt: skip
                                for cell in cells:
                                    cell['run'] = run
                                results += cells
                                if args.json:
                                    Path(args.json).write_text(json.dumps(results, indent=2))
            finally:
                session.close()
    finally:
        for hog in beside:
            hog.kill()
            hog.wait()
    print(table(results))
    print(
        f'{len(results)} cells in {time.monotonic() - started:.0f} s, {args.hogs} hogs, load '
        f'{os.getloadavg()[0]:.1f}; chatter above {CHATTER} would be chatter'
    )
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
