# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A constant matrix applied to short vectors of floats.

The control laws run at 1 kHz on n ≲ 10 joints, where numpy's per-call overhead
(≈ 0.4 µs) costs more than the arithmetic; the per-step vectors are therefore plain
lists of floats (:data:`Floats`), and the one coupling they need, a constant M̄ or M̄⁻¹, is
applied here. A dense product is the exception: its n² multiply-adds cost more in Python
than one numpy call from n = 3 on (1.3 vs 0.8 µs at n = 3, 4.8 vs 1.0 µs at n = 7).
Arrays at the public interfaces are :data:`FloatArray`.
"""

from __future__ import annotations

import operator
from typing import List, Optional, Sequence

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
