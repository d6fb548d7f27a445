# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Time-delay estimation of the lumped uncertainty, derived from eqs. (2)–(4).

From (2), ``M̄ q̈ + H = τ``, and (4), ``w = −M̄⁻¹H``, the uncertainty is
``w = q̈ − M̄⁻¹τ``. (Eq. (5) as printed reads ``ẋ2(t−L) − M̄⁻¹τ(t−L)`` with
``ẋ2 = q̈ − q̈_d``; used literally it drops ``q̈_d(t−L)`` and leaves a bias of the
size of the reference acceleration.) The estimate one sample late is

    ŵ_k = ā_{k−1} − M̄⁻¹ τ_{k−1}                                         (5, corrected)

where ``ā_{k−1}`` is the mean joint acceleration over ``[t_{k−1}, t_k]``, during which
the held torque ``τ_{k−1}`` acted, and L is the measured period ``t_k − t_{k−1}``.
An optional first-order low-pass of time constant T_w (exactly discretized:
``ŵ_k = ŵ_{k−1} + β (raw − ŵ_{k−1})``, ``β = 1 − exp(−L/T_w)``) is what makes the
observer-based law stable (see :mod:`ftde_control.core.observer`).

M̄ may depend on the configuration, ``M̄(q) = s·M(q)`` of a model (an extension beyond the
paper, :class:`~ftde_control.core.linalg.ConfigurationInertia`): ``τ_{k−1}`` is then
normalised with ``M̄(q_{k−1})``, the matrix it was computed with.

