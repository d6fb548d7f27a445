# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Nominal rigid-body models of arms, pure numpy (no ROS, no simulator).

Each model satisfies :class:`ftde_control.core.RigidBodyModel`: FIDC's nominal model and the
(A5) check of M̄ take one. Simulators (``ftde_sim``) integrate their own plants; a model here is
what a controller believes about an arm.
"""

from .two_link import TABLE1_ACTUAL, TABLE1_NOMINAL, TwoLinkModel, TwoLinkParameters

__all__ = ['TABLE1_ACTUAL', 'TABLE1_NOMINAL', 'TwoLinkModel', 'TwoLinkParameters']
