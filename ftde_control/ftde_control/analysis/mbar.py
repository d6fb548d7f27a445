# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
r"""Choosing the constant M̄ of TDE for an arm: condition (A5) and the TDE error map.

Pure numpy (no scipy: ftde_control does not depend on it). It works on any model with
``mass_matrix(q) -> (n, n)`` (kg·m²) and, if it has them, ``position_limits = (lower, upper)``
(rad), e.g.
:class:`ftde_control.models.UrdfModel` and :class:`ftde_control.models.TwoLinkModel`.

The TDE error map
-----------------
Plant (1) ``M(q) q̈ + N = τ`` (N: Coriolis, gravity, disturbance, slowly varying), law (6)
``τ_k = M̄ (b_k − ŵ_k)`` with ``b_k = q̈_d + v`` the bracket of (12)/(22), held over
``[t_k, t_k + L]``. Write ``P = M(q)⁻¹ M̄``. The acceleration over the period is

    a_k = P (b_k − ŵ_k) − M⁻¹N.

TDE (:mod:`ftde_control.core.tde`, eq. (5) derived from (2)–(4)) forms the raw estimate
``ā_k − M̄⁻¹τ_k = a_k − b_k + ŵ_k`` one period late and low-passes it,
``ŵ_{k+1} = ŵ_k + β (raw − ŵ_k)``, ``β = 1 − exp(−L/T_w)`` (β = 1 without filter). So

    ŵ_{k+1} = ŵ_k + β (d_k − P ŵ_k),        d_k = (P − I) b_k − M⁻¹N,

and the deviation ``s = ŵ − P⁻¹d`` from the estimate that would cancel the uncertainty obeys,
for b and N locally constant (the forcing terms ς1, ς2 of (A4)),

    s_{k+1} = (I − β M⁻¹M̄) s_k.                                        (TDE error map)

With β = 1 this is the paper's (A4), ``δ_t = E δ_{t−L} + …`` with ``E = I − M⁻¹M̄``: the
acceleration error ``δ_k = a_k − b_k = −P s_k`` obeys ``δ_{k+1} = P (I − βP) P⁻¹ δ_k``, the
same spectrum. The estimate converges iff the *spectral radius* of this map is < 1, which is
what (A5) is meant to guarantee: ``‖E‖₂ < 1`` is a sufficient condition only, and a poor one
on a coupled arm, because ``P`` is not symmetric: ``‖I − P‖₂`` can be large where every
eigenvalue of ``P`` is in the stable range (the full M(q0) of the iiwa scores 8.85 and
converges; the one diagonal that passes diverges).

The eigenvalues λ of ``P = M⁻¹M̄`` are those of the symmetric pencil ``(M̄, M)``: real and > 0
for symmetric positive definite M̄ and M. The map decouples into modes with
``1 − βλ``: stable iff ``0 < λ < 2/β``.

FT-TDE-OB feeds TDE the observer's acceleration instead (:mod:`ftde_control.core.observer`):
the observer's input is ``M̄⁻¹τ + ŵ = b``, its prediction error is driven by ``a − b = −P s``
and TDE integrates its innovation r with gain ``β k2 / L``. Per mode λ of P the error
``(q − q̂, q̇ − q̂̇, −λ s)`` obeys

    z_{k+1} = (I − K_λ C) F z_k,   F = [[1, L, L²/2], [0, 1, L], [0, 0, 1]],
    K_λ = (k1, k2, λ β k2 / L)ᵀ,   C = (1, 0, 0),

which is :func:`ftde_control.core.stability.observer_tde_error_matrix` with β replaced by λβ
(λ = 1: the model is exact). For the paper's observer, T_w = 4 ms at 1 kHz its radius is 0.75
at λ = 1 and < 1 for 0 < λ < about 4.3.

In both cases the radius of one mode is a function ρ(λ) that falls and then rises, so the
worst radius over a set of configurations is ``max(ρ(λ_min), ρ(λ_max))`` over the extreme
eigenvalues of the pencils: minimising it over M̄ is minimising the spread ``λ_max/λ_min`` of
``M(q)⁻¹M̄`` over the configurations (the shape of M̄), then choosing its scale.

What the map leaves out: the outer loop v. In closed loop the filtered TDE and v also need λ
not too *small* (v's gain is multiplied by λ; the 1-DOF tolerance measured for FT-TDE-OB is
λ in about 0.3–3), which is why a diagonal M̄ fails on the coupled iiwa near a pose where the
full M(q0) works. A proposal must be verified in closed loop (``ftde check-mbar``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple

import numpy as np
import yaml
from numpy.typing import ArrayLike

from ..core.errors import ParameterError
from ..core.law_specs import LAWS
from ..core.linalg import FloatArray
from ..core.observer import observer_correction_gains
from ..core.params import ObserverGains, inertia_matrix

#: range of a joint without finite limits (continuous), rad
CONTINUOUS_RANGE = (-math.pi, math.pi)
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
        """Return the error map of each mode λ of ``M⁻¹M̄`` (see the module docstring).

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


