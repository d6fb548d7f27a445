# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The signed power ``Sig^xi`` and its singularity-free derivative (eq. 20).

Each formula is written once, on Python floats: :func:`sig_float` and
:func:`sig_derivative_float`. The laws' per-joint hot path calls them
(:class:`~ftde_control.core.laws.ft_hinf.FtHinfLaw` for eqs. (8), (9), (11) and (20), FIDC for the
``Sig^β`` of eq. (24)), and the array forms :func:`sig` and :func:`sig_derivative`, for offline
use on records, apply the same kernels elementwise.
"""

from __future__ import annotations

from math import copysign  # a global name, not math's attribute: read once per call

import numpy as np
from numpy.typing import ArrayLike

from .linalg import FloatArray


def sig_float(x: float, xi: float) -> float:
    """Signed power ``Sig^xi(x) = |x|^xi * sign(x)`` of one float.

    Args:
        x: the signal (e.g. a joint's x1 = q − q_d in rad, or η1 of eq. (8) in rad/s).
        xi: exponent, ``0 < xi < 1`` in the paper (any positive value works).

    Returns:
        ``Sig^xi(x)``, in the unit of ``x`` to the power ``xi``; ``Sig^xi(±0) = ±0``.
    """
    return copysign(abs(x) ** xi, x)


def sig_derivative_float(x: float, dx: float, xi: float, zeta: float, delta: float) -> float:
    """Time derivative of ``Sig^xi(x)`` of one float, made singularity-free as in eq. (20).

    The exact derivative ``xi |x|^(xi-1) dx`` is unbounded as ``x -> 0`` for
    ``xi < 1``; inside the band ``|x| < zeta`` eq. (20) replaces ``|x|`` by the
    constant ``delta``. With ``delta == zeta`` the result is continuous in ``x``.

    Args:
        x: the signal (e.g. x1 = q − q_d, rad).
        dx: its time derivative (e.g. x2, rad/s).
        xi: exponent of ``Sig``, ``0 < xi < 1``.
        zeta: half-width of the band around 0 where the derivative is frozen, > 0, unit of x.
        delta: value substituted for ``|x|`` inside the band, > 0, unit of x.

    Returns:
        The derivative, in the unit of ``x`` to the power ``xi`` per second; 0 when ``dx`` is 0.
    """
    magnitude = abs(x)
    slope: float = xi * (magnitude if magnitude >= zeta else delta) ** (xi - 1.0)  # (20)
    return slope * dx


# the array forms: the float kernels applied elementwise, with numpy's broadcasting
_SIG = np.frompyfunc(sig_float, 2, 1)
_SIG_DERIVATIVE = np.frompyfunc(sig_derivative_float, 5, 1)


def sig(x: ArrayLike, xi: float) -> FloatArray:
    """Signed power ``Sig^xi(x) = |x|^xi * sign(x)``, elementwise (:func:`sig_float`).

    Args:
        x: array of any shape.
        xi: exponent, ``0 < xi < 1`` in the paper (any positive value works).

    Returns:
        Array of the shape of ``x``; ``Sig^xi(0) = 0``.
    """
    result: FloatArray = np.asarray(_SIG(np.asarray(x, dtype=float), float(xi)), dtype=float)
    return result


def sig_derivative(x: ArrayLike, dx: ArrayLike, xi: float, zeta: float, delta: float) -> FloatArray:
    """Time derivative of ``Sig^xi(x)`` made singularity-free as in eq. (20), elementwise.

    :func:`sig_derivative_float` applied to each element; see there for the band.

    Args:
        x: signal, any shape (e.g. (N, n)).
        dx: its time derivative, same shape (or broadcastable), same units per second.
        xi: exponent of ``Sig``, ``0 < xi < 1``.
        zeta: half-width of the band around 0 where the derivative is frozen, > 0.
        delta: value substituted for ``|x|`` inside the band, > 0.

    Returns:
        Array of the broadcast shape; zero wherever ``dx`` is zero.
    """
    result: FloatArray = np.asarray(
        _SIG_DERIVATIVE(
            np.asarray(x, dtype=float),
            np.asarray(dx, dtype=float),
            float(xi),
            float(zeta),
            float(delta),
        ),
        dtype=float,
    )
    return result
