# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""`ftde bench --quick --json`: the figures' schema, and a guard against gross slowdowns only.

The bench claims its own ROS domain (as `ftde demo` does) and runs real processes over DDS.
Every bound is a ratio with generous slack, never an absolute time: the goals themselves are
benchmarks (docs/benchmarks.md), not tests, and this must hold on a busy 2-core machine.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import time

import pytest

from ftde_control.processes import find_executable
from ftde_msgs_py.testing import private_domain

pytestmark = pytest.mark.slow

LAWS = ('ft_tde', 'ft_tde_ob', 'fidc', 'tdc')
NODE_RATES = ('500', '1000', '2000')
LOOP_RATES = ('500', '1000')


def _number(value) -> bool:
    return isinstance(value, (int, float)) and math.isfinite(value)


@pytest.fixture(scope='module')
def run_folder(tmp_path_factory):
    return tmp_path_factory.mktemp('bench')


@pytest.fixture(scope='module')
def logs(run_folder):
    return run_folder / 'logs'


@pytest.fixture(scope='module')
def figures(run_folder, logs):
    out = run_folder / 'bench.json'
    run = subprocess.run(
        [find_executable('ftde_control', 'ftde'), 'bench', '--quick', '--json', str(out)]
        + ['--logs', str(logs)],
        env={**os.environ, 'PYTHONUNBUFFERED': '1'},
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert 'MISSED' in run.stdout or 'met' in run.stdout, run.stdout  # the goals' table
    # a goal missed is a figure, not a failure: the bench exits 0 either way (checked above)
    return json.loads(out.read_text())


def test_the_json_holds_every_figure_of_the_issue(figures):
    assert figures['quick'] is True
    assert set(figures['core_step_us']) == set(LAWS)
    for law in LAWS:
        assert set(figures['core_step_us'][law]) == {'2', '7'}
        assert all(_number(v) and v > 0 for v in figures['core_step_us'][law].values())
    ratios = figures['node_rate_ratio']
    assert set(ratios) == set(NODE_RATES) and all(_number(v) for v in ratios.values()), ratios

    def unmeasured(rate: str, value) -> bool:
        # a period takes two answers in the window: beside make test-under-load's load the
        # pulse once took none at 2 kHz (ratio 0.0), and the bench writes null then; at 500 Hz
        # and 1 kHz test_no_gross_slowdown asks for answers (and a tenth of the rate at one)
        return value is None and ratios[rate] < 0.01

    assert set(figures['node_period_p99_error']) == set(NODE_RATES)
    for rate, p99 in figures['node_period_p99_error'].items():
        assert _number(p99) or unmeasured(rate, p99), (rate, p99, ratios)
    # the node's periods by its DDS source timestamps, and beside them what the reader saw
    # and what the pulse itself sent (its own jitter, so that a reader can judge the figure)
    for key in ('node_period_error', 'node_period_error_received', 'node_input_period_error'):
        assert set(figures[key]) == set(NODE_RATES), key
        for rate, errors in figures[key].items():
            if key != 'node_input_period_error' and unmeasured(rate, errors['p99']):
                assert errors == {'p50': None, 'p99': None, 'max': None}, (key, rate, errors)
                continue
            assert all(_number(errors[k]) and errors[k] >= 0 for k in ('p50', 'p99', 'max'))
            assert errors['p50'] <= errors['p99'] <= errors['max'], (key, rate, errors)
    assert all(isinstance(n, int) and n >= 0 for n in figures['node_missed_by_reader'].values())
    assert set(figures['fresh_command_share']) == set(LOOP_RATES)
    for key in ('latency_ratio_to_floor', 'lockstep_realtime_factor', 'recorder_msgs_per_s'):
        assert _number(figures[key]), (key, figures[key])
    assert figures['machine']['cores'] >= 1
    goals = figures['goals']
    assert len(goals) == 9 and all(isinstance(goal['met'], bool) for goal in goals)
    assert all(set(goal) >= {'goal', 'bound', 'value', 'controller', 'floor'} for goal in goals)


def _positive(value) -> bool:
    return _number(value) and value > 0


def test_the_floors_of_issue_22_were_measured_in_the_same_run(figures, logs):
    # CPU per sample of the controller and of the echo node at 1 kHz (quick: the echo there
    # only), each the node's own process over the window, and their ratio
    cpu = figures['tick_cpu_us']
    assert set(cpu['controller']) == set(NODE_RATES) and '1000' in cpu['echo'], cpu
    assert all(_positive(us) for kind in cpu.values() for us in kind.values()), cpu
    for kind in ('controller', 'echo'):
        window = figures['tick_cpu'][kind]['1000']
        assert window['samples'] > 0 and window['wall_s'] > 0, window
        # a Python node answering 1000 states a second uses CPU, and no more than the 2+
        # cores of a machine (a gross check of the meter's units: s, not ticks or ns)
        assert 0.0 < window['cpu_share'] < figures['machine']['cores'], (kind, window)
    ratio = figures['tick_cpu_ratio_to_floor']['1000']
    assert ratio == pytest.approx(cpu['controller']['1000'] / cpu['echo']['1000'])
    assert _number(figures['echo_rate_ratio']['1000'])
    assert _number(figures['echo_period_p99_error']['1000'])
    # the echo node in the controller's place in the driver_arm loop and in the lockstep loop
    assert 0.0 <= figures['echo_fresh_command_share']['1000'] <= 1.0
    assert _positive(figures['lockstep_echo_realtime_factor']), figures['lockstep_echo']
    # the bare raw subscriber beside the recorder, on the same loads
    assert _positive(figures['recorder_floor_msgs_per_s']), figures['recorder_floor_loads']
    loads = [(load['topics'], load['rate_per_topic']) for load in figures['recorder_floor_loads']]
    assert loads[0] == (1, 1000), loads
    # the goals are judged against those floors, each given beside the controller's figure
    rows = {goal['goal']: goal for goal in figures['goals']}
    floors = [row['floor'] for name, row in rows.items() if 'at 500 Hz' not in name]
    assert all(_positive(floor) for floor in floors), rows
    # and the floors ran in this run: each echo node's log says it answered (this run's folder)
    for log in ('echo_1000.log', 'loop_echo_1000.log'):
        text = (logs / log).read_text()
        assert 'answered' in text and ' 0 joint states' not in text, (log, text[-500:])
    assert (logs / 'lockstep_echo' / 'bench_echo.log').exists()
    # the controller under a JointState flood: the states the pulse sent (beside make test's
    # load it reached 1,439/s of the 20,000 asked: then the goal is not judged), and the rate
    flood = figures['flood']
    assert _positive(flood['states_per_s']), flood
    assert _number(figures['flood_rate_ratio']) and _positive(flood['tick_cpu_us']), flood
    flooded = rows[next(name for name in rows if 'flood' in name)]
    assert (flooded['value'] is None) == (flood['states_per_s'] < 2 * flood['controller_hz'])
    assert 'started' in (logs / 'controller_flood.log').read_text()  # ran in this run


def test_no_gross_slowdown(figures):
    # a law at n = 7 costs a few times its n = 2 step (matrix products), not tens of times
    for law, sizes in figures['core_step_us'].items():
        assert sizes['7'] / sizes['2'] < 20.0, (law, sizes)
    # the controller keeps a tenth of its rate at the goals' rates (10x slower is gross): beside
    # two CPU hogs, a loop of ftde demo and the other tests (make test-under-load) 0.29 at 1 kHz
    # was seen in a quick run, 0.998 on a quiet machine. A node 10x slower is so at every rate,
    # and the quick run's windows are short: beside the same load one had 0.034 at 500 Hz (its
    # answers 24 ms apart throughout) and 0.68 at 1 kHz in the same run, so the better of the
    # two is judged, and the other must answer at all. Not at 2 kHz: there the probe, a Python
    # process taking 4000 messages a second, is the limit under load (0.012 was seen beside
    # the same load, with 0.74 at 500 Hz and 0.65 at 1 kHz in the same run)
    ratios = figures['node_rate_ratio']
    assert max(ratios['500'], ratios['1000']) > 0.1, ratios
    assert min(ratios['500'], ratios['1000']) > 0.0, ratios
    # its latency within ten times that of a bare echo node on the same path, when the run
    # shows that the machine let the node keep its rate: beside make test-under-load's load a
    # quick run's controller answered at 0.39 and 0.36 of 500 Hz and 1 kHz, and its latency
    # was 41 times the echo's (10.7 ms against 0.26, median): a starved process, not slow code
    latency_ratio = figures['latency_ratio_to_floor']
    assert latency_ratio > 0.0, figures['latency_ms']
    if min(ratios['500'], ratios['1000']) >= 0.9:
        assert latency_ratio < 10.0, (figures['latency_ms'], ratios)
    else:
        print(f'latency ratio {latency_ratio:.1f} not judged: node rate ratios {ratios}')
    # the driver stand-in gets a fresh command on most ticks at 500 Hz, when the machine let
    # the same loop with the echo node get them at 1 kHz (beside make test's workers and two
    # CPU hogs 0.47 was seen, and 0.37 at 1 kHz: starved processes, the driver's too)
    if figures['echo_fresh_command_share']['1000'] >= 0.9:
        assert figures['fresh_command_share']['500'] > 0.5, figures['closed_loop']
    else:
        assert figures['fresh_command_share']['500'] > 0.0, figures['closed_loop']
    assert 0.0 <= figures['fresh_command_share']['1000'] <= 1.0
    # the lockstep loop against the same loop with the echo node, in the same run: beside two
    # CPU hogs and make test's other workers the loop itself ran at 0.09x real time
    assert figures['lockstep_ratio_to_floor'] > 0.1, (figures['lockstep'], figures['lockstep_echo'])
    # the recorder keeps up with at least the smallest load (1 topic at 1 kHz)
    assert figures['recorder_msgs_per_s'] > 500.0, figures['recorder_loads']


def _nodes_on(domain: int) -> list:
    """Return the pids of the ftde nodes running on ROS domain ``domain``."""
    found = []
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            environ = open(f'/proc/{entry}/environ', 'rb').read().split(b'\0')
            command = open(f'/proc/{entry}/cmdline', 'rb').read()
        except OSError:
            continue  # ended meanwhile, or another user's
        if f'ROS_DOMAIN_ID={domain}'.encode() in environ and b'/lib/ftde_' in command:
            found.append(int(entry))
    return found


def test_sigterm_stops_the_bench_and_its_nodes(tmp_path):
    """SIGTERM's default would end the bench at once and leave its nodes running, unclaimed."""
    with private_domain() as claim:
        domain = claim.domain_id  # free now; the bench claims it itself
    bench = subprocess.Popen(
        [find_executable('ftde_control', 'ftde'), 'bench', '--quick']
        + ['--domain-id', str(domain), '--logs', str(tmp_path)],
        env={**os.environ, 'PYTHONUNBUFFERED': '1'},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        lines = []
        for line in bench.stderr:
            lines.append(line)
            if line.startswith('controller at 500 Hz'):
                break
        deadline = time.monotonic() + 60.0
        while not _nodes_on(domain) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _nodes_on(domain), lines  # a node of the bench runs
        bench.send_signal(signal.SIGTERM)
        code = bench.wait(timeout=60)
        rest = bench.stderr.read()
    finally:
        if bench.poll() is None:
            bench.kill()
            bench.wait()
    assert code == 128 + signal.SIGTERM, ''.join(lines) + rest
    assert 'stopped by SIGTERM; its nodes were stopped' in rest, rest
    deadline = time.monotonic() + 10.0
    while _nodes_on(domain) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _nodes_on(domain)