On a live loop ``τ_{k−1}`` may not be what acted: a command reaches the arm a delay after its
sample. :class:`CommandSchedule` keeps when each command took effect and gives the time average
of the torque that acted over the period instead (an extension beyond the paper, used by
:meth:`~ftde_control.core.laws.base.Controller.set_command_delay`; docs/live_loop.md).
"""

from __future__ import annotations

import bisect
import math
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .linalg import ConstantInertia, FloatArray, Floats, NominalInertia
from .params import TdeParams


class TimeDelayEstimator:
    """Estimates ``w = q̈ − M̄⁻¹τ`` (rad/s²) from one period of history.

    Vectors go in as sequences of n floats and come out as lists (see :mod:`.linalg`).

    Args:
        params: validated :class:`TdeParams` (M̄ and the filter time constant).
    """

    def __init__(self, params: TdeParams, inertia: Optional[NominalInertia] = None) -> None:
        self.params = params
        self.inertia_bar = params.inertia_bar
        self.inertia: NominalInertia = (
            ConstantInertia(params.inertia_bar) if inertia is None else inertia
        )
        # a constant M̄⁻¹ is applied directly: the paper's case costs no call for q
        self._constant_inverse = (
            self.inertia.inverse.apply if isinstance(self.inertia, ConstantInertia) else None
        )
        self._time_constant = params.filter_time_constant
        self.reset()

    def reset(self, q: Optional[Sequence[float]] = None) -> None:
        """Forget the history: ŵ = 0 and no torque applied yet, at the configuration q (n)."""
        self.estimate_list: Floats = [0.0] * self.params.n_joints
        self._normalized_torque: Floats = [0.0] * self.params.n_joints
        #: the configuration of the last accepted sample, where its torque was computed
        self.configuration: Floats = [0.0] * self.params.n_joints if q is None else list(q)

    @property
    def estimate(self) -> FloatArray:
        """The committed ŵ, shape (n,), rad/s²."""
        return np.array(self.estimate_list)

    def propose_from_velocity(
        self,
        dt: float,
        *,
        velocity: Sequence[float],
        previous_velocity: Sequence[float],
        applied_torque: Optional[Sequence[float]] = None,
    ) -> Floats:
        """Propose ŵ from the velocities at both ends of the last ``dt`` s.

        Eq. (5, corrected) with the mean acceleration ``ā = (q̇_k − q̇_{k−1}) / dt``:
        ``ŵ_k = ā − M̄⁻¹τ_{k−1}``, low-passed if T_w > 0. Pure: nothing changes until
        :meth:`accept`, so a step that fails loses nothing. The vectors are keyword-only,
        as in :meth:`~ftde_control.core.laws.base.Controller.step`: the two velocities cannot
        trade places unnoticed.

        Args:
            dt: the period L = t_k − t_{k−1} > 0, s.
            velocity: q̇_k at its end, n floats, rad/s.
            previous_velocity: q̇_{k−1} at its start, n floats, rad/s.
            applied_torque: the torque τ_{k−1} (n, N·m) that acted over the period if it was
                measured; by default, the one committed by the last :meth:`accept`.

        Returns:
            ŵ, n floats, rad/s².
        """
        normalized = (
            self._normalized_torque
            if applied_torque is None
            else self.normalize(applied_torque, self.configuration)
        )
        if self._time_constant == 0.0:
            return [(v - v0) / dt - b for v, v0, b in zip(velocity, previous_velocity, normalized)]
        beta = -math.expm1(-dt / self._time_constant)  # exact discretization of the low-pass
        return [
            w + beta * ((v - v0) / dt - b - w)
            for w, v, v0, b in zip(self.estimate_list, velocity, previous_velocity, normalized)
        ]

    def normalize(self, torque: Sequence[float], q: Sequence[float]) -> Floats:
        """``M̄(q)⁻¹τ`` for a torque (n) N·m at the configuration q (n) rad, in rad/s²."""
        return self.inertia.solve(q, torque)

    def accept(
        self, estimate: Sequence[float], torque: Sequence[float], q: Sequence[float]
    ) -> Floats:
        """Commit ``estimate`` (n) and the torque (n) N·m applied from now at q; returns M̄⁻¹τ."""
        self.estimate_list = list(estimate)
        if self._constant_inverse is not None:
            self._normalized_torque = self._constant_inverse(torque)
        else:
            self.configuration = list(q)
            self._normalized_torque = self.inertia.solve(q, torque)
        return self._normalized_torque


class CommandSchedule:
    """When each command takes effect on the arm, and the torque that acted over a period.

    Eq. (5) needs the torque that acted over ``[t_{k−1}, t_k]``; on a lockstep loop it is
    ``τ_{k−1}``, the one computed at ``t_{k−1}``. On a live loop a command reaches the arm a
    delay δ after the stamp of its sample, and the arm holds the previous one until then, so
    over the period the torque is ``τ_{k−2}`` for min(δ, L) and ``τ_{k−1}`` after (with δ > L,
    older commands). Assuming ``τ_{k−1}`` then feeds TDE the difference ``τ_{k−1} − τ_{k−2}``
    as uncertainty, which the law cancels one period later: a loop that diverges for
    δ ≳ 0.7 L on the paper's arm without the TDE low-pass (docs/live_loop.md).

    The schedule keeps each command with the time it takes effect, ``stamp + δ``, and the arm
    applies the command that arrived last (as a held topic does): :meth:`acted` is the time
    average of that piecewise-constant torque over a period. Before any command, the arm holds
    ``initial_torque`` (zero by default: what :meth:`TimeDelayEstimator.reset` assumes).
    Torques are kept in N·m; with a configuration-dependent M̄ the average is normalised at
    the configuration of the period's start, where the newest of them was computed.

    Args:
        n_joints: n.
    """

    def __init__(self, n_joints: int) -> None:
        self.n_joints = n_joints
        self.reset()

    def reset(self, initial_torque: Optional[Sequence[float]] = None) -> None:
        """Forget every command: the arm holds ``initial_torque`` (n floats, N·m; zero)."""
        held = [0.0] * self.n_joints if initial_torque is None else list(initial_torque)
        #: (effect time s, sequence number, torque n floats), sorted by (effect time, number)
        self._entries: List[Tuple[float, int, Floats]] = [(-math.inf, 0, held)]
        self._count = 0

    def add(self, effect_time: float, torque: Sequence[float]) -> None:
        """Record that ``torque`` (n floats, N·m) acts from ``effect_time`` (s) on."""
        self._count += 1
        bisect.insort(self._entries, (float(effect_time), self._count, list(torque)))

    def retime_last(self, effect_time: float, torque: Optional[Sequence[float]] = None) -> None:
        """Move the last added command to ``effect_time`` (s): its delay has been measured.

        ``torque`` (n floats, N·m), if given, replaces its torque: what was actually sent.
        """
        if self._count == 0:
            return
        index = next(i for i, entry in enumerate(self._entries) if entry[1] == self._count)
        _, number, kept = self._entries.pop(index)
        held = kept if torque is None else list(torque)
        bisect.insort(self._entries, (float(effect_time), number, held))

    def forget_before(self, t: float) -> None:
        """Drop the commands overwritten before ``t`` (s): keep the one acting at t and later."""
        acting = bisect.bisect_right(self._entries, (t, math.inf)) - 1
        if acting > 0:
            del self._entries[:acting]

    def acted(
        self, start: float, end: float, measured: Optional[Sequence[float]] = None
    ) -> Optional[Floats]:
        """Return the time average of the torque acting over ``[start, end]`` (s), N·m.

        Args:
            start, end: the period, s.
            measured: the torque (n floats, N·m) the arm reports it applies at ``end``, if
                any: it replaces the schedule's torque on the last piece of the period (the
                schedule says since when, the arm says what), which also accounts for a lost
                or limited command in this period (the schedule itself is not changed: a
                sample and an arrival at the same instant would make it ambiguous which
                command the report belongs to).

        Returns:
            n floats; or ``None`` when, without ``measured``, the last command added acted over
            the whole period, which is what TDE assumes without a schedule (so zero delay
            changes nothing, to the bit). A single torque acting throughout is returned as it
            is, unrounded.
        """
        entries = self._entries
        first = bisect.bisect_right(entries, (start, math.inf)) - 1  # acting at start
        last = bisect.bisect_left(entries, (end, -math.inf))  # the first taking effect at/after end
        if last - first <= 1:
            if measured is not None:
                return list(measured)
            if entries[first][1] == self._count:
                return None
            return list(entries[first][2])
        total = [0.0] * self.n_joints
        span = end - start
        for index in range(first, last):
            begin = max(entries[index][0], start)
            finish = entries[index + 1][0] if index + 1 < last else end
            weight = (finish - begin) / span
            torque = entries[index][2] if measured is None or index + 1 < last else measured
            for i in range(self.n_joints):
                total[i] += weight * torque[i]
        return total
