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
from typing import Any, Callable, Dict, List, Optional, Set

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
from .report import divide, goals

#: the controller node's rates, Hz
NODE_RATES = (500.0, 1000.0, 2000.0)
#: the realtime closed loop's rates, Hz
LOOP_RATES = (500.0, 1000.0)
#: the latency runs: states at this rate, the controller at twice it (every state finds a
#: sample due, so the figure is the path, not the wait for the controller's next tick)
LATENCY_STATE_HZ = 500.0
LATENCY_CONTROLLER_HZ = 1000.0
#: tries of a latency round in which no answer reached the bench within its window (beside
#: make test's load, the first echo round once had none of 2,230 answers there)
LATENCY_ATTEMPTS = 3
#: the JointState flood: the controller at this rate, states at FLOOD_STATE_HZ (as fast as the
#: pulse can send, if slower); it keeps only the newest state between ticks
FLOOD_CONTROLLER_HZ = 1000.0
FLOOD_STATE_HZ = 20000.0
#: the driver_arm loop's rates at which the echo node takes the controller's place too
ECHO_LOOP_RATES = (1000.0,)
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
    sources: Set[str] = set()
    pulse = Pulse(probe.node.context, JOINTS)
    seconds = settings['node_seconds']

    def measure(kind: str, rate: float, state_hz: float, tag: str) -> Dict[str, Any]:
        probe.clear()
        since = time.time()
        with start_node(kind, rate, domain, folder, tag) as node:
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
            # the CPU read at the window's ends (its first state 0.1 s in, past the node's
            # first answers), so that both sides of the ratio are the window's
            run = pulse.run(state_hz, seconds + 0.2, node, cpu.seconds, (0.1, 0.1 + seconds))
            start = float(run.published[0]) + 0.1
            window = run.window(start, start + seconds)
            figure = node_rate_figures(window, rate, seconds)
            figure['tick_cpu'] = tick_cpu(run)
            figure['states_per_s'] = window.published.size / seconds
        probe.watch_commands(True)
        probe.drain()
        return figure

    try:
        for rate in NODE_RATES:
            kinds = ('echo', 'controller') if rate in settings['echo_rates'] else ('controller',)
            for kind in kinds:
                say(f'{kind} at {rate:g} Hz ...')
                figures[kind][_key(rate)] = measure(kind, rate, rate, _key(rate))
        say(f'controller at {FLOOD_CONTROLLER_HZ:g} Hz, states at {FLOOD_STATE_HZ:g} Hz ...')
        flood = measure('controller', FLOOD_CONTROLLER_HZ, FLOOD_STATE_HZ, 'flood')
    finally:
        pulse.close()
    results['flood'] = {
        'controller_hz': FLOOD_CONTROLLER_HZ,
        'state_hz': FLOOD_STATE_HZ,
        **{k: v for k, v in flood.items() if k != 'tick_cpu'},
        'tick_cpu_us': flood['tick_cpu']['us_per_sample'],
    }
    results['flood_rate_ratio'] = flood['rate_ratio']
    results['flood_states_per_s'] = flood['states_per_s']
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
        k: divide(results['tick_cpu_us']['controller'][k], us)
        for k, us in results['tick_cpu_us']['echo'].items()
        if k in controller
    }


def _latency(probe, settings, domain, folder, results, say) -> None:
    """Echo and controller in alternating rounds, states at LATENCY_STATE_HZ."""
    pooled: Dict[str, List[float]] = {'echo': [], 'controller': []}
    medians: Dict[str, List[float]] = {'echo': [], 'controller': []}
    repeated = 0
    for round_ in range(settings['latency_rounds']):
        for kind in ('echo', 'controller'):
            for attempt in range(1, LATENCY_ATTEMPTS + 1):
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
                if latencies:
                    break
                # none of the answers reached this (loaded) process within the round's window
                if attempt == LATENCY_ATTEMPTS:
                    raise BenchError(
                        f'no {kind} answer matched in latency round {round_ + 1}, '
                        f'{LATENCY_ATTEMPTS} times'
                    )
                repeated += 1
                say(f'latency, round {round_ + 1}: no {kind} answer came in the window; again')
            pooled[kind] += latencies
            medians[kind].append(float(np.median(latencies)))
    latency = {kind: percentiles(values, 1e3) for kind, values in pooled.items()}
    results['latency_ms'] = latency
    results['latency_hz'] = {'states': LATENCY_STATE_HZ, 'controller': LATENCY_CONTROLLER_HZ}
    results['latency_rounds_repeated'] = repeated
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