def _limits(model: Any) -> Tuple[FloatArray, FloatArray]:
    """Finite sampling bounds (lower, upper), each (n,), rad: [−π, π] where a limit is infinite."""
    n = int(model.n_joints)
    limits = getattr(model, 'position_limits', None)
    if limits is None:
        lower, upper = np.full(n, CONTINUOUS_RANGE[0]), np.full(n, CONTINUOUS_RANGE[1])
    else:
        lower = np.array(limits[0], dtype=float).reshape(n)
        upper = np.array(limits[1], dtype=float).reshape(n)
    infinite = ~(np.isfinite(lower) & np.isfinite(upper))
    lower[infinite] = CONTINUOUS_RANGE[0]
    upper[infinite] = CONTINUOUS_RANGE[1]
    if np.any(lower > upper):
        raise ParameterError(f'position limits with lower > upper: {lower}, {upper}')
    return lower, upper


def sample_configurations(
    model: Any,
    count: int,
    seed: Optional[int] = 0,
    *,
    center: Optional[ArrayLike] = None,
    half_width: Optional[float] = None,
) -> FloatArray:
    """Draw configurations uniformly within the joint limits (not a grid).

    Args:
        model: has ``n_joints`` and, optionally, ``position_limits = (lower, upper)``, each (n,),
            rad; a joint whose limits are infinite (continuous), or a model without limits
            (the two-link model), is sampled in [−π, π].
        count: number of configurations m, >= 1 (thousands for a 7-joint arm).
        seed: seed of numpy's default generator: the same seed gives the same sample.
        center, half_width: if ``half_width`` (rad, > 0) is given, sample only the box
            ``center ± half_width`` (center: n values, default the middle of the limits)
            intersected with the limits: the region the arm will work in.

    Returns:
        Shape (count, n), rad.

    Raises:
        ParameterError: count < 1, limits with lower > upper, a half width not > 0, a center
            of the wrong length or a box outside the limits.
    """
    if int(count) < 1:
        raise ParameterError(f'count must be >= 1, got {count!r}')
    lower, upper = _limits(model)
    if half_width is not None:
        if not half_width > 0.0:
            raise ParameterError(f'half_width must be > 0, got {half_width!r}')
        middle = 0.5 * (lower + upper) if center is None else np.asarray(center, dtype=float)
        if middle.shape != lower.shape:
            raise ParameterError(f'center must have {lower.size} values, got {middle.shape}')
        lower, upper = (
            np.maximum(lower, middle - half_width),
            np.minimum(upper, middle + half_width),
        )
        if np.any(lower > upper):
            raise ParameterError('the box center ± half_width lies outside the joint limits')
    rng = np.random.default_rng(seed)
    samples: FloatArray = rng.uniform(lower, upper, size=(int(count), lower.size))
    return samples


