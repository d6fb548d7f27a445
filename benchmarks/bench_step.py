# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Benchmark: µs per controller step (``step()`` and ``step_floats()``) and reproduction speed.

``ftde bench`` (``make bench``) measures ``step()`` as part of its run (:mod:`ftde_sim.bench.core`,
which this script uses); this script adds ``step_floats()``, the paper runs' speed and the
import cost. Run with ``.venv/bin/python benchmarks/bench_step.py``. Timings are medians over
repeated batches, measured side by side in one process; quote them as such.
"""

from __future__ import annotations

import platform
import statistics
import subprocess
import sys

import numpy as np

from ftde_sim.bench.core import GOAL_STEP_US, LAWS, step_times_us
from ftde_sim.cli import freeze_loaded_objects
from ftde_sim.reproduce import run_paper_scenario

GOAL_SPEEDUP = 100.0


def step_time_us(law: str, n: int, floats: bool = False) -> float:
    """Median over 15 batches of 2000 calls of a batch's mean ``step`` (or ``step_floats``), µs."""
    return step_times_us(law, n, floats=floats)[2]


def reproduction_speed(repeats: int = 7, duration: float = 5.0):
    """Median wall seconds per simulated second of each law's paper run (plant + law + logging).

    Measured as ``ftde reproduce`` runs: after its imports, with the loaded objects frozen
    out of garbage collection (:func:`ftde_sim.cli.freeze_loaded_objects`).
    """
    freeze_loaded_objects()
    per_law = {law: [] for law in ('ft_tde', 'ft_tde_ob', 'fidc')}
    for _ in range(repeats):
        _, wall = run_paper_scenario(tuple(per_law), duration)
        for law, seconds in wall.items():
            per_law[law].append(seconds / duration)
    return {law: (statistics.median(values), max(values)) for law, values in per_law.items()}


def import_seconds(module: str, repeats: int = 5) -> float:
    """Median wall seconds of importing ``module`` in a fresh interpreter (numba's cache warm)."""
    code = f'import time; t = time.perf_counter(); import {module}; print(time.perf_counter() - t)'
    runs = [
        float(
            subprocess.run(
                [sys.executable, '-c', code], check=True, capture_output=True, text=True
            ).stdout
        )
        for _ in range(repeats)
    ]
    return statistics.median(runs)


def main() -> None:
    print(f'python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}')
    print(
        f'{"law":<10} {"step() n=2":>11} {"step() n=7":>11} {"step_floats n=2":>16} {"n=7":>6}'
        f'   µs per call; goal step() <= {GOAL_STEP_US:g} µs at n=7'
    )
    for law in LAWS:
        small, large = step_time_us(law, 2), step_time_us(law, 7)
        small_floats, large_floats = (
            step_time_us(law, 2, floats=True),
            step_time_us(law, 7, floats=True),
        )
        verdict = 'ok' if large <= GOAL_STEP_US else 'MISSED'
        print(
            f'{law:<10} {small:>11.2f} {large:>11.2f} {small_floats:>16.2f} {large_floats:>6.2f}'
            f'   {verdict}'
        )
    print()
    print(
        f'{"paper run":<10} {"wall s / sim s":>14} {"x real time":>12} {"slowest run":>12}'
        f'   median of 7 runs of 5 s; goal >= {GOAL_SPEEDUP:g}x'
    )
    for law, (ratio, worst) in reproduction_speed().items():
        speedup = 1.0 / ratio
        verdict = 'ok' if speedup >= GOAL_SPEEDUP else 'MISSED'
        print(f'{law:<10} {ratio:>14.4f} {speedup:>11.0f}x {1.0 / worst:>11.0f}x   {verdict}')
    print()
    print(
        'one-time cost: import ftde_sim.plants (numba loads the compiled arm) '
        f'{import_seconds("ftde_sim.plants"):.2f} s'
        f', import numpy {import_seconds("numpy"):.2f} s (fresh interpreters, medians of 5)'
    )


if __name__ == '__main__':
    main()
