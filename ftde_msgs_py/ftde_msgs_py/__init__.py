# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""ftde_msgs_py: the one place that defines ftde's topic names (and, later, conversions)."""

from .topics import CLOCK, CONTROLLER_STATE, DIAGNOSTICS, EFFORT_COMMANDS, JOINT_STATES, REFERENCE

__all__ = [
    'CLOCK',
    'CONTROLLER_STATE',
    'DIAGNOSTICS',
    'EFFORT_COMMANDS',
    'JOINT_STATES',
    'REFERENCE',
]
