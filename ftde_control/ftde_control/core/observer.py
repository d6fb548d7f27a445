# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
r"""High-gain velocity observer of eq. (21), discretized so that it is stable at any period.

Coordinates
-----------
Eq. (21) is written in error coordinates ``x1 = q − q_d``, ``x2 = q̇ − q̇_d`` with the
input ``M̄⁻¹τ − q̈_d + ŵ``. Substituting ``x̂1 = q̂ − q_d``, ``x̂2 = p̂ − q̇_d`` gives the same
observer in joint coordinates::

    q̂' = p̂ + (h1/ε)(q − q̂)
    p̂' = u + (h2/ε²)(q − q̂),      u = M̄⁻¹τ + ŵ            (21, joint coordinates)

which is what is implemented: it needs no q̈_d and a jump of the reference does not
disturb it. Each joint has its own copy; the gains are shared.

Discretization
--------------
Explicit Euler of (21) maps the error poles λ (roots of ``s² + (h1/ε)s + h2/ε²``) to
``1 + λ dt``; with the paper's h1 = h2 = 1, ε = 1 ms and dt = 1 ms, ``|1 + λ dt| = 1``:
the boundary of stability. Instead the observer is a *current estimator* on the exact
ZOH model of the double integrator (u held over the period, as the torque is)::

    predict:  q̂⁻ = q̂ + dt p̂ + dt²/2 u,    p̂⁻ = p̂ + dt u
    correct:  r = q_k − q̂⁻,   q̂ = q̂⁻ + k1 r,   p̂ = p̂⁻ + k2 r

with (k1, k2) chosen so that the error map ``(I − K C) F`` has the poles ``exp(λ dt)`` of
the continuous observer (pole mapping). Its characteristic polynomial is
``z² − (2 − k1 − k2 dt) z + (1 − k1)``, hence

    k1 = 1 − exp(−(h1/ε) dt),      k2 = (1 + exp(−(h1/ε) dt) − 2 Re exp(λ dt)) / dt.

``|exp(λ dt)| = exp(Re λ dt) < 1`` for every dt > 0, so the observer is stable at any
period, and ``k1 → (h1/ε) dt``, ``k2 → (h2/ε²) dt`` as dt → 0: it converges to (21).
For a constant acceleration the prediction is exact, so there is no lag bias.

Coupling with TDE
-----------------
TDE (eq. 5, derived from (2)–(4)) estimates ``w = q̈ − M̄⁻¹τ``. Fed with the observer's
acceleration over the last period, ``(p̂_k − p̂_{k−1})/dt = u_{k−1} + k2 r_k / dt``, it
becomes ``ŵ_k = ŵ_{k−1} + (k2/dt) r_k``: an integrator of the observer's innovation, i.e.
a third observer state with gain ``h2/(ε² L)`` (L = dt). In continuous time the loop is
``s³ + (h1/ε)s² + (h2/ε²)s + h2/(ε² L)``, stable by Routh iff ``h1 L > ε``; with the
paper's gains at 1 kHz, ``h1 L = ε`` exactly, and the discrete loop has spectral radius
1.02: it diverges.

The construction chosen here keeps (21) and (22) as printed and filters the TDE with a
first-order low-pass of time constant T_w (the standard filtered TDE), which multiplies
the third gain by ``β = 1 − exp(−dt/T_w)``; the continuous condition becomes
``h1 (T_w + L) > ε``. The default T_w = 4 ε = 4 ms gives a discrete spectral radius of
0.75 at 1 kHz and < 1 for every period tested from 10 µs to 0.1 s
(:func:`ftde_control.core.stability.observer_tde_spectral_radius`, test_observer.py).
The price is an uncertainty estimate with a ~4 ms lag, which the H∞ term absorbs.
"""

from __future__ import annotations

import math
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .linalg import FloatArray
from .params import ObserverGains

_GAIN_CACHE_SIZE = 64


