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
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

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
        as in :meth:`~ftde_control.core.laws.Controller.step`: the two velocities cannot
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
