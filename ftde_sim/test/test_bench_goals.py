# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The bench's goals and report (ftde_sim.bench.report), on made-up figures: no DDS.

Every goal is a ratio to (or a difference from) the floor measured in the same run.
"""

from __future__ import annotations

import copy

import pytest

from ftde_sim.bench.counter import counted
from ftde_sim.bench.report import format_report, goals

RATES = ('500', '1000', '2000')


def _errors(p99):
    return {'p50': p99 / 4, 'p99': p99, 'max': p99 * 3}


def _cpu(us, rate):
    return {
        'us_per_sample': us,
        'cpu_s': us * 3e-3,
        'samples': 3000,
        'wall_s': 3.0,
        'cpu_share': us * float(rate) * 1e-6,
    }


def _loop(fresh):
    return {
        'fresh_command_share': fresh,
        'late_ticks': 2,
        'latency_ms': {'median': 1.0, 'p99': 2.0, 'max': 5.0},
        'tracking_rms_rad': 1e-4,
        'torque_step_nm': 0.1,
    }


def _load(rate, dropped=0):
    return {
        'topics': 5,
        'rate_per_topic': rate,
        'sent': 3 * 5 * rate,
        'recorded': 3 * 5 * rate - dropped,
        'dropped': dropped,
        'blocked': False,
        'acked': True,
        'ack_wait_s': 0.1,
        'sent_per_s': 5.0 * rate,
    }


@pytest.fixture
def results():
    """Return a full run's figures where every goal sits exactly on its bound."""
    return {
        'quick': False,
        'machine': {
            'cpu': 'test',
            'cores': 2,
            'python': '3.11',
            'numpy': '2',
            'rmw': 'rmw',
            'load_average_at_start': [1.0, 1.0, 1.0],
            'load_average_at_end': [1.0, 1.0, 1.0],
        },
        'wall_s': 200.0,
        'core_step_us': {'ft_tde': {'2': 5.0, '7': 10.0}},
        'core_step_p99_us': {'ft_tde': {'2': 6.0, '7': 12.0}},
        'node_rate_ratio': {'500': 1.0, '1000': 0.990, '2000': 0.9},
        'node_period_error': {r: _errors(0.5) for r in RATES},
        'node_period_p99_error': {'500': 0.5, '1000': 0.5, '2000': 1.0},
        'node_period_error_received': {r: _errors(0.6) for r in RATES},
        'node_input_period_error': {r: _errors(0.01) for r in RATES},
        'echo_rate_ratio': {'500': 1.0, '1000': 0.995, '2000': 0.95},
        'echo_period_p99_error': {'500': 0.4, '1000': 0.4, '2000': 0.8},
        'tick_cpu': {
            'controller': {r: _cpu(150.0, r) for r in RATES},
            'echo': {r: _cpu(100.0, r) for r in RATES},
        },
        'tick_cpu_source': 'clock',
        'tick_cpu_us': {'controller': {r: 150.0 for r in RATES}, 'echo': {r: 100.0 for r in RATES}},
        'tick_cpu_ratio_to_floor': {r: 1.5 for r in RATES},
        'latency_ms': {
            'controller': {'median': 1.25, 'p99': 2.0, 'max': 3.0},
            'echo': {'median': 1.0, 'p99': 1.5, 'max': 2.0},
        },
        'latency_hz': {'states': 500.0, 'controller': 1000.0},
        'latency_ratio_to_floor': 1.25,
        'latency_p99_ratio_to_floor': 2.0 / 1.5,
        'latency_round_ratios': [1.25],
        'fresh_command_share': {'500': 0.99, '1000': 0.95},
        'closed_loop': {'500': _loop(0.99), '1000': _loop(0.95)},
        'echo_fresh_command_share': {'1000': 0.96},
        'closed_loop_echo': {'1000': _loop(0.96)},
        'lockstep_realtime_factor': 0.8,
        'lockstep': {'realtime_factor': 0.8, 'simulated_s': 4.5, 'wall_s': 5.625},
        'lockstep_echo_realtime_factor': 1.0,
        'lockstep_echo': {'realtime_factor': 1.0, 'simulated_s': 4.5, 'wall_s': 4.5},
        'lockstep_ratio_to_floor': 0.8,
        'recorder_msgs_per_s': 8000.0,
        'recorder_loads': [_load(1600.0), _load(2000.0, dropped=3)],
        'recorder_floor_msgs_per_s': 10000.0,
        'recorder_floor_loads': [_load(2000.0)],
        'recorder_ratio_to_floor': 0.8,
        'flood_rate_ratio': 0.985,
        'flood_states_per_s': 19000.0,
        'flood': {
            'controller_hz': 1000.0,
            'state_hz': 20000.0,
            'rate_ratio': 0.985,
            'period_error': _errors(0.7),
            'states_per_s': 19000.0,
            'tick_cpu_us': 300.0,
        },
    }


