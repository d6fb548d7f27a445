# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""What the runtime hands its caller: torques to publish, and its counts."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Optional

from ..core.linalg import FloatArray
from .intake import REJECT_REASONS


@dataclass
class Output:
    """One torque to publish.

    Attributes:
        torque: (n,) N·m.
        stop: True for the zero torque of a stop (or its repetition).
        stamp: the sample time of a law's command, s (NaN for a stop).
        state: the controller state of a law's command (:data:`CONTROLLER_STATE_LAYOUT`'s
            fields) on every ``state_decimation``-th command, else ``None`` (and for a stop).
    """

    torque: FloatArray
    stop: bool = False
    stamp: float = math.nan
    state: Optional[Dict[str, FloatArray]] = None


@dataclass
class Counts:
    """What the runtime did, for /diagnostics."""

    commands_sent: int = 0
    #: refusals per reason (the intake's counts)
    rejected: Dict[str, int] = field(default_factory=lambda: dict.fromkeys(REJECT_REASONS, 0))
    accepted: int = 0
    stops: int = 0


__all__ = ['Counts', 'Output']
