# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Sample intake: joint states in, accepted samples (or counted refusals) out.

Every joint state is read by joint name (:class:`~ftde_msgs_py.conversions.JointStateReader`:
missing or duplicated joints, wrong lengths, non-finite values), then judged by the
:class:`~ftde_control.core.supervision.SampleGate` (stamps zero, repeated, backwards or in the
future, position jumps beyond ``max_joint_speed``) and ``position_limits``. A refused sample is
counted per reason and never reaches the estimators. The newest accepted sample is kept until a
tick uses it (:meth:`SampleIntake.take`): a flood of states between two ticks costs a read and
a gate check each, nothing more.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Deque, Dict, Optional, Sequence, Tuple

import numpy as np

from ftde_msgs_py.conversions import ConversionError, JointStateReader

from ..core.linalg import FloatArray
from ..core.supervision import RELATIVE_REASONS, RejectReason, SampleChecks, SampleGate

#: why a sample is refused before the gate (JointStateReader's reasons), and by the limits
READ_REASONS = ('missing joint', 'duplicated joint', 'wrong length', 'no velocity', 'malformed')
LIMIT_REASON = 'outside position limits'
#: every reason a sample can be refused for, in the order /diagnostics lists them
REJECT_REASONS: Tuple[str, ...] = (
    tuple(reason.value for reason in RejectReason) + READ_REASONS + (LIMIT_REASON,)
)
#: samples a start velocity is fitted to (:meth:`SampleIntake.start_velocity`)
START_VELOCITY_SAMPLES = 5
#: rad by which they may leave the fitted line (quantisation, and the curvature of a few ms)
START_VELOCITY_RESIDUAL = 1e-3


@dataclass
class AcceptedSample:
    """A joint state that passed every check.

    Attributes:
        stamp: its header stamp, s (the law's time).
        q: (n,) rad, in the configured joint order.
        dq: (n,) rad/s, if the law needs velocities; else ``None``.
        effort: (n,) N·m, if ``use_measured_effort`` and the message has efforts; else ``None``.
        received: the steady clock when it arrived, s.
    """

    stamp: float
    q: FloatArray
    dq: Optional[FloatArray]
    effort: Optional[FloatArray]
    received: float


@dataclass
class _JointArrays:
    """A JointState's arrays, as :class:`JointStateReader` reads them."""

    name: Sequence[str]
    position: Sequence[float]
    velocity: Sequence[float]
    effort: Sequence[float]


