# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The simulated arms' parameter schemas (``arm_sim.yaml``, ``driver_arm.yaml``, shipped here).

The format and the loader are ftde_control's (:mod:`ftde_control.parameters.schema`).
"""

from functools import lru_cache
from importlib.resources import files
from pathlib import Path

from ftde_control.parameters import Schema, load_schema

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
