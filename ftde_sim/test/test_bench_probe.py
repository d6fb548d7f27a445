# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The latency part's arithmetic (ftde_sim.bench.probe), on made-up arrivals: no DDS."""

from __future__ import annotations

import pytest

from ftde_sim.bench.probe import Received, echo_latencies

START, END = 100.0, 101.0


def test_only_the_answers_to_the_windows_states_count():
    received = Received()
    # a backlog of the bring-up (states before the window) pours in at its start, 2 s late
    received.commands += [(START + 0.01 * i, [START - 2.0 + 0.01 * i]) for i in range(5)]
    # the window's own states, each answered 0.5 ms later
    received.commands += [(START + t + 5e-4, [START + t]) for t in (0.1, 0.2)]
    latencies = echo_latencies(received, START, END)
    assert latencies == pytest.approx([5e-4, 5e-4])


def test_an_answer_after_the_window_is_left_out():
    received = Received()
    received.commands += [(START + 0.5, [START + 0.499]), (END + 0.2, [END - 0.1])]
    assert echo_latencies(received, START, END) == pytest.approx([1e-3])
