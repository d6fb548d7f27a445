# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde bench``'s goals and report: each goal judged against the floor of the same run.

:func:`goals` turns the figures of :func:`~ftde_sim.bench.runner.run_bench` into one row per
goal of issue 22, each a ratio to (or a difference from) a floor measured in the same run;
:func:`format_report` prints the figures as tables, the goals last.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional

#: the goals' bounds, each on a ratio to (or a difference from) the floor of the same run
GOAL_TICK_CPU_RATIO = 1.5
GOAL_RATE_BELOW_ECHO = 0.005
GOAL_FLOOD_RATE_BELOW_UNFLOODED = 0.005
GOAL_PERIOD_P99_RATIO = 1.25
GOAL_LATENCY_RATIO = 1.25
GOAL_FRESH_500 = 0.99
GOAL_FRESH_BELOW_ECHO = 0.01
GOAL_LOCKSTEP_RATIO = 0.8
GOAL_RECORDER_RATIO = 0.8


def divide(top: Optional[float], bottom: Optional[float]) -> Optional[float]:
    """Return ``top / bottom``, or ``None`` if either is missing or ``bottom`` is not positive."""
    if top is None or bottom is None or bottom <= 0:
        return None
    return top / bottom


def _difference(top: Optional[float], bottom: Optional[float]) -> Optional[float]:
    return None if top is None or bottom is None else top - bottom


def _flood_difference(results: Dict[str, Any]) -> Optional[float]:
    """Return the flooded rate ratio minus the unflooded one (``None``: the states were no flood).

    A flood is at least twice the controller's rate: a loaded bench process may send less.
    """
    flood = results.get('flood')
    if flood is None or flood['states_per_s'] < 2 * flood['controller_hz']:
        return None
    return _difference(results.get('flood_rate_ratio'), results['node_rate_ratio'].get('1000'))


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
            divide(node_p99, echo_p99),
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
        (
            'controller at 1 kHz under a 20 kHz JointState flood: rate - its rate without',
            f'>= -{GOAL_FLOOD_RATE_BELOW_UNFLOODED:g}',
            _flood_difference(results),
            results.get('flood_rate_ratio'),
            results['node_rate_ratio'].get('1000'),
            lambda v: v >= -GOAL_FLOOD_RATE_BELOW_UNFLOODED - 1e-12,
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
    flood = results.get('flood')
    if flood is not None:
        lines.append(
            f'{"1000 Hz, flooded":<16} {flood["rate_ratio"]:>10.3f} '
            f'{_fmt(flood["period_error"]["p50"], ".3f"):>15} '
            f'{_fmt(flood["period_error"]["p99"], ".2f"):>6} '
            f'{_fmt(flood["period_error"]["max"], ".2f"):>6}   states at '
            f'{flood["states_per_s"]:.0f}/s ({flood["state_hz"]:g} asked), '
            f'{_fmt(flood["tick_cpu_us"], ".0f")} us CPU per command'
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
    latency, hz = results['latency_ms'], results['latency_hz']
    lines.append(
        f'latency, states at {hz["states"]:g} Hz (controller at {hz["controller"]:g} Hz),'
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
