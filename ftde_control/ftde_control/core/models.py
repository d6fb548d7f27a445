"""Rigid-body arm models that baselines and analyses need (the TDE laws do not).

A model provides ``M(q)``, ``C(q, q̇) q̇`` and ``G(q)`` of eq. (1). The two-link
arm of eq. (23) with the parameters of Table 1 is included because FIDC (eq. 24)
needs a nominal model and the (A5) check needs a mass matrix; simulations of
it live in ``ftde_sim.plants``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from .errors import ParameterError


@runtime_checkable
class RigidBodyModel(Protocol):
    """Joint-space dynamics ``M(q) q̈ + C(q, q̇) q̇ + G(q) = τ`` of an n-joint arm."""

    n_joints: int

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q), shape (n, n), kg·m², for q of shape (n,) in rad."""

    def coriolis_vector(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """C(q, q̇) q̇, shape (n,), N·m."""

    def gravity_vector(self, q: np.ndarray) -> np.ndarray:
        """G(q), shape (n,), N·m."""


@dataclass(frozen=True)
class TwoLinkParameters:
    """Point-mass two-link arm of eq. (23) (Feng, Yu & Man 2002; the paper's Table 1).

    Attributes:
        r1, r2: link lengths, m.
        J1, J2: rotor-like inertias added to the diagonal of M, kg·m².
        m1, m2: point masses at the link ends, kg.
        gravity: gravitational acceleration along -y of the plane of motion, m/s²;
            0 reproduces eq. (23), which has no gravity term (a horizontal arm).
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


class TwoLinkModel:
    """Eq. (23) for given parameters, plus the gravity term ``G(q)`` of point masses.

    ``m11 = (m1+m2) r1² + m2 r2² + 2 m2 r1 r2 cos q2 + J1``, ``m12 = m2 r2² + m2 r1 r2 cos q2``,
    ``m22 = m2 r2² + J2``, ``b = m2 r1 r2 sin q2``, ``C = [[-2b q̇2, -b q̇2], [b q̇1, 0]]``, and
    with gravity g (q1 measured from the horizontal):
    ``G = [(m1+m2) g r1 cos q1 + m2 g r2 cos(q1+q2), m2 g r2 cos(q1+q2)]``.
    """

    n_joints = 2

    def __init__(self, parameters: TwoLinkParameters) -> None:
        self.parameters = parameters
        p = parameters
        self._m11_const = (p.m1 + p.m2) * p.r1 ** 2 + p.m2 * p.r2 ** 2 + p.J1
        self._m12_const = p.m2 * p.r2 ** 2
        self._m22 = p.m2 * p.r2 ** 2 + p.J2
        self._coupling = p.m2 * p.r1 * p.r2
        self._g1 = (p.m1 + p.m2) * p.gravity * p.r1
        self._g2 = p.m2 * p.gravity * p.r2

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        c2 = math.cos(q[1])
        m12 = self._m12_const + self._coupling * c2
        return np.array([[self._m11_const + 2.0 * self._coupling * c2, m12], [m12, self._m22]])

    def coriolis_vector(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        b = self._coupling * math.sin(q[1])
        dq1, dq2 = float(dq[0]), float(dq[1])
        return np.array([-2.0 * b * dq2 * dq1 - b * dq2 * dq2, b * dq1 * dq1])

    def gravity_vector(self, q: np.ndarray) -> np.ndarray:
        c12 = math.cos(q[0] + q[1])
        return np.array([self._g1 * math.cos(q[0]) + self._g2 * c12, self._g2 * c12])

    def forward_dynamics_scalar(self, q1: float, q2: float, dq1: float, dq2: float,
                                f1: float, f2: float) -> tuple:
        """q̈ for generalized force ``f`` (τ + τ_d), in plain floats: the plant's hot path.

        Solves ``M q̈ = f − C q̇ − G`` by the explicit 2×2 inverse; returns (q̈1, q̈2) in rad/s².
        """
        c2 = math.cos(q2)
        b = self._coupling * math.sin(q2)
        m11 = self._m11_const + 2.0 * self._coupling * c2
        m12 = self._m12_const + self._coupling * c2
        m22 = self._m22
        r1 = f1 + 2.0 * b * dq2 * dq1 + b * dq2 * dq2
        r2 = f2 - b * dq1 * dq1
        if self._g1 or self._g2:
            c12 = math.cos(q1 + q2)
            r1 -= self._g1 * math.cos(q1) + self._g2 * c12
            r2 -= self._g2 * c12
        det = m11 * m22 - m12 * m12
        return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det