def test_a_run_on_every_bound_meets_every_goal(results):
    rows = goals(results)
    assert len(rows) == 9
    assert [row['met'] for row in rows] == [True] * 9, rows
    cpu = rows[0]
    assert (cpu['value'], cpu['controller'], cpu['floor']) == (1.5, 150.0, 100.0)
    assert rows[1]['value'] == pytest.approx(-0.005)
    assert rows[2]['value'] == pytest.approx(1.25)
    assert rows[5]['value'] == pytest.approx(-0.01)
    assert rows[8]['value'] == pytest.approx(-0.005)


@pytest.mark.parametrize(
    'change, missed',
    [
        ({'tick_cpu_ratio_to_floor': {'1000': 1.51}}, 0),
        ({'node_rate_ratio': {'500': 1.0, '1000': 0.989, '2000': 0.9}}, 1),
        ({'echo_period_p99_error': {'1000': 0.39}}, 2),
        ({'latency_ratio_to_floor': 1.26}, 3),
        ({'fresh_command_share': {'500': 0.989, '1000': 0.95}}, 4),
        ({'echo_fresh_command_share': {'1000': 0.961}}, 5),
        ({'lockstep_ratio_to_floor': 0.79}, 6),
        ({'recorder_ratio_to_floor': 0.79}, 7),
        ({'flood_rate_ratio': 0.984}, 8),
    ],
)
def test_each_goal_is_missed_just_past_its_bound_and_only_that_one(results, change, missed):
    results.update(change)
    met = [row['met'] for row in goals(results)]
    assert met == [i != missed for i in range(9)], met


def test_a_flood_the_bench_could_not_send_is_not_judged(results):
    results['flood']['states_per_s'] = 1900.0  # under twice the controller's 1 kHz
    row = goals(results)[8]
    assert row['value'] is None and not row['met'], row


def test_a_floor_not_measured_misses_its_goal(results):
    del results['echo_fresh_command_share']
    results['echo_period_p99_error'] = {'1000': None}
    results['tick_cpu_ratio_to_floor'] = {}
    rows = goals(results)
    assert [rows[i]['value'] for i in (0, 2, 5)] == [None, None, None]
    assert not any(rows[i]['met'] for i in (0, 2, 5))


def test_the_report_shows_each_goal_with_the_controller_and_its_floor(results):
    quick = copy.deepcopy(results)  # a quick run: the echo at 1 kHz only
    for key in ('echo_rate_ratio', 'echo_period_p99_error'):
        quick[key] = {'1000': quick[key]['1000']}
    quick['tick_cpu']['echo'] = {'1000': quick['tick_cpu']['echo']['1000']}
    for figures in (results, quick):
        figures['goals'] = goals(figures)
        report = format_report(figures)
        table = report[report.index('goal (each against the floor') :].splitlines()[1:]
        assert len(table) == 9 and all(line.endswith('  met') for line in table), report
        assert 'echo 100.0' in report and 'controller 150.0' in report  # CPU per sample, µs
        assert 'the echo node in its place 1.00x' in report
        assert 'bare subscriber: 5x2000: 10000/s sent, 0 dropped' in report
        assert 'states at 19000/s (20000 asked), 300 us CPU per command' in report
    assert '(not run)' in format_report(quick)
    results['latency_ratio_to_floor'] = 1.3
    results['goals'] = goals(results)
    assert format_report(results).count('MISSED') == 1


def test_the_counters_last_line_gives_its_count():
    assert counted('counter counted 12345 messages') == 12345
    assert counted('counter matched /bench0') is None
    assert counted('counter counted many messages') is None
