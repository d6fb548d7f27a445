# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde bench``: every figure of issues 11 and 22 measured side by side in one run.

The parts run one after the other in one process, on one claimed ROS domain, and each part
puts what it compares next to each other (the laws batch by batch, the echo floor and the
controller in alternating rounds), so that the noise of a shared machine falls on both sides
of a ratio. Absolute times are quoted as medians of one run, with the machine they ran on.

Each goal (:func:`goals`) is a ratio to a floor measured in the same run: the ``bench_echo``
node in the controller's place (its CPU per sample, rate, period error and latency; the
driver_arm and lockstep loops with the echo answering), and a bare raw subscriber beside the
recorder (:mod:`~ftde_sim.bench.counter`). Machines differ by 2-3x; those ratios carry.
"""

from __future__ import annotations

import os
import platform
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.signals import SignalHandlerOptions

from ftde_control.processes import pick_domain_id
from ftde_msgs_py.domains import DomainClaim, DomainClaimError, claim_domain_id

from . import core
from .cpu import CpuReadError, ProcessCpu
from .lockstep import lockstep
from .probe import (
    JOINTS,
    START_TIMEOUT_S,
    Probe,
    await_answers,
    closed_loop,
    measure_node,
    percentiles,
    start_node,
)
from .processes import BenchError
from .pulse import Pulse, node_rate_figures, tick_cpu
from .recorder import (
    LOADS,
    QUICK_LOADS,
    analysis_speed,
    read_speed,
    recorder_ramp,
)

#: the controller node's rates, Hz
NODE_RATES = (500.0, 1000.0, 2000.0)
#: the realtime closed loop's rates, Hz
LOOP_RATES = (500.0, 1000.0)
#: the latency runs: states at this rate, the controller at twice it (every state finds a
#: sample due, so the figure is the path, not the wait for the controller's next tick)
LATENCY_STATE_HZ = 500.0
LATENCY_CONTROLLER_HZ = 1000.0
#: the driver_arm loop's rates at which the echo node takes the controller's place too
ECHO_LOOP_RATES = (1000.0,)
#: the goals' bounds, each on a ratio to (or a difference from) the floor of the same run
GOAL_TICK_CPU_RATIO = 1.5
GOAL_RATE_BELOW_ECHO = 0.005
GOAL_PERIOD_P99_RATIO = 1.25
GOAL_LATENCY_RATIO = 1.25
GOAL_FRESH_500 = 0.99
GOAL_FRESH_BELOW_ECHO = 0.01
GOAL_LOCKSTEP_RATIO = 0.8
GOAL_RECORDER_RATIO = 0.8

#: how long each part runs, s (and how often), full and ``--quick``
SETTINGS: Dict[str, Dict[str, Any]] = {
    'full': {
        'core_quick': False,
        'node_seconds': 3.0,
        'echo_rates': NODE_RATES,
        'latency_rounds': 3,
        'latency_seconds': 3.0,
        'loop_seconds': 4.0,
        'lockstep_duration': 5.0,
        'loads': LOADS,
        'load_seconds': 3.0,
        'read_repeats': 3,
    },
    'quick': {
        'core_quick': True,
        'node_seconds': 1.0,
        'echo_rates': (1000.0,),
        'latency_rounds': 1,
        'latency_seconds': 1.0,
        'loop_seconds': 1.0,
        'lockstep_duration': 1.5,
        'loads': QUICK_LOADS,
        'load_seconds': 1.0,
        'read_repeats': 1,
    },
}


def _key(rate: float) -> str:
    return f'{rate:g}'


def machine() -> Dict[str, Any]:
    """Describe the machine the figures are measured on."""
    cpu = ''
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                cpu = line.partition(':')[2].strip()
                break
    except OSError:
        pass
    return {
        'cpu': cpu or platform.processor(),
        'cores': os.cpu_count(),
        'machine': platform.machine(),
        'system': f'{platform.system()} {platform.release()}',
        'python': platform.python_version(),
        'numpy': np.__version__,
        'rmw': os.environ.get('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp (default)'),
        'load_average_at_start': list(os.getloadavg()),
    }


def _claim(domain_id: Optional[int]) -> DomainClaim:
    if domain_id is None:
        return pick_domain_id()
    try:
        return claim_domain_id(candidates=[domain_id])
    except DomainClaimError:
        raise BenchError(f'ROS domain {domain_id} is in use by another ftde run') from None


def run_bench(
    quick: bool = False,
    domain_id: Optional[int] = None,
    logs: Optional[Path] = None,
    say: Callable[[str], None] = print,
) -> Dict[str, Any]:
    """Run every part; returns the results (the JSON of ``ftde bench --json``).

    Args:
        quick: shorter parts (seconds, not minutes), for the test.
        domain_id: the ROS domain to claim; default a free one.
        logs: where the nodes' logs go (created); default a temporary folder, removed
            after a run that raised nothing.
        say: where progress goes, a line at a time.

    Raises:
        BenchError: a part could not run (a node failed; its log is named).
        ProcessError: no free ROS domain.
    """
    settings = SETTINGS['quick' if quick else 'full']
    started = time.monotonic()
    results: Dict[str, Any] = {'quick': quick, 'machine': machine()}
    folder = Path(tempfile.mkdtemp(prefix='ftde-bench-')) if logs is None else Path(logs)
    folder.mkdir(parents=True, exist_ok=True)
    say(f'ftde bench{" --quick" if quick else ""}: node logs in {folder}')
    say('core step() ...')
    steps = core.core_step(quick=settings['core_quick'])
    results['core_step_us'] = steps['median']
    results['core_step_p99_us'] = steps['p99']
    with _claim(domain_id) as claim:
        domain = claim.domain_id
        results['ros_domain_id'] = domain
        context = Context()
        rclpy.init(
            context=context, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO
        )
        try:
            probe = Probe(context)
            try:
                _node_rates(probe, settings, domain, folder, results, say)
                _latency(probe, settings, domain, folder, results, say)
                _closed_loops(probe, settings, domain, folder, results, say)
            finally:
                probe.close()
            say('lockstep closed loop (ftde demo, analytic arm, 1 kHz) ...')
            timed = lockstep(folder / 'lockstep', settings['lockstep_duration'], domain)
            results['lockstep_realtime_factor'] = timed['realtime_factor']
            results['lockstep'] = timed
            say("lockstep closed loop, the echo node in the controller's place ...")
            floor = lockstep(
                folder / 'lockstep_echo', settings['lockstep_duration'], domain, echo=True
            )
            results['lockstep_echo_realtime_factor'] = floor['realtime_factor']
            results['lockstep_echo'] = floor
            results['lockstep_ratio_to_floor'] = timed['realtime_factor'] / floor['realtime_factor']
            say('recorder ramp, each load to the recorder and to a bare counting subscriber ...')
            ramps = recorder_ramp(
                context, domain, folder / 'recorder', settings['loads'], settings['load_seconds']
            )
        finally:
            rclpy.try_shutdown(context=context)
    bag = ramps['recorder']['bag']
    results['recorder_msgs_per_s'] = ramps['recorder']['best']
    results['recorder_loads'] = [
        {key: value for key, value in load.items() if key not in ('bag', 'sink')}
        for load in ramps['recorder']['loads']
    ]
    results['recorder_floor_msgs_per_s'] = ramps['counter']['best']
    results['recorder_floor_loads'] = [
        {key: value for key, value in load.items() if key not in ('bag', 'sink')}
        for load in ramps['counter']['loads']
    ]
    results['recorder_ratio_to_floor'] = (
        results['recorder_msgs_per_s'] / results['recorder_floor_msgs_per_s']
        if results['recorder_floor_msgs_per_s'] > 0
        else None
    )
    say('bag reading and analysis ...')
    if bag is not None:
        reading = read_speed(bag, settings['read_repeats'])
        results['bag_read_msgs_per_s'] = reading['raw_msgs_per_s']
        results['bag_decode_msgs_per_s'] = reading['decoded_msgs_per_s']
        results['bag_read_messages'] = reading['messages']
    analysed = analysis_speed(folder / 'lockstep' / 'bag', settings['read_repeats'])
    results['bag_analysis_msgs_per_s'] = analysed['msgs_per_s']
    results['bag_analysis_messages'] = analysed['messages']
    results['machine']['load_average_at_end'] = list(os.getloadavg())
    results['wall_s'] = time.monotonic() - started
    results['goals'] = goals(results)
    if logs is None:
        shutil.rmtree(folder, ignore_errors=True)
    return results


def _node_rates(probe, settings, domain, folder, results, say) -> None:
    """Run the controller at each rate against the pulse at that rate (and the echo floor).

    The probe brings each node up (its first answer and half a second); then the
    :class:`~ftde_sim.bench.pulse.Pulse` drives it alone for the part's seconds, with the
    probe's command subscription removed so that the bench's process does nothing else. The
    pulse reads the node's CPU time (:class:`~ftde_sim.bench.cpu.ProcessCpu`) at the window's
    two ends: CPU per command, the node's whole process (executor, middleware threads, law).
    """
    figures: Dict[str, Dict[str, Any]] = {'echo': {}, 'controller': {}}
    sources = set()
    pulse = Pulse(probe.node.context, JOINTS)
    try:
        for rate in NODE_RATES:
            kinds = ('echo', 'controller') if rate in settings['echo_rates'] else ('controller',)
            for kind in kinds:
                say(f'{kind} at {rate:g} Hz ...')
                probe.clear()
                since = time.time()
                with start_node(kind, rate, domain, folder, f'{rate:g}') as node:
                    await_answers(probe, node, rate, 0.5, since)
                    probe.watch_commands(False)
                    pulse.await_matched(node, START_TIMEOUT_S)
                    pulse.await_answers(rate, node, START_TIMEOUT_S)
                    pulse.discard()
                    try:
                        cpu = ProcessCpu(node.proc.pid)
                    except CpuReadError:
                        node.check()  # it exited: BenchError with its log
                        raise
                    sources.add(cpu.source)
                    seconds = settings['node_seconds']
                    # the CPU read at the window's ends (its first state 0.1 s in, past the
                    # node's first answers), so that both sides of the ratio are the window's
                    run = pulse.run(rate, seconds + 0.2, node, cpu.seconds, (0.1, 0.1 + seconds))
                    start = float(run.published[0]) + 0.1
                    window = run.window(start, start + seconds)
                    figure = node_rate_figures(window, rate, seconds)
                    figure['tick_cpu'] = tick_cpu(run)
                    figures[kind][_key(rate)] = figure
                probe.watch_commands(True)
                probe.drain()
    finally:
        pulse.close()
    controller, echo = figures['controller'], figures['echo']
    results['node_rate_ratio'] = {k: v['rate_ratio'] for k, v in controller.items()}
    results['node_period_error'] = {k: v['period_error'] for k, v in controller.items()}
    results['node_period_p99_error'] = {k: v['period_error']['p99'] for k, v in controller.items()}
    results['node_period_error_received'] = {
        k: v['period_error_received'] for k, v in controller.items()
    }
    results['node_input_period_error'] = {k: v['input_period_error'] for k, v in controller.items()}
    results['node_missed_by_reader'] = {k: v['missed_by_reader'] for k, v in controller.items()}
    results['echo_rate_ratio'] = {k: v['rate_ratio'] for k, v in echo.items()}
    results['echo_period_error'] = {k: v['period_error'] for k, v in echo.items()}
    results['echo_period_p99_error'] = {k: v['period_error']['p99'] for k, v in echo.items()}
    results['echo_missed_by_reader'] = {k: v['missed_by_reader'] for k, v in echo.items()}
    results['tick_cpu'] = {
        kind: {k: v['tick_cpu'] for k, v in figures[kind].items()} for kind in figures
    }
    results['tick_cpu_source'] = ', '.join(sorted(sources))
    results['tick_cpu_us'] = {
        kind: {k: v['tick_cpu']['us_per_sample'] for k, v in figures[kind].items()}
        for kind in figures
    }
    results['tick_cpu_ratio_to_floor'] = {
        k: _divide(results['tick_cpu_us']['controller'][k], us)
        for k, us in results['tick_cpu_us']['echo'].items()
        if k in controller
    }


def _divide(top: Optional[float], bottom: Optional[float]) -> Optional[float]:
    """Return ``top / bottom``, or ``None`` if either is missing or ``bottom`` is not positive."""
    if top is None or bottom is None or bottom <= 0:
        return None
    return top / bottom


def _latency(probe, settings, domain, folder, results, say) -> None:
    """Echo and controller in alternating rounds, states at LATENCY_STATE_HZ."""
    pooled: Dict[str, List[float]] = {'echo': [], 'controller': []}
    medians: Dict[str, List[float]] = {'echo': [], 'controller': []}
    for round_ in range(settings['latency_rounds']):
        for kind in ('echo', 'controller'):
            say(f'latency, round {round_ + 1}: {kind} ...')
            figure = measure_node(
                probe,
                kind,
                LATENCY_CONTROLLER_HZ if kind == 'controller' else LATENCY_STATE_HZ,
                LATENCY_STATE_HZ,
                settings['latency_seconds'],
                domain,
                folder,
            )
            latencies = figure['latencies']
            assert isinstance(latencies, list)
            if not latencies:
                raise BenchError(f'no {kind} answer matched in latency round {round_ + 1}')
            pooled[kind] += latencies
            medians[kind].append(float(np.median(latencies)))
    latency = {kind: percentiles(values, 1e3) for kind, values in pooled.items()}
    results['latency_ms'] = latency
    results['latency_ratio_to_floor'] = _ratio(latency['controller'], latency['echo'], 'median')
    results['latency_p99_ratio_to_floor'] = _ratio(latency['controller'], latency['echo'], 'p99')
    results['latency_round_ratios'] = [
        c / e for c, e in zip(medians['controller'], medians['echo'])
    ]


def _ratio(top: Dict[str, Optional[float]], bottom: Dict[str, Optional[float]], key: str) -> float:
    """Return ``top[key] / bottom[key]`` (both figures exist: the latencies are not empty)."""
    numerator, denominator = top[key], bottom[key]
    assert numerator is not None and denominator is not None
    return numerator / denominator


def _closed_loops(probe, settings, domain, folder, results, say) -> None:
    """Run the controller against driver_arm at each of LOOP_RATES (and the echo floor)."""
    loops: Dict[str, Dict[str, Any]] = {'controller': {}, 'echo': {}}
    for rate in LOOP_RATES:
        kinds = ('controller', 'echo') if rate in ECHO_LOOP_RATES else ('controller',)
        for kind in kinds:
            what = ', the echo node in its place' if kind == 'echo' else ''
            say(f'realtime closed loop at {rate:g} Hz{what} ...')
            figure = closed_loop(probe, rate, settings['loop_seconds'], domain, folder, kind)
            figure['latency_ms'] = {
                k: (None if v is None else v * 1e3) for k, v in figure.pop('latency_s').items()
            }
            loops[kind][_key(rate)] = figure
    results['fresh_command_share'] = {
        k: v['fresh_command_share'] for k, v in loops['controller'].items()
    }
    results['closed_loop'] = loops['controller']
    results['echo_fresh_command_share'] = {
        k: v['fresh_command_share'] for k, v in loops['echo'].items()
    }
    results['closed_loop_echo'] = loops['echo']


# -- the goals ----------------------------------------------------------------------------------
def _difference(top: Optional[float], bottom: Optional[float]) -> Optional[float]:
    return None if top is None or bottom is None else top - bottom


def goals(results: Dict[str, Any]) -> List[Dict[str, Any]]:
    """Return each goal of issue 22, judged against the floor measured in the same run.

    Each row: ``goal`` (what), ``bound`` (on ``value``), ``value`` (the ratio to the floor, or
    the difference from it), ``controller`` and ``floor`` (the two figures it is made of) and
    ``met``. A figure that could not be measured (``None``) misses its goal.
    """
    echo_p99 = results.get('echo_period_p99_error', {}).get('1000')
    node_p99 = results['node_period_p99_error'].get('1000')
    tick_cpu = results.get('tick_cpu_us', {})
    latency = results['latency_ms']
    rows = [
        (
            "controller CPU per sample / echo floor's, 1 kHz",
            f'<= {GOAL_TICK_CPU_RATIO:g}',
            results.get('tick_cpu_ratio_to_floor', {}).get('1000'),
            tick_cpu.get('controller', {}).get('1000'),
            tick_cpu.get('echo', {}).get('1000'),
            lambda v: v <= GOAL_TICK_CPU_RATIO,
        ),
        (
            "controller at 1 kHz: achieved / requested rate - echo floor's",
            f'>= -{GOAL_RATE_BELOW_ECHO:g}',
            _difference(
                results['node_rate_ratio'].get('1000'),
                results.get('echo_rate_ratio', {}).get('1000'),
            ),
            results['node_rate_ratio'].get('1000'),
            results.get('echo_rate_ratio', {}).get('1000'),
            lambda v: v >= -GOAL_RATE_BELOW_ECHO - 1e-12,
        ),
        (
            "controller at 1 kHz: p99 period error / echo floor's",
            f'<= {GOAL_PERIOD_P99_RATIO:g}',
            _divide(node_p99, echo_p99),
            node_p99,
            echo_p99,
            lambda v: v <= GOAL_PERIOD_P99_RATIO,
        ),
        (
            "state -> command latency / echo floor's (medians)",
            f'<= {GOAL_LATENCY_RATIO:g}',
            results['latency_ratio_to_floor'],
            latency['controller']['median'],
            latency['echo']['median'],
            lambda v: v <= GOAL_LATENCY_RATIO,
        ),
        (
            'driver ticks with a fresh command at 500 Hz',
            f'>= {GOAL_FRESH_500:g}',
            results['fresh_command_share'].get('500'),
            results['fresh_command_share'].get('500'),
            None,
            lambda v: v >= GOAL_FRESH_500,
        ),
        (
            "fresh commands at 1 kHz - echo floor's in the same loop",
            f'>= -{GOAL_FRESH_BELOW_ECHO:g}',
            _difference(
                results['fresh_command_share'].get('1000'),
                results.get('echo_fresh_command_share', {}).get('1000'),
            ),
            results['fresh_command_share'].get('1000'),
            results.get('echo_fresh_command_share', {}).get('1000'),
            lambda v: v >= -GOAL_FRESH_BELOW_ECHO - 1e-12,
        ),
        (
            "lockstep loop at 1 kHz: real-time factor / echo loop's",
            f'>= {GOAL_LOCKSTEP_RATIO:g}',
            results.get('lockstep_ratio_to_floor'),
            results['lockstep_realtime_factor'],
            results.get('lockstep_echo_realtime_factor'),
            lambda v: v >= GOAL_LOCKSTEP_RATIO,
        ),
        (
            "recorder msg/s without a drop / bare subscriber's",
            f'>= {GOAL_RECORDER_RATIO:g}',
            results.get('recorder_ratio_to_floor'),
            results['recorder_msgs_per_s'],
            results.get('recorder_floor_msgs_per_s'),
            lambda v: v >= GOAL_RECORDER_RATIO,
        ),
    ]
    return [
        {
            'goal': name,
            'bound': bound,
            'value': value,
            'controller': ours,
            'floor': floor,
            'met': value is not None and bool(check(value)),
        }
        for name, bound, value, ours, floor, check in rows
    ]


def _fmt(value: Any, spec: str = '.3g') -> str:
    return 'n/a' if value is None else format(value, spec)


def format_report(results: Dict[str, Any]) -> str:
    """Format the results as a readable table, goals last."""
    lines: List[str] = []
    m = results['machine']
    lines.append(
        f'ftde bench{" --quick" if results["quick"] else ""}: {m["cpu"]}, {m["cores"]} cores, '
        f'Python {m["python"]}, numpy {m["numpy"]}, {m["rmw"]}; load average '
        f'{m["load_average_at_start"][0]:.1f} at start, {m["load_average_at_end"][0]:.1f} at '
        f'end; {results["wall_s"]:.0f} s'
    )
    lines.append('')
    lines.append(
        f'{"core step(), µs":<16} {"n=2 median":>10} {"p99":>7} {"n=7 median":>11} {"p99":>7}'
    )
    for law, sizes in results['core_step_us'].items():
        p99 = results['core_step_p99_us'][law]
        lines.append(
            f'{law:<16} {sizes["2"]:>10.2f} {p99["2"]:>7.2f} {sizes["7"]:>11.2f} {p99["7"]:>7.2f}'
        )
    lines.append('')
    lines.append(
        f'{"controller node":<16} {"rate ratio":>10} {"period err p50":>15} {"p99":>6} '
        f'{"max":>6} {"at reader p99":>14} {"input p99":>10}   echo: rate ratio, p99 err'
    )
    for rate, ratio in results['node_rate_ratio'].items():
        error = results['node_period_error'][rate]
        echo = (
            f'   {results["echo_rate_ratio"][rate]:.3f}, '
            f'{_fmt(results["echo_period_p99_error"][rate], ".2f")}'
            if rate in results.get('echo_rate_ratio', {})
            else '   (not run)'
        )
        lines.append(
            f'{rate + " Hz":<16} {ratio:>10.3f} {_fmt(error["p50"], ".3f"):>15} '
            f'{_fmt(error["p99"], ".2f"):>6} {_fmt(error["max"], ".2f"):>6} '
            f'{_fmt(results["node_period_error_received"][rate]["p99"], ".2f"):>14} '
            f'{_fmt(results["node_input_period_error"][rate]["p99"], ".3f"):>10}{echo}'
        )
    lines.append(
        "(period error: of the node's publication times, DDS source timestamps; at reader: "
        "the reception timestamps; input: the pulse's own states)"
    )
    lines.append('')
    tick = results['tick_cpu']
    lines.append(
        f'CPU per sample, µs ({results["tick_cpu_source"]}): '
        + '; '.join(
            f'{rate} Hz controller {_fmt(figure["us_per_sample"], ".1f")} '
            f'({_fmt(figure["cpu_share"], ".0%")} of a core)'
            + (
                f', echo {_fmt(tick["echo"][rate]["us_per_sample"], ".1f")} '
                f'({_fmt(tick["echo"][rate]["cpu_share"], ".0%")}), ratio '
                f'{_fmt(results["tick_cpu_ratio_to_floor"].get(rate), ".2f")}'
                if rate in tick['echo']
                else ''
            )
            for rate, figure in tick['controller'].items()
        )
    )
    lines.append('')
    latency = results['latency_ms']
    lines.append(
        f'latency, states at {LATENCY_STATE_HZ:g} Hz (controller at {LATENCY_CONTROLLER_HZ:g} Hz),'
        f' ms: echo floor median {latency["echo"]["median"]:.3f} p99 '
        f'{latency["echo"]["p99"]:.3f}; controller median {latency["controller"]["median"]:.3f}'
        f' p99 {latency["controller"]["p99"]:.3f}; ratio median '
        f'{results["latency_ratio_to_floor"]:.2f}, p99 {results["latency_p99_ratio_to_floor"]:.2f}'
        f' (per round: {", ".join(f"{r:.2f}" for r in results["latency_round_ratios"])})'
    )
    lines.append('')
    lines.append(
        f'{"driver_arm loop":<16} {"fresh":>7} {"late ticks":>10} {"latency ms p50":>15} '
        f'{"p99":>6} {"RMS e (rad)":>12} {"median |dtau| (N m)":>20}'
    )
    rows = [(f'{rate} Hz', loop) for rate, loop in results['closed_loop'].items()]
    rows += [(f'{rate} Hz, echo', loop) for rate, loop in results['closed_loop_echo'].items()]
    for label, loop in rows:
        lines.append(
            f'{label:<16} {loop["fresh_command_share"]:>7.1%} {loop["late_ticks"]:>10.0f} '
            f'{_fmt(loop["latency_ms"]["median"], ".3f"):>15} '
            f'{_fmt(loop["latency_ms"]["p99"], ".2f"):>6} {loop["tracking_rms_rad"]:>12.2e} '
            f'{_fmt(loop["torque_step_nm"], ".3g"):>20}'
        )
    lines.append('')
    lock, floor = results['lockstep'], results['lockstep_echo']
    lines.append(
        'lockstep (arm_sim, controller, recorder; analytic, 1 kHz): '
        f'{lock["realtime_factor"]:.2f}x '
        f'real time ({lock["simulated_s"]:g} simulated s in {lock["wall_s"]:.2f} s); the echo '
        f'node in its place {floor["realtime_factor"]:.2f}x ({floor["wall_s"]:.2f} s)'
    )
    for label, key in (('recorder', 'recorder_loads'), ('bare subscriber', 'recorder_floor_loads')):
        lines.append(
            f'{label}: '
            + ', '.join(
                f'{load["topics"]}x{load["rate_per_topic"]:g}: {load["sent_per_s"]:.0f}/s sent, '
                f'{load["dropped"]} dropped'
                + (', blocked' if load.get('blocked') else '')
                + ('' if load.get('acked', True) else ', not all acknowledged')
                for load in results[key]
            )
        )
    if 'bag_read_msgs_per_s' in results:
        lines.append(
            f'bags: read {results["bag_read_msgs_per_s"]:,.0f} msg/s raw, '
            f'{results["bag_decode_msgs_per_s"]:,.0f} decoded; analysis (load_run + metrics) '
            f'{results["bag_analysis_msgs_per_s"]:,.0f} msg/s'
        )
    lines.append('')
    width = max(len(goal['goal']) for goal in results['goals'])
    lines.append(
        f'{"goal (each against the floor of this run)":<{width}} {"bound":>9} {"figure":>10} '
        f'{"ours":>10} {"floor":>10}'
    )
    for goal in results['goals']:
        lines.append(
            f'{goal["goal"]:<{width}} {goal["bound"]:>9} {_fmt(goal["value"], ".4g"):>10} '
            f'{_fmt(goal["controller"], ".4g"):>10} {_fmt(goal["floor"], ".4g"):>10}  '
            + ('met' if goal['met'] else 'MISSED')
        )
    return '\n'.join(lines)
