# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The wall time of one ``Controller.step()`` per law, n = 2 and n = 7, in this process.

Every law at both sizes is timed in one run, batch after batch, so that the machine's noise
falls on all of them alike; quote medians (and ratios between them).
"""

from __future__ import annotations

import statistics
import time
from typing import Any, Dict, List, Tuple

import numpy as np

from ftde_control.core import LAWS as LAW_SPECS
from ftde_control.core import make_controller
from ftde_control.models import TABLE1_NOMINAL, TwoLinkModel

#: every law of the registry
LAWS = tuple(LAW_SPECS)
SIZES = (2, 7)
#: the goal of the issue: at most this many µs per ``step()`` at n = 7, every law
GOAL_STEP_US = 20.0


class SevenJointModel:
    """A stand-in nominal model for FIDC at n = 7: configuration-dependent M, C q̇ and G."""

    n_joints = 7

    def __init__(self) -> None:
        """Build the constant part of M (kg m²)."""
        self._base = np.diag([4.0, 3.5, 3.0, 2.0, 1.0, 0.5, 0.2])

    def mass_matrix(self, q):
        """M(q), kg m²."""
        return self._base + 0.1 * np.diag(np.cos(q))

    def coriolis_vector(self, q, dq):
        """C(q, q̇) q̇, N m."""
        return 0.05 * np.sin(q) * dq * dq

    def gravity_vector(self, q):
        """G(q), N m."""
        return 2.0 * np.cos(q)


def make_law(law: str, n: int):
    """Return the law ``law`` for n joints; n = 7 with a full (non-diagonal) M̄, the worst case."""
    params: Dict[str, Any] = {}
    if LAW_SPECS[law].needs_model:
        params['model'] = TwoLinkModel(TABLE1_NOMINAL) if n == 2 else SevenJointModel()
    elif n != 2:
        # a full (non-diagonal) M̄: the worst case of the M̄ and M̄⁻¹ products
        coupling = np.full((n, n), 0.05) + np.diag(np.linspace(4.0, 0.2, n))
        params['inertia_bar'] = coupling
    return make_controller(law, n, **params)


def step_times_us(
    law: str, n: int, floats: bool = False, batch: int = 2000, repeats: int = 15
) -> Tuple[float, float, float]:
    """Time ``step`` (or ``step_floats``) of one law: µs per call.

    Each call is timed on its own (``perf_counter_ns``, which adds about 0.1 µs) after a
    warm-up batch; ``repeats`` batches of ``batch`` calls.

    Returns:
        The median and the 99th percentile of the single calls, and the median over the
        batches of a batch's mean (bench_step.py's figure before the calls were timed singly).
    """
    controller = make_law(law, n)
    rng = np.random.default_rng(0)
    q = rng.uniform(-0.5, 0.5, n)
    dq = rng.uniform(-1.0, 1.0, n)
    q_ref, dq_ref, ddq_ref = q + 0.01, dq - 0.02, np.zeros(n)
    if floats:
        q, dq, q_ref, dq_ref, ddq_ref = (a.tolist() for a in (q, dq, q_ref, dq_ref, ddq_ref))
    step = controller.step_floats if floats else controller.step
    controller.reset(0.0, q)
    t = 0.0
    clock = time.perf_counter_ns
    for _ in range(batch):  # warm-up
        t += 1e-3
        step(t, q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=dq)
    singles: List[int] = []
    means: List[float] = []
    for _ in range(repeats):
        start_batch = clock()
        for _ in range(batch):
            t += 1e-3
            start = clock()
            step(t, q, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref, dq=dq)
            singles.append(clock() - start)
        means.append((clock() - start_batch) / batch * 1e-3)
    calls = np.asarray(singles, dtype=float) * 1e-3
    return float(np.median(calls)), float(np.percentile(calls, 99)), statistics.median(means)


def core_step(quick: bool = False) -> Dict[str, Dict[str, Dict[str, float]]]:
    """``step()`` of every law at n = 2 and 7: ``{'median': {law: {'2': µs, '7': µs}}, 'p99': …}``.

    The laws and sizes are interleaved batch by batch (one batch of each in turn, several
    rounds), so that a slow spell of the machine hits all of them; each figure is the median
    over the rounds of a batch's median (or 99th percentile) of single calls, µs.
    """
    batch, rounds = (500, 4) if quick else (2000, 10)
    singles: Dict[Tuple[str, int], List[float]] = {(law, n): [] for law in LAWS for n in SIZES}
    p99s: Dict[Tuple[str, int], List[float]] = {key: [] for key in singles}
    for _ in range(rounds):
        for law, n in singles:
            median, p99, _mean = step_times_us(law, n, batch=batch, repeats=1)
            singles[law, n].append(median)
            p99s[law, n].append(p99)
    return {
        'median': {
            law: {str(n): statistics.median(singles[law, n]) for n in SIZES} for law in LAWS
        },
        'p99': {law: {str(n): statistics.median(p99s[law, n]) for n in SIZES} for law in LAWS},
    }