def _mass_matrices(model: Any, configurations: ArrayLike) -> FloatArray:
    grid = np.asarray(configurations, dtype=float)
    if grid.ndim == 1:
        grid = grid[np.newaxis, :]
    if grid.ndim != 2 or grid.shape[0] == 0:
        raise ParameterError(f'configurations must have shape (m, n), got {grid.shape}')
    masses = np.array([np.asarray(model.mass_matrix(q), dtype=float) for q in grid])
    n = grid.shape[1]
    if masses.shape[1:] != (n, n):
        raise ParameterError(f'mass_matrix(q) must be ({n}, {n}), got {masses.shape[1:]}')
    return masses


def _whiteners(masses: FloatArray) -> FloatArray:
    """``L⁻¹`` of each Cholesky factor ``M = L Lᵀ``, (m, n, n)."""
    try:
        factors = np.linalg.cholesky(masses)
    except np.linalg.LinAlgError as error:
        raise ParameterError(f'a mass matrix is not positive definite: {error}') from error
    whiteners: FloatArray = np.linalg.inv(factors)
    return whiteners


def _ratios(whiteners: FloatArray, inertia_bar: FloatArray) -> FloatArray:
    """Eigenvalues of ``M⁻¹M̄`` = of ``L⁻¹ M̄ L⁻ᵀ``, ascending, (m, n)."""
    pencil = whiteners @ inertia_bar @ np.swapaxes(whiteners, 1, 2)
    values: FloatArray = np.asarray(np.linalg.eigvalsh(pencil), dtype=float)
    return values


@dataclass(frozen=True)
class A5Point:
    """(A5) and the TDE error map at configurations.

    Attributes:
        norm: ``‖I − M(q)⁻¹M̄‖₂`` of (A5), shape (m,).
        spectral_radius: radius of the TDE error map of the loop, shape (m,).
        ratio_min, ratio_max: smallest and largest eigenvalue of ``M(q)⁻¹M̄``, shape (m,).
    """

    norm: FloatArray
    spectral_radius: FloatArray
    ratio_min: FloatArray
    ratio_max: FloatArray


def a5_norm(model: Any, mbar: ArrayLike, q: ArrayLike, loop: TdeLoop = TdeLoop()) -> A5Point:
    """Condition (A5), ``‖I − M(q)⁻¹M̄‖₂``, and the spectral radius of the TDE error map.

    Args:
        model: has ``mass_matrix(q) -> (n, n)``, kg·m².
        mbar: M̄ in any form :class:`~ftde_control.core.TdeParams` takes: a scalar (times I),
            n values (its diagonal), or (n, n) symmetric positive definite, kg·m².
        q: one configuration (n,) or m of them (m, n), rad.
        loop: the law, period and filter the map is taken for (see the module docstring).

    Returns:
        :class:`A5Point` with arrays of shape (m,) (m = 1 for a single q).

    Raises:
        ParameterError: M̄ invalid, shapes that do not match, M(q) not positive definite.
    """
    masses = _mass_matrices(model, q)
    n = masses.shape[1]
    inertia = inertia_matrix('inertia_bar', mbar, n)
    ratio = np.linalg.solve(masses, np.broadcast_to(inertia, masses.shape))
    norm = np.linalg.norm(np.eye(n) - ratio, 2, axis=(1, 2))
    values = _ratios(_whiteners(masses), inertia)
    radius = np.max(loop.mode_radius(values), axis=1)
    return A5Point(norm, radius, values[:, 0], values[:, -1])


@dataclass(frozen=True)
class WorstCase:
    """The worst (A5) norm and TDE radius of one M̄ over a sample of configurations.

    Attributes:
        norm, norm_configuration: the largest ``‖I − M⁻¹M̄‖₂`` and where (n,), rad.
        spectral_radius, radius_configuration: the largest radius of the TDE error map and where.
        ratio_min, ratio_max: the extreme eigenvalues of ``M(q)⁻¹M̄`` over the sample.
        samples: number of configurations.
    """

    norm: float
    norm_configuration: FloatArray
    spectral_radius: float
    radius_configuration: FloatArray
    ratio_min: float
    ratio_max: float
    samples: int

    @property
    def stable(self) -> bool:
        """Whether the TDE error map is a contraction everywhere in the sample (radius < 1)."""
        return self.spectral_radius < 1.0


