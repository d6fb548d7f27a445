# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The ``ftde`` command line: ``ftde reproduce --out DIR`` and ``ftde demo``."""

from __future__ import annotations

import argparse
import gc
import sys
from pathlib import Path
from typing import Optional, Sequence

from ftde_msgs_py.conversions import ConversionError

from .core.errors import FtdeError


def freeze_loaded_objects() -> None:
    """Exempt every object alive now (mostly imported modules) from cyclic garbage collection.

    With numpy, numba and matplotlib loaded a process holds ~10^5 objects, and each full
    collection re-traverses all of them (≈50 ms, as long as a whole simulated run of 5 s).
    Right after the imports they are modules, classes and functions that live as long as the
    process anyway, so freezing them loses nothing collectable.
    """
    gc.freeze()


def _reproduce(args: argparse.Namespace) -> int:
    from .analysis.reproduce import load_law_parameters, metrics_table, reproduce

    if args.duration < 5.0:
        print(
            f"ftde reproduce: --duration must be at least 5 s (the paper's run), got {args.duration}",
            file=sys.stderr,
        )
        return 2
    if not args.no_figures:
        from .analysis import plots  # noqa: F401  (loaded before freezing, see freeze_loaded_objects)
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
    from .analysis.reproduce import metrics_table
    from .demo import DemoError, run_demo

    try:
        summary = run_demo(Path(args.out), args.backend, args.controller, args.duration, args.mode)
    except DemoError as error:
        print(f'ftde demo: {error}', file=sys.stderr)
        return 1
    print(
        f'{args.backend} arm, {args.controller}, {args.mode}, {args.duration:g} s simulated in '
        f'{summary["wall_s"]:.1f} s over DDS (domain {summary["ros_domain_id"]}), {summary["samples"]} samples'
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


def _analyze(args: argparse.Namespace) -> int:
    import json

    from .analysis.bags import load_run
    from .analysis.metrics import compute_metrics
    from .analysis.plots import error_figure, overview_figure, plt, torque_figure
    from .analysis.reproduce import metrics_table
    from .config import build_config, controller_parameters, inertia_bar_parameter
    from .core.params import PAPER_TWO_LINK_INERTIA_BAR

    record = load_run(Path(args.bag), law=args.law)
    n = record.q.shape[1]
    inertia_bar = None
    if args.params:
        inertia_bar = build_config(controller_parameters(Path(args.params))).law_kwargs.get(
            'inertia_bar'
        )
        if inertia_bar is None and n == 2:
            inertia_bar = PAPER_TWO_LINK_INERTIA_BAR
    elif args.inertia_bar:
        inertia_bar = inertia_bar_parameter(args.inertia_bar, n)
    if inertia_bar is not None:
        record = load_run(Path(args.bag), inertia_bar, law=args.law)
    metrics = compute_metrics(record)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / 'metrics.json').write_text(json.dumps(metrics, indent=2) + '\n')
    for make, stem in ((error_figure, 'error'), (torque_figure, 'torque')):
        for joint in range(record.q.shape[1]):
            figure = make([record], joint, f'{stem} of joint {joint + 1} ({args.bag})')
            figure.savefig(out / f'{stem}_joint{joint + 1}.png', dpi=110)
            plt.close(figure)
    figure = overview_figure([record])
    figure.savefig(out / 'overview.png', dpi=110)
    plt.close(figure)
    print(f'{args.bag}: {record.t.size} samples, {record.t[-1] - record.t[0]:.3f} s')
    print(metrics_table({args.law: metrics}))
    missing = [name for name, value in metrics.items() if value is None]
    if missing:
        print('unavailable in this bag: ' + ', '.join(missing))
    print(f'wrote {out}/metrics.json and figures')
    return 0


