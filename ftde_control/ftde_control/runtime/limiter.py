# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The torque limiter: the last word on every torque the law asks for.

In this order: ``max_torque_rate`` (N·m/s, over the time since the last command), the bound
the command-path check sets until the arm is seen to apply a command, and ``effort_limits``
last, so that nothing beyond a limit leaves, whatever came before.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from ..core.linalg import FloatArray


class TorqueLimiter:
    """Rate-limit and clip torques; remember the last one sent.

    Args:
        n: joints.
        max_torque_rate: (n,) N·m/s, or ``None``: no rate limit.
        effort_limits: (n,) N·m, or ``None``: unlimited.
        rate_hz: the control rate, Hz: the rate limit's period for the first command.
    """

    def __init__(
        self,
        n: int,
        max_torque_rate: Optional[FloatArray],
        effort_limits: Optional[FloatArray],
        rate_hz: float,
    ) -> None:
        self.n = n
        self.max_torque_rate = max_torque_rate
        self.effort_limits = effort_limits
        self.period = 1.0 / rate_hz
        #: the torque (n,) N·m sent last (zero after a start or stop)
        self.last_sent: FloatArray = np.zeros(n)
        self._last_stamp: Optional[float] = None

    def reconfigure(
        self, max_torque_rate: Optional[FloatArray], effort_limits: Optional[FloatArray]
    ) -> None:
        """Take new limits (from the next command)."""
        self.max_torque_rate, self.effort_limits = max_torque_rate, effort_limits

    def reset(self) -> None:
        """Zero torque is in force (a start, a stop)."""
        self.last_sent = np.zeros(self.n)
        self._last_stamp = None

    def limit(self, torque: FloatArray, t: float, bound: Optional[FloatArray]) -> FloatArray:
        """Return ``torque`` (n,) N·m limited, for the sample stamped ``t`` (s).

        Args:
            bound: (n,) N·m the torque stays within besides the limits, or ``None``.
        """
        rate = self.max_torque_rate
        if rate is not None:
            last = self._last_stamp
            dt = t - last if last is not None and t > last else self.period
            step = rate * dt
            torque = self.last_sent + np.clip(torque - self.last_sent, -step, step)
        if bound is not None:
            torque = np.minimum(np.maximum(torque, -bound), bound)
        limits = self.effort_limits
        if limits is None:
            return np.asarray(torque, dtype=float)
        # on n floats: a third of np.minimum(np.maximum(...)) at n = 2, a ninth of np.clip
        return np.array(
            [min(max(x, -limit), limit) for x, limit in zip(torque.tolist(), limits.tolist())]
        )

    def sent(self, torque: FloatArray, t: float) -> None:
        """Record the torque sent for the sample stamped ``t``."""
        self.last_sent, self._last_stamp = torque, t
