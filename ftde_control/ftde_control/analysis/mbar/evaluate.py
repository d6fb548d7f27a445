# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""(A5) and the TDE error map over the workspace: sampling it, the worst case of one M̄.

:func:`sample_configurations` draws configurations within the joint limits;
:func:`a5_norm` gives, at each, the (A5) norm ``‖I − M(q)⁻¹M̄‖₂`` and the radius of a
:class:`~.error_map.TdeLoop`'s error map, and :func:`worst_case` the worst of each over a
sample. The eigenvalues of ``M(q)⁻¹M̄`` are those of the symmetric pencil (M̄, M), computed
through the Cholesky factors of M(q) (:func:`_whiteners`, :func:`_ratios`, which
:mod:`.propose` uses too). :class:`ArmatureModel` adds the reflected rotor inertia a URDF lacks
to M(q), and :func:`work_configuration` checks a work pose against the limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike

from ...core.errors import ParameterError
from ...core.linalg import FloatArray
from ...core.params import inertia_matrix
from .error_map import TdeLoop

#: range of a joint without finite limits (continuous), rad
CONTINUOUS_RANGE = (-math.pi, math.pi)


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


def _joint_label(model: Any, i: int) -> str:
    names = getattr(model, 'joint_names', None)
    return str(names[i]) if names is not None else f'joint {i} (from 0)'


def work_configuration(model: Any, q0: ArrayLike, name: str = 'q0') -> FloatArray:
    """Check a work pose: one finite value per joint, each within the joint's limits.

    Args:
        model: has ``n_joints`` and, optionally, ``position_limits = (lower, upper)``, rad
            (infinite for a continuous joint: any finite value is accepted there).
        q0: the pose, n values, rad.
        name: how the pose is called in messages (e.g. ``'--q0'``).

    Returns:
        q0 as a float array, shape (n,), rad.

    Raises:
        ParameterError: a wrong count, a value not finite or outside its joint's limits.
    """
    n = int(model.n_joints)
    pose = np.array(q0, dtype=float).ravel()
    if pose.size != n:
        raise ParameterError(f'{name} takes {n} values (one per joint), got {pose.size}')
    limits = getattr(model, 'position_limits', None)
    lower, upper = (np.full(n, -np.inf), np.full(n, np.inf)) if limits is None else limits
    for i, (value, low, high) in enumerate(zip(pose, lower, upper)):
        if not math.isfinite(value):
            raise ParameterError(f'{name}: {_joint_label(model, i)} is {value}, not finite')
        if not low <= value <= high:
            raise ParameterError(
                f'{name}: {_joint_label(model, i)} = {value:g} rad is outside its limits '
                f'[{low:g}, {high:g}]'
            )
    return pose


class ArmatureModel:
    """A model with reflected rotor inertia added to the diagonal of its M(q).

    A joint driven through a gear of ratio r by a rotor of inertia J_m sees ``r² J_m`` more
    inertia about its axis than the links give; a URDF usually leaves it out. This adds it:
    ``mass_matrix(q) = M(q) + diag(armature)``. Everything else (``n_joints``, limits,
    joint names) is the wrapped model's.

    Args:
        model: has ``n_joints`` and ``mass_matrix(q) -> (n, n)``, kg·m².
        armature: n values, kg·m² (kg for a prismatic joint), finite and >= 0.

    Raises:
        ParameterError: a wrong count, or a value negative or not finite.
    """

    def __init__(self, model: Any, armature: ArrayLike) -> None:
        n = int(model.n_joints)
        values = np.array(armature, dtype=float).ravel()
        if values.size != n:
            raise ParameterError(f'armature takes {n} values (one per joint), got {values.size}')
        if not np.all(np.isfinite(values) & (values >= 0.0)):
            raise ParameterError(f'armature must be finite and >= 0 kg m^2, got {values}')
        values.setflags(write=False)
        self.model = model
        #: the added inertia per joint, (n,), kg·m²
        self.armature: FloatArray = values
        self.n_joints = n

    def __getattr__(self, name: str) -> Any:
        # position_limits, joint_names, effort_limits, ... of the wrapped model
        if name == 'model':  # not set yet (copy, pickle): no recursion
            raise AttributeError(name)
        return getattr(self.model, name)

    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """``M(q) + diag(armature)``, (n, n), kg·m², at q (n,), rad."""
        mass: FloatArray = np.asarray(self.model.mass_matrix(q), dtype=float) + np.diag(
            self.armature
        )
        return mass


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
        loop: the law, period and filter the map is taken for (see
            :mod:`ftde_control.analysis.mbar`).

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
