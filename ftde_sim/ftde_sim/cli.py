# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The simulator's subcommands of ``ftde``: ``ftde reproduce`` and ``ftde demo``.

``ftde_control``'s command line finds them through the ``ftde.commands`` entry points this
package declares, so a controller installed without the simulator has no PyBullet or numba to
import and says which package these commands need.
"""

from __future__ import annotations

import argparse
import gc
import sys
from pathlib import Path

from ftde_control.core.laws import LAW_PARAMETERS


def freeze_loaded_objects() -> None:
    """Exempt every object alive now (mostly imported modules) from cyclic garbage collection.

    With numpy, numba and matplotlib loaded a process holds ~10^5 objects, and each full
    collection re-traverses all of them (≈50 ms, as long as a whole simulated run of 5 s).
    Right after the imports they are modules, classes and functions that live as long as the
    process anyway, so freezing them loses nothing collectable.
    """
    gc.freeze()


def _reproduce(args: argparse.Namespace) -> int:
    from ftde_control.analysis.metrics import metrics_table

    from .reproduce import load_law_parameters, reproduce

    if args.duration < 5.0:
        print(
            "ftde reproduce: --duration must be at least 5 s (the paper's run), "
            f'got {args.duration}',
            file=sys.stderr,
        )
        return 2
    if not args.no_figures:
        from ftde_control.analysis import plots  # noqa: F401  (loaded before freezing, see freeze_loaded_objects)
    freeze_loaded_objects()
    law_parameters = load_law_parameters(Path(args.params)) if args.params else None
    metrics, speed = reproduce(
        Path(args.out),
        args.duration,
        args.rate,
        figures=not args.no_figures,
        law_parameters=law_parameters,
    )
    print(f'Paper Section 4, two-link arm, {args.duration:g} s at {args.rate:g} Hz')
    print(metrics_table(metrics))
    print(
        'simulation speed: '
        + ', '.join(f'{law} {1.0 / s:.0f}x real time' for law, s in speed.items())
    )
    print(
        f'wrote {Path(args.out) / "metrics.json"}'
        + ('' if args.no_figures else ' and fig1..fig8.png, overview.png')
    )
    return 0


def _demo(args: argparse.Namespace) -> int:
    from ftde_control.analysis.metrics import metrics_table
    from ftde_control.processes import ProcessError

    from .demo import DemoError, DemoInterrupted, run_demo

    try:
        summary = run_demo(
            Path(args.out),
            args.backend,
            args.controller,
            args.duration,
            args.mode,
            domain_id=args.domain_id,
        )
    except DemoInterrupted as error:
        print(f'ftde demo: {error}', file=sys.stderr)
        return error.exit_code
    except (DemoError, ProcessError) as error:
        print(f'ftde demo: {error}', file=sys.stderr)
        return 1
    print(
        f'{args.backend} arm, {args.controller}, {args.mode}, {args.duration:g} s simulated in '
        f'{summary["wall_s"]:.1f} s over DDS (domain {summary["ros_domain_id"]}), '
        f'{summary["samples"]} samples'
    )
    print(metrics_table({args.controller: summary['metrics']}))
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


def add_reproduce(commands: argparse._SubParsersAction) -> None:
    """Register ``ftde reproduce``: the paper's Section 4 without ROS."""
    reproduce = commands.add_parser(
        'reproduce',
        help="the paper's two-link comparison: figures and metrics.json",
        description="The paper's Section 4: FT-TDE, FT-TDE-OB and FIDC on the Table 1 arm.",
    )
    reproduce.add_argument('--out', required=True, help='output folder (created if missing)')
    reproduce.add_argument(
        '--duration', type=float, default=5.0, help='simulated seconds (>= 5, default 5)'
    )
    reproduce.add_argument(
        '--rate', type=float, default=1000.0, help='controller rate in Hz (default 1000)'
    )
    reproduce.add_argument('--no-figures', action='store_true', help='write metrics.json only')
    reproduce.add_argument(
        '--params', help='YAML of per-law parameter overrides (see config/paper_section4.yaml)'
    )
    reproduce.set_defaults(handler=_reproduce)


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
        choices=sorted(LAW_PARAMETERS),
        default='ft_tde_ob',
        help='control law (default ft_tde_ob: positions only)',
    )
    demo.add_argument('--duration', type=float, default=5.0, help='simulated seconds (default 5)')
    demo.add_argument(
        '--mode',
        choices=('lockstep', 'realtime'),
        default='lockstep',
        help='lockstep: the arm steps on each command (reproducible); realtime: on the wall clock',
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
