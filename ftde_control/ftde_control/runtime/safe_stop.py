# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The safe-stop state machine: what the controller is doing, and zero torque when it stops.

Phases: ``inactive`` (the lifecycle node is not active: nothing is commanded), ``waiting``
(active, no accepted sample yet), ``running`` (commanding), ``stopped`` (active, after a safe
stop; it resumes by itself). A stop, or a deactivation, sends zero torque at once and repeats
it at every tick for ``stop_hold_time`` (downstream, ros2_control's JointGroupEffortController
holds the last command for ever: a safe stop is an explicit zero, delivered reliably).
"""

from __future__ import annotations

import math
from enum import Enum


class Phase(str, Enum):
    """What the controller is doing."""

    INACTIVE = 'inactive'
    WAITING = 'waiting'
    RUNNING = 'running'
    STOPPED = 'stopped'


class SafeStop:
    """The phase, the stop reason and the hold of a stop's zero torque.

    Args:
        stop_hold_time: s of repeated zero torque after a stop.
    """

    def __init__(self, stop_hold_time: float) -> None:
        self.stop_hold_time = stop_hold_time
        self.phase = Phase.INACTIVE
        #: why it last stopped ('' before any stop)
        self.reason = ''
        #: stops and deactivations so far
        self.count = 0
        self._hold_until = -math.inf
        self._last_zero = -math.inf

    def activate(self) -> None:
        """Active: wait for the first accepted sample (no hold)."""
        self.phase = Phase.WAITING
        self._hold_until = -math.inf

    def holding(self, now: float) -> bool:
        """Whether a stop's zero torque is still being repeated at ``now`` (steady, s)."""
        return now < self._hold_until

    def fault(self, reason: str, now: float) -> bool:
        """Stop after a fault if running (then the caller sends zero); returns whether it did."""
        if self.phase != Phase.RUNNING:
            return False
        self.phase = Phase.STOPPED
        self._zero(reason, now)
        return True

    def deactivate(self, reason: str, now: float) -> None:
        """Inactive: the caller sends zero, repeated for the hold."""
        self.phase = Phase.INACTIVE
        self._zero(reason, now)

    def repeat_due(self, now: float, interval: float) -> bool:
        """Whether the hold's zero is due again at ``now`` (none within half ``interval``)."""
        if now - self._last_zero < 0.5 * interval:  # the control timer sent one just now
            return False
        self._last_zero = now
        return True

    def _zero(self, reason: str, now: float) -> None:
        self.reason = reason
        self.count += 1
        self._hold_until = now + self.stop_hold_time
        self._last_zero = now
