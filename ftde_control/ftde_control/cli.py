# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The ``ftde`` command line: bag tools here, simulator commands from the simulator package.

``analyze``, ``rerun``, ``lifecycle`` and ``bag recover`` need only this package. Packages add
subcommands through the ``ftde.commands`` entry-point group (each entry a ``register(subparsers)``
callable): ``ftde_sim`` adds ``reproduce`` and ``demo``. Without it those two still parse and
say which package to install.
"""

from __future__ import annotations

import argparse
import math
import sys
from importlib.metadata import entry_points
from pathlib import Path
from typing import Optional, Sequence

from ftde_msgs_py import topics
from ftde_msgs_py.bag import BagError
from ftde_msgs_py.conversions import ConversionError

from .core.errors import FtdeError, ParameterError


def finite_positive_float(text: str) -> float:
    """Parse a duration (s), a rate (Hz) or a timeout (s) option: a finite number > 0.

    The argparse ``type`` of every such option of every ``ftde`` command, the simulator's too
    (``ftde_sim.cli``), so that ``inf``, ``nan``, zero and negatives are one usage error
    (``ftde CMD: error: argument --duration: ...``, exit 2) before anything runs; ``inf`` ended
    in an ``OverflowError`` when a run's sample count was computed.

    Raises:
        argparse.ArgumentTypeError: ``text`` is not such a number; argparse reports it.
    """
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f'must be a finite number > 0, got {text!r}')
    return value


def _analyze(args: argparse.Namespace) -> int:
    import json

    from .analysis.bags import load_run
    from .analysis.metrics import (
        compute_metrics,
        ft_hinf_gains,
        metrics_table,
        unavailable_reasons,
    )
    from .analysis.plots import label, write_run_figures
    from .config import build_config, controller_parameters, inertia_bar_parameter
    from .core.params import PAPER_TWO_LINK_INERTIA_BAR

    bag_topics = dict(
        state_topic=args.state_topic,
        joint_states_topic=args.joint_states_topic,
        ground_truth_topic=args.ground_truth_topic,
    )
    record = load_run(Path(args.bag), **bag_topics)
    n = record.q.shape[1]
    inertia_bar = None
    config = None
    if args.params:
        config = build_config(controller_parameters(Path(args.params)))
        if len(config.joints) != n:
            raise ParameterError(f'{args.params} has {len(config.joints)} joints, the bag {n}')
        inertia_bar = None if config.tde is None else config.tde.inertia_bar
        if inertia_bar is None and n == 2:  # a law without M-bar (fidc): the paper arm's
            inertia_bar = PAPER_TWO_LINK_INERTIA_BAR
    elif args.inertia_bar:
        inertia_bar = inertia_bar_parameter(args.inertia_bar, n)
    law = args.law or (config.law if config is not None else 'recorded')
    if inertia_bar is not None:
        record = load_run(Path(args.bag), inertia_bar, law=law, **bag_topics)
    record.law = law
    # z and V of the L2 ratio are the law's: γ, λ1, λ2, L0, L1, ξ of the file (else the paper's)
    gains = ft_hinf_gains(config.law, config.gains) if config is not None else None
    metrics = compute_metrics(record, gains)
    if config is not None and gains is None:
        metrics['dissipation_ratio'] = None  # (19) bounds the FT-H∞ laws only, not fidc or tdc
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / 'metrics.json').write_text(json.dumps(metrics, indent=2) + '\n')
    title = f'{args.bag}: ' + ('recorded run' if law == 'recorded' else label(law))
    title += f', parameters {args.params}' if args.params else ''
    figures = write_run_figures(record, out, title)
    print(f'{args.bag}: {record.t.size} samples, {record.t[-1] - record.t[0]:.3f} s')
    print(metrics_table({law: metrics}))
    reasons = unavailable_reasons(record, metrics)
    if config is not None and gains is None:
        reasons['dissipation_ratio'] = f'eq. (19) bounds ft_tde and ft_tde_ob, not {config.law}'
    elif 'dissipation_ratio' in reasons and inertia_bar is None and record.w_hat is not None:
        reasons['dissipation_ratio'] += '; give M-bar with --params FILE or --inertia-bar'
    if reasons:
        print(
            'unavailable in this bag: '
            + '; '.join(f'{name} ({reason})' for name, reason in reasons.items())
        )
    print(f'wrote {out}/metrics.json, ' + ', '.join(path.name for path in figures))
    return 0


def _rerun(args: argparse.Namespace) -> int:
    import json

    import numpy as np

    from .analysis.plots import label, plt, rerun_figure
    from .analysis.rerun import rerun

    result = rerun(
        Path(args.bag),
        Path(args.params) if args.params else None,
        state_topic=args.state_topic,
        joint_states_topic=args.joint_states_topic,
    )
    record, recomputed = result['record'], result['recomputed']
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    parameters = args.params or 'the default parameters'
    title = f'{args.bag}: recorded torque, and {label(result["law"])} with {parameters}'
    figure = rerun_figure(record, recomputed, result['law'], title)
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


def _lifecycle(args: argparse.Namespace) -> int:
    from .lifecycle_client import run

    return run(args.node, args.transition, args.timeout)


def _bag_recover(args: argparse.Namespace) -> int:
    from ftde_msgs_py.bag import recover

    out, count = recover(Path(args.path), Path(args.out) if args.out else None)
    print(f'recovered {count} messages into {out}')
    return 0


def _add_topic_options(parser: argparse.ArgumentParser, ground_truth: bool) -> None:
    """--state-topic, --joint-states-topic (and --ground-truth-topic): where a bag has them."""
    options = [
        ('--state-topic', topics.CONTROLLER_STATE_RESOLVED, "the controller's state"),
        ('--joint-states-topic', topics.JOINT_STATES, 'the joint states'),
    ]
    if ground_truth:
        options.append(
            ('--ground-truth-topic', topics.GROUND_TRUTH_RESOLVED, "the simulator's ground truth")
        )
    for option, default, what in options:
        parser.add_argument(
            option,
            default=default,
            metavar='TOPIC',
            help=f'topic of {what} in the bag, for a remapped or namespaced run '
            f'(default {default})',
        )


#: subcommands that a simulator package provides, and the package that provides them
SIMULATOR_COMMANDS = {
    'reproduce': "the paper's two-link comparison (needs ftde_sim)",
    'demo': 'simulated arm, controller and recorder over ROS 2 (needs ftde_sim)',
    'check-mbar': 'M-bar for a URDF arm, verified in a PyBullet closed loop (needs ftde_sim)',
    'setup': 'a complete controller parameter file for a URDF arm, M-bar checked (needs ftde_sim)',
    'bench': 'speed figures side by side: core, nodes, latency, loops, recorder (needs ftde_sim)',
}
ENTRY_POINT_GROUP = 'ftde.commands'
#: the end of ``ftde --help``; each command's ``--help`` lists its options
EXAMPLES = """\
examples:
  ftde demo --out out/demo
  ftde reproduce --out out/reproduce
  ftde analyze bags/paper_pybullet_1s --params bags/paper_pybullet_1s.params.yaml --out out/analyze
  ftde setup --urdf arm.urdf --q0 0 -1 1 -1.2 -1.5 0 --out arm.yaml
  ftde lifecycle controller status
