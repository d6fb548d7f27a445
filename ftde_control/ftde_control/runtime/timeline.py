# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The reference timeline: what the arm is asked to do at each sample, without a step.

The reference clock is the samples' stamps, from the first sample after activation: a resume
continues it (the sine is where it would have been), and a clock that jumped back (a bag that
loops, a driver that restarted) continues from where it stopped. ``hold`` (and ``topic``
before any trajectory) holds the pose measured at the start.

A start or resume blends from the measured pose (and velocity) into the target over
``start_blend_time`` (:class:`~ftde_control.core.supervision.BlendedReference`); a changed
target is cross-faded in over ``change_blend_time``. Either is stretched over a wide gap, so
that it moves at no more than half of ``max_joint_speed``
(:func:`~ftde_control.core.supervision.blend_duration`): the arm that follows it stays within
the gate's bound on its samples. A trajectory (``~/reference``) starts from where the
reference is now, as ros2_control's joint_trajectory_controller does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, List, Optional, Tuple

import numpy as np

from ..core.errors import FtdeError
from ..core.linalg import FloatArray
from ..core.references import HoldReference, TrajectoryReference
from ..core.supervision import BlendedReference, Reference, blend_duration, quintic

#: (q_d, q̇_d, q̈_d), each (n,): rad, rad/s, rad/s²
Sample = Tuple[FloatArray, FloatArray, FloatArray]


@dataclass
class Shifted:
    """``reference.sample(t + shift)``: a reference on another clock."""

    reference: Reference
    shift: float

    def sample(self, t: float) -> Sample:
        """Sample the reference at ``t + shift``."""
        return self.reference.sample(t + self.shift)


@dataclass
class CrossFade:
    """``(1 − s) old + s new`` from ``start`` over ``duration`` s, with its derivatives."""

    old: Reference
    new: Reference
    start: float
    duration: float

    def done(self, t: float) -> bool:
        """Whether the fade is over at ``t``."""
        return t >= self.start + self.duration

    def sample(self, t: float) -> Sample:
        """Return the faded (q_d, q̇_d, q̈_d) at ``t``."""
        new = [np.asarray(v, dtype=float) for v in self.new.sample(t)]
        if self.done(t):
            return new[0], new[1], new[2]
        old = [np.asarray(v, dtype=float) for v in self.old.sample(t)]
        s, ds, dds = quintic(t - self.start, self.duration)
        gap = [b - a for a, b in zip(old, new)]
        return (
            old[0] + s * gap[0],
            old[1] + s * gap[1] + ds * gap[0],
            old[2] + s * gap[2] + 2.0 * ds * gap[1] + dds * gap[0],
        )


