# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Sample pacing: whether an accepted sample is commanded when it arrives or at the next tick.

The law runs at most once a control period (``1 / rate_hz``): a sample is commanded on
arrival if a tick came since the last command (it is *due*), or if it was sampled at least
:data:`ARRIVAL_SPACING` periods after the state before it and after the last commanded one
(the arm samples no faster than ``rate_hz``: it *paces* the loop, and waiting for the tick
cost up to a period, for a third of the samples against a probe at half the rate and two in
three against an arm on its own clock at the rate, whose phase drifts against the tick's).
Otherwise it waits for the tick, and a newer one replaces it meanwhile: a driver faster than
the rate is decimated by the ticks. Stamps are the samples' own (s), on the arm's clock.
"""

from __future__ import annotations

import math
from typing import Optional

#: a sample is answered when it arrives, without waiting for a tick, if it was sampled at
#: least this many control periods (``1 / rate_hz``) after the one before it and after the
#: last one the law ran on: an arm no faster than ``rate_hz`` is answered at once, and a
#: faster one is still decimated by the ticks
ARRIVAL_SPACING = 0.9


class SamplePacing:
    """The tick and arrival rule above, and what it remembers between samples.

    Args:
        rate_hz: the control rate, Hz (read-only: fixed for the controller's life).
    """

    def __init__(self, rate_hz: float) -> None:
        #: s between samples from which one is answered on arrival
        self.spacing = ARRIVAL_SPACING / rate_hz
        #: a tick came since the last command
        self.due = True
        #: the last command answered a state on arrival, spaced (no tick since): the arm
        #: paces the loop, and the caller's tick timer may sleep
        self.paced = False
        #: the stamp of the last sample the law ran on, s
        self.commanded_stamp = -math.inf

    def restart(self) -> None:
        """Forget the last command (activation; a clock that jumped back): the next is due."""
        self.due, self.paced = True, False

    def forget_stamps(self) -> None:
        """Forget the last commanded stamp too (the clock jumped back: every stamp is older)."""
        self.commanded_stamp = -math.inf
        self.due = True

    def tick(self) -> None:
        """Mark the next sample due: the control timer ticked."""
        self.due, self.paced = True, False

    def answers_on_arrival(self, stamp: float, previous: Optional[float]) -> bool:
        """Whether an accepted sample stamped ``stamp`` is commanded now.

        Args:
            stamp: its stamp, s. previous: the stamp of the state that arrived before it
                (accepted or deferred), or ``None``.
        """
        spacing = self.spacing
        spaced = (
            previous is not None
            and stamp - previous >= spacing
            and stamp - self.commanded_stamp >= spacing
        )
        if not (self.due or spaced):
            return False
        self.paced = spaced and not self.due
        return True

    def waits(self, stamp: float, previous: float) -> bool:
        """Whether a state stamped ``stamp`` would wait for the tick (not due, not spaced)."""
        if self.due:
            return False
        spacing = self.spacing
        return stamp - previous < spacing or stamp - self.commanded_stamp < spacing

    def commanded(self, stamp: float) -> None:
        """Record that the law ran on the sample stamped ``stamp`` (s): the next one waits."""
        self.due = False
        self.commanded_stamp = stamp


__all__ = ['ARRIVAL_SPACING', 'SamplePacing']
