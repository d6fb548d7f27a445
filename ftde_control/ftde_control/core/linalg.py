"""A constant matrix applied to short vectors of floats.

The control laws run at 1 kHz on n ≲ 10 joints, where numpy's per-call overhead
(≈ 0.4 µs) costs more than the arithmetic; the per-step vectors are therefore plain
lists of floats, and the one coupling they need, a constant M̄ or M̄⁻¹, is applied here.
"""

from __future__ import annotations

import operator
from typing import List, Sequence

import numpy as np


class ConstantMatrix:
    """A fixed (n, n) matrix; :meth:`apply` multiplies a length-n sequence of floats.

    A diagonal matrix (the usual M̄) costs n multiplications.
    """

    def __init__(self, matrix: np.ndarray) -> None:
        self.array = np.array(matrix, dtype=float)
        self.array.setflags(write=False)
        diagonal = np.diag(self.array)
        self._diagonal = diagonal.tolist() if np.array_equal(self.array, np.diag(diagonal)) else None
        self._rows = self.array.tolist()

    def apply(self, vector: Sequence[float]) -> List[float]:
        """``matrix @ vector`` as a list of floats."""
        if self._diagonal is not None:
            return [d * v for d, v in zip(self._diagonal, vector)]
        return [sum(map(operator.mul, row, vector)) for row in self._rows]
