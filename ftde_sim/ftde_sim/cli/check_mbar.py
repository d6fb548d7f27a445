# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde check-mbar``: propose and verify the constant M̄ of TDE for a URDF arm.

The check itself is :mod:`ftde_sim.mbar_check`'s (the proposal and the (A5)/error-map figures
:mod:`ftde_control.analysis.mbar`'s, the closed-loop verification :mod:`ftde_sim.verify_mbar`'s),
which ``ftde setup`` calls too; this module parses the options and prints the report.
:func:`gain_parameters` maps the ``--gain`` names to the controller node's parameters.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ftde_control.cli import finite_positive_float
from ftde_control.core import LAWS

from ..mbar_check import MbarCheckOptions, gain_parameters


def finite_float(text: str) -> float:
    """Parse a finite number (argparse type); ArgumentTypeError otherwise."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'must be a finite number, got {text!r}')
    return value


def finite_nonnegative_float(text: str) -> float:
    """Parse a finite number >= 0 (argparse type); ArgumentTypeError otherwise."""
    value = finite_float(text)
    if value < 0.0:
        raise argparse.ArgumentTypeError(f'must be a finite number >= 0, got {text!r}')
    return value


def _law_gains(law: str, items) -> dict:
    """``NAME=VALUE`` items of ``--gain`` as make_controller keywords (ParameterError if bad)."""
    from ftde_control.core.errors import ParameterError

    accepted = gain_parameters(law)
    gains = {}
    for item in items:
        name, _, text = item.partition('=')
        if name not in accepted:
            raise ParameterError(
                f'--gain {item!r}: {law} takes NAME=VALUE with NAME in {sorted(accepted)}'
            )
        try:
            gains[name] = float(text)
        except ValueError:
            raise ParameterError(f'--gain {item!r}: {text!r} is not a number') from None
    return gains


def _format_vector(values) -> str:
    return '[' + ', '.join(f'{float(x):.3g}' for x in values) + ']'


def options_from(args: argparse.Namespace, gains: dict) -> MbarCheckOptions:
    """Return the typed options of the check from ``check-mbar``'s (or ``setup``'s) arguments."""
    return MbarCheckOptions(
        urdf=Path(args.urdf),
        joints=None if args.joints is None else tuple(args.joints),
        law=args.law,
        rate=args.rate,
        samples=args.samples,
        seed=args.seed,
        half_width=args.half_width,
        q0=None if args.q0 is None else tuple(args.q0),
        armature=None if args.armature is None else tuple(args.armature),
        live_loop=args.live_loop,
        measured_effort=args.measured_effort,
        margin=args.margin,
        amplitude=args.amplitude,
        duration=args.duration,
        settle=args.settle,
        gains=gains,
        mbar=None if getattr(args, 'mbar', None) is None else tuple(args.mbar),
    )


def _check_mbar(args: argparse.Namespace) -> int:
    import numpy as np

    from ftde_control.analysis.mbar import worst_case, yaml_snippet
    from ftde_control.core.errors import ParameterError

    from ..mbar_check import prepare_check, propose, verify
    from ..plants import PlantError
    from ..verify_mbar import ERROR_GOAL, SATURATION_GOAL

    try:
        gains = _law_gains(args.law, args.gain or [])
        check = prepare_check(options_from(args, gains))
    except ParameterError as error:  # UrdfModelError, MissingJointError, a bad M̄ or option
        print(f'ftde check-mbar: {error}', file=sys.stderr)
        return 2
    urdf_model, model, loop, q0 = check.urdf_model, check.model, check.loop, check.q0
    n, armature, samples, given = check.n_joints, check.armature, check.samples, check.given
    center = q0 if check.q0_given else None
    region = (
        'uniform within the joint limits'
        if args.half_width is None
        else f'uniform within q0 ± {args.half_width:g} rad and the joint limits'
    )
    print(
        f'{args.urdf}: {n} joints, {args.law} at {args.rate:g} Hz '
        f'(TDE filter T_w = {loop.time_constant * 1e3:g} ms)'
    )
    print(f'sample: {args.samples} configurations, {region} (seed {args.seed})')
    print(
        f'centre q0 = {_format_vector(q0)} rad'
        f' ({"--q0" if center is not None else "the middle of the limits"}), half-width '
        + ('none (the whole range)' if args.half_width is None else f'{args.half_width:g} rad')
        + ', armature '
        + (
            'none'
            if armature is None
            else f'{_format_vector(armature)} kg m^2 (added to the diagonal of M(q))'
        )
    )
    try:
        proposal = propose(check)
        rows = []
        if given is not None:
            rows.append(('given', worst_case(model, given, samples, loop)))
    except ParameterError as error:  # the model's M(q) not positive definite somewhere
        print(f'ftde check-mbar: {error}', file=sys.stderr)
        return 2
    rows += [('proposed, full', proposal.worst), ('best diagonal', proposal.diagonal_worst)]
    print(f'{"M-bar":<16} {"worst (A5) norm":>16} {"worst TDE radius":>17}  eig(M^-1 M-bar)')
    for name, worst in rows:
        print(
            f'{name:<16} {worst.norm:>16.3g} {worst.spectral_radius:>17.4f}  '
            f'{worst.ratio_min:.3g} .. {worst.ratio_max:.3g}'
        )
    for name, worst in rows:
        print(
            f'  {name}: worst norm at q = {_format_vector(worst.norm_configuration)}, '
            f'worst radius at q = {_format_vector(worst.radius_configuration)}'
        )
    if not proposal.meets_margin:
        print(
            f'  the proposal misses the margin: worst radius {proposal.worst.spectral_radius:.4f}'
            f' > {1.0 - args.margin:g} (a smaller sampled region, --half-width, may reach it)'
        )
    status = 0
    if not args.no_verify:
        candidates = [
            ('best diagonal', np.diag(proposal.diagonal)),
            ('proposed, full', proposal.inertia_bar),  # last: the exit status is its result
        ]
        if given is not None:
            candidates.insert(0, ('given', given))
        print(
            f'closed loop in PyBullet: q_d = q0 + a sin(pi t + i pi/4), q0 = '
            f'{_format_vector(q0)}, a <= {args.amplitude:g} rad, {args.duration:g} s, '
            f'errors after {args.settle:g} s, saturation after 0.5 s'
        )
        live = args.live_loop or args.measured_effort
        print(
            '  loop: '
            + (
                'lockstep (each torque acts from its own sample)'
                if not live
                else 'as live: each torque one period late, TDE '
                + ('on the measured effort' if args.measured_effort else 'told so (command_delay)')
                + ', the URDF friction: damping '
                + f'{_format_vector(urdf_model.damping)} N m s/rad, dry '
                + f'{_format_vector(urdf_model.friction)} N m'
            )
            + f', {args.rate:g} Hz'
            + ('' if armature is None else ', the armature on the arm')
        )
        try:
            results = [(name, verify(check, matrix)) for name, matrix in candidates]
        except (ParameterError, PlantError) as error:
            print(f'ftde check-mbar: {error}', file=sys.stderr)
            return 2
        width = max(len(joint) for joint in model.joint_names)
        for name, result in results:
            verdict = 'meets' if result.meets() else 'MISSES'
            print(
                f'{name}: {verdict} the goal (max |e| <= {ERROR_GOAL:g} rad, <= '
                f'{SATURATION_GOAL:.0%} at a limit)' + (', DIVERGED' if result.diverged else '')
            )
            print(f'  {"joint":<{width}}  max |e| (rad)  RMS e (rad)')
            for joint, peak, rms in zip(result.joints, result.max_error, result.rms_error):
                print(f'  {joint:<{width}}  {peak:>13.3g}  {rms:>11.3g}')
            print(f'  torque at a limit: {result.saturated_share:.1%} of samples')
        if not results[-1][1].meets():
            status = 1
    snippet = yaml_snippet(
        proposal,
        model.joint_names,
        args.law,
        args.rate,
        effort_limits=model.effort_limits,
        parameters={gain_parameters(args.law)[key]: value for key, value in gains.items()},
    )
    if args.out:
        Path(args.out).write_text(snippet)
        print(f'wrote {args.out}')
    else:
        print(snippet, end='')
    return status


def add_check_mbar(commands: argparse._SubParsersAction) -> None:
    """Register ``ftde check-mbar``: propose and verify the constant M̄ of TDE for a URDF arm."""
    check = commands.add_parser(
        'check-mbar',
        help='propose M-bar of TDE for a URDF arm, check (A5), the TDE error map, closed loop',
        description='Sample configurations of a URDF arm, report the worst (A5) norm '
        '||I - M^-1 M-bar|| and the worst spectral radius of the TDE error map of a given '
        'M-bar, propose the full constant M-bar that minimises that radius (and the best '
        'diagonal one), verify the proposal in closed loop in PyBullet, and write a controller '
        'parameter snippet. Exits 0 if the proposal meets the goal (or with --no-verify), 1 if '
        'it misses it, 2 on bad input.',
    )
    check.add_argument('--urdf', required=True, help='the arm URDF')
    check.add_argument(
        '--joints', nargs='+', help='joints to control, in order (default: every movable joint)'
    )
    check.add_argument(
        '--mbar', nargs='+', type=float, help='an M-bar to check: n values (diagonal) or n*n'
    )
    check.add_argument(
        '--law',
        choices=[name for name, spec in LAWS.items() if spec.uses_tde],
        default='ft_tde_ob',
        help='the law (default ft_tde_ob)',
    )
    check.add_argument(
        '--rate', type=finite_positive_float, default=1000.0, help='control rate, Hz (1000)'
    )
    check.add_argument('--samples', type=int, default=2000, help='configurations (2000)')
    check.add_argument('--seed', type=int, default=0, help='seed of the sample (0)')
    check.add_argument(
        '--half-width',
        type=float,
        help='sample only q0 ± this many rad (q0: --q0, else the middle of the limits), the '
        'region the arm works in; default: the whole joint range',
    )
    check.add_argument(
        '--q0',
        nargs='+',
        type=finite_float,
        metavar='Q',
        help='the pose the arm works around, rad, one value per joint within the limits: the '
        'centre of --half-width and of the verification (default: the middle of the limits)',
    )
    check.add_argument(
        '--armature',
        nargs='+',
        type=finite_nonnegative_float,
        metavar='A',
        help='reflected rotor inertia, kg m^2, one value for every joint or one per joint '
        '(gear ratio^2 x rotor inertia, from the datasheet), added to the diagonal of M(q) '
        'for the radius, the proposal and the verification (default: none, the URDF alone)',
    )
    check.add_argument(
        '--live-loop',
        action='store_true',
        help='verify as the live loop runs: each command one period late (the law told so, '
        'command_delay), at --rate, with the URDF joint damping and friction',
    )
    check.add_argument(
        '--measured-effort',
        action='store_true',
        help='as --live-loop, but TDE uses the effort the arm reports (use_measured_effort)',
    )
    check.add_argument(
        '--margin', type=float, default=0.05, help='goal: worst radius <= 1 - margin (0.05)'
    )
    check.add_argument(
        '--amplitude', type=float, default=0.3, help='verification sine amplitude, rad (0.3)'
    )
    check.add_argument(
        '--duration',
        type=finite_positive_float,
        default=2.5,
        help='verification seconds simulated (2.5)',
    )
    check.add_argument(
        '--settle', type=float, default=1.0, help='errors measured after this time, s (1)'
    )
    check.add_argument(
        '--gain',
        action='append',
        metavar='NAME=VALUE',
        help="a law's gain by make_controller's name (its gains' fields: xi, l0, l1, l2, ... "
        "or kp, kd; the observer's h1, h2, epsilon; tde_filter_time_constant) for the TDE "
        'map, the closed loop and the snippet; repeatable',
    )
    check.add_argument('--no-verify', action='store_true', help='skip the PyBullet run')
    check.add_argument('--out', help='write the YAML snippet here (default: stdout)')
    check.set_defaults(handler=_check_mbar)
