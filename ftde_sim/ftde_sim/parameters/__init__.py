# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The simulated arms' parameter schemas (``arm_sim.yaml``, ``driver_arm.yaml``, shipped here).

The format and the loader are ftde_control's (:mod:`ftde_control.parameters.schema`).
"""

from functools import lru_cache
from importlib.resources import files
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping

from ftde_control.parameters import Schema, load_schema

if TYPE_CHECKING:  # the plants load numba: not for reading a schema
    from ..plants.actuators import ActuatorDynamics

#: the schema file of the arm_sim node
ARM_SIM_SCHEMA = Path(str(files(__package__) / 'arm_sim.yaml'))


@lru_cache(maxsize=None)
def arm_sim_schema() -> Schema:
    """Return the arm_sim node's schema."""
    return load_schema(ARM_SIM_SCHEMA)


#: the schema file of the driver_arm node
DRIVER_ARM_SCHEMA = Path(str(files(__package__) / 'driver_arm.yaml'))


@lru_cache(maxsize=None)
def driver_arm_schema() -> Schema:
    """Return the driver_arm node's schema."""
    return load_schema(DRIVER_ARM_SCHEMA)


def actuators_from(values: Mapping[str, Any], n_joints: int) -> 'ActuatorDynamics':
    """Return the drives' dynamics of a node's validated parameters (driver_arm's or arm_sim's).

    ``rotor_inertia`` (kg m^2), ``viscous_friction`` (N m s/rad) and ``coulomb_friction``
    (N m), each 1 or ``n_joints`` values >= 0 (the schema checked them).
    """
    from ..plants.actuators import ActuatorDynamics

    return ActuatorDynamics.per_joint(
        n_joints, values['rotor_inertia'], values['viscous_friction'], values['coulomb_friction']
    )
