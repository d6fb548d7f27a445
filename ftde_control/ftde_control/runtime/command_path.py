# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The command-path check: whether the torques sent reach the arm.

With ``use_measured_effort`` and effort limits, the arm's reported effort is compared with the
torques sent (:class:`~ftde_control.core.supervision.AppliedEffortMonitor`): when it matches
none of them for ``effort_mismatch_timeout``, the commands do not reach the arm, and the
runtime stops safely. After a start, the torque stays within twice
``effort_mismatch_tolerance`` until the arm reports an effort that shows a command applied,
so a command path that comes up late, or never, gets no torque risen meanwhile.

A start that the check stops with no command applied may be a DDS writer that matched a
restarted reader and never delivers to it, where a new writer delivers (README, Safety): the
check asks the node for a new command writer at the 1st, 4th, 16th, ... such start in a row
(:meth:`CommandPathCheck.take_renewal`).
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from ..core.linalg import FloatArray
from ..core.supervision import AppliedEffortMonitor


def _is_power_of_four(count: int) -> bool:
    return count > 0 and count & (count - 1) == 0 and (count.bit_length() - 1) % 2 == 0


class CommandPathCheck:
    """Judge each sample's reported effort against the torques sent.

    Args:
        joints: the n joint names (for the report).
        effort_limits: (n,) N·m, or ``None``: no check (nothing to scale the tolerance by).
        use_measured_effort: the arm reports the effort it applies; else no check.
        timeout: s of mismatch before a fault (0: no check).
        tolerance: a fraction of each effort limit.
    """

    def __init__(
        self,
        joints: Sequence[str],
        effort_limits: Optional[FloatArray],
        use_measured_effort: bool,
        timeout: float,
        tolerance: float,
    ) -> None:
        self.joints = tuple(joints)
        self.reconfigure(effort_limits, use_measured_effort, timeout, tolerance)
        self._monitor: Optional[AppliedEffortMonitor] = None
        #: (n,) N·m the torque stays within until the arm is seen to apply a command
        self.bound: Optional[FloatArray] = None
        self._renew = False
        self._unapplied_starts = 0  # starts in a row stopped with no command applied

    def reconfigure(
        self,
        effort_limits: Optional[FloatArray],
        use_measured_effort: bool,
        timeout: float,
        tolerance: float,
    ) -> None:
        """Take new parameters (from the next start on)."""
        self.effort_limits = effort_limits
        self.use_measured_effort = use_measured_effort
        self.timeout, self.tolerance = timeout, tolerance

    def activate(self) -> None:
        """Count the starts without an applied command afresh."""
        self._unapplied_starts = 0

    def start(self, now: float) -> None:
        """Begin a start or resume at ``now`` (steady, s): zero torque is in force."""
        limits = self.effort_limits
        if not self.use_measured_effort or limits is None or self.timeout <= 0.0:
            self._monitor, self.bound = None, None
            return
        monitor = AppliedEffortMonitor(
            self.tolerance * limits, self.timeout, joint_names=self.joints
        )
        monitor.reset(np.zeros(len(self.joints)), now)  # a stopped or new arm: nothing in force
        self._monitor = monitor
        self.bound = monitor.UNCONFIRMED_BOUND * monitor.tolerance

    def check(self, effort: Optional[FloatArray], now: float) -> Optional[str]:
        """Judge a sample's reported effort (n,) N·m (``None``: none); returns the fault."""
        monitor = self._monitor
        if effort is None:
            self.bound = None  # an arm that reports no effort: nothing to see
            return None
        if monitor is None:
            return None
        fault = monitor.check(effort, now)
        if fault is not None:
            if self.bound is not None:  # nothing of this start reached the arm
                self._unapplied_starts += 1
                if _is_power_of_four(self._unapplied_starts):
                    self._renew = True
            return fault
        if self.bound is not None and monitor.confirms(effort):
            self.bound = None
            self._unapplied_starts = 0
        return None

    def sent(self, torque: FloatArray, now: float) -> None:
        """Record a torque (n,) N·m sent at ``now`` (steady, s)."""
        if self._monitor is not None:
            self._monitor.sent(torque, now)

    def take_renewal(self) -> bool:
        """Whether the command writer should be replaced now (true once per request)."""
        renew, self._renew = self._renew, False
        return renew
