# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Benchmark: how well the ROS loop keeps 1 kHz in realtime mode (arm, controller, recorder).

Runs ``ftde demo --mode realtime`` (three processes over FastDDS, the arm stepping on the
wall clock whether or not a command came in time) several times and prints, per run: the
share of the arm's 1 ms steps the controller answered, the controller's sample periods
(median, 99th percentile, largest), the response time and the RMS tracking error.
Run with ``.venv/bin/python benchmarks/bench_realtime.py [runs] [backend]``.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
from pathlib import Path

import numpy as np

from ftde_control.analysis.bags import load_run
from ftde_sim.demo import run_demo


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    backend = sys.argv[2] if len(sys.argv) > 2 else 'pybullet'
    duration = 5.0
    print(f'ftde demo --mode realtime --backend {backend}, ft_tde_ob, {duration:g} s, {runs} runs')
    print(
        f'{"run":>3} {"answered":>9} {"period p50":>11} {"p99":>6} {"max":>6} {"response":>9} '
        f'{"RMS e j1 / j2 (rad)":>22}'
    )
    answered, p99s, rms = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for run in range(runs):
            out = Path(tmp) / f'run{run}'
            summary = run_demo(out, backend, 'ft_tde_ob', duration, 'realtime', show_progress=False)
            periods_ms = np.diff(load_run(out / 'bag').t) * 1e3
            metrics = summary['metrics']
            share = summary['samples'] / (duration * 1000.0)
            p99 = float(np.percentile(periods_ms, 99))
            answered.append(share)
            p99s.append(p99)
            rms.append(max(metrics['rms_error_rad']))
            response = metrics['response_time_s']
            print(
                f'{run:>3} {share:>8.1%} {np.median(periods_ms):>9.2f}ms {p99:>6.1f} '
                f'{periods_ms.max():>6.1f} '
                f'{"never" if response is None else f"{response:.3f} s":>9} '
                f'{" / ".join(f"{v:.2g}" for v in metrics["rms_error_rad"]):>22}'
            )
    print(
        f'median: answered {statistics.median(answered):.1%}, '
        f'period p99 {statistics.median(p99s):.1f} ms, '
        f'worst-joint RMS {statistics.median(rms):.2g} rad'
    )


if __name__ == '__main__':
    main()
