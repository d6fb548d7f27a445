# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde tune-mbar`` on the driver-like stand-in at each rate, then the tracking of its M̄.

For each rate (``--rates``, 500 and 1000 Hz) and run (``--runs``): driver_arm (the paper's arm
with rotor inertia [2, 1] kg m², viscous friction 0.5 N m s/rad, Coulomb friction [2, 0.5] N m,
at the rate, SCHED_FIFO 50) and tune-mbar with the template's controller file (the stand-in's
joints, 250 N m limits, M̄ = diag(7.5, 6.5), the rigid arm's, command_delay one period,
``--measured-effort`` or not); then the ``controller`` with the file tune-mbar wrote, on a
0.1 rad 0.25 Hz sine about the pose, for ``--track`` s after its start blend and 1 s: the max
|e| per joint, the share of ticks at a limit, the safe stops. The same as
``test/test_tune_mbar.py``, as figures. Run:
``.venv/bin/python benchmarks/tune_mbar_rates.py [--rates 500 1000] [--runs 2] [--json FILE]``
(about 80 s per run).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from tempfile import TemporaryDirectory

import numpy as np
import rclpy
import rclpy.node
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.parameters import (
    node_schema,
    read_parameter_file,
    render_parameter_file,
    split_header,
)
from ftde_control.processes import NodeProcess
from ftde_control.realtime import LOOP_PRIORITY
from ftde_msgs_py import topics
from ftde_msgs_py.conversions import JointStateReader
from ftde_msgs_py.domains import claim_domain_id
from ftde_msgs_py.layouts import CONTROLLER_STATE_LAYOUT
from ftde_msgs_py.qos import CONTROLLER_STATE_QOS, FEEDBACK_QOS

REPO = Path(__file__).resolve().parents[1]
TEMPLATE = REPO / 'config' / 'controller_ros2_control.yaml'
JOINTS = ['shoulder', 'elbow']
LIMIT = 250.0


def parameter_file(path: Path, rate: float, measured_effort: bool) -> None:
    header, _ = split_header(TEMPLATE.read_text())
    values = read_parameter_file(TEMPLATE, 'controller')
    values.update(
        {
            'joints': JOINTS,
            'rate_hz': rate,
            'thread_priority': LOOP_PRIORITY,
            'effort_limits': [LIMIT],
            'position_limits.lower': [-3.0],
            'position_limits.upper': [3.0],
            'feedback_timeout': 0.25,
            'start_blend_time': 2.0,
            'change_blend_time': 0.5,
            'use_measured_effort': measured_effort,
            'command_delay': 1.0 / rate,
            'inertia_bar': [7.5, 6.5],
        }
    )
    path.write_text(render_parameter_file(node_schema('controller'), values, header))


def arm(rate: float, measured_effort: bool):
    return [
        'backend:=analytic',
        f'joints:=[{", ".join(JOINTS)}]',
        f'rate_hz:={rate}',
        'effort_limits:=[300.0]',
        'rotor_inertia:=[2.0, 1.0]',
        'viscous_friction:=[0.5]',
        'coulomb_friction:=[2.0, 0.5]',
        'brake_until_command:=true',
        f'publish_effort:={str(measured_effort).lower()}',
        f'thread_priority:={LOOP_PRIORITY}',
    ]


def spin_until(executor, condition, timeout):
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.02)
    return condition()


