# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Benchmark: median µs per controller step (n = 2 and n = 7) and reproduction speed.

Run with ``make bench`` (or ``.venv/bin/python benchmarks/bench_step.py``). Timings are
medians over repeated batches, measured side by side in one process; quote them as such.
"""

from __future__ import annotations

import platform
import statistics
import subprocess
import sys
import time

import numpy as np

from ftde_control.core import make_controller
from ftde_control.models import TABLE1_NOMINAL, TwoLinkModel
from ftde_sim.cli import freeze_loaded_objects
from ftde_sim.reproduce import run_paper_scenario

LAWS = ('ft_tde', 'ft_tde_ob', 'fidc', 'tdc')
GOAL_STEP_US = 20.0
GOAL_SPEEDUP = 100.0


class SevenJointModel:
    """A stand-in nominal model for FIDC at n = 7: configuration-dependent M, C q̇ and G."""

    n_joints = 7

    def __init__(self) -> None:
        self._base = np.diag([4.0, 3.5, 3.0, 2.0, 1.0, 0.5, 0.2])

    def mass_matrix(self, q):
        return self._base + 0.1 * np.diag(np.cos(q))

    def coriolis_vector(self, q, dq):
        return 0.05 * np.sin(q) * dq * dq

    def gravity_vector(self, q):
        return 2.0 * np.cos(q)


def _controller(law: str, n: int):
    params = {}
    if law == 'fidc':
        params['model'] = TwoLinkModel(TABLE1_NOMINAL) if n == 2 else SevenJointModel()
    elif n != 2:
        # a full (non-diagonal) M̄: the worst case of the M̄ and M̄⁻¹ products
        coupling = np.full((n, n), 0.05) + np.diag(np.linspace(4.0, 0.2, n))
        params['inertia_bar'] = coupling
    return make_controller(law, n, **params)


def step_time_us(
    law: str, n: int, floats: bool = False, batch: int = 2000, repeats: int = 15
) -> float:
    """Median over ``repeats`` batches of the mean time of one ``step`` (or ``step_floats``), µs."""
    controller = _controller(law, n)
    rng = np.random.default_rng(0)
    q = rng.uniform(-0.5, 0.5, n)
    dq = rng.uniform(-1.0, 1.0, n)
    q_ref, dq_ref, ddq_ref = q + 0.01, dq - 0.02, np.zeros(n)
    if floats:
        q, dq, q_ref, dq_ref, ddq_ref = (a.tolist() for a in (q, dq, q_ref, dq_ref, ddq_ref))
    step = controller.step_floats if floats else controller.step
    controller.reset(0.0, q)
    t = 0.0
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(batch):
            t += 1e-3
            step(t, q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=dq)
        samples.append((time.perf_counter() - start) / batch * 1e6)
    return statistics.median(samples)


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
