# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The signed power ``Sig^xi`` and its singularity-free derivative (eq. 20), vectorized.

These are the definitions: :func:`ftde_control.core.laws.ft_hinf_acceleration` composes
eq. (11) from them, and the laws' per-joint fast path (:class:`~ftde_control.core.laws.FtHinfLaw`,
FIDC's ``Sig^β``), which inlines them on Python floats, is tested against them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .linalg import FloatArray


def sig(x: ArrayLike, xi: float) -> FloatArray:
    """Signed power ``Sig^xi(x) = |x|^xi * sign(x)``, elementwise.

    Args:
        x: array of any shape.
        xi: exponent, ``0 < xi < 1`` in the paper (any positive value works).

    Returns:
        Array of the shape of ``x``; ``Sig^xi(0) = 0``.
    """
    x = np.asarray(x, dtype=float)
    result: FloatArray = np.sign(x) * np.abs(x) ** xi
    return result


def sig_derivative(x: ArrayLike, dx: ArrayLike, xi: float, zeta: float, delta: float) -> FloatArray:
    """Time derivative of ``Sig^xi(x)`` made singularity-free as in eq. (20).

    The exact derivative ``xi |x|^(xi-1) dx`` is unbounded as ``x -> 0`` for
    ``xi < 1``; inside the band ``|x| < zeta`` eq. (20) replaces ``|x|`` by the
    constant ``delta``. With ``delta == zeta`` the result is continuous in ``x``.

    Args:
        x: signal, any shape (e.g. (n,)).
        dx: its time derivative, same shape (or broadcastable), same units per second.
        xi: exponent of ``Sig``, ``0 < xi < 1``.
        zeta: half-width of the band around 0 where the derivative is frozen, > 0.
        delta: value substituted for ``|x|`` inside the band, > 0.

    Returns:
        Array of the broadcast shape; zero wherever ``dx`` is zero.
    """
    magnitude = np.abs(np.asarray(x, dtype=float))
    base = np.where(magnitude >= zeta, magnitude, delta)
    result: FloatArray = xi * base ** (xi - 1.0) * np.asarray(dx, dtype=float)
    return result