def one_run(rate: float, measured_effort: bool, track: float, folder: Path) -> dict:
    claim = claim_domain_id()
    context = Context()
    rclpy.init(context=context, domain_id=claim.domain_id)
    node = rclpy.node.Node('tune_rates', context=context)
    executor = EventsExecutor(context=context)
    executor.add_node(node)
    processes = []
    try:
        params = folder / f'arm_{rate:g}.yaml'
        parameter_file(params, rate, measured_effort)
        driver = NodeProcess(
            'ftde_sim', 'driver_arm', claim, folder / 'driver.log', arm(rate, measured_effort)
        )
        processes.append(driver)
        pose = []
        reader = JointStateReader(JOINTS)
        sub = node.create_subscription(
            JointState,
            topics.JOINT_STATES,
            lambda m: pose.append(reader.positions(m)),
            FEEDBACK_QOS,
        )
        assert spin_until(executor, lambda: pose, 60.0), driver.describe()
        node.destroy_subscription(sub)
        started = time.monotonic()
        tuner = subprocess.run(
            [sys.executable, '-m', 'ftde_control.cli', 'tune-mbar', '--params', str(params)],
            env={**os.environ, 'ROS_DOMAIN_ID': str(claim.domain_id)},
            capture_output=True,
            text=True,
            timeout=240,
        )
        tuning_s = time.monotonic() - started
        report = [line for line in tuner.stdout.splitlines() if not line.startswith('[')]
        print('\n'.join(report + tuner.stderr.splitlines()[-1:]))
        result = {
            'rate_hz': rate,
            'measured_effort': measured_effort,
            'exit': tuner.returncode,
            'tuning_s': round(tuning_s, 1),
        }
        if tuner.returncode != 0:
            return result
        found = read_parameter_file(params, 'controller')['inertia_bar']
        result['inertia_bar'] = found
        result['scale'] = [found[0] / 7.5, found[1] / 6.5]
        pose.clear()
        sub = node.create_subscription(
            JointState,
            topics.JOINT_STATES,
            lambda m: pose.append(reader.positions(m)),
            FEEDBACK_QOS,
        )
        assert spin_until(executor, lambda: pose, 30.0)
        node.destroy_subscription(sub)
        states = []
        node.create_subscription(
            Float64MultiArray,
            topics.CONTROLLER_STATE_RESOLVED,
            states.append,
            CONTROLLER_STATE_QOS,
        )
        offset = ', '.join(f'{q:.4f}' for q in pose[-1])
        controller = NodeProcess(
            'ftde_control',
            'controller',
            claim,
            folder / 'controller.log',
            [
                'autostart:=true',
                'state_decimation:=1',
                'reference.type:=sine',
                'reference.amplitude:=[0.1]',
                'reference.frequency_hz:=[0.25]',
                f'reference.offset:=[{offset}]',
            ],
            ros_arguments=['--params-file', str(params)],
        )
        processes.append(controller)

        def enough():
            if not states:
                return False
            span = CONTROLLER_STATE_LAYOUT.split(states[-1])[0]
            return span - CONTROLLER_STATE_LAYOUT.split(states[0])[0] >= 3.0 + track

        spin_until(executor, enough, 120.0)
        controller.stop()
        rows = CONTROLLER_STATE_LAYOUT.rows(states)
        judged = rows.t >= rows.t[0] + 3.0
        error = np.abs(rows.field('error', JOINTS)[judged])
        torque = rows.field('torque', JOINTS)[judged]
        result.update(
            max_error_mrad=(1e3 * error.max(axis=0)).round(4).tolist(),
            at_limit_percent=round(100 * float(np.mean(np.abs(torque) >= LIMIT * (1 - 1e-6))), 3),
            safe_stops=controller.log.count('safe stop'),
            tracked_s=round(float(rows.t[judged][-1] - rows.t[judged][0]), 1),
        )
        return result
    finally:
        for process in reversed(processes):
            process.stop()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        claim.release()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--rates', type=float, nargs='+', default=[500.0, 1000.0])
    parser.add_argument('--runs', type=int, default=2)
    parser.add_argument('--track', type=float, default=10.0, help='s of the sine judged')
    parser.add_argument('--last-command', action='store_true', help='TDE without measured effort')
    parser.add_argument('--json', help='write the results here')
    args = parser.parse_args()
    results = []
    with TemporaryDirectory() as folder:
        for rate in args.rates:
            for _ in range(args.runs):
                result = one_run(rate, not args.last_command, args.track, Path(folder))
                print(json.dumps(result))
                results.append(result)
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