class ReferenceTimeline:
    """The reference clock, the target, blends and cross-fades, and trajectories.

    Args:
        n: joints.
        start_blend_time: s of the blend from the measured pose (0: none at activation; a
            resume then blends over ``change_blend_time``).
        change_blend_time: s of a cross-fade (> 0).
        max_joint_speed: rad/s; blends move at no more than half of it.
        say: ``say(level, text)`` for the log (a stretched blend).
    """

    def __init__(
        self,
        n: int,
        start_blend_time: float,
        change_blend_time: float,
        max_joint_speed: float,
        say: Callable[[str, str], None],
    ) -> None:
        self.n = n
        self.start_blend_time = start_blend_time
        self.change_blend_time = change_blend_time
        self.max_joint_speed = max_joint_speed
        self._say = say
        self._target: Optional[Reference] = None  # the configured reference, reference clock
        self._reference: Optional[Reference] = None  # what is sampled (blends included)
        self._change: Optional[Reference] = None  # a changed target to fade into
        self._anchor: Optional[float] = None  # the stamp at reference time 0
        self._last_stamp: Optional[float] = None  # of the last command since the last start
        self.last_tau = 0.0  # reference time of the last command, s
        #: q_d of the last command (n,) rad, ``None`` before any
        self.last_q_ref: Optional[FloatArray] = None

    def reconfigure(
        self, start_blend_time: float, change_blend_time: float, max_joint_speed: float
    ) -> None:
        """Take new blend times and speed bound (from the next blend on)."""
        self.start_blend_time = start_blend_time
        self.change_blend_time = change_blend_time
        self.max_joint_speed = max_joint_speed

    @property
    def running(self) -> bool:
        """Whether a reference is being sampled (between a start and a stop)."""
        return self._reference is not None

    @property
    def cross_fading(self) -> bool:
        """Whether a changed reference is being cross-faded in (from its first command on)."""
        return isinstance(self._reference, CrossFade)

    def reset(self, target: Optional[Reference]) -> None:
        """Start a new clock at the next start (activation); ``None``: hold the pose there."""
        self._anchor, self._last_stamp, self.last_tau = None, None, 0.0
        self._target, self._reference, self._change = target, None, None

    def stop(self) -> None:
        """Stop sampling (a stop): the clock and the target stay for the resume."""
        self._take_change()
        self._reference = None

    def _take_change(self) -> None:
        """Make a change not yet cross-faded in the target: a resume goes to it."""
        if self._change is not None:
            self._target, self._change = self._change, None

    def retarget(self, target: Optional[Reference], running: bool) -> None:
        """Take a changed configured reference: cross-faded in at the next command if running.

        ``None`` (hold, or topic before any trajectory): hold where the reference is now.
        """
        if not running or self.last_q_ref is None:
            self._target = target  # for the next start
            return
        self._change = target if target is not None else HoldReference(self.n, self.last_q_ref)
        self._say('info', 'reference parameters changed: cross-fading')

    def start(self, t: float, q: FloatArray, velocity: Optional[FloatArray]) -> bool:
        """Start (or resume) at stamp ``t`` from the measured pose ``q`` (and ``velocity``).

        Returns:
            Whether it is a resume (the clock ran before).
        """
        resuming = self._anchor is not None
        if self._anchor is None:
            self._anchor = t
        elif self._last_stamp is not None and t <= self._last_stamp:
            self._anchor = t - self.last_tau  # the clock jumped back: continue from the stop
        tau = t - self._anchor
        self._take_change()  # changed just before a stop: the resume blends onto the new one
        if self._target is None:  # hold, or topic before any trajectory: the pose at start
            self._target = HoldReference(self.n, q)
        reference: Reference = self._target
        blend = self.start_blend_time
        if resuming and blend == 0.0:
            # the paper's unblended start is for t = 0 alone: after a stop the reference ran
            # on (up to 2 rad away on the paper's sine) and an unblended resume steps to it
            blend = self.change_blend_time
        if blend > 0.0:  # from the measured pose (and velocity, if the arm moves)
            shifted = Shifted(self._target, tau)
            gap = np.asarray(shifted.sample(0.0)[0], dtype=float) - q
            stretched = self._stretched(blend, gap, 'the blend from the measured pose')
            # the arm's own velocity fades over the configured time, not the stretched one
            blended = BlendedReference(shifted, q, stretched, velocity, blend)
            reference = Shifted(blended, -tau)
        self._reference = reference
        self._last_stamp = None
        return resuming

    def sample(self, t: float) -> Tuple[float, Sample]:
        """Return the reference time and (q_d, q̇_d, q̈_d) for the sample stamped ``t``."""
        assert self._reference is not None and self._anchor is not None  # started
        tau = t - self._anchor
        if self._change is not None:
            gap = np.asarray(self._change.sample(tau)[0], dtype=float) - np.asarray(
                self._reference.sample(tau)[0], dtype=float
            )
            fade = self._stretched(self.change_blend_time, gap, 'the cross-fade')
            self._reference = CrossFade(self._reference, self._change, tau, fade)
            self._target, self._change = self._change, None
        if isinstance(self._reference, CrossFade) and self._reference.done(tau):
            self._reference = self._reference.new
        q_ref, dq_ref, ddq_ref = self._reference.sample(tau)
        return tau, (
            np.asarray(q_ref, dtype=float),
            np.asarray(dq_ref, dtype=float),
            np.asarray(ddq_ref, dtype=float),
        )

    def commanded(self, t: float, tau: float, q_ref: FloatArray) -> None:
        """Record that the sample stamped ``t`` (reference time ``tau``) was commanded."""
        self._last_stamp, self.last_tau, self.last_q_ref = t, tau, q_ref

    def set_trajectory(
        self,
        offsets: FloatArray,
        positions: FloatArray,
        velocities: FloatArray,
        accelerations: FloatArray,
    ) -> Optional[str]:
        """Follow a trajectory from the last command on; returns why not, or ``None``.

        Times (k,) s are relative to the last command; positions, velocities, accelerations
        (k, n), NaN where left out. Like ros2_control's trajectory controller, it starts from
        where the reference is now; a joint whose positions are all NaN (a partial goal of
        FollowJointTrajectory) holds where its reference is now.
        """
        if self._reference is None:
            return 'trajectory ignored: not commanding'
        if not offsets.size:
            return None
        now = self.last_tau
        current = self._reference.sample(now)
        held = np.all(np.isnan(positions), axis=0)
        if np.any(held):
            positions = np.where(held, np.asarray(current[0], dtype=float), positions)
        times = np.concatenate([[now], now + offsets])
        q = np.vstack([current[0], positions])
        dq = np.vstack([current[1], velocities])
        ddq = np.vstack([current[2], accelerations])
        first = 1 if times[1] <= now else 0  # a first point at "now" replaces the current state
        try:
            trajectory = TrajectoryReference(times[first:], q[first:], dq[first:], ddq[first:])
        except FtdeError as error:
            return f'trajectory refused: {error}'
        self._target = self._reference = trajectory
        self._change = None
        return None

    def hold(self, q: FloatArray, blend: bool = True) -> Optional[str]:
        """Bring the reference to rest at ``q`` (n,) rad; returns why not, or ``None``.

        ``blend``: a quintic from the current reference state (position, velocity,
        acceleration) to ``q`` at rest over ``change_blend_time`` (stretched over a wide gap),
        no step in the reference, for a cancelled goal of FollowJointTrajectory (the arm
        tracks its reference). Else at once, as joint_trajectory_controller holds after an
        aborted goal: the arm is away from its reference, and a reference that first went on
        along the trajectory would drive it further; a pose ``q`` that is the measured one
        steps the reference towards the arm, lowering the law's effort. Not commanding, the
        next start holds the pose it starts from instead.
        """
        if self._reference is None or self.last_q_ref is None:
            self._take_change()
            self._target = None
            return None
        q = np.asarray(q, dtype=float)
        if not blend:
            self._target = self._reference = HoldReference(self.n, q)
            self._change = None
            return None
        duration = self._stretched(self.change_blend_time, q - self.last_q_ref, 'the hold')
        zero = np.zeros((1, self.n))
        return self.set_trajectory(np.array([duration]), q[np.newaxis, :], zero, zero)

    def _stretched(self, duration: float, gap: FloatArray, what: str) -> float:
        """Return ``duration`` stretched for ``gap`` (:func:`blend_duration`), said if it is."""
        speed = self.max_joint_speed
        stretched = blend_duration(duration, gap, speed)
        if stretched > duration:
            self._say(
                'info',
                f'{what} takes {stretched:.3g} s, not {duration:g}: the reference is '
                f'{float(np.max(np.abs(gap))):.4g} rad away, and a blend moves at no more '
                f'than half of max_joint_speed ({speed:g} rad/s)',
            )
        return stretched


__all__: List[str] = ['CrossFade', 'ReferenceTimeline', 'Sample', 'Shifted']
