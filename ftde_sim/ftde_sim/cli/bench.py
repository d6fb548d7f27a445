# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde bench``: the speed figures, measured side by side in one run (:mod:`ftde_sim.bench`)."""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

#: the signals that stop ``ftde bench`` cleanly
_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _bench(args: argparse.Namespace) -> int:
    import json

    from ftde_control.processes import ProcessError

    from ..bench.processes import BenchError, BenchInterrupted
    from ..bench.report import format_report
    from ..bench.runner import run_bench

    def interrupt(signum: int, _frame: object) -> None:
        raise BenchInterrupted(signum)

    logs = Path(args.logs) if args.logs else None
    # where the bench is, the exception stops and reaps its nodes on the way out (SIGTERM's
    # default would end the process there, and its nodes would run on, orphans on a domain
    # no longer claimed)
    handlers = {signum: signal.signal(signum, interrupt) for signum in _STOP_SIGNALS}
    try:
        results = run_bench(
            quick=args.quick,
            domain_id=args.domain_id,
            logs=logs,
            say=lambda line: print(line, file=sys.stderr, flush=True),
        )
    except (BenchError, ProcessError) as error:
        print(f'ftde bench: {error}', file=sys.stderr)
        return 1
    except BenchInterrupted as stop:
        print(f'ftde bench: {stop}', file=sys.stderr)
        return stop.exit_code
    finally:
        for signum, handler in handlers.items():
            signal.signal(signum, handler)
    print(format_report(results))
    if args.json:
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(results, indent=2) + '\n')
        print(f'wrote {path}')
    return 0


def add_bench(commands: argparse._SubParsersAction) -> None:
    """Register ``ftde bench``: the speed figures, measured side by side in one run."""
    bench = commands.add_parser(
        'bench',
        help='speed figures side by side: core, nodes, latency, loops, recorder',
        description="Measure in one run, side by side: the laws' step() at n = 2 and 7; the "
        'controller node at 500 Hz, 1 kHz, 2 kHz (rate, period error); its state -> command '
        'latency against an echo node (the floor); the realtime closed loop against driver_arm '
        'at 500 Hz and 1 kHz; the lockstep demo loop; the recorder without a drop; bag reading '
        'and analysis. Prints a table with each goal met or missed (docs/benchmarks.md). '
        'Exits 0 whether or not the goals are met, 1 if a part could not run. About 4 minutes '
        '(--quick: about a minute).',
    )
    bench.add_argument('--json', metavar='FILE', help='write the figures to FILE as JSON')
    bench.add_argument('--quick', action='store_true', help='every part shorter (for the test)')
    bench.add_argument(
        '--domain-id',
        type=int,
        choices=range(0, 233),
        metavar='ID',
        help='ROS_DOMAIN_ID to run on (default: a free one, claimed as ftde demo does)',
    )
    bench.add_argument(
        '--logs', metavar='DIR', help="keep the nodes' logs in DIR (default: a temporary folder)"
    )
    bench.set_defaults(handler=_bench)
