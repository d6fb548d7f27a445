# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The goal follower: a FollowJointTrajectory goal, judged at every command, and how it ends.

A goal's trajectory goes through the reference timeline as a ``~/reference`` trajectory does
(from the current reference state: no jump). Each command is judged against the goal's
tolerances (:class:`~.trajectory_goal.GoalMonitor`); a violated one ends the goal and holds
the reference where the arm is, at once, as joint_trajectory_controller's
``set_hold_position`` does; a cancel brings the reference to rest there, blended. The verdict
waits for the action server (:meth:`GoalFollower.take_verdict`). The rules of validation and
tolerance are :mod:`~.trajectory_goal`'s; this stage owns only the goal's life.
"""

from __future__ import annotations

from typing import Callable, Optional, Sequence

import numpy as np

from ..core.linalg import FloatArray
from .timeline import ReferenceTimeline, Sample
from .trajectory_goal import INVALID_GOAL, GoalMonitor, PlannedGoal, Tolerances, Verdict


class GoalFollower:
    """The goal being followed (if any), its verdict, and the pose a hold holds.

    Args:
        joints: the n joint names, in command order.
        timeline: the runtime's reference timeline, which the goal's trajectory goes through.
        say: ``say(level, text)``, the runtime's log.
    """

    def __init__(
        self,
        joints: Sequence[str],
        timeline: ReferenceTimeline,
        say: Callable[[str, str], None],
    ) -> None:
        self.joints = tuple(joints)
        self.timeline = timeline
        self._say = say
        #: the accepted goal being followed
        self.goal: Optional[GoalMonitor] = None
        self._verdict: Optional[Verdict] = None  # how the last goal ended, not yet taken
        #: the measured pose of the last command, (n,) rad (what a hold holds)
        self.last_q: Optional[FloatArray] = None

    def follow(self, planned: PlannedGoal, tolerances: Tolerances) -> Optional[str]:
        """Follow a goal from the current reference state (the caller checked it may).

        The goal being followed is replaced (its verdict is the caller's: it preempted it).

        Returns:
            Why the timeline refused its trajectory, or ``None``.
        """
        self.goal, self._verdict = None, None
        problem = self.timeline.set_trajectory(
            planned.offsets, planned.positions, planned.velocities, planned.accelerations
        )
        if problem is not None:
            return problem
        start = self.timeline.last_tau
        self.goal = GoalMonitor(self.joints, tolerances, start, start + float(planned.offsets[-1]))
        return None

    def cancel(self) -> None:
        """End the goal without a verdict; the reference comes to rest where the arm is.

        Blended (:meth:`ReferenceTimeline.hold`): from the current reference state, which the
        arm tracks, to rest at the arm's pose; the law goes on, no safe stop.
        """
        self.goal, self._verdict = None, None
        self.hold_here()

    def take_verdict(self) -> Optional[Verdict]:
        """Return how the last goal ended (once), or ``None`` while it runs or was taken."""
        verdict, self._verdict = self._verdict, None
        return verdict

    def end(self, verdict: Verdict) -> None:
        """End the goal being followed with ``verdict`` (the reference is left as it is)."""
        self.goal, self._verdict = None, verdict

    def abort(self, reason: str) -> None:
        """End the goal at a stop (JTC aborts it on deactivate); the resume holds its pose."""
        if self.goal is None:
            return
        self.end(Verdict(INVALID_GOAL, f'Aborted: {reason}'))
        self.timeline.retarget(None, running=False)

    def commanded(
        self, tau: float, references: Sample, q: FloatArray, dq: Optional[FloatArray]
    ) -> None:
        """Record a command's measured pose; judge it against the goal, if one is followed.

        Args:
            tau: its reference time, s. references: (q_d, q̇_d, q̈_d) at ``tau``.
            q, dq: the measured (or, for ft_tde_ob, observed) pose and velocity, (n,) rad and
                rad/s (``dq`` needed only while a goal is followed).
        """
        self.last_q = q
        goal = self.goal
        if goal is None:
            return
        assert dq is not None
        verdict = goal.check(tau, references, q, np.asarray(dq, dtype=float))
        if verdict is None:
            return
        self.end(verdict)
        if verdict.succeeded:
            self._say('info', 'FollowJointTrajectory goal reached')
            return
        self._say('warn', f'FollowJointTrajectory goal aborted: {verdict.text}; holding here')
        self.hold_here(blend=False)

    def hold_here(self, blend: bool = True) -> None:
        """Hold the reference at the last command's measured pose (blended, or at once)."""
        if self.last_q is not None:
            problem = self.timeline.hold(np.array(self.last_q, dtype=float), blend)
            if problem is not None:
                self._say('warn', f'hold refused: {problem}')


__all__ = ['GoalFollower']
