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
import signal
import sys
from pathlib import Path

from ftde_control.core import LAWS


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

    from .demo import DemoError, DemoInterrupted, robot_arm, run_demo, urdf_arm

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
        choices=sorted(LAWS),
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


def gain_parameters(law: str) -> dict:
    """Return ``check-mbar --gain``'s names for a law -> the controller node's parameters.

    The names are make_controller's keywords of the fields of the law's gains and observer
    (:class:`~ftde_control.core.LawSpec`) and ``tde_filter_time_constant``: ``l1`` -> ``ft.l1``.
    """
    from ftde_control.config import parameter_name

    spec = LAWS[law]
    names = {
        name: parameter_name(spec, name)
        for group in spec.parameter_sets
        if group != 'tde'
        for name in spec.group_fields(group)
    }
    if spec.uses_tde:
        names['tde_filter_time_constant'] = parameter_name(spec, 'filter_time_constant')
    return names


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


def _check_mbar(args: argparse.Namespace) -> int:
    import numpy as np

    from ftde_control.analysis.mbar import (
        TdeLoop,
        a5_norm,
        propose_mbar,
        sample_configurations,
        worst_case,
        yaml_snippet,
    )
    from ftde_control.core.errors import ParameterError
    from ftde_control.core.params import ObserverGains
    from ftde_control.models import UrdfModel

    from .plants import PlantError
    from .verify_mbar import ERROR_GOAL, SATURATION_GOAL, verification_start, verify_mbar

    try:
        gains = _law_gains(args.law, args.gain or [])
        model = UrdfModel.from_urdf(args.urdf, args.joints)
        n = model.n_joints
        observer = {key: gains[key] for key in ('h1', 'h2', 'epsilon') if key in gains}
        loop = TdeLoop(
            law=args.law,
            period=1.0 / args.rate,
            filter_time_constant=gains.get('tde_filter_time_constant'),
            observer=ObserverGains(**observer),
        )
        given = None
        if args.mbar is not None:
            if len(args.mbar) not in (n, n * n):
                raise ParameterError(
                    f'--mbar takes {n} values (a diagonal) or {n * n} (row-major), '
                    f'got {len(args.mbar)}'
                )
            given = np.array(args.mbar).reshape(n, n) if len(args.mbar) == n * n else args.mbar
            a5_norm(model, given, np.zeros(n), loop)  # validates M̄ (SPD, shape)
        q0, _ = verification_start(model, args.amplitude)
        samples = sample_configurations(
            model, args.samples, args.seed, center=q0, half_width=args.half_width
        )
    except ParameterError as error:  # UrdfModelError, MissingJointError, a bad M̄ or option
        print(f'ftde check-mbar: {error}', file=sys.stderr)
        return 2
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
    try:
        proposal = propose_mbar(model, samples, margin=args.margin, loop=loop)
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
        try:
            results = [
                (
                    name,
                    verify_mbar(
                        args.urdf,
                        matrix,
                        joints=model.joint_names,
                        law=args.law,
                        rate_hz=args.rate,
                        duration=args.duration,
                        settle_time=args.settle,
                        amplitude=args.amplitude,
                        law_parameters=gains,
                    ),
                )
                for name, matrix in candidates
            ]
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
    check.add_argument('--rate', type=float, default=1000.0, help='control rate, Hz (1000)')
    check.add_argument('--samples', type=int, default=2000, help='configurations (2000)')
    check.add_argument('--seed', type=int, default=0, help='seed of the sample (0)')
    check.add_argument(
        '--half-width',
        type=float,
        help='sample only q0 ± this many rad (q0: the middle of the limits), the region the '
        'arm works in; default: the whole joint range',
    )
    check.add_argument(
        '--margin', type=float, default=0.05, help='goal: worst radius <= 1 - margin (0.05)'
    )
    check.add_argument(
        '--amplitude', type=float, default=0.3, help='verification sine amplitude, rad (0.3)'
    )
    check.add_argument(
        '--duration', type=float, default=2.5, help='verification seconds simulated (2.5)'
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


#: the signals that stop ``ftde bench`` cleanly
_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _bench(args: argparse.Namespace) -> int:
    import json

    from ftde_control.processes import ProcessError

    from .bench.processes import BenchError, BenchInterrupted
    from .bench.runner import format_report, run_bench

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
