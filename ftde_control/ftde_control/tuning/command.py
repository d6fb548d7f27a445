# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The ``ftde tune-mbar`` subcommand: its options, and the call of :func:`.live.run`."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ftde_msgs_py import topics

from .search import SearchSettings

HELP = 'find M-bar on the arm: raise it until the torque chatters, back off, write the file'
DESCRIPTION = """\
Tune TDE's M-bar (inertia_bar) on a live arm, with the controller of the parameter file run
in this process at its rate_hz, on the usual topics (remap them after --ros-args). It holds
the measured pose with a conservative M-bar (--start times the file's), adds a small sine
(--amplitude, --frequency) within a position envelope (--envelope) and the file's effort
limits, and raises M-bar by --ratio a step, per joint (or by one common scale), until the
torque chatters (its RMS step per tick over its range above --chatter-ratio or growing more
than --chatter-growth times in a step, or more than --limit-share of the ticks at a limit)
or the RMS error stops improving by --min-improvement; each joint keeps --margin times the
scale where it stopped, checked for one more window. Any safe stop of the controller aborts
(zero torque, file untouched). It writes inertia_bar into the file (the old one kept as
FILE.bak) unless --dry-run.
exit status: 0 done, 1 aborted (a fault, a signal, chatter at the start or in the result's
check), 2 bad input."""
EXAMPLE = (
    f'ftde tune-mbar --params my_arm.yaml --ros-args -r {topics.JOINT_STATES}:=/arm'
    f'{topics.JOINT_STATES}'
)


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f'must be a finite number > 0, got {text!r}')
    return value


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 <= value < 1.0:
        raise argparse.ArgumentTypeError(f'must be a number in [0, 1), got {text!r}')
    return value


def add_tune_mbar(commands: argparse._SubParsersAction) -> None:
    """Add ``tune-mbar`` to the ``ftde`` subcommands."""
    defaults = SearchSettings()
    parser = commands.add_parser(
        'tune-mbar',
        help=HELP,
        description=DESCRIPTION,
        epilog=f'example:\n  {EXAMPLE}',
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        '--params', required=True, help="the controller's parameter file (it is rewritten)"
    )
    parser.add_argument(
        '--envelope', type=_positive, default=0.2, help='rad about the start pose (default 0.2)'
    )
    parser.add_argument(
        '--amplitude', type=_positive, default=0.05, help='rad of the excitation (default 0.05)'
    )
    parser.add_argument(
        '--frequency', type=_positive, default=0.5, help='Hz of the excitation (default 0.5)'
    )
    parser.add_argument(
        '--start',
        type=_positive,
        default=defaults.start,
        help=f"first scale of the file's M-bar (default {defaults.start:g})",
    )
    parser.add_argument(
        '--ratio',
        type=_positive,
        default=defaults.ratio,
        help=f'scale factor per step, > 1 (default {defaults.ratio:g})',
    )
    parser.add_argument(
        '--max-scale',
        type=_positive,
        default=defaults.max_scale,
        help=f"highest scale of the file's M-bar (default {defaults.max_scale:g})",
    )
    parser.add_argument(
        '--margin',
        type=_positive,
        default=defaults.margin,
        help=f'the result is this times where each joint stopped (default {defaults.margin:g})',
    )
    parser.add_argument(
        '--chatter-ratio',
        type=_positive,
        default=defaults.chatter_ratio,
        help=f'RMS torque step per tick / range that is chatter (default '
        f'{defaults.chatter_ratio:g})',
    )
    parser.add_argument(
        '--chatter-growth',
        type=_positive,
        default=defaults.chatter_growth,
        help=f'growth of that ratio from one step to the next that is chatter (default '
        f'{defaults.chatter_growth:g})',
    )
    parser.add_argument(
        '--limit-share',
        type=_fraction,
        default=defaults.limit_share,
        help=f'share of ticks at a limit that is chatter (default {defaults.limit_share:g})',
    )
    parser.add_argument(
        '--min-improvement',
        type=_fraction,
        default=defaults.min_improvement,
        help=f'relative RMS error improvement below which it stops (default '
        f'{defaults.min_improvement:g})',
    )
    parser.add_argument(
        '--plateau-steps',
        type=int,
        default=defaults.plateau_steps,
        help=f'steps in a row without improvement that are a plateau (default '
        f'{defaults.plateau_steps})',
    )
    parser.add_argument(
        '--common-scale', action='store_true', help='one scale for all joints, not one per joint'
    )
    parser.add_argument(
        '--settle', type=float, default=0.1, help='s after each cross-fade (default 0.1)'
    )
    parser.add_argument(
        '--max-time', type=_positive, default=60.0, help='s of arm time at most (default 60)'
    )
    parser.add_argument(
        '--wait-arm',
        type=_positive,
        default=30.0,
        help="s to wait for the arm's joint states (default 30)",
    )
    parser.add_argument('--dry-run', action='store_true', help='print, do not write the file')
    parser.add_argument(
        '--ros-args',
        nargs=argparse.REMAINDER,
        default=[],
        dest='ros_args',
        help='ROS arguments for the controller node, to the end of the line: remaps (-r '
        'FROM:=TO) and QoS overrides; parameter values come from --params, which is tuned',
    )
    parser.set_defaults(handler=_tune_mbar)


def _tune_mbar(args: argparse.Namespace) -> int:
    from .live import TuneOptions, run

    settings = SearchSettings(
        start=args.start,
        ratio=args.ratio,
        max_scale=args.max_scale,
        margin=args.margin,
        chatter_ratio=args.chatter_ratio,
        chatter_growth=args.chatter_growth,
        limit_share=args.limit_share,
        min_improvement=args.min_improvement,
        plateau_steps=args.plateau_steps,
        common_scale=args.common_scale,
    )
    options = TuneOptions(
        params=Path(args.params),
        envelope=args.envelope,
        amplitude=args.amplitude,
        frequency_hz=args.frequency,
        settle=args.settle,
        max_time=args.max_time,
        wait_arm=args.wait_arm,
        dry_run=args.dry_run,
        settings=settings,
        ros_args=tuple(args.ros_args),
    )
    return run(options)


__all__ = ['add_tune_mbar']
