# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The signed power ``Sig^xi`` and its singularity-free derivative (eq. 20)."""

from __future__ import annotations

import numpy as np


def sig(x: np.ndarray, xi: float) -> np.ndarray:
    """Signed power ``Sig^xi(x) = |x|^xi * sign(x)``, elementwise.

    Args:
        x: array of any shape.
        xi: exponent, ``0 < xi < 1`` in the paper (any positive value works).

    Returns:
        Array of the shape of ``x``; ``Sig^xi(0) = 0``.
    """
    x = np.asarray(x, dtype=float)
    return np.sign(x) * np.abs(x) ** xi


def sig_derivative(
    x: np.ndarray, dx: np.ndarray, xi: float, zeta: float, delta: float
) -> np.ndarray:
    """Time derivative of ``Sig^xi(x)`` made singularity-free as in eq. (20).

    The exact derivative ``xi |x|^(xi-1) dx`` is unbounded as ``x -> 0`` for
    ``xi < 1``; inside the band ``|x| < zeta`` eq. (20) replaces ``|x|`` by the
    constant ``delta``. With ``delta == zeta`` the result is continuous in ``x``.

    Args:
        x: signal, shape (n,).
        dx: its time derivative, shape (n,), same units per second.
        xi: exponent of ``Sig``, ``0 < xi < 1``.
        zeta: half-width of the band around 0 where the derivative is frozen, > 0.
        delta: value substituted for ``|x|`` inside the band, > 0.

    Returns:
        Array of shape (n,); zero wherever ``dx`` is zero.
    """
    magnitude = np.abs(x)
    base = np.where(magnitude >= zeta, magnitude, delta)
    return xi * base ** (xi - 1.0) * dx
