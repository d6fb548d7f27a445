# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Nominal rigid-body models of arms (no ROS, no simulator).

Each model satisfies :class:`ftde_control.core.RigidBodyModel`: FIDC's nominal model and the
(A5) check of M̄ take one. :class:`TwoLinkModel` is eq. (23), pure Python and numpy;
:class:`UrdfModel` is any URDF arm, computed by pinocchio. Simulators (``ftde_sim``) integrate
their own plants; a model here is what a controller believes about an arm.
"""

from .rigid_body import STANDARD_GRAVITY, MissingJointError, UrdfModel, UrdfModelError
from .two_link import TABLE1_ACTUAL, TABLE1_NOMINAL, TwoLinkModel, TwoLinkParameters

__all__ = [
    'STANDARD_GRAVITY',
    'MissingJointError',
    'UrdfModel',
    'UrdfModelError',
    'TABLE1_ACTUAL',
    'TABLE1_NOMINAL',
    'TwoLinkModel',
    'TwoLinkParameters',
]