def worst_case(
    model: Any, mbar: ArrayLike, configurations: ArrayLike, loop: TdeLoop = TdeLoop()
) -> WorstCase:
    """:func:`a5_norm` over configurations (m, n), rad, reduced to the worst of each metric."""
    grid = np.atleast_2d(np.asarray(configurations, dtype=float))
    point = a5_norm(model, mbar, grid, loop)
    i, j = int(np.argmax(point.norm)), int(np.argmax(point.spectral_radius))
    return WorstCase(
        float(point.norm[i]),
        grid[i].copy(),
        float(point.spectral_radius[j]),
        grid[j].copy(),
        float(point.ratio_min.min()),
        float(point.ratio_max.max()),
        grid.shape[0],
    )


@dataclass(frozen=True)
class MbarProposal:
    """A proposed constant M̄ and the best diagonal one, each with its worst case.

    Attributes:
        inertia_bar: the proposed full M̄, (n, n), kg·m², symmetric positive definite.
        worst: its :class:`WorstCase` over the sample.
        diagonal: the best diagonal M̄, (n,), kg·m² (for comparison).
        diagonal_worst: its :class:`WorstCase`.
        margin: the margin asked for: the goal is a worst radius <= 1 − margin.
        loop: the loop the radius was taken for.
    """

    inertia_bar: FloatArray
    worst: WorstCase
    diagonal: FloatArray
    diagonal_worst: WorstCase
    margin: float
    loop: TdeLoop

    @property
    def meets_margin(self) -> bool:
        """Whether the full M̄'s worst radius is <= 1 − margin."""
        return self.worst.spectral_radius <= 1.0 - self.margin


def _soft_max(values: FloatArray, sharpness: float) -> Tuple[float, FloatArray]:
    """Smooth maximum (log-sum-exp / sharpness) and its gradient (softmax weights)."""
    top = float(values.max())
    weights = np.exp(sharpness * (values - top))
    total = float(weights.sum())
    return top + math.log(total) / sharpness, weights / total


def _log_spread(
    whiteners: FloatArray, inertia_bar: FloatArray, sharpness: float
) -> Tuple[float, FloatArray]:
    """Smooth ``log λ_max − log λ_min`` over the sample and its gradient with respect to M̄."""
    pencil = whiteners @ inertia_bar @ np.swapaxes(whiteners, 1, 2)
    values, vectors = np.linalg.eigh(pencil)
    # generalized eigenvectors x = L⁻ᵀ u: dλ = xᵀ dM̄ x
    top_vectors = np.swapaxes(whiteners, 1, 2) @ vectors[:, :, -1:]
    low_vectors = np.swapaxes(whiteners, 1, 2) @ vectors[:, :, :1]
    high, high_weights = _soft_max(np.log(values[:, -1]), sharpness)
    low, low_weights = _soft_max(-np.log(values[:, 0]), sharpness)
    gradient = np.einsum(
        'm,mik,mjk->ij', high_weights / values[:, -1], top_vectors, top_vectors
    ) - np.einsum('m,mik,mjk->ij', low_weights / values[:, 0], low_vectors, low_vectors)
    return high + low, gradient


def _best_scale(loop: TdeLoop, low: float, high: float) -> float:
    """Return the factor c minimising ``max(ρ(c λ_min), ρ(c λ_max))`` (golden section on log c).

    The worst of the two is unimodal in log c: ρ(c λ_min) falls and ρ(c λ_max) rises with c
    once each is past the minimum of ρ.
    """

    def worst(log_c: float) -> float:
        c = math.exp(log_c)
        return float(np.max(loop.mode_radius(np.array([c * low, c * high]))))

    center = -0.5 * math.log(low * high)  # the spread centred on λ = 1
    a, b = center - 12.0, center + 12.0
    ratio = 0.5 * (math.sqrt(5.0) - 1.0)
    c, d = b - ratio * (b - a), a + ratio * (b - a)
    fc, fd = worst(c), worst(d)
    while b - a > 1e-6:
        if fc <= fd:
            b, d, fd = d, c, fc
            c = b - ratio * (b - a)
            fc = worst(c)
        else:
            a, c, fc = c, d, fd
            d = a + ratio * (b - a)
            fd = worst(d)
    return math.exp(0.5 * (a + b))


