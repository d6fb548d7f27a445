# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Numerical checks of the stability conditions the laws rely on.

* (A5): the TDE error stays bounded only if ``‖I − M(q)⁻¹M̄‖ < 1`` over the
  workspace (Appendix A). :func:`tde_contraction` evaluates the left side.
* The observer–TDE loop of FT-TDE-OB: :func:`observer_tde_spectral_radius` gives
  the spectral radius of its discrete error dynamics at a sample period; see
  :mod:`ftde_control.core.observer` for the derivation.
"""

from __future__ import annotations

import itertools
import math
from typing import Callable, Sequence, Union

import numpy as np
from numpy.typing import ArrayLike

from .errors import ParameterError
from .linalg import FloatArray
from .observer import observer_correction_gains
from .params import ObserverGains, inertia_matrix


def configuration_grid(
    lower: ArrayLike, upper: ArrayLike, points_per_joint: int = 37
) -> FloatArray:
    """All combinations of ``points_per_joint`` evenly spaced values per joint.

    Args:
        lower, upper: joint bounds, shape (n,), rad.
        points_per_joint: grid resolution per joint (the grid has points_per_joint**n rows).

    Returns:
        Array of shape (points_per_joint**n, n).
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    if lower.shape != upper.shape or lower.ndim != 1:
        raise ParameterError('lower and upper must be vectors of equal length')
    axes = [np.linspace(lo, hi, points_per_joint) for lo, hi in zip(lower, upper)]
    return np.array(list(itertools.product(*axes)))


def tde_contraction(
    mass_matrix: Callable[[FloatArray], ArrayLike],
    inertia_bar: ArrayLike,
    configurations: Union[Sequence[ArrayLike], FloatArray],
) -> float:
    """``max_q ‖I − M(q)⁻¹ M̄‖₂`` over the given configurations: condition (A5) holds if < 1.

    Args:
        mass_matrix: callable q (n,) -> M(q) (n, n), kg·m² (a model's or a simulator's).
        inertia_bar: M̄, kg·m², in any form :class:`~ftde_control.core.params.TdeParams`
            takes: a scalar (times I), its diagonal (n,), or an (n, n) symmetric positive
            definite matrix (:func:`~ftde_control.core.params.inertia_matrix`).
        configurations: joint vectors, shape (m, n), rad, m >= 1 (e.g. :func:`configuration_grid`).

    Returns:
        The largest spectral norm found (dimensionless).

    Raises:
        ParameterError: no configurations, M̄ invalid or not n×n, or M(q) not n×n.
    """
    grid = np.asarray(configurations, dtype=float)
    if grid.ndim != 2 or grid.shape[0] == 0:
        raise ParameterError(
            f'configurations must be m >= 1 joint vectors, shape (m, n); got shape {grid.shape}'
        )
    n = grid.shape[1]
    # the same reading of M̄ as TdeParams: a vector is diag(M̄), never a right-hand side
    inertia = inertia_matrix('inertia_bar', inertia_bar, n)
    identity = np.eye(n)
    worst = 0.0
    for q in grid:
        mass = np.asarray(mass_matrix(q), dtype=float)
        if mass.shape != (n, n):
            raise ParameterError(f'mass_matrix(q) must have shape ({n}, {n}), got {mass.shape}')
        worst = max(worst, float(np.linalg.norm(identity - np.linalg.solve(mass, inertia), 2)))
    return worst


def observer_tde_error_matrix(
    gains: ObserverGains, filter_time_constant: float, dt: float
) -> FloatArray:
    """One-period map of the per-joint error ``(q − q̂, q̇ − q̂̇, w − ŵ)`` of observer + TDE.

    For a locally constant uncertainty ``w``, the observer of
    :class:`~ftde_control.core.observer.HighGainObserver` and the (filtered) TDE fed by
    its acceleration estimate form a three-state current estimator with gains
    ``(k1, k2, β k2 / dt)``, ``β = 1 − exp(−dt/T_w)`` (β = 1 for T_w = 0).

    Returns:
        Array of shape (3, 3); the loop is stable at ``dt`` iff its spectral radius is < 1.
    """
    if dt <= 0.0:
        raise ParameterError(f'dt must be > 0, got {dt!r}')
    k1, k2 = observer_correction_gains(gains, dt)
    beta = 1.0 if filter_time_constant == 0.0 else -math.expm1(-dt / filter_time_constant)
    transition = np.array([[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    correction = np.array([[k1], [k2], [beta * k2 / dt]]) @ np.array([[1.0, 0.0, 0.0]])
    matrix: FloatArray = (np.eye(3) - correction) @ transition
    return matrix


def observer_tde_spectral_radius(
    gains: ObserverGains, filter_time_constant: float, dt: float
) -> float:
    """Spectral radius of :func:`observer_tde_error_matrix`; < 1 means the loop is stable."""
    return float(
        np.max(
            np.abs(np.linalg.eigvals(observer_tde_error_matrix(gains, filter_time_constant, dt)))
        )
    )
