# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The two-link arm of eq. (23) with the parameters of the paper's Table 1.

Pure Python floats and numpy: FIDC (eq. 24) uses :class:`TwoLinkModel` with
:data:`TABLE1_NOMINAL` as its nominal model on a controller that installs without a simulator.
The simulated plant (``ftde_sim.plants.TwoLinkPlant``) integrates the same equations, compiled,
from :attr:`TwoLinkModel.constants`; a test holds the two equal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np

from ..core.errors import ParameterError
from ..core.linalg import FloatArray


@dataclass(frozen=True)
class TwoLinkParameters:
    """Point-mass two-link arm of eq. (23) (Feng, Yu & Man 2002; the paper's Table 1).

    Attributes:
        r1, r2: link lengths, m.
        J1, J2: rotor-like inertias added to the diagonal of M, kg·m².
        m1, m2: point masses at the link ends, kg.
        gravity: gravitational acceleration along -y of the plane of motion, m/s²;
            0 reproduces eq. (23), which has no gravity term (a horizontal arm).

    Raises:
        ParameterError: a length or mass not > 0, an inertia or gravity < 0.
    """

    r1: float
    r2: float
    J1: float
    J2: float
    m1: float
    m2: float
    gravity: float = 0.0

    def __post_init__(self) -> None:
        for name in ('r1', 'r2', 'm1', 'm2'):
            if not getattr(self, name) > 0.0:
                raise ParameterError(f'{name} must be > 0, got {getattr(self, name)!r}')
        for name in ('J1', 'J2', 'gravity'):
            if not getattr(self, name) >= 0.0:
                raise ParameterError(f'{name} must be >= 0, got {getattr(self, name)!r}')


#: Table 1, "Actual values": the plant.
TABLE1_ACTUAL = TwoLinkParameters(r1=1.0, r2=0.8, J1=5.0, J2=5.0, m1=0.5, m2=1.5)
#: Table 1, "Nominal values": what FIDC believes.
TABLE1_NOMINAL = TwoLinkParameters(r1=1.2, r2=0.9, J1=4.5, J2=5.1, m1=0.6, m2=1.3)

#: (m11 without its cos q2 term, m12 without it, m22, m2 r1 r2, (m1+m2) g r1, m2 g r2)
ModelConstants = Tuple[float, float, float, float, float, float]


class TwoLinkModel:
    """Eq. (23) for given parameters, plus the gravity term ``G(q)`` of point masses.

    ``m11 = (m1+m2) r1² + m2 r2² + 2 m2 r1 r2 cos q2 + J1``, ``m12 = m2 r2² + m2 r1 r2 cos q2``,
    ``m22 = m2 r2² + J2``, ``b = m2 r1 r2 sin q2``, ``C = [[-2b q̇2, -b q̇2], [b q̇1, 0]]``, and
    with gravity g (q1 measured from the horizontal):
    ``G = [(m1+m2) g r1 cos q1 + m2 g r2 cos(q1+q2), m2 g r2 cos(q1+q2)]``.

    Args:
        parameters: the arm's lengths, masses, inertias and gravity.
    """

    n_joints = 2

    def __init__(self, parameters: TwoLinkParameters) -> None:
        self.parameters = parameters
        p = parameters
        #: the six numbers eq. (23) needs; the compiled plant integrates from these
        self.constants: ModelConstants = (
            (p.m1 + p.m2) * p.r1**2 + p.m2 * p.r2**2 + p.J1,
            p.m2 * p.r2**2,
            p.m2 * p.r2**2 + p.J2,
            p.m2 * p.r1 * p.r2,
            (p.m1 + p.m2) * p.gravity * p.r1,
            p.m2 * p.gravity * p.r2,
        )

    def _inertia(self, q2: float) -> Tuple[float, float, float]:
        m11_const, m12_const, m22, coupling, _, _ = self.constants
        c2 = math.cos(q2)
        return m11_const + 2.0 * coupling * c2, m12_const + coupling * c2, m22

    def _bias(self, q1: float, q2: float, dq1: float, dq2: float) -> Tuple[float, float]:
        """``C(q, q̇) q̇ + G(q)`` (N·m)."""
        b = self.constants[3] * math.sin(q2)
        g1, g2 = self.constants[4], self.constants[5]
        c12 = math.cos(q1 + q2)
        return (
            -2.0 * b * dq2 * dq1 - b * dq2 * dq2 + g1 * math.cos(q1) + g2 * c12,
            b * dq1 * dq1 + g2 * c12,
        )

    def mass_matrix(self, q: FloatArray) -> FloatArray:
        """M(q), shape (2, 2), kg·m², for q of shape (2,) in rad."""
        m11, m12, m22 = self._inertia(float(q[1]))
        return np.array([[m11, m12], [m12, m22]])

    def coriolis_vector(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """C(q, q̇) q̇, shape (2,), N·m."""
        b = self.constants[3] * math.sin(float(q[1]))
        dq1, dq2 = float(dq[0]), float(dq[1])
        return np.array([-2.0 * b * dq2 * dq1 - b * dq2 * dq2, b * dq1 * dq1])

    def gravity_vector(self, q: FloatArray) -> FloatArray:
        """G(q), shape (2,), N·m; zero without gravity, as in eq. (23)."""
        c12 = math.cos(float(q[0]) + float(q[1]))
        g1, g2 = self.constants[4], self.constants[5]
        return np.array([g1 * math.cos(float(q[0])) + g2 * c12, g2 * c12])

    def inverse_dynamics(
        self, q: Sequence[float], dq: Sequence[float], ddq: Sequence[float]
    ) -> Tuple[float, float]:
        """``τ = M(q) q̈ + C(q, q̇) q̇ + G(q)`` (N·m) for sequences of 2 floats: FIDC's hot path."""
        m11, m12, m22 = self._inertia(float(q[1]))
        h1, h2 = self._bias(float(q[0]), float(q[1]), float(dq[0]), float(dq[1]))
        ddq1, ddq2 = float(ddq[0]), float(ddq[1])
        return m11 * ddq1 + m12 * ddq2 + h1, m12 * ddq1 + m22 * ddq2 + h2

    def forward_dynamics(
        self, q: Sequence[float], dq: Sequence[float], force: Sequence[float]
    ) -> Tuple[float, float]:
        """q̈ (rad/s²) under the generalized force ``force`` (τ + τ_d, N·m): M q̈ = f − C q̇ − G."""
        m11, m12, m22 = self._inertia(float(q[1]))
        h1, h2 = self._bias(float(q[0]), float(q[1]), float(dq[0]), float(dq[1]))
        r1, r2 = float(force[0]) - h1, float(force[1]) - h2
        det = m11 * m22 - m12 * m12
        return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det
