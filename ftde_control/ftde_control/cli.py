"""The ``ftde`` command line: ``ftde reproduce --out DIR`` and ``ftde demo``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Optional, Sequence

from .core.errors import FtdeError


def _reproduce(args: argparse.Namespace) -> int:
    from .analysis.reproduce import load_law_parameters, metrics_table, reproduce

    if args.duration < 5.0:
        print(f'ftde reproduce: --duration must be at least 5 s (the paper\'s run), got {args.duration}',
              file=sys.stderr)
        return 2
    law_parameters = load_law_parameters(Path(args.params)) if args.params else None
    metrics, speed = reproduce(Path(args.out), args.duration, args.rate, figures=not args.no_figures,
                               law_parameters=law_parameters)
    print(f'Paper Section 4, two-link arm, {args.duration:g} s at {args.rate:g} Hz')
    print(metrics_table(metrics))
    print('simulation speed: ' + ', '.join(f'{law} {1.0 / s:.0f}x real time' for law, s in speed.items()))
    print(f'wrote {Path(args.out) / "metrics.json"}' + ('' if args.no_figures else ' and fig1..fig8.png, overview.png'))
    return 0


def _demo(args: argparse.Namespace) -> int:
    from .analysis.reproduce import metrics_table
    from .demo import DemoError, run_demo

    try:
        summary = run_demo(Path(args.out), args.backend, args.controller, args.duration, args.mode)
    except DemoError as error:
        print(f'ftde demo: {error}', file=sys.stderr)
        return 1
    print(f'{args.backend} arm, {args.controller}, {args.mode}, {args.duration:g} s simulated in '
          f'{summary["wall_s"]:.1f} s over DDS (domain {summary["ros_domain_id"]}), {summary["samples"]} samples')
    print(metrics_table({args.controller: summary['metrics']}))
    print(f'wrote {args.out}/bag, metrics.json, overview.png, params.yaml and the node logs')
    failed = {name: code for name, code in summary['exit_codes'].items() if code != 0}
    if failed:
        print(f'ftde demo: nodes exited with errors: {failed}', file=sys.stderr)
        return 1
    if summary['metrics']['response_time_s'] is None:
        print('ftde demo: tracking did not converge (|e| > 0.01 rad at the end)', file=sys.stderr)
        return 1
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='ftde', description='Robust finite-time TDE control (Zhang & Zhang 2020).')
    commands = parser.add_subparsers(dest='command', required=True)
    reproduce = commands.add_parser('reproduce', help="the paper's two-link comparison: figures and metrics.json")
    reproduce.add_argument('--out', required=True, help='output folder (created if missing)')
    reproduce.add_argument('--duration', type=float, default=5.0, help='simulated seconds (>= 5, default 5)')
    reproduce.add_argument('--rate', type=float, default=1000.0, help='controller rate in Hz (default 1000)')
    reproduce.add_argument('--no-figures', action='store_true', help='write metrics.json only')
    reproduce.add_argument('--params', help='YAML of per-law parameter overrides (see config/paper_section4.yaml)')
    reproduce.set_defaults(handler=_reproduce)
    demo = commands.add_parser('demo', help='simulated arm, controller and recorder as ROS 2 processes, then metrics')
    demo.add_argument('--out', default='out/demo', help='output folder (default out/demo)')
    demo.add_argument('--backend', choices=('pybullet', 'analytic'), default='pybullet')
    demo.add_argument('--controller', choices=('ft_tde_ob', 'ft_tde', 'fidc', 'tdc'), default='ft_tde_ob')
    demo.add_argument('--duration', type=float, default=5.0, help='simulated seconds (default 5)')
    demo.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    demo.set_defaults(handler=_demo)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except FtdeError as error:
        print(f'ftde {args.command}: {error}', file=sys.stderr)
        return 2
    except OSError as error:
        print(f'ftde {args.command}: {error}', file=sys.stderr)
        return 1


if __name__ == '__main__':
    sys.exit(main())