"""


def _needs_simulator(args: argparse.Namespace) -> int:
    print(
        f'ftde {args.command}: this command needs the simulator package ftde_sim, which is not '
        'installed; build it with `colcon build --packages-select ftde_sim` (a full ROS 2 '
        'install) or `pip install ./ftde_sim` next to ftde_control',
        file=sys.stderr,
    )
    return 2


def _add_simulator_commands(commands: argparse._SubParsersAction) -> None:
    """Subcommands registered by other packages; placeholders for missing simulator ones."""
    registered = set()
    for entry in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        entry.load()(commands)
        registered.add(entry.name)
    for name, text in SIMULATOR_COMMANDS.items():
        if name not in registered:
            placeholder = commands.add_parser(name, help=text, add_help=False)
            placeholder.set_defaults(handler=_needs_simulator)  # whatever its options (main)


def build_parser() -> argparse.ArgumentParser:
    """Build the ``ftde`` argument parser, with the subcommands other packages register."""
    parser = argparse.ArgumentParser(
        prog='ftde',
        description='Robust finite-time TDE control (Zhang & Zhang 2020).',
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,  # the examples' lines as written
    )
    commands = parser.add_subparsers(dest='command', required=True)
    _add_simulator_commands(commands)
    analyze = commands.add_parser('analyze', help='metrics and figures of a recorded run')
    analyze.add_argument('bag', help='bag folder or .mcap file')
    analyze.add_argument('--out', default='out/analyze', help='output folder (default out/analyze)')
    nominal = analyze.add_mutually_exclusive_group()
    nominal.add_argument(
        '--params',
        help='controller parameter file of the run: its M-bar defines w, and its law and gains '
        'z and V, for the L2 ratio',
    )
    nominal.add_argument(
        '--inertia-bar',
        nargs='+',
        type=float,
        help="M-bar (n diagonal or n*n values) instead, with the paper's FT gains",
    )
    analyze.add_argument(
        '--law',
        help="label of the run in tables and figures (default: the --params file's law, else "
        "'recorded')",
    )
    _add_topic_options(analyze, ground_truth=True)
    analyze.set_defaults(handler=_analyze)
    rerun = commands.add_parser(
        'rerun', help='recompute the torques of a bag with other controller parameters'
    )
    rerun.add_argument('bag', help='bag folder or .mcap file')
    rerun.add_argument(
        '--params', help='controller parameter file (like config/controller.yaml); none: defaults'
    )
    rerun.add_argument('--out', default='out/rerun', help='output folder (default out/rerun)')
    _add_topic_options(rerun, ground_truth=False)
    rerun.set_defaults(handler=_rerun)
    from .lifecycle_client import COMMANDS

    lifecycle = commands.add_parser(
        'lifecycle',
        help='drive a lifecycle node (the controller) through its states, as `ros2 lifecycle`',
    )
    lifecycle.add_argument('node', help='the node name, e.g. controller or /arm/controller')
    lifecycle.add_argument('transition', choices=COMMANDS, help='a transition, or status')
    lifecycle.add_argument(
        '--timeout',
        type=finite_positive_float,
        default=5.0,
        help='s to wait for the node (default 5)',
    )
    lifecycle.set_defaults(handler=_lifecycle)
    from .tuning.command import add_tune_mbar

    add_tune_mbar(commands)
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
    """Run ``ftde`` with ``argv`` (default: the command line); returns the exit code."""
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown and args.handler is not _needs_simulator:
        parser.error(f'unrecognized arguments: {" ".join(unknown)}')
    try:
        return args.handler(args)
    except (FtdeError, ConversionError) as error:
        print(f'ftde {args.command}: {error}', file=sys.stderr)
        return 2
    except (BagError, OSError) as error:  # a bag that cannot be read or written, any I/O failure
        print(f'ftde {args.command}: {error}', file=sys.stderr)
        return 1


if __name__ == '__main__':
    sys.exit(main())
