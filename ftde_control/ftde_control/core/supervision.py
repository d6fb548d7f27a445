# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""What stands between a driver's measurements and the law: sample checks and soft starts.

A law may only see samples that could have come from a real arm: finite positions (and
velocities where the law needs them), stamps that advance by a plausible period, and positions
that moved no faster than the arm can. :class:`SampleGate` decides that for each sample and
counts what it refuses, per reason, so that the node can report it. After a safe stop the gate
forgets the old samples (:meth:`SampleGate.reset`), so that a clock that jumped back — a bag
that loops, a driver that restarts — starts afresh instead of being refused for ever.

:class:`BlendedReference` starts a law from the measured pose: it moves the reference from
where the arm is to where the configured reference is, over a blend time, with a quintic whose
velocity and acceleration are zero at both ends, so that activating or resuming a law asks for
no step in position or velocity; :func:`blend_duration` stretches the blend time so that the
blend's speed stays within the gate's speed bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Dict, List, Optional, Protocol, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from .errors import InputError, ParameterError
from .linalg import FloatArray

#: (q_d, q̇_d, q̈_d) in rad, rad/s, rad/s²
Sample = Tuple[FloatArray, FloatArray, FloatArray]


class RejectReason(str, Enum):
    """Why a sample did not reach the law."""

    NOT_FINITE = 'not finite'
    STAMP_ZERO = 'stamp zero'
    STAMP_REPEATED = 'stamp repeated'
    STAMP_BACKWARDS = 'stamp backwards'
    STAMP_FUTURE = 'stamp in the future'
    POSITION_JUMP = 'position jump'


#: the refusals that compare a sample with the last accepted one (the others judge it alone)
RELATIVE_REASONS = frozenset({RejectReason.STAMP_BACKWARDS, RejectReason.POSITION_JUMP})


