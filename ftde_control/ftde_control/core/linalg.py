# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A constant matrix applied to short vectors of floats.

The control laws run at 1 kHz on n ≲ 10 joints, where numpy's per-call overhead
(≈ 0.4 µs) costs more than the arithmetic; the per-step vectors are therefore plain
lists of floats, and the one coupling they need, a constant M̄ or M̄⁻¹, is applied here.
A dense product is the exception: its n² multiply-adds cost more in Python than one
numpy call from n = 3 on (1.3 vs 0.8 µs at n = 3, 4.8 vs 1.0 µs at n = 7).
"""

from __future__ import annotations

import operator
from typing import List, Sequence

import numpy as np

_NUMPY_FROM_SIZE = 3


class ConstantMatrix:
    """A fixed (n, n) matrix; :meth:`apply` multiplies a length-n sequence of floats.

    A diagonal matrix (the usual M̄) costs n multiplications in Python; a dense one is a
    numpy product from n = 3 on.
    """

    def __init__(self, matrix: np.ndarray) -> None:
        self.array = np.array(matrix, dtype=float)
        self.array.setflags(write=False)
        diagonal = np.diag(self.array)
        self._diagonal = (
            diagonal.tolist() if np.array_equal(self.array, np.diag(diagonal)) else None
        )
        self._rows = self.array.tolist() if len(self.array) < _NUMPY_FROM_SIZE else None

    def apply(self, vector: Sequence[float]) -> List[float]:
        """``matrix @ vector`` as a list of floats."""
        if self._diagonal is not None:
            return [d * v for d, v in zip(self._diagonal, vector)]
        if self._rows is not None:
            return [sum(map(operator.mul, row, vector)) for row in self._rows]
        return np.dot(self.array, vector).tolist()
