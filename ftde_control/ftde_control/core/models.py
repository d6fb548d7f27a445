# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The interface of a rigid-body arm model, which the model-based baseline needs.

The TDE laws are model-free. FIDC (eq. 24) needs a nominal model, and the (A5)
check needs a mass matrix: both take any object with this interface. The two-link arm of
eq. (23) with Table 1 values is :class:`ftde_control.models.TwoLinkModel`; the simulated
arms (plants) live in ``ftde_sim.plants``.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from .linalg import FloatArray


@runtime_checkable
class RigidBodyModel(Protocol):
    """Joint-space dynamics ``M(q) q̈ + C(q, q̇) q̇ + G(q) = τ`` of an n-joint arm.

    A model may also offer ``inverse_dynamics(q, dq, ddq) -> τ`` on sequences of n floats
    (rad, rad/s, rad/s² -> N·m), equal to ``M q̈ + C q̇ + G``; FIDC then calls it once a
    step instead of composing the three terms with numpy.
    """

    n_joints: int

    def mass_matrix(self, q: FloatArray) -> FloatArray:
        """M(q), shape (n, n), kg·m², for q of shape (n,) in rad."""

    def coriolis_vector(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """C(q, q̇) q̇, shape (n,), N·m."""

    def gravity_vector(self, q: FloatArray) -> FloatArray:
        """G(q), shape (n,), N·m."""