def _rerun(args: argparse.Namespace) -> int:
    import json

    import numpy as np

    from .analysis.plots import plt
    from .analysis.rerun import rerun

    result = rerun(Path(args.bag), Path(args.params) if args.params else None)
    record, recomputed = result['record'], result['recomputed']
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    n = record.q.shape[1]
    figure, axes = plt.subplots(n, 1, figsize=(8, 3 * n), constrained_layout=True, squeeze=False)
    elapsed = record.t - record.t[0]
    for joint in range(n):
        axes[joint, 0].plot(elapsed, record.torque[:, joint], label='recorded', linewidth=0.8)
        axes[joint, 0].plot(
            elapsed,
            recomputed[:, joint],
            label=f'recomputed ({result["law"]})',
            linewidth=0.8,
            linestyle='--',
        )
        axes[joint, 0].set(xlabel='t (s)', ylabel=f'τ{joint + 1} (N·m)', title=f'joint {joint + 1}')
        axes[joint, 0].legend(fontsize=8)
        axes[joint, 0].grid(True, alpha=0.3)
    figure.savefig(out / 'rerun.png', dpi=110)
    plt.close(figure)
    difference = np.abs(recomputed - record.torque)
    summary = {
        'law': result['law'],
        'samples': int(record.t.size),
        'max_abs_difference_nm': difference.max(axis=0).tolist(),
        'rms_difference_nm': np.sqrt(np.mean(difference**2, axis=0)).tolist(),
    }
    (out / 'rerun.json').write_text(json.dumps(summary, indent=2) + '\n')
    print(
        f'{record.t.size} samples re-run with {result["law"]}: max |recomputed - recorded| = '
        + ' / '.join(f'{v:.4g}' for v in summary['max_abs_difference_nm'])
        + ' N·m'
    )
    print(f'wrote {out}/rerun.png and rerun.json')
    return 0


def _bag_recover(args: argparse.Namespace) -> int:
    from ftde_msgs_py.bag import recover

    out, count = recover(Path(args.path), Path(args.out) if args.out else None)
    print(f'recovered {count} messages into {out}')
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='ftde', description='Robust finite-time TDE control (Zhang & Zhang 2020).'
    )
    commands = parser.add_subparsers(dest='command', required=True)
    reproduce = commands.add_parser(
        'reproduce', help="the paper's two-link comparison: figures and metrics.json"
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
    demo = commands.add_parser(
        'demo', help='simulated arm, controller and recorder as ROS 2 processes, then metrics'
    )
    demo.add_argument('--out', default='out/demo', help='output folder (default out/demo)')
    demo.add_argument('--backend', choices=('pybullet', 'analytic'), default='pybullet')
    demo.add_argument(
        '--controller', choices=('ft_tde_ob', 'ft_tde', 'fidc', 'tdc'), default='ft_tde_ob'
    )
    demo.add_argument('--duration', type=float, default=5.0, help='simulated seconds (default 5)')
    demo.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    demo.set_defaults(handler=_demo)
    analyze = commands.add_parser('analyze', help='metrics and figures of a recorded run')
    analyze.add_argument('bag', help='bag folder or .mcap file')
    analyze.add_argument('--out', default='out/analyze', help='output folder (default out/analyze)')
    analyze.add_argument(
        '--params', help='controller parameter file: its M-bar defines w for the L2 metric'
    )
    analyze.add_argument(
        '--inertia-bar', nargs='+', type=float, help='M-bar (n diagonal or n*n values) instead'
    )
    analyze.add_argument('--law', default='recorded', help='label of the run in tables and figures')
    analyze.set_defaults(handler=_analyze)
    rerun = commands.add_parser(
        'rerun', help='recompute the torques of a bag with other controller parameters'
    )
    rerun.add_argument('bag', help='bag folder or .mcap file')
    rerun.add_argument(
        '--params', help='controller parameter file (like config/controller.yaml); none: defaults'
    )
    rerun.add_argument('--out', default='out/rerun', help='output folder (default out/rerun)')
    rerun.set_defaults(handler=_rerun)
    bag = commands.add_parser('bag', help='bag tools')
    bag_commands = bag.add_subparsers(dest='bag_command', required=True)
    recover = bag_commands.add_parser(
        'recover', help='rewrite a damaged bag (e.g. after SIGKILL) as a clean one'
    )
    recover.add_argument('path', help='the damaged bag folder or .mcap file')
    recover.add_argument('--out', help='the clean bag folder (default: PATH_recovered)')
    recover.set_defaults(handler=_bag_recover)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except (FtdeError, ConversionError) as error:
        print(f'ftde {args.command}: {error}', file=sys.stderr)
        return 2
    except OSError as error:
        print(f'ftde {args.command}: {error}', file=sys.stderr)
        return 1


if __name__ == '__main__':
    sys.exit(main())
