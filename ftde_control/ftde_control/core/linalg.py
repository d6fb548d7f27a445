# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A constant matrix applied to short vectors of floats, and M̄ as the laws use it.

The control laws run at 1 kHz on n ≲ 10 joints, where numpy's per-call overhead
(≈ 0.4 µs) costs more than the arithmetic; the per-step vectors are therefore plain
lists of floats (:data:`Floats`), and the one coupling they need, a constant M̄ or M̄⁻¹, is
applied here. A dense product is the exception: its n² multiply-adds cost more in Python
than one numpy call from n = 3 on (1.3 vs 0.8 µs at n = 3, 4.8 vs 1.0 µs at n = 7).
Arrays at the public interfaces are :data:`FloatArray`.
"""

from __future__ import annotations

import operator
from typing import Callable, List, Optional, Protocol, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ParameterError

#: a float64 array (shapes are given where it is used)
FloatArray = NDArray[np.float64]
#: a vector of n Python floats, the type of the per-step arithmetic
Floats = List[float]

_NUMPY_FROM_SIZE = 3


class ConstantMatrix:
    """A fixed (n, n) matrix; :meth:`apply` multiplies a length-n sequence of floats.

    A diagonal matrix (the usual M̄) costs n multiplications in Python; a dense one is a
    numpy product from n = 3 on.

    Raises:
        ParameterError: ``matrix`` is not square (a vector is refused, not read as a diagonal).
    """

    def __init__(self, matrix: ArrayLike) -> None:
        self.array: FloatArray = np.array(matrix, dtype=float)
        if self.array.ndim != 2 or self.array.shape[0] != self.array.shape[1]:
            # a vector is not read as a diagonal here: params.inertia_matrix does that
            raise ParameterError(f'a square (n, n) matrix is needed, got shape {self.array.shape}')
        self.array.setflags(write=False)
        diagonal = np.diag(self.array)
        self._diagonal: Optional[Floats] = (
            diagonal.tolist() if np.array_equal(self.array, np.diag(diagonal)) else None
        )
        self._rows: Optional[List[Floats]] = (
            self.array.tolist() if len(self.array) < _NUMPY_FROM_SIZE else None
        )
        # the bound method: ~0.2 µs less per product than np.dot, which dispatches first
        self._dot = self.array.dot

    def apply(self, vector: Sequence[float]) -> Floats:
        """``matrix @ vector`` (n floats) as a list of n floats."""
        if self._diagonal is not None:  # map: ~0.15 µs less than a comprehension at n <= 7
            return list(map(operator.mul, self._diagonal, vector))
        if self._rows is not None:
            return [sum(map(operator.mul, row, vector)) for row in self._rows]
        product: Floats = self._dot(vector).tolist()
        return product


class NominalInertia(Protocol):
    """M̄ as the TDE laws use it, at the sample's configuration q (n floats, rad).

    ``τ = M̄ v`` (eqs. (12), (22)) and ``M̄⁻¹ τ`` (the TDE, eq. (5)); a constant M̄, the
    paper's, ignores q (:class:`ConstantInertia`).
    """

    def apply(self, q: Sequence[float], vector: Sequence[float]) -> Floats:
        """``M̄(q) @ vector`` (n floats)."""
        ...

    def solve(self, q: Sequence[float], vector: Sequence[float]) -> Floats:
        """``M̄(q)⁻¹ @ vector`` (n floats)."""
        ...


class ConstantInertia:
    """The paper's constant M̄ (n, n): q is ignored; products as in :class:`ConstantMatrix`."""

    def __init__(self, matrix: ArrayLike) -> None:
        """Take M̄ (n, n), symmetric positive definite (validated by ``TdeParams``)."""
        #: M̄ and M̄⁻¹; the laws' hot path calls their ``apply`` directly (a call less)
        self.matrix = ConstantMatrix(matrix)
        self.inverse = ConstantMatrix(np.linalg.inv(self.matrix.array))

    def apply(self, q: Sequence[float], vector: Sequence[float]) -> Floats:
        """``M̄ @ vector``."""
        return self.matrix.apply(vector)

    def solve(self, q: Sequence[float], vector: Sequence[float]) -> Floats:
        """``M̄⁻¹ @ vector``."""
        return self.inverse.apply(vector)


class ConfigurationInertia:
    """``M̄(q) = s·M(q)`` from a model's mass matrix: an extension beyond the paper.

    With M̄(q) = s·M(q), (A5)'s ``I − M⁻¹M̄ = (1 − s) I`` wherever the model is exact, so
    any 0 < s < 2 keeps it, at every configuration; a constant M̄ on a coupled arm cannot
    (see ``ftde check-mbar``). The TDE then estimates only what the model misses. It costs a
    mass matrix per sample (about 10-30 µs at n = 7 with pinocchio) and a solve; the matrix
    of the last q is kept, so the law's product and the TDE's solve of one sample share it.

    Args:
        mass_matrix: ``M(q)`` (n, n), kg·m², for q (n,) rad, e.g. a
            :class:`~ftde_control.models.rigid_body.UrdfModel`'s ``mass_matrix``.
        scale: s > 0.
        n_joints: n.

    Raises:
        ParameterError: ``scale`` not finite and > 0.
    """

    def __init__(
        self, mass_matrix: Callable[[FloatArray], ArrayLike], scale: float, n_joints: int
    ) -> None:
        if not (isinstance(scale, (int, float)) and np.isfinite(scale) and scale > 0.0):
            raise ParameterError(
                f'the inertia scale must be finite and > 0, got {scale!r}', fields=('scale',)
            )
        self._mass_matrix = mass_matrix
        self.scale = float(scale)
        self.n_joints = n_joints
        self._q: Optional[List[float]] = None
        self._matrix: FloatArray = np.eye(n_joints)

    def at(self, q: Sequence[float]) -> FloatArray:
        """Return ``M̄(q)`` (n, n), computed once per configuration.

        Raises:
            ParameterError: the model's matrix is not (n, n) and finite.
        """
        key = list(q)
        if key != self._q:
            matrix = self.scale * np.asarray(self._mass_matrix(np.array(key)), dtype=float)
            if matrix.shape != (self.n_joints, self.n_joints) or not np.all(np.isfinite(matrix)):
                raise ParameterError(
                    f'the model gave M(q) of shape {matrix.shape} (finite: '
                    f'{bool(np.all(np.isfinite(matrix)))}) for {self.n_joints} joints'
                )
            self._q, self._matrix = key, matrix
        return self._matrix

    def apply(self, q: Sequence[float], vector: Sequence[float]) -> Floats:
        """``M̄(q) @ vector``."""
        product: Floats = self.at(q).dot(vector).tolist()
        return product

    def solve(self, q: Sequence[float], vector: Sequence[float]) -> Floats:
        """``M̄(q)⁻¹ @ vector``."""
        solution: Floats = np.linalg.solve(self.at(q), np.asarray(vector, dtype=float)).tolist()
        return solution