@dataclass(frozen=True)
class SampleChecks:
    """Bounds a sample must keep to reach the law.

    Attributes:
        max_joint_speed: rad/s; a position that moved faster than this since the last accepted
            sample is a glitch (an encoder wrap, a wrong joint), not motion.
        max_future: s; how far a stamp may lie ahead of the receiver's clock.
        jump_tolerance: rad added to the speed bound, for quantisation and stamp jitter.
    """

    max_joint_speed: float = 100.0
    max_future: float = 1.0
    jump_tolerance: float = 1e-3

    def __post_init__(self) -> None:
        for name in ('max_joint_speed', 'max_future', 'jump_tolerance'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise ParameterError(f'{name} must be finite and > 0, got {value!r}')


class SampleGate:
    """Accept or refuse each measurement before it reaches the law; count the refusals.

    A zero stamp is an unset one and refused, unless the receiver's clock itself is within
    ``max_future`` of zero: a simulation's first sample, at sim time 0.

    Args:
        checks: the bounds.
        n_joints: n.
    """

    def __init__(self, checks: SampleChecks, n_joints: int) -> None:
        self.checks = checks
        self.n_joints = n_joints
        self.rejected: Dict[RejectReason, int] = {reason: 0 for reason in RejectReason}
        self.accepted = 0
        self._last_stamp: Optional[float] = None
        self._last_q: Optional[List[float]] = None  # n floats, rad

    def reset(self) -> None:
        """Forget the last accepted sample: the next valid one starts afresh (after a stop)."""
        self._last_stamp, self._last_q = None, None

    def restart_from(self, stamp: float, q: ArrayLike) -> None:
        """Judge the next samples against this one, without accepting it (nor counting it).

        For a receiver that is not commanding and was sent a sample that contradicts the last
        accepted one (stamp backwards, position jump): one of the two is not the arm's present,
        and only what follows can tell which. Without this, one stray sample (a far-future
        stamp from another publisher) would have every later sample of the arm refused.
        """
        self._last_stamp, self._last_q = float(stamp), _floats(q)

    def check(
        self,
        stamp: float,
        q: ArrayLike,
        now: float,
        dq: Optional[ArrayLike] = None,
    ) -> Optional[RejectReason]:
        """Judge one sample; an accepted one becomes the reference of the next check.

        Args:
            stamp: the measurement's time stamp, s.
            q: positions (n,), rad.
            now: the receiver's clock at this check, s (the same time base as the stamps).
            dq: velocities (n,), rad/s, if the law uses them.

        Returns:
            ``None`` if accepted, else the reason (also counted in :attr:`rejected`).

        Raises:
            InputError: ``q`` has not n values.
        """
        positions = _floats(q)
        reason = self._reason(float(stamp), positions, now, dq)
        if reason is None:
            self.accepted += 1
            self._last_stamp, self._last_q = stamp, positions
        else:
            self.rejected[reason] += 1
        return reason

    def _reason(
        self, stamp: float, positions: List[float], now: float, dq: Optional[ArrayLike]
    ) -> Optional[RejectReason]:
        # in the kernels' style, on n Python floats: at n = 2 numpy's calls cost 17 µs a
        # sample here, these 2 µs
        if len(positions) != self.n_joints:
            raise InputError(f'{len(positions)} positions for {self.n_joints} joints')
        if not (math.isfinite(stamp) and _all_finite(positions)):
            return RejectReason.NOT_FINITE
        if dq is not None and not _all_finite(_floats(dq)):
            return RejectReason.NOT_FINITE
        checks = self.checks
        if stamp == 0.0 and not (math.isfinite(now) and abs(now) <= checks.max_future):
            # an unset stamp; but at a simulation's start (sim time 0) 0 is the true time
            return RejectReason.STAMP_ZERO
        if math.isfinite(now) and stamp > now + checks.max_future:
            return RejectReason.STAMP_FUTURE
        last_stamp, last_q = self._last_stamp, self._last_q
        if last_stamp is None or last_q is None:
            return None
        if stamp == last_stamp:
            return RejectReason.STAMP_REPEATED
        if stamp < last_stamp:
            return RejectReason.STAMP_BACKWARDS
        # finite but huge values (1e308) overflow to inf here (Python floats do not raise),
        # which judges them rightly: a jump beyond any reach, or stamps so far apart that
        # any motion fits
        bound = checks.max_joint_speed * (stamp - last_stamp) + checks.jump_tolerance
        for position, last in zip(positions, last_q):
            if abs(position - last) > bound:
                return RejectReason.POSITION_JUMP
        return None

    def summary(self) -> str:
        """Summarise: ``accepted N; refused: reason n, ...`` (the reasons that occurred)."""
        refused = ', '.join(f'{r.value} {n}' for r, n in self.rejected.items() if n)
        return f'accepted {self.accepted}' + (f'; refused: {refused}' if refused else '')


def _floats(values: ArrayLike) -> List[float]:
    """Return an (n,) vector as a list of n Python floats."""
    if type(values) is np.ndarray:
        floats: List[float] = values.astype(float, copy=False).ravel().tolist()
        return floats
    return [float(value) for value in values]  # type: ignore[union-attr, arg-type]


def _all_finite(values: List[float]) -> bool:
    """Whether every value is finite (a finite sum is; only an overflowing one needs each)."""
    return math.isfinite(sum(values)) or all(map(math.isfinite, values))


class Reference(Protocol):
    """Anything with ``sample(t) -> (q_d, q̇_d, q̈_d)``, t in s from the law's start."""

    def sample(self, t: float) -> Sample:
        """Return q_d (n,) rad, q̇_d (n,) rad/s, q̈_d (n,) rad/s² at t (s)."""
        ...


def quintic(t: float, duration: float) -> Tuple[float, float, float]:
    """Return the quintic s = 10x³ − 15x⁴ + 6x⁵ of x = t / duration, ds/dt (1/s), d²s/dt² (1/s²).

    x is clipped to [0, 1]: (0, 0, 0) before the start, (1, 0, 0) from ``duration`` on; s
    rises from 0 to 1 with zero first and second derivatives at both ends.
    """
    x = min(max(t / duration, 0.0), 1.0)
    return (
        x**3 * (10.0 + x * (-15.0 + 6.0 * x)),
        30.0 * x**2 * (1.0 - x) ** 2 / duration,
        60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / duration**2,
    )


#: max of s'(x) for the quintic s = 10x³ − 15x⁴ + 6x⁵: a blend over a gap D in T s moves at
#: up to 1.875 D / T
QUINTIC_PEAK_SPEED = 1.875
#: the share of ``max_joint_speed`` a blend's own speed may take (see :func:`blend_duration`)
BLEND_SPEED_SHARE = 0.5


def blend_duration(duration: float, gap: ArrayLike, max_joint_speed: float) -> float:
    """Return the blend time for ``gap``: ``duration``, longer if the blend would be too fast.

    A blend's own speed peaks at ``1.875·|gap|/T``. Over a fixed time it grows with the gap:
    a resume 152 rad from the reference (an arm spun round by others' commands) asked for
    570 rad/s in 0.5 s; the law drove the arm at its effort limits past ``max_joint_speed``,
    where its own samples are refused as glitches, and the arm, stopped with zero torque and no
    friction, spun on at 101 rad/s for ever. So the time is stretched until the blend's speed is
    at most :data:`BLEND_SPEED_SHARE` of ``max_joint_speed``: the arm's own speed stays within
    the gate's bound while it follows.

    Args:
        duration: the configured blend time, s (> 0).
        gap: target − start positions (n,), rad.
        max_joint_speed: the gate's speed bound, rad/s (> 0).
    """
    gap = np.asarray(gap, dtype=float)
    widest = float(np.max(np.abs(gap))) if gap.size else 0.0
    if not math.isfinite(widest):
        return duration
    return max(duration, QUINTIC_PEAK_SPEED * widest / (BLEND_SPEED_SHARE * max_joint_speed))


class BlendedReference:
    """Move from the measured pose ``q0`` to ``target`` over ``duration`` seconds.

    ``q_d(t) = q0 + s(t/T)·(q_t(t) − q0)`` with ``s(x) = 10x³ − 15x⁴ + 6x⁵`` for t < T and
    ``q_d = q_t`` after, so q_d starts at q0 at rest (s, s', s'' are 0 at x = 0) and joins the
    target with matching position, velocity and acceleration (s = 1, s' = s'' = 0 at x = 1).

    An arm that is moving when the law starts (a resume after a stop) starts from its measured
    velocity ``dq0`` instead: ``q_d = q_t + (1 − s)·(q0 + dq0·t − q_t)``, which starts at q0
    with velocity dq0 and no acceleration, and is the blend above for dq0 = 0. Its
    extrapolation ``dq0·t`` carries the reference on in the arm's direction by up to
    ``0.27·T·|dq0|`` before it turns back; a blend stretched for a wide gap
    (:func:`blend_duration`) lets that part fade over a shorter ``velocity_duration`` T_v:
    ``q_d = q_t + (1 − s(t/T))·(q0 − q_t) + (1 − s(t/T_v))·dq0·t``, the same start.

    Args:
        target: the configured reference, sampled at the same t.
        q0: the measured positions (n,) rad at t = 0.
        duration: T, s (> 0).
        dq0: the measured velocities (n,) rad/s at t = 0; ``None``: at rest.
        velocity_duration: T_v, s, in (0, T]; default T.
    """

    def __init__(
        self,
        target: Reference,
        q0: ArrayLike,
        duration: float,
        dq0: Optional[ArrayLike] = None,
        velocity_duration: Optional[float] = None,
    ) -> None:
        if not (math.isfinite(duration) and duration > 0.0):
            raise ParameterError(f'blend duration must be finite and > 0, got {duration!r}')
        if velocity_duration is not None and not (0.0 < velocity_duration <= duration):
            raise ParameterError(
                f'velocity_duration must be in (0, {duration!r}], got {velocity_duration!r}'
            )
        self.target = target
        self.q0 = np.array(q0, dtype=float)
        self.duration = float(duration)
        self.velocity_duration = (
            None
            if velocity_duration is None or velocity_duration == duration
            else float(velocity_duration)
        )
        self.dq0 = None if dq0 is None else np.array(dq0, dtype=float)
        if self.dq0 is not None and not (
            self.dq0.shape == self.q0.shape and np.all(np.isfinite(self.dq0))
        ):
            raise ParameterError(f'dq0 must be finite, of the shape of q0, got {dq0!r}')

    def sample(self, t: float) -> Sample:
        """Return the blended (q_d, q̇_d, q̈_d) at t (s since the start)."""
        q, dq, ddq = self.target.sample(t)
        if t >= self.duration:
            return q, dq, ddq
        s, ds, dds = quintic(t, self.duration)
        if self.dq0 is not None and self.velocity_duration is not None:
            return self._fading_velocity(max(t, 0.0), (s, ds, dds), q, dq, ddq)
        if self.dq0 is not None:
            t = max(t, 0.0)
            q_t, dq_t, ddq_t = (np.asarray(v, dtype=float) for v in (q, dq, ddq))
            offset = self.q0 + self.dq0 * t - q_t  # from the extrapolated start to the target
            speed = self.dq0 - dq_t
            return (
                q_t + (1.0 - s) * offset,
                dq_t + (1.0 - s) * speed - ds * offset,
                s * ddq_t - 2.0 * ds * speed - dds * offset,
            )
        gap = np.asarray(q, dtype=float) - self.q0
        return (
            self.q0 + s * gap,
            ds * gap + s * np.asarray(dq, dtype=float),
            dds * gap + 2.0 * ds * np.asarray(dq, dtype=float) + s * np.asarray(ddq, dtype=float),
        )

    def _fading_velocity(
        self,
        t: float,
        weights: Tuple[float, float, float],
        q: ArrayLike,
        dq: ArrayLike,
        ddq: ArrayLike,
    ) -> Sample:
        """Return the blend with ``dq0·t`` faded over ``velocity_duration`` (t < ``duration``)."""
        assert self.dq0 is not None and self.velocity_duration is not None
        s, ds, dds = weights
        q_t, dq_t, ddq_t = (np.asarray(v, dtype=float) for v in (q, dq, ddq))
        s_v, ds_v, dds_v = quintic(t, self.velocity_duration)
        gap = self.q0 - q_t
        return (
            q_t + (1.0 - s) * gap + (1.0 - s_v) * self.dq0 * t,
            s * dq_t - ds * gap + self.dq0 * ((1.0 - s_v) - ds_v * t),
            s * ddq_t + 2.0 * ds * dq_t - dds * gap - self.dq0 * (2.0 * ds_v + dds_v * t),
        )


class AppliedEffortMonitor:
    """Whether the arm applies the torques sent to it, judged on the effort it reports.

    A controller whose commands do not reach the arm (a driver's effort controller not active,
    a command path down, a middleware that matched but delivers nothing) sees the arm not follow
    and raises its torque, up to the limits, which the arm then gets at once when the path comes
    back. An arm that reports the effort it applies (``use_measured_effort``) shows this: its
    effort stays away from every torque sent lately. A sample *mismatches* when, on some joint,
    its effort differs by more than ``tolerance`` from each torque sent in the last ``window``
    seconds (and the one in force at the window's start: a driver reports a command one or two
    of its periods after it was sent). The arm is judged not to apply the commands when every
    sample has mismatched for ``timeout`` s and at least :attr:`MIN_SAMPLES` samples, so that
    one late sample after a stall (the driver's own command timeout applied zero) is no fault.

    Until the arm has been seen to apply a command (:meth:`confirms`: an effort beyond the
    tolerance from zero that matches a torque sent), a zero effort matches every small torque,
    so the path is not known to work: the caller keeps its torque within
    :attr:`UNCONFIRMED_BOUND` tolerances then. A restarted arm whose command reader DDS matched
    80 ms late got its controller's torque, risen meanwhile to the limits, at once.

    Args:
        tolerance: (n,) N·m per joint, > 0.
        timeout: s of mismatch before :meth:`check` reports it (> 0).
        window: s of sent torques a reported effort is compared with (> 0); default ``timeout``.
        joint_names: the n joints' names, for the report; default their indices.
    """

    #: the fewest mismatching samples in a row that make a fault (besides ``timeout`` s)
    MIN_SAMPLES = 5
    #: the bound on the torque, in tolerances, until the arm is seen to apply the commands:
    #: beyond one, a zero effort mismatches it (the fault comes in ``timeout``)
    UNCONFIRMED_BOUND = 2.0

    def __init__(
        self,
        tolerance: ArrayLike,
        timeout: float,
        window: Optional[float] = None,
        joint_names: Optional[Sequence[str]] = None,
    ):
        self.tolerance = np.asarray(tolerance, dtype=float).ravel()
        self.joint_names = (
            list(joint_names)
            if joint_names is not None
            else [str(i) for i in range(self.tolerance.size)]
        )
        if not (np.all(np.isfinite(self.tolerance)) and np.all(self.tolerance > 0.0)):
            raise ParameterError(f'tolerance must be finite and > 0, got {self.tolerance}')
        if not (math.isfinite(timeout) and timeout > 0.0):
            raise ParameterError(f'timeout must be finite and > 0 s, got {timeout!r}')
        self.timeout = float(timeout)
        self.window = self.timeout if window is None else float(window)
        if not (math.isfinite(self.window) and self.window > 0.0):
            raise ParameterError(f'window must be finite and > 0 s, got {window!r}')
        self._sent: List[
            Tuple[float, FloatArray]
        ] = []  # (steady time s, torque (n,)), oldest first
        self._since: Optional[float] = None
        self._count = 0

    def reset(self, torque_in_force: ArrayLike, now: float) -> None:
        """Start afresh (a start or resume): ``torque_in_force`` (n,) N·m is acting at ``now``."""
        self._sent = [(float(now), np.asarray(torque_in_force, dtype=float).copy())]
        self._since, self._count = None, 0

    def sent(self, torque: ArrayLike, now: float) -> None:
        """Record a torque (n,) N·m sent at ``now`` (steady clock, s)."""
        self._sent.append((float(now), np.asarray(torque, dtype=float).copy()))
        cutoff = now - self.window
        while len(self._sent) > 1 and self._sent[1][0] <= cutoff:
            self._sent.pop(0)  # the newest send at or before the window's start stays

    def confirms(self, effort: ArrayLike) -> bool:
        """Whether a reported effort (n,) N·m shows a command applied.

        True when, on some joint, it is more than the tolerance from zero and within the
        tolerance of a torque sent in the window: no arm at rest reports that by chance.
        """
        if not self._sent:
            return False
        effort = np.asarray(effort, dtype=float)
        sent = np.array([torque for _, torque in self._sent])  # (k, n)
        matched = np.any(np.abs(sent - effort) <= self.tolerance, axis=0)  # (n,)
        return bool(np.any(matched & (np.abs(effort) > self.tolerance)))

    def check(self, effort: ArrayLike, now: float) -> Optional[str]:
        """Judge a sample's reported effort (n,) N·m at ``now``; returns the fault, or ``None``."""
        if not self._sent:
            return None
        effort = np.asarray(effort, dtype=float)
        sent = np.array([torque for _, torque in self._sent])  # (k, n)
        off = np.abs(sent - effort) > self.tolerance  # (k, n)
        mismatched = np.any(np.all(off, axis=0))  # a joint whose effort matches no torque
        if not mismatched:
            self._since, self._count = None, 0
            return None
        if self._since is None:
            self._since = now
        self._count += 1
        lasted = now - self._since
        if lasted < self.timeout or self._count < self.MIN_SAMPLES:
            return None
        joint = int(np.argmax(np.all(off, axis=0) * np.min(np.abs(sent - effort), axis=0)))
        return (
            f'the arm does not apply the commands: {self.joint_names[joint]} reports '
            f'{effort[joint]:.4g} N m while {sent[-1][joint]:.4g} N m was sent (no torque '
            f'sent in the last {self.window:g} s within {self.tolerance[joint]:g} N m of it) '
            f'for {lasted:.3f} s'
        )
