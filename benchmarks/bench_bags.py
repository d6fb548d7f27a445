# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Benchmark: recorder throughput without drops, and bag reading speed.

The measurement is :mod:`ftde_sim.bench.recorder`, which ``ftde bench`` (``make bench``) runs
as one of its parts; this script runs that part alone, every load of ``LOADS`` (it does not
stop at the first drop), and prints each. A publisher in this process sends 2-joint
JointState messages to a real ``recorder`` process over FastDDS for 3 s per load; the bag is
read back and counted. Then the largest bag is read back as raw CDR and decoded.
Run with ``.venv/bin/python benchmarks/bench_bags.py``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import rclpy
from rclpy.context import Context
from rclpy.signals import SignalHandlerOptions

from ftde_control.processes import pick_domain_id
from ftde_sim.bench.recorder import LOADS, read_speed, record_load

SECONDS = 3.0


def main() -> None:
    """Run every load, print a table, then the reading speed of the largest bag."""
    with tempfile.TemporaryDirectory() as folder, pick_domain_id() as claim:
        context = Context()
        rclpy.init(
            context=context,
            domain_id=claim.domain_id,
            signal_handler_options=SignalHandlerOptions.NO,
        )
        print(f'recorder over FastDDS, {SECONDS:g} s per load, JointState with 2 joints')
        print(
            f'{"topics":>6} {"rate/topic":>10} {"sent msg/s":>11} {"sent":>7} '
            f'{"recorded":>9} {"dropped":>8}'
        )
        largest = None
        try:
            for topics, rate in LOADS:
                result = record_load(context, claim.domain_id, Path(folder), topics, rate, SECONDS)
                print(
                    f'{topics:>6} {rate:>10.0f} {result["sent_per_s"]:>11.0f} '
                    f'{result["sent"]:>7} {result["recorded"]:>9} {result["dropped"]:>8}'
                )
                largest = Path(str(result['bag']))
        finally:
            rclpy.try_shutdown(context=context)
        assert largest is not None  # LOADS is not empty
        reading = read_speed(largest)
        print()
        print(
            f'reading {reading["messages"]:.0f} messages: {reading["raw_msgs_per_s"]:,.0f} msg/s '
            f'raw, {reading["decoded_msgs_per_s"]:,.0f} msg/s decoded (median of 3)'
        )


if __name__ == '__main__':
    main()
