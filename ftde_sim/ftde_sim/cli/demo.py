# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde demo``: the simulated arm, controller and recorder as ROS 2 processes.

The run is :mod:`ftde_sim.demo`'s; this module parses the options and prints the summary.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ftde_control.cli import finite_positive_float
from ftde_control.core import LAWS


def _print_urdf_summary(summary: dict) -> None:
    """Print a URDF arm's metrics per joint and its settled figures (``--robot``, ``--urdf``)."""
    arm, settled, metrics = summary['arm'], summary['settled'], summary['metrics']
    start = settled['from_s']

    def fmt(values, index, spec='.3g'):
        return 'n/a' if values is None else format(values[index], spec)

    width = max(len('joint'), *(len(name) for name in arm['joints']))
    header = (
        f'{"joint":<{width}} {f"max |e|, t>={start:g}s (rad)":>24} {"RMS e, t>=1s (rad)":>19} '
        f'{"peak |tau| (N m)":>17} {"limit (N m)":>12}'
    )
    print(header)
    print('-' * len(header))
    for index, name in enumerate(arm['joints']):
        print(
            f'{name:<{width}} {fmt(settled["max_abs_error_rad"], index):>24} '
            f'{fmt(metrics["rms_error_rad"], index):>19} '
            f'{fmt(metrics["peak_torque_nm"], index, ".4g"):>17} '
            f'{arm["effort_limits_nm"][index]:>12.4g}'
        )
    response = metrics['response_time_s']
    within = 'never' if response is None else f'from t = {response:.3f} s'
    print(f'|e| <= 0.01 rad on every joint {within}; M-bar: {arm["inertia_bar_source"]}')
    if settled['max_abs_error_rad'] is None:
        print(f'no samples for t >= {start:g} s')
        return
    print(
        f'for t >= {start:g} s: max |e| {max(settled["max_abs_error_rad"]):.3g} rad over all '
        f'joints, {100.0 * settled["at_torque_limit_fraction"]:.2f} % of samples at a torque limit'
    )


def _demo(args: argparse.Namespace) -> int:
    from ftde_control.analysis.metrics import metrics_table
    from ftde_control.processes import ProcessError

    from ..demo import DemoError, DemoInterrupted, robot_arm, run_demo, urdf_arm

    try:
        arm = None
        if args.robot is not None:
            arm = robot_arm(args.robot, args.joints)
        elif args.urdf is not None:
            arm = urdf_arm(Path(args.urdf), args.joints)
        elif args.joints is not None:
            raise DemoError('--joints selects joints of a --robot or --urdf arm')
        summary = run_demo(
            Path(args.out),
            args.backend,
            args.controller,
            args.duration,
            args.mode,
            domain_id=args.domain_id,
            arm=arm,
        )
    except DemoInterrupted as error:
        print(f'ftde demo: {error}', file=sys.stderr)
        return error.exit_code
    except (DemoError, ProcessError) as error:
        print(f'ftde demo: {error}', file=sys.stderr)
        return 1
    arm_label = f'{args.backend} arm' if arm is None else f'{arm.name}, {len(arm.joints)} joints'
    print(
        f'{arm_label}, {args.controller}, {args.mode}, {args.duration:g} s simulated in '
        f'{summary["wall_s"]:.1f} s over DDS (domain {summary["ros_domain_id"]}), '
        f'{summary["samples"]} samples'
    )
    if arm is None:
        print(metrics_table({args.controller: summary['metrics']}))
    else:
        _print_urdf_summary(summary)
    print(f'wrote {args.out}/bag, metrics.json, overview.png, params.yaml and the node logs')
    if not summary['recording_complete']:
        print(
            'ftde demo: the bag misses samples (in lockstep it must hold every step from t = 0)',
            file=sys.stderr,
        )
        return 1
    failed = {name: code for name, code in summary['exit_codes'].items() if code != 0}
    if failed:
        print(f'ftde demo: nodes exited with errors: {failed}', file=sys.stderr)
        return 1
    if summary['metrics']['response_time_s'] is None:
        print('ftde demo: tracking did not converge (|e| > 0.01 rad at the end)', file=sys.stderr)
        return 1
    return 0


def add_demo(commands: argparse._SubParsersAction) -> None:
    """Register ``ftde demo``: simulated arm, controller and recorder as ROS 2 processes."""
    demo = commands.add_parser(
        'demo',
        help='simulated arm, controller and recorder as ROS 2 processes, then metrics',
        description='Run arm_sim, controller and recorder over DDS on a free ROS domain, then '
        'compute the metrics and figures from the bag alone. Exits non-zero if a node failed, '
        'the bag misses samples or tracking did not converge.',
    )
    demo.add_argument(
        '--out', default='out/demo', help='output folder: bag, metrics, figures, logs (out/demo)'
    )
    demo.add_argument(
        '--backend',
        choices=('pybullet', 'analytic'),
        default='pybullet',
        help='simulated arm: the Table 1 arm in PyBullet, or the exact eq. (23) model',
    )
    demo.add_argument(
        '--controller',
        choices=sorted(LAWS),
        default='ft_tde_ob',
        help='control law (default ft_tde_ob: positions only)',
    )
    demo.add_argument(
        '--duration',
        type=finite_positive_float,
        default=5.0,
        help='simulated seconds (default 5)',
    )
    demo.add_argument(
        '--mode',
        choices=('lockstep', 'realtime'),
        default='lockstep',
        help='lockstep: the arm steps on each command (reproducible); realtime: on the wall clock',
    )
    arm = demo.add_mutually_exclusive_group()
    arm.add_argument(
        '--robot',
        choices=('iiwa',),
        help="a URDF arm of pybullet_data under gravity instead of the paper's arm: iiwa, the "
        'KUKA LBR iiwa (7 joints)',
    )
    arm.add_argument(
        '--urdf',
        metavar='FILE',
        help="any fixed-base URDF arm under gravity (-9.81 z) instead of the paper's arm, in "
        'PyBullet, with the effort limits of its <limit effort>',
    )
    demo.add_argument(
        '--joints',
        nargs='+',
        metavar='JOINT',
        help='the joints of --robot or --urdf to control, in command order (default: every '
        "revolute joint, in the URDF's order); the URDF's other movable joints are held",
    )
    demo.add_argument(
        '--domain-id',
        type=int,
        choices=range(0, 233),
        metavar='ID',
        help='ROS_DOMAIN_ID to run on (0..232; default: one in 1..101 that no other ftde run has '
        'claimed and where no node is seen)',
    )
    demo.set_defaults(handler=_demo)
