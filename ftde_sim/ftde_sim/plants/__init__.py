# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Arm simulations behind one small :class:`Plant` interface (no ROS here).

The eq. (23) two-link arm (:class:`TwoLinkPlant`, numba-compiled) and any URDF arm in
PyBullet (:class:`PybulletArm`), either with the rotor inertia and friction of
:class:`ActuatorDynamics` that no controller's model has. ``PybulletArm`` and
``shipped_urdf`` are imported on first use, so that importing the analytic plant does not
load PyBullet (which prints its build banner on import; test_reproduce_cli.py checks it is not
loaded).
"""

from .actuators import NO_ACTUATORS, ActuatorDynamics
from .base import Plant, PlantError
from .two_link import (
    NO_DISTURBANCE,
    PaperDisturbance,
    TwoLinkPlant,
    paper_two_link_plant,
)

__all__ = [
    'ActuatorDynamics',
    'NO_ACTUATORS',
    'Plant',
    'PlantError',
    'PybulletArm',
    'shipped_urdf',
    'NO_DISTURBANCE',
    'PaperDisturbance',
    'TwoLinkPlant',
    'paper_two_link_plant',
]


def __getattr__(name):
    if name in ('PybulletArm', 'shipped_urdf'):
        from . import pybullet_arm

        return getattr(pybullet_arm, name)
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
