# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Proposing a constant M̄ for an arm (:func:`propose_mbar`) and writing it (:func:`yaml_snippet`).

The proposal minimises the spread of the eigenvalues of ``M(q)⁻¹M̄`` over a sample of
configurations (BFGS, pure numpy), then chooses the scale that minimises the worst radius of
the TDE error map; :func:`yaml_snippet` writes it as a controller parameter file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple

import numpy as np
import yaml
from numpy.typing import ArrayLike

from ...core.errors import ParameterError
from ...core.linalg import FloatArray
from .error_map import TdeLoop
from .evaluate import WorstCase, _mass_matrices, _ratios, _whiteners, worst_case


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
