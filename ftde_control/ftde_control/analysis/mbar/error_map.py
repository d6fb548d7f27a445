# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The TDE error map of a law at a period: :class:`TdeLoop`.

Its derivation, for TDE on the measured velocity and for FT-TDE-OB's observer, is in the
docstring of :mod:`ftde_control.analysis.mbar`; this module evaluates it, per mode λ of
``M(q)⁻¹M̄`` (:meth:`TdeLoop.mode_radius`) or as the whole map at one configuration
(:meth:`TdeLoop.error_matrix`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import ArrayLike

from ...core.errors import ParameterError
from ...core.law_specs import LAWS
from ...core.linalg import FloatArray
from ...core.observer import observer_correction_gains
from ...core.params import ObserverGains

#: the laws with TDE, whose error map this module knows (the observer's for an observer law)
TDE_LAWS = tuple(name for name, spec in LAWS.items() if spec.uses_tde)


@dataclass(frozen=True)
class TdeLoop:
    """What the TDE error map depends on besides M(q) and M̄.

    Attributes:
        law: ``'ft_tde_ob'`` (observer + TDE), ``'ft_tde'`` or ``'tdc'`` (TDE on the measured
            velocity).
        period: the control period L, s (> 0).
        filter_time_constant: T_w of the TDE low-pass, s (>= 0); ``None``, the law's default
            (:attr:`~ftde_control.core.LawSpec.default_tde_filter_time_constant`: 4 ms for
            ft_tde_ob, 0 otherwise), as :func:`ftde_control.core.make_controller`.
        observer: the observer gains (h1, h2, ε) of ft_tde_ob (the paper's by default).

    Raises:
        ParameterError: an unknown law, a period not > 0 or a negative T_w.
    """

    law: str = 'ft_tde_ob'
    period: float = 1e-3
    filter_time_constant: Optional[float] = None
    observer: ObserverGains = ObserverGains()

    def __post_init__(self) -> None:
        if self.law not in TDE_LAWS:
            raise ParameterError(f'law {self.law!r} has no TDE; choose one of {list(TDE_LAWS)}')
        if not (self.period > 0.0 and math.isfinite(self.period)):
            raise ParameterError(f'period must be finite and > 0, got {self.period!r}')
        if self.filter_time_constant is not None and not self.filter_time_constant >= 0.0:
            raise ParameterError(
                f'filter_time_constant must be >= 0, got {self.filter_time_constant!r}'
            )

    @property
    def time_constant(self) -> float:
        """T_w in effect, s."""
        if self.filter_time_constant is None:
            default = LAWS[self.law].default_tde_filter_time_constant
            assert default is not None  # a law with TDE
            return default
        return self.filter_time_constant

    @property
    def beta(self) -> float:
        """The low-pass gain β = 1 − exp(−L/T_w) per period (1 without filter)."""
        tw = self.time_constant
        return 1.0 if tw == 0.0 else -math.expm1(-self.period / tw)

    def mode_matrices(self, ratios: ArrayLike) -> FloatArray:
        """Return the error map of each mode λ of ``M⁻¹M̄`` (see :mod:`ftde_control.analysis.mbar`).

        Args:
            ratios: eigenvalues λ of ``M(q)⁻¹M̄``, any shape S (dimensionless).

        Returns:
            Shape S + (1, 1), ``1 − βλ``, for ft_tde and tdc; S + (3, 3) for ft_tde_ob.
        """
        lam = np.asarray(ratios, dtype=float)
        beta, dt = self.beta, self.period
        if not LAWS[self.law].uses_observer:
            matrices: FloatArray = (1.0 - beta * lam)[..., np.newaxis, np.newaxis]
            return matrices
        k1, k2 = observer_correction_gains(self.observer, dt)
        transition = np.array([[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
        gains = np.zeros(lam.shape + (3, 1))
        gains[..., 0, 0] = k1
        gains[..., 1, 0] = k2
        gains[..., 2, 0] = lam * beta * k2 / dt
        correction = gains @ np.array([[1.0, 0.0, 0.0]])
        result: FloatArray = (np.eye(3) - correction) @ transition
        return result

    def mode_radius(self, ratios: ArrayLike) -> FloatArray:
        """Spectral radius ρ(λ) of each mode's map, same shape as ``ratios``."""
        lam = np.asarray(ratios, dtype=float)
        if not LAWS[self.law].uses_observer:
            radius: FloatArray = np.abs(1.0 - self.beta * lam)
            return radius
        eigenvalues = np.linalg.eigvals(self.mode_matrices(lam))
        radius = np.max(np.abs(eigenvalues), axis=-1)
        return radius

    def error_matrix(self, mass: ArrayLike, inertia_bar: ArrayLike) -> FloatArray:
        """Return the whole error map at one configuration, in joint coordinates.

        Args:
            mass: M(q), (n, n), kg·m².
            inertia_bar: M̄, (n, n), kg·m².

        Returns:
            ``I − β M⁻¹M̄``, (n, n), for ft_tde and tdc. For ft_tde_ob (3n, 3n) on the state
            ``(q − q̂, q̇ − q̂̇, −P s)`` stacked by kind (n positions, n velocities, n
            acceleration errors), with P = M⁻¹M̄ in place of λ.
        """
        ratio = np.linalg.solve(np.asarray(mass, dtype=float), np.asarray(inertia_bar, float))
        n = ratio.shape[0]
        identity = np.eye(n)
        beta, dt = self.beta, self.period
        if not LAWS[self.law].uses_observer:
            single: FloatArray = identity - beta * ratio
            return single
        k1, k2 = observer_correction_gains(self.observer, dt)
        transition = np.kron(
            np.array([[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]]), identity
        )
        correction = np.zeros((3 * n, 3 * n))
        correction[:n, :n] = k1 * identity
        correction[n : 2 * n, :n] = k2 * identity
        correction[2 * n :, :n] = (beta * k2 / dt) * ratio
        full: FloatArray = (np.eye(3 * n) - correction) @ transition
        return full
