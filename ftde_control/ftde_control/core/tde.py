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
"""

from __future__ import annotations

import math

import numpy as np

from .params import TdeParams


class TimeDelayEstimator:
    """Estimates ``w = q̈ − M̄⁻¹τ`` (rad/s²) from one period of history.

    Args:
        params: validated :class:`TdeParams` (M̄ and the filter time constant).
    """

    def __init__(self, params: TdeParams) -> None:
        self.params = params
        self.inertia_bar = params.inertia_bar
        self._inertia_bar_inv = np.linalg.inv(params.inertia_bar)
        self._time_constant = params.filter_time_constant
        self.estimate = np.zeros(params.n_joints)
        self.previous_normalized_torque = np.zeros(params.n_joints)

    def reset(self) -> None:
        """Forget the history: ŵ = 0 and no torque applied yet."""
        self.estimate = np.zeros(self.params.n_joints)
        self.previous_normalized_torque = np.zeros(self.params.n_joints)

    def propose(self, mean_acceleration: np.ndarray, dt: float) -> np.ndarray:
        """The next estimate from the mean acceleration (n,) rad/s² over the last ``dt`` s.

        Pure: nothing changes until :meth:`accept`, so a step that fails loses nothing.

        Returns:
            ŵ, shape (n,), rad/s².
        """
        raw = mean_acceleration - self.previous_normalized_torque
        if self._time_constant == 0.0:
            return raw
        beta = -math.expm1(-dt / self._time_constant)
        return self.estimate + beta * (raw - self.estimate)

    def accept(self, estimate: np.ndarray, torque: np.ndarray) -> np.ndarray:
        """Commit ``estimate`` (n,) and the torque (n,) N·m applied from now; returns M̄⁻¹τ."""
        self.estimate = estimate
        self.previous_normalized_torque = self._inertia_bar_inv @ torque
        return self.previous_normalized_torque