def observer_correction_gains(gains: ObserverGains, dt: float) -> Tuple[float, float]:
    """Pole-map the correction gains (k1, k2) of the current estimator at period ``dt`` (s).

    Returns:
        (k1, k2): k1 dimensionless, k2 in 1/s.
    """
    a = gains.h1 / gains.epsilon
    b = gains.h2 / gains.epsilon**2
    half_a_dt = 0.5 * a * dt
    discriminant = 0.25 * a * a - b  # (λ + a/2)², real or negative
    if discriminant > 0.0:
        oscillation = math.cosh(math.sqrt(discriminant) * dt)
    elif discriminant < 0.0:
        oscillation = math.cos(math.sqrt(-discriminant) * dt)
    else:
        oscillation = 1.0
    decay = math.exp(-half_a_dt)
    trace = 2.0 * decay * oscillation  # exp(λ1 dt) + exp(λ2 dt)
    determinant = decay * decay  # exp(λ1 dt) exp(λ2 dt) = exp(−a dt)
    k1 = -math.expm1(-a * dt)
    k2 = (1.0 + determinant - trace) / dt
    return k1, k2


class HighGainObserver:
    """Per-joint discrete high-gain observer of joint position and velocity (see module doc).

    Vectors go in as sequences of n floats and come out as lists (see :mod:`.linalg`).

    Args:
        gains: validated :class:`ObserverGains`.
        n_joints: number of joints n.
    """

    def __init__(self, gains: ObserverGains, n_joints: int) -> None:
        self.gains = gains
        self.n_joints = n_joints
        # gains by period: a fixed-rate loop measures only a few distinct float periods
        self._gains_by_period: Dict[float, Tuple[float, float]] = {}
        self.reset([0.0] * n_joints)

    def reset(self, q: Sequence[float], dq: Optional[Sequence[float]] = None) -> None:
        """Start from the measured position ``q`` (n) rad and velocity ``dq`` (n) rad/s.

        Starting at the measurement makes the initial innovation zero, which is what keeps
        the high-gain observer from peaking (Khalil & Praly 2014). ``dq`` defaults to rest.
        """
        self.position_list: List[float] = [float(x) for x in q]
        self.velocity_list: List[float] = (
            [0.0] * self.n_joints if dq is None else [float(x) for x in dq]
        )

    @property
    def position(self) -> FloatArray:
        """Committed position estimate, shape (n,), rad."""
        return np.array(self.position_list)

    @property
    def velocity(self) -> FloatArray:
        """Committed velocity estimate, shape (n,), rad/s."""
        return np.array(self.velocity_list)

    def propose(
        self, dt: float, q: Sequence[float], *, u: Sequence[float]
    ) -> Tuple[List[float], List[float]]:
        """Predict over ``dt`` under ``u``, then correct with the measured ``q`` (eq. 21).

        Pure: the estimate changes only on :meth:`accept`, so a failed step loses nothing.
        As in :meth:`~ftde_control.core.laws.base.Controller.step`, the time and the measured
        position are positional and the other vector is keyword-only.

        Args:
            dt: the period since the last estimate, > 0, s.
            q: measured position q_k, n floats, rad.
            u: the input ``M̄⁻¹τ + ŵ`` held over the period, n floats, rad/s².

        Returns:
            (position estimate, n floats in rad; velocity estimate, n floats in rad/s).
        """
        gains = self._gains_by_period.get(dt)
        if gains is None:
            if len(self._gains_by_period) >= _GAIN_CACHE_SIZE:  # jittery periods: keep it bounded
                self._gains_by_period.clear()
            gains = self._gains_by_period[dt] = observer_correction_gains(self.gains, dt)
        k1, k2 = gains
        half_dt = 0.5 * dt
        positions, velocities = [], []
        for position, velocity, measured, acceleration in zip(
            self.position_list, self.velocity_list, q, u
        ):
            velocity_prior = velocity + dt * acceleration
            position_prior = position + half_dt * (velocity + velocity_prior)
            innovation = measured - position_prior
            positions.append(position_prior + k1 * innovation)
            velocities.append(velocity_prior + k2 * innovation)
        return positions, velocities

    def accept(self, position: Sequence[float], velocity: Sequence[float]) -> None:
        """Commit an estimate returned by :meth:`propose`."""
        self.position_list = list(position)
        self.velocity_list = list(velocity)