class SampleIntake:
    """Read, judge and count joint states; keep the newest accepted one for the next tick.

    Args:
        joints: the n joint names, in command order.
        max_joint_speed: rad/s, the gate's bound on position jumps.
        position_lower, position_upper: (n,) rad, or ``None``: no such limit.
        use_measured_effort: read the efforts (the arm reports the applied torque).
    """

    def __init__(
        self,
        joints: Sequence[str],
        max_joint_speed: float,
        position_lower: Optional[FloatArray],
        position_upper: Optional[FloatArray],
        use_measured_effort: bool,
    ) -> None:
        self.joints = tuple(joints)
        self._reader = JointStateReader(self.joints)
        self._gate = SampleGate(SampleChecks(max_joint_speed=max_joint_speed), len(self.joints))
        self.lower, self.upper = position_lower, position_upper
        self.use_measured_effort = use_measured_effort
        self.accepted = 0
        self.rejected: Dict[str, int] = dict.fromkeys(REJECT_REASONS, 0)
        #: the last refusal, with its detail ('' before any)
        self.last_refusal = ''
        #: the last sample refused was the last accepted one sent again (a heartbeat, no fault)
        self.resent = False
        #: the last accepted sample, and the one not yet used by the law
        self.newest: Optional[AcceptedSample] = None
        self.pending: Optional[AcceptedSample] = None
        #: states never judged: the node deferred them to the next tick and a newer one came
        #: first (:meth:`~ftde_control.runtime.ControllerRuntime.defers`)
        self.superseded = 0
        #: the stamp of the last state that arrived and was accepted or deferred (s), for
        #: telling an arm no faster than the rate from a faster one
        self.arrival_stamp: Optional[float] = None
        #: the last accepted samples since the last :meth:`forget`, for a start velocity
        self._history: Deque[AcceptedSample] = deque(maxlen=START_VELOCITY_SAMPLES)

    def reconfigure(
        self,
        max_joint_speed: float,
        position_lower: Optional[FloatArray],
        position_upper: Optional[FloatArray],
    ) -> None:
        """Take new bounds; they judge the next sample."""
        self._gate.checks = SampleChecks(max_joint_speed=max_joint_speed)
        self.lower, self.upper = position_lower, position_upper

    def forget(self) -> None:
        """Forget every sample (activation, a stop): the next valid one starts afresh."""
        self._gate.reset()
        self.pending = self.newest = None
        self.arrival_stamp = None
        self._history.clear()

    def refuse(self, reason: str, text: str) -> None:
        """Count a refusal for ``reason`` (one of :data:`REJECT_REASONS`), with its detail."""
        self.rejected[reason] = self.rejected.get(reason, 0) + 1
        self.last_refusal = f'{reason}: {text}' if text else reason

    def judge(
        self,
        stamp: float,
        names: Sequence[str],
        positions: Sequence[float],
        velocities: Sequence[float],
        efforts: Sequence[float],
        now_ros: float,
        now: float,
        needs_velocity: bool,
        waiting: bool,
    ) -> Optional[AcceptedSample]:
        """Judge a joint state; an accepted one becomes :attr:`pending` and :attr:`newest`.

        Args:
            stamp: its header stamp, s.
            names, positions, velocities, efforts: its arrays (velocities, efforts may be empty).
            now_ros: the ROS clock (the stamps' time base), s.
            now: the steady clock, s.
            needs_velocity: the law needs measured velocities.
            waiting: active and not commanding (waiting to start, or stopped): a sample that
                contradicts the last accepted one then restarts the gate from itself
                (:meth:`SampleGate.restart_from`).

        Returns:
            The accepted sample, or ``None`` (counted in :attr:`rejected`).
        """
        self.resent = False
        msg = _JointArrays(names, positions, velocities, efforts)
        try:
            q = self._reader.positions(msg)
            dq = self._reader.velocities(msg) if needs_velocity else None
            if needs_velocity and dq is None:
                self.refuse('no velocity', 'the law needs velocities')
                return None
            effort = self._reader.efforts(msg) if self.use_measured_effort else None
        except ConversionError as error:
            reason = error.reason if error.reason in self.rejected else 'malformed'
            self.refuse(reason, str(error))
            return None
        stamp = float(stamp)
        gate_reason = self._gate.check(stamp, q, now_ros, dq)
        if gate_reason is not None:
            self._refused_by_gate(gate_reason, stamp, q, waiting)
            return None
        outside = self._outside_limits(q)
        if outside:
            self.refuse(LIMIT_REASON, outside)
            return None
        self.accepted += 1
        accepted = AcceptedSample(stamp, q, dq, effort, now)
        self.newest = self.pending = accepted
        self.arrival_stamp = stamp
        self._history.append(accepted)
        return accepted

    def _refused_by_gate(
        self, reason: RejectReason, stamp: float, q: FloatArray, waiting: bool
    ) -> None:
        self.rejected[reason.value] += 1
        self.last_refusal = f'{reason.value} (stamp {stamp!r})'
        # the last accepted state sent again (a driver's or a lockstep arm's heartbeat) is
        # not used twice, but it is no fault: no stop. A driver that only repeats itself
        # still ends in the feedback timeout, since nothing new is accepted.
        newest = self.newest
        self.resent = (
            reason is RejectReason.STAMP_REPEATED
            and newest is not None
            and np.array_equal(q, newest.q)
        )
        if reason in RELATIVE_REASONS and waiting:
            # not commanding, and this sample contradicts the last accepted one: judge the
            # next against this one, so that the arm's own samples start the law once a
            # stray one (another publisher, a far-future stamp) or a restarted driver's
            # older clock has stopped contradicting them: the law starts from the first
            # sample consistent with this one.
            self._gate.restart_from(stamp, q)
            self.pending = None
            # nor may the sample this contradicts give the start velocity
            self._history.clear()

    def _outside_limits(self, q: FloatArray) -> str:
        lower, upper = self.lower, self.upper
        below = lower is not None and bool((q < lower).any())
        above = upper is not None and bool((q > upper).any())
        if not (below or above):
            return ''
        for i, name in enumerate(self.joints):
            low = -math.inf if lower is None else float(lower[i])
            high = math.inf if upper is None else float(upper[i])
            if not low <= q[i] <= high:
                return f'{name} at {q[i]:.4g} rad, limits [{low:.4g}, {high:.4g}]'
        return ''  # unreachable: a NaN position is refused by the gate

    def start_velocity(self, sample: AcceptedSample) -> Optional[FloatArray]:
        """Return the velocity at a start: measured, or fitted to the last samples (or none).

        Without a measured velocity (ft_tde_ob), a straight line is fitted to the last
        :data:`START_VELOCITY_SAMPLES` accepted samples (at least 3, the start sample the
        newest). If they do not lie on it within ``START_VELOCITY_RESIDUAL`` rad, one of
        them is not the arm's (a stray sample from another publisher, a glitch within the
        speed bound): two samples alone gave such a stray's 56 rad/s as the start velocity,
        and a torque step to the limits. Then, as with too few samples, the arm is taken to
        be at rest.
        """
        if sample.dq is not None:
            return sample.dq
        history = list(self._history)
        if len(history) < 3 or history[-1] is not sample:
            return None
        t = np.array([h.stamp for h in history]) - sample.stamp
        if not np.all(np.diff(t) > 0.0):
            return None
        q = np.array([h.q for h in history])  # (k, n)
        design = np.column_stack([np.ones_like(t), t])
        coefficients, *_ = np.linalg.lstsq(design, q, rcond=None)
        residual = np.abs(design @ coefficients - q).max()
        velocity = coefficients[1]
        if not (residual <= START_VELOCITY_RESIDUAL and np.all(np.isfinite(velocity))):
            return None
        return np.asarray(velocity, dtype=float)
