# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""ftde_msgs_py: the interface contract of ftde.

Topic names and types (:mod:`.topics`), QoS profiles (:mod:`.qos`), message conversions by
joint name (:mod:`.conversions`), the layouts of the labelled controller state and ground truth
(:mod:`.layouts`), message-definition text (:mod:`.msgdefs`) and rosbag2 MCAP bag I/O
(:mod:`.bag`). Every other package takes names and conversions from here.
"""

from .topics import (
    CLOCK,
    CONTROLLER_STATE,
    DIAGNOSTICS,
    EFFORT_COMMANDS,
    GROUND_TRUTH,
    JOINT_STATES,
    REFERENCE,
)

__all__ = [
    'CLOCK',
    'CONTROLLER_STATE',
    'DIAGNOSTICS',
    'EFFORT_COMMANDS',
    'GROUND_TRUTH',
    'JOINT_STATES',
    'REFERENCE',
]
