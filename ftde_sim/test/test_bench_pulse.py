# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The node-rate part's arithmetic (ftde_sim.bench.pulse), on made-up timestamps: no DDS."""

from __future__ import annotations

import numpy as np
import pytest

from ftde_sim.bench.pulse import PulseRun, node_rate_figures, period_errors, tick_cpu

RATE = 1000.0


def _run(source, sequence, received=None, published=None) -> PulseRun:
    source = np.asarray(source, dtype=float)
    return PulseRun(
        published=np.asarray(source if published is None else published, dtype=float),
        source=source,
        received=source + 5e-4 if received is None else np.asarray(received, dtype=float),
        sequence=np.asarray(sequence, dtype=np.int64),
    )


def test_period_errors_are_fractions_of_the_period():
    times = np.array([0.0, 1e-3, 2.5e-3, 3.5e-3])  # intervals 1.0, 1.5, 1.0 periods
    errors = period_errors(times, RATE)
    assert errors['p50'] == pytest.approx(0.0, abs=1e-9)
    assert errors['max'] == pytest.approx(0.5)
    assert period_errors(np.array([1.0]), RATE) == {'p50': None, 'p99': None, 'max': None}


def test_a_command_the_reader_dropped_is_no_period_error_and_still_counts():
    # the node published 10 commands a period apart; the reader lost the 5th (sequence 4)
    sequence = np.array([0, 1, 2, 3, 5, 6, 7, 8, 9])
    figures = node_rate_figures(_run(sequence * 1e-3, sequence), RATE, seconds=0.01)
    assert figures['missed_by_reader'] == 1
    assert figures['rate_ratio'] == pytest.approx(1.0)
    assert figures['period_error']['max'] == pytest.approx(0.0, abs=1e-6)


def test_a_late_command_shows_at_the_source_and_the_order_is_the_writers():
    # the 4th command went out half a period late; the reader took them out of order
    source = np.array([0.0, 1e-3, 2e-3, 3.5e-3, 4e-3, 5e-3])
    order = np.array([1, 0, 2, 3, 5, 4])
    figures = node_rate_figures(_run(source[order], order), RATE, seconds=0.006)
    assert figures['period_error']['max'] == pytest.approx(0.5, abs=1e-6)
    assert figures['period_error']['p50'] == pytest.approx(0.0, abs=1e-6)
    assert figures['missed_by_reader'] == 0


def test_the_window_keeps_what_was_sent_in_it():
    run = _run(np.arange(10) * 1e-3, np.arange(10))
    window = run.window(2e-3, 5e-3)
    assert window.sequence.tolist() == [2, 3, 4, 5]
    assert window.published.size == 4


def test_cpu_per_command_is_the_meters_rise_over_the_commands_between_its_readings():
    # commands a period apart; the meter (CPU s) read at 10.5 and 20.5 ms: commands 11..20
    # were published between them, 2 ms of CPU, so 200 µs each; the reader lost one (15)
    sequence = np.array([i for i in range(30) if i != 15])
    run = _run(sequence * 1e-3, sequence)
    run.meter = np.array([[10.5e-3, 1.000], [20.5e-3, 1.002]])
    figures = tick_cpu(run)
    assert figures['samples'] == 10
    assert figures['us_per_sample'] == pytest.approx(200.0)
    assert figures['cpu_share'] == pytest.approx(0.2)


def test_cpu_per_command_needs_two_readings_and_a_command():
    run = _run(np.arange(5) * 1e-3, np.arange(5))
    assert tick_cpu(run)['us_per_sample'] is None  # no reading
    run.meter = np.array([[10.0, 1.0], [11.0, 1.5]])  # no command between them
    assert tick_cpu(run)['us_per_sample'] is None


def test_the_window_keeps_the_readings_in_it():
    run = _run(np.arange(10) * 1e-3, np.arange(10))
    run.meter = np.array([[1e-3, 0.5], [4e-3, 0.6], [9e-3, 0.7]])
    assert run.window(2e-3, 5e-3).meter.tolist() == [[4e-3, 0.6]]
