# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde setup``: a complete controller parameter file for one URDF arm.

The values and the file are :mod:`ftde_control.analysis.arm_setup`'s; M̄ is ``ftde
check-mbar``'s, by its own functions (:mod:`ftde_sim.mbar_check`): proposed around the work
pose q0 and verified in closed loop in PyBullet as the live loop runs (each command a period
late, the law told so by ``command_delay``; with ``--measured-effort``, TDE on the applied
effort), which is what the file asks of the controller. Exit status: 0 written and the check
met its goal (or ``--no-verify``), 1 written but the check missed its goal (the header says
so), 2 bad input, and nothing written.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
import tempfile
from pathlib import Path
from typing import Optional

from ftde_control.cli import finite_positive_float
from ftde_control.realtime import LOOP_PRIORITY

from .check_mbar import finite_nonnegative_float

#: the half-width of the sampled region around q0, rad: the whole-range proposal missed its
#: goal on the iiwa (docs/real_arm.md), the region a task works in meets it
HALF_WIDTH = 0.3


#: the scales of the proposal that setup verifies in turn, until one meets the closed-loop
#: goal: the proposal minimises the TDE radius of a loop without the live loop's one-period
#: lag, and at 500 Hz that left the iiwa's (with the drives' rotor inertia) past the lag's
#: margin (1.4 % of the samples at a limit), where 0.7 times it tracked to 7 µrad; 0.7 is
#: tune-mbar's margin. A single verification takes about 0.5 s
BACKOFF = (1.0, 0.7, 0.5)

#: the options of ``ftde setup`` in the order its header's command line gives them
_OPTIONS = (
    'urdf', 'joints', 'q0', 'rate', 'effort_scale', 'limit_inset', 'max_joint_speed',
    'thread_priority', 'measured_effort', 'armature', 'half_width', 'samples', 'seed',
    'no_verify', 'out',
)  # fmt: skip


def command_line(args: argparse.Namespace, parser_defaults: dict) -> str:
    """Return the ``ftde setup`` command line of ``args``, options at their defaults left out."""
    words = ['ftde', 'setup']
    for name in _OPTIONS:
        value = getattr(args, name)
        if value is None or value is False or value == parser_defaults.get(name):
            continue
        words.append('--' + name.replace('_', '-'))
        if value is not True:
            values = value if isinstance(value, list) else [value]
            words += [shlex.quote(f'{v:g}' if isinstance(v, float) else str(v)) for v in values]
    return ' '.join(words)


def _write_checked(path: Optional[Path], text: str) -> None:
    """Write ``text`` to ``path`` (``None``: standard output) once the controller configures it.

    The text goes to a temporary file first, which :func:`load_setup_file` reads as the
    controller's configure would; only then is it renamed to ``path`` (or printed), so a
    file that would not configure is never written.

    Raises:
        ParameterError: the file would not configure (a bug of setup: nothing is written).
        OSError: it cannot be written.
    """
    from ftde_control.analysis.arm_setup import load_setup_file

    directory = None if path is None else path.resolve().parent
    handle, temporary = tempfile.mkstemp(prefix='.ftde-setup.', suffix='.yaml', dir=directory)
    try:
        with os.fdopen(handle, 'w') as stream:
            stream.write(text)
        load_setup_file(temporary)
        if path is None:
            sys.stdout.write(text)
        else:
            os.replace(temporary, path)
    finally:
        Path(temporary).unlink(missing_ok=True)