Objective = Callable[[FloatArray], Tuple[float, FloatArray]]


def _bfgs(objective: Objective, start: FloatArray, iterations: int = 400) -> FloatArray:
    """Minimise a smooth objective (value, gradient) by BFGS with a backtracking line search."""
    x = np.array(start, dtype=float)
    value, gradient = objective(x)
    inverse_hessian = np.eye(x.size)
    for _ in range(iterations):
        direction = -inverse_hessian @ gradient
        slope = float(gradient @ direction)
        if slope >= 0.0:  # not a descent direction: restart from the gradient
            inverse_hessian = np.eye(x.size)
            direction, slope = -gradient, -float(gradient @ gradient)
        step = 1.0
        while True:
            candidate = x + step * direction
            new_value, new_gradient = objective(candidate)
            if math.isfinite(new_value) and new_value <= value + 1e-4 * step * slope:
                break
            step *= 0.5
            if step < 1e-12:
                return x
        s_k, y_k = candidate - x, new_gradient - gradient
        x, improvement, value, gradient = candidate, value - new_value, new_value, new_gradient
        curvature = float(y_k @ s_k)
        if curvature > 1e-12:
            rho = 1.0 / curvature
            left = np.eye(x.size) - rho * np.outer(s_k, y_k)
            inverse_hessian = left @ inverse_hessian @ left.T + rho * np.outer(s_k, s_k)
        if improvement < 1e-10 * max(1.0, abs(value)) and np.linalg.norm(gradient) < 1e-6:
            break
    return x


def propose_mbar(
    model: Any,
    samples: ArrayLike,
    margin: float = 0.05,
    loop: TdeLoop = TdeLoop(),
    sharpness: float = 50.0,
) -> MbarProposal:
    """Propose the constant full M̄ that minimises the worst TDE radius over the sample.

    Because each mode's radius ρ(λ) first falls and then rises, the worst radius over the
    sample is ``max(ρ(λ_min), ρ(λ_max))``: the shape of M̄ is chosen to minimise the spread
    ``λ_max/λ_min`` of the eigenvalues of ``M(q)⁻¹M̄`` over the sample (BFGS on a Cholesky
    factor, from the mean M(q), with an analytic gradient of a smooth maximum), then its
    scale to minimise the worst radius (a golden-section search). The best diagonal M̄ is
    found the same way (on log-diagonals) for comparison.

    Args:
        model: has ``mass_matrix(q) -> (n, n)``, kg·m².
        samples: configurations (m, n), rad (e.g. :func:`sample_configurations`).
        margin: the goal ``worst radius <= 1 − margin`` (0 <= margin < 1), reported by
            :attr:`MbarProposal.meets_margin`.
        loop: the law, period and filter the radius is taken for.
        sharpness: of the smooth maximum over the sample (larger: closer to the true maximum).

    Returns:
        :class:`MbarProposal`.

    Raises:
        ParameterError: a margin outside [0, 1), no samples or mass matrices not SPD.
    """
    if not 0.0 <= margin < 1.0:
        raise ParameterError(f'margin must be in [0, 1), got {margin!r}')
    grid = np.atleast_2d(np.asarray(samples, dtype=float))
    masses = _mass_matrices(model, grid)
    whiteners = _whiteners(masses)
    n = masses.shape[1]
    rows, cols = np.tril_indices(n)
    mean = masses.mean(axis=0)
    scale = float(np.trace(mean)) / n  # work on M̄ / scale: entries of order 1

    def full(parameters: FloatArray) -> FloatArray:
        factor = np.zeros((n, n))
        factor[rows, cols] = parameters
        matrix: FloatArray = scale * (factor @ factor.T)
        return matrix

    def full_objective(parameters: FloatArray) -> Tuple[float, FloatArray]:
        factor = np.zeros((n, n))
        factor[rows, cols] = parameters
        value, gradient = _log_spread(whiteners, scale * (factor @ factor.T), sharpness)
        factor_gradient = 2.0 * scale * (gradient @ factor)
        return value, factor_gradient[rows, cols]

    start = np.linalg.cholesky(mean / scale)[rows, cols]
    shape = full(_bfgs(full_objective, start))
    shape = 0.5 * (shape + shape.T)

    def diagonal_objective(logs: FloatArray) -> Tuple[float, FloatArray]:
        diagonal = scale * np.exp(logs)
        value, gradient = _log_spread(whiteners, np.diag(diagonal), sharpness)
        return value, np.diag(gradient) * diagonal

    logs = _bfgs(diagonal_objective, np.log(np.diag(mean) / scale))
    diagonal_shape = scale * np.exp(logs)

    values = _ratios(whiteners, shape)
    inertia_bar = shape * _best_scale(loop, float(values[:, 0].min()), float(values[:, -1].max()))
    diagonal_values = _ratios(whiteners, np.diag(diagonal_shape))
    diagonal = diagonal_shape * _best_scale(
        loop, float(diagonal_values[:, 0].min()), float(diagonal_values[:, -1].max())
    )
    return MbarProposal(
        inertia_bar=inertia_bar,
        worst=worst_case(model, inertia_bar, grid, loop),
        diagonal=diagonal,
        diagonal_worst=worst_case(model, diagonal, grid, loop),
        margin=float(margin),
        loop=loop,
    )


