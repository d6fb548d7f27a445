# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde reproduce``: the paper's Section 4 without ROS (:mod:`ftde_sim.reproduce`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ftde_control.cli import finite_positive_float

from .common import freeze_loaded_objects


def _reproduce(args: argparse.Namespace) -> int:
    from ftde_control.analysis.metrics import metrics_table

    from ..reproduce import load_law_parameters, reproduce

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


def add_reproduce(commands: argparse._SubParsersAction) -> None:
    """Register ``ftde reproduce``: the paper's Section 4 without ROS."""
    reproduce = commands.add_parser(
        'reproduce',
        help="the paper's two-link comparison: figures and metrics.json",
        description="The paper's Section 4: FT-TDE, FT-TDE-OB and FIDC on the Table 1 arm.",
    )
    reproduce.add_argument('--out', required=True, help='output folder (created if missing)')
    reproduce.add_argument(
        '--duration',
        type=finite_positive_float,
        default=5.0,
        help='simulated seconds (>= 5, default 5)',
    )
    reproduce.add_argument(
        '--rate',
        type=finite_positive_float,
        default=1000.0,
        help='controller rate in Hz (default 1000)',
    )
    reproduce.add_argument('--no-figures', action='store_true', help='write metrics.json only')
    reproduce.add_argument(
        '--params', help='YAML of per-law parameter overrides (see config/paper_section4.yaml)'
    )
    reproduce.set_defaults(handler=_reproduce)