def _setup(args: argparse.Namespace) -> int:
    import numpy as np

    from ftde_control.analysis.arm_setup import (
        MbarCheckSummary,
        SetupRequest,
        arm_values,
        setup_file,
    )
    from ftde_control.analysis.mbar.evaluate import worst_case
    from ftde_control.core.errors import ParameterError

    from ..mbar_check import MbarCheckOptions, prepare_check, propose, verify
    from ..plants import PlantError
    from ..verify_mbar import ERROR_GOAL, SATURATION_GOAL

    command = command_line(args, args.setup_defaults)
    loop = 'live loop, TDE on the measured effort' if args.measured_effort else 'live loop'
    try:
        if args.out is not None and not Path(args.out).resolve().parent.is_dir():
            raise ParameterError(f'--out: no directory {Path(args.out).resolve().parent}')
        check = prepare_check(
            MbarCheckOptions(
                urdf=Path(args.urdf),
                joints=None if args.joints is None else tuple(args.joints),
                rate=args.rate,
                samples=args.samples,
                seed=args.seed,
                half_width=args.half_width,
                q0=None if args.q0 is None else tuple(args.q0),
                armature=None if args.armature is None else tuple(args.armature),
                live_loop=not args.measured_effort,
                measured_effort=args.measured_effort,
            )
        )
        request = SetupRequest(
            urdf=Path(args.urdf),
            rate_hz=args.rate,
            q0=tuple(float(x) for x in check.q0),
            q0_given=check.q0_given,
            joints_given=args.joints is not None,
            effort_scale=args.effort_scale,
            limit_inset=args.limit_inset,
            max_joint_speed=args.max_joint_speed,
            thread_priority=args.thread_priority,
            measured_effort=args.measured_effort,
            command=command,
        )
        n = check.n_joints
        # every value but M-bar, now: bad input exits before the check's minutes
        arm_values(
            check.urdf_model,
            request,
            MbarCheckSummary(np.eye(n), 0.0, 1, None, 0.0, 0.05, None, loop, None),
        )
        proposal = propose(check)
        inertia_bar, scale, worst_radius = proposal.inertia_bar, 1.0, proposal.worst.spectral_radius
        result = first = None
        if not args.no_verify:
            result = first = verify(check, proposal.inertia_bar)
            for backoff in BACKOFF[1:]:
                if result.meets():
                    break
                candidate = verify(check, backoff * proposal.inertia_bar)
                if candidate.meets():
                    result, scale, inertia_bar = candidate, backoff, backoff * proposal.inertia_bar
                    worst_radius = worst_case(
                        check.model, inertia_bar, check.samples, check.loop
                    ).spectral_radius
    except (ParameterError, PlantError) as error:
        print(f'ftde setup: {error}', file=sys.stderr)
        return 2
    summary = MbarCheckSummary(
        inertia_bar=inertia_bar,
        filter_time_constant=check.loop.time_constant,
        samples=int(check.samples.shape[0]),
        half_width=args.half_width,
        worst_radius=worst_radius,
        margin=proposal.margin,
        armature=check.armature,
        loop=loop,
        verified=None if result is None else result.meets(),
        max_error=None if result is None else float(np.max(result.max_error)),
        saturated_share=None if result is None else result.saturated_share,
        error_goal=ERROR_GOAL,
        saturation_goal=SATURATION_GOAL,
        scale=scale,
        proposal_max_error=None
        if first is None or scale == 1.0
        else float(np.max(first.max_error)),
        proposal_saturated_share=None if first is None or scale == 1.0 else first.saturated_share,
    )
    try:
        text = setup_file(check.urdf_model, request, summary)
    except ParameterError as error:  # a value the schema refuses: of the URDF or an option
        print(f'ftde setup: {error}', file=sys.stderr)
        return 2
    report = sys.stdout if args.out else sys.stderr
    print(
        f'{args.urdf}: {n} joints {list(check.urdf_model.joint_names)}, q0 = '
        f'{[round(float(x), 4) for x in check.q0]} rad, M-bar: worst TDE radius '
        f'{worst_radius:.4f} over {summary.samples} configurations'
        + ('' if scale == 1.0 else f' (the proposal times {scale:g})'),
        file=report,
    )
    if scale != 1.0:
        print(
            f'closed loop ({loop}): the proposal MISSES the goal: max |e| '
            f'{summary.proposal_max_error:.3g} rad, {summary.proposal_saturated_share:.1%} at a '
            f'torque limit; backed off to {scale:g} times it',
            file=report,
        )
    if result is not None:
        print(
            f'closed loop ({loop}): '
            + ('meets' if result.meets() else 'MISSES')
            + f' the goal: max |e| {summary.max_error:.3g} rad, '
            f'{result.saturated_share:.1%} at a torque limit',
            file=report,
        )
    try:
        _write_checked(None if args.out is None else Path(args.out), text)
    except ParameterError as error:  # a bug of setup, which the tests look for
        print(f'ftde setup: the file would not configure: {error}', file=sys.stderr)
        return 2
    if args.out is not None:
        print(f'wrote {args.out}', file=report)
    if result is not None and not result.meets():
        print(
            'ftde setup: the check MISSED its goal: do not move the arm with this M-bar '
            "(a smaller --half-width, the drives' --armature or another --q0 may meet it)",
            file=sys.stderr,
        )
        return 1
    return 0