def yaml_snippet(
    proposal: MbarProposal,
    joints: Sequence[str],
    law: str,
    rate: float,
    effort_limits: Optional[ArrayLike] = None,
    parameters: Optional[Mapping[str, Any]] = None,
) -> str:
    """Write a controller parameter file snippet with the proposed M̄ (``config/*.yaml`` form).

    Args:
        proposal: from :func:`propose_mbar`.
        joints: the n joint names, in the order of M̄'s rows.
        law: the controller's ``law``.
        rate: the controller's ``rate_hz``, Hz.
        effort_limits: per-joint torque limits, N·m, n values, written if all are finite.
        parameters: further controller parameters by dotted name (e.g. ``{'ft.xi': 0.9}``).

    Returns:
        YAML text: ``controller: ros__parameters:`` with law, joints, rate_hz, inertia_bar
        (n·n values, row-major), the TDE filter time constant and, if given, effort_limits.

    Raises:
        ParameterError: the joint count does not match M̄.
    """
    matrix = np.asarray(proposal.inertia_bar, dtype=float)
    names = [str(name) for name in joints]
    if matrix.shape != (len(names), len(names)):
        raise ParameterError(f'{len(names)} joints for an M̄ of shape {matrix.shape}')
    parameters_out: dict = {
        'law': law,
        'joints': names,
        'rate_hz': float(rate),
        'inertia_bar': [float(f'{value:.6g}') for value in matrix.ravel()],
        'tde': {'filter_time_constant': float(proposal.loop.time_constant)},
    }
    if effort_limits is not None:
        limits = np.asarray(effort_limits, dtype=float).ravel()
        if limits.size == len(names) and np.all(np.isfinite(limits)):
            parameters_out['effort_limits'] = [float(x) for x in limits]
    for name, value in (parameters or {}).items():
        *groups, key = name.split('.')
        target = parameters_out
        for group in groups:
            target = target.setdefault(group, {})
        target[key] = value
    worst = proposal.worst
    header = (
        f'# M-bar proposed by ftde check-mbar for {law} at {rate:g} Hz over {worst.samples} '
        f'configurations:\n# worst TDE spectral radius {worst.spectral_radius:.4f}, worst (A5) '
        f'norm {worst.norm:.3g}; verify it in closed loop before use.\n'
    )
    return header + yaml.safe_dump(
        {'controller': {'ros__parameters': parameters_out}},
        sort_keys=False,
        default_flow_style=None,
    )