def add_setup(commands: argparse._SubParsersAction) -> None:
    """Register ``ftde setup``: a complete controller parameter file for a URDF arm."""
    setup = commands.add_parser(
        'setup',
        help='a complete controller parameter file for a URDF arm, M-bar checked',
        description='Write the controller parameter file of a URDF arm: its joints in command '
        'order, effort limits, inset position limits and max_joint_speed from the URDF, '
        "feedback_timeout and command_delay for the rate, the paper's gains (one value for "
        "every joint), M-bar from ftde check-mbar's check around --q0 (verified in closed "
        'loop as the live loop runs), and the real-arm settings (inactive at start, hold the '
        'pose, measured effort off unless --measured-effort), rendered from the schema, with '
        'a header saying where each value came from and what to check before the arm moves. '
        'Exits 0 if the check met its goal (or --no-verify), 1 if it missed it (the file is '
        'written, its header says so), 2 on bad input (nothing written).',
    )
    setup.add_argument('--urdf', required=True, help='the arm URDF')
    setup.add_argument(
        '--joints', nargs='+', help='joints to control, in command order (default: every movable)'
    )
    setup.add_argument(
        '--q0',
        nargs='+',
        type=float,
        metavar='Q',
        help='the pose the arm works around, rad, one per joint within the limits: the centre '
        'of the M-bar check (default: the middle of the limits)',
    )
    setup.add_argument(
        '--rate',
        type=finite_positive_float,
        default=1000.0,
        help="control rate, Hz, and the driver's (1000)",
    )
    setup.add_argument('--out', help='the file to write (default: standard output)')
    setup.add_argument(
        '--effort-scale',
        type=float,
        default=1.0,
        help="effort_limits = the URDF's <limit effort> times this, 0 < S <= 1 (1)",
    )
    setup.add_argument(
        '--limit-inset',
        type=float,
        default=0.05,
        metavar='RAD',
        help='move each URDF position limit inwards by this, rad (0.05)',
    )
    setup.add_argument(
        '--max-joint-speed',
        type=float,
        metavar='RAD_S',
        help='rad/s (default: the largest <limit velocity> of the joints)',
    )
    setup.add_argument(
        '--thread-priority',
        type=int,
        default=LOOP_PRIORITY,
        help=f'SCHED_FIFO priority written for the controller, 0..99, 0: normal scheduling '
        f"({LOOP_PRIORITY}, the real-arm templates')",
    )
    setup.add_argument(
        '--measured-effort',
        action='store_true',
        help='use_measured_effort: true (the driver reports the applied torque in N m); the '
        'check then runs with TDE on it',
    )
    setup.add_argument(
        '--armature',
        nargs='+',
        type=finite_nonnegative_float,
        metavar='A',
        help='reflected rotor inertia, kg m^2, one value for every joint or one per joint, for '
        'the M-bar check (default: none)',
    )
    setup.add_argument(
        '--half-width',
        type=float,
        default=HALF_WIDTH,
        help=f'the M-bar check samples q0 ± this many rad ({HALF_WIDTH})',
    )
    setup.add_argument('--samples', type=int, default=2000, help='configurations (2000)')
    setup.add_argument('--seed', type=int, default=0, help='seed of the sample (0)')
    setup.add_argument('--no-verify', action='store_true', help='skip the closed-loop run')
    defaults = {name: setup.get_default(name) for name in _OPTIONS}
    setup.set_defaults(handler=_setup, setup_defaults=defaults)
