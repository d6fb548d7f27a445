# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""FollowJointTrajectory goals without ROS: validation, tolerances, and the goal's verdict.

What ros2_controllers' joint_trajectory_controller (JTC, Jazzy) does with a
``control_msgs/action/FollowJointTrajectory`` goal, as plain arrays, so that
:mod:`ftde_control.nodes.trajectory_action` is glue and this is tested without DDS:

- :func:`plan_goal` validates a goal's trajectory as JTC's ``validate_trajectory_msg`` does
  (joint names known, all of them unless ``allow_partial_joints_goal``, points present and
  strictly increasing in ``time_from_start``, one value per joint, a zero last velocity unless
  ``allow_nonzero_velocity_at_trajectory_end``, no efforts, a start stamp that does not end
  the trajectory in the past) and adds what a torque controller needs: every value finite,
  every position within ``position_limits``, and a last point after now. A refusal is a
  :class:`GoalRejected` with JTC's error code and the reason.
- :func:`resolve_tolerances` merges a goal's ``path_tolerance``, ``goal_tolerance`` and
  ``goal_time_tolerance`` into the defaults of the ``constraints.*`` parameters, with JTC's
  rules (0: the default; -1: no bound; another negative value, or an unknown joint: the
  defaults, with a warning).
- :class:`GoalMonitor` judges each command against the tolerances, as JTC's ``update``
  does: the path tolerance before the last point's time (and at the first sample), the goal
  tolerance from then on, success once inside it, and an abort when ``goal_time`` (if not 0)
  has passed outside it.

Times are in seconds, positions in rad, velocities in rad/s, accelerations in rad/s²; n is
the controller's joint count, k a trajectory's point count. Nothing here imports rclpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..core.errors import FtdeError, ParameterError
from ..core.linalg import FloatArray

#: control_msgs/action/FollowJointTrajectory Result error codes (Jazzy)
SUCCESSFUL = 0
INVALID_GOAL = -1
INVALID_JOINTS = -2
OLD_HEADER_TIMESTAMP = -3
PATH_TOLERANCE_VIOLATED = -4
GOAL_TOLERANCE_VIOLATED = -5

#: JTC's bound on a velocity taken as zero, and on the -1 of an erased tolerance (float epsilon)
FLOAT_EPSILON = float(np.finfo(np.float32).eps)
#: the tolerance value that removes a bound (JointTolerance.msg), within float epsilon as JTC
ERASE = -1.0


class GoalRejected(FtdeError):
    """A goal refused before it starts; ``code`` is its FollowJointTrajectory error code."""

    def __init__(self, code: int, reason: str) -> None:
        super().__init__(reason)
        self.code = code
        self.reason = reason


@dataclass(frozen=True)
class ActionSettings:
    """The action's parameters (the schema's, named as JTC's: docs/parameters.md).

    Attributes:
        allow_partial_joints_goal: a goal may name some of the joints; the others hold.
        allow_nonzero_velocity_at_trajectory_end: a last point may have a velocity.
        monitor_rate: Hz of feedback and of the result's delivery (JTC's action_monitor_rate).
        trajectory: (n,) rad, the default path tolerance per joint (0: none).
        goal: (n,) rad, the default goal tolerance per joint (0: none).
        stopped_velocity_tolerance: rad/s, the default goal tolerance on velocity (0: none).
        goal_time: s past the last point within which the goal tolerance must be met
            (0: no limit, the goal waits).
    """

    allow_partial_joints_goal: bool
    allow_nonzero_velocity_at_trajectory_end: bool
    monitor_rate: float
    trajectory: FloatArray
    goal: FloatArray
    stopped_velocity_tolerance: float
    goal_time: float


def _per_joint(name: str, values: Optional[Sequence[float]], n: int) -> FloatArray:
    if values is None:
        return np.zeros(n)
    array = np.asarray(values, dtype=float).ravel()
    if array.size not in (1, n) or not np.all(np.isfinite(array)) or np.any(array < 0.0):
        raise ParameterError(
            f'{name} must be 1 or {n} finite values >= 0, got {array.tolist()}', fields=(name,)
        )
    return np.full(n, array[0]) if array.size == 1 else array


def action_settings_from(values: Mapping[str, Any], n: int) -> ActionSettings:
    """Read the action's settings from the node's parameter values (flat names).

    The values are completed with the schema's defaults (the only place they are written).

    Raises:
        ParameterError: a value of the wrong type or range, the parameter named.
    """
    from ..config import controller_schema

    v = controller_schema().validate(values)
    return ActionSettings(
        allow_partial_joints_goal=bool(v['action.allow_partial_joints_goal']),
        allow_nonzero_velocity_at_trajectory_end=bool(
            v['action.allow_nonzero_velocity_at_trajectory_end']
        ),
        monitor_rate=float(v['action.monitor_rate']),
        trajectory=_per_joint('constraints.trajectory', v['constraints.trajectory'], n),
        goal=_per_joint('constraints.goal', v['constraints.goal'], n),
        stopped_velocity_tolerance=float(v['constraints.stopped_velocity_tolerance']),
        goal_time=float(v['constraints.goal_time']),
    )


# -- goals ---------------------------------------------------------------------------------
@dataclass
class GoalTrajectory:
    """A goal's ``trajectory`` (trajectory_msgs/JointTrajectory) as plain values.

    Attributes:
        joint_names: the goal's joints (m names).
        start: ``header.stamp``, s (0: now).
        times: ``time_from_start`` of each point, (k,) s.
        positions, velocities, accelerations, efforts: per point, each a sequence of m
            values or empty.
    """

    joint_names: Sequence[str]
    start: float
    times: Sequence[float]
    positions: Sequence[Sequence[float]]
    velocities: Sequence[Sequence[float]]
    accelerations: Sequence[Sequence[float]]
    efforts: Sequence[Sequence[float]] = field(default_factory=list)


@dataclass
class PlannedGoal:
    """A validated goal, on the controller's joints, timed from now.

    Attributes:
        offsets: (k,) s after now of the points still to come, > 0 and increasing.
        positions, velocities, accelerations: (k, n) in the controller's joint order; NaN for
            a joint the goal leaves out (it holds) and for a value not given.
        dropped: how many points were already past at ``now`` (a start stamp in the past).
    """

    offsets: FloatArray
    positions: FloatArray
    velocities: FloatArray
    accelerations: FloatArray
    dropped: int = 0


def plan_goal(
    goal: GoalTrajectory,
    joints: Sequence[str],
    settings: ActionSettings,
    now: float,
    lower: Optional[FloatArray] = None,
    upper: Optional[FloatArray] = None,
) -> PlannedGoal:
    """Validate a goal's trajectory and time it from ``now`` (the ROS clock, s).

    Points due at or before ``now`` (a ``start`` stamp in the past) are dropped: the
    trajectory goes from the current reference state to the first point still to come, as a
    torque controller must not jump to where the trajectory would be by now.

    Args:
        goal: the goal's trajectory.
        joints: the controller's joints (n names).
        settings: the action's settings.
        now: the ROS clock, s.
        lower, upper: (n,) rad, ``position_limits``, or ``None``.

    Raises:
        GoalRejected: with JTC's error code (INVALID_JOINTS for the joint names,
            OLD_HEADER_TIMESTAMP for a trajectory that ends before now, INVALID_GOAL for the
            rest) and the reason.
    """
    names = list(goal.joint_names)
    n = len(joints)
    if not settings.allow_partial_joints_goal and len(names) != n:
        raise GoalRejected(
            INVALID_JOINTS,
            f'the goal names {len(names)} joints {names}, the controller has {n} {list(joints)} '
            '(allow_partial_joints_goal is false)',
        )
    if not names:
        raise GoalRejected(INVALID_JOINTS, 'the goal names no joints')
    unknown = [name for name in names if name not in joints]
    if unknown:
        raise GoalRejected(
            INVALID_JOINTS, f'the goal names joints {unknown} the controller lacks {list(joints)}'
        )
    if len(set(names)) != len(names):
        raise GoalRejected(INVALID_JOINTS, f'the goal names a joint twice: {names}')
    k = len(goal.times)
    if k == 0:
        raise GoalRejected(INVALID_GOAL, 'the goal has no points')
    times = np.asarray(goal.times, dtype=float)
    if not np.all(np.isfinite(times)) or times[0] < 0.0:
        raise GoalRejected(INVALID_GOAL, f'time_from_start must be finite and >= 0: {times}')
    for i in range(1, k):
        if times[i] <= times[i - 1]:
            raise GoalRejected(
                INVALID_GOAL,
                f'time_from_start is not strictly increasing: point {i - 1} at '
                f'{times[i - 1]:g} s, point {i} at {times[i]:g} s',
            )
    m = len(names)
    arrays = []
    for kind, rows, required in (
        ('positions', goal.positions, True),
        ('velocities', goal.velocities, False),
        ('accelerations', goal.accelerations, False),
    ):
        array = np.full((k, m), np.nan)
        for i in range(k):
            values = rows[i] if i < len(rows) else ()
            if len(values) == 0 and not required:
                continue
            if len(values) != m:
                raise GoalRejected(
                    INVALID_GOAL,
                    f'point {i} has {len(values)} {kind}, not one per joint name ({m})',
                )
            row = np.asarray(values, dtype=float)
            if not np.all(np.isfinite(row)):
                raise GoalRejected(INVALID_GOAL, f'point {i} has {kind} not finite: {row}')
            array[i] = row
        arrays.append(array)
    if any(len(row) for row in goal.efforts):
        raise GoalRejected(
            INVALID_GOAL, 'the goal gives efforts: this controller computes its own torques'
        )
    positions, velocities, accelerations = arrays
    last_velocity = velocities[-1]
    if not settings.allow_nonzero_velocity_at_trajectory_end and np.any(
        np.abs(np.nan_to_num(last_velocity)) > FLOAT_EPSILON
    ):
        raise GoalRejected(
            INVALID_GOAL,
            f'the last point has a velocity {last_velocity.tolist()} '
            '(allow_nonzero_velocity_at_trajectory_end is false)',
        )
    index = [list(joints).index(name) for name in names]
    for bound, name, outside in ((lower, 'lower', np.less), (upper, 'upper', np.greater)):
        if bound is None:
            continue
        limit = np.asarray(bound, dtype=float)[index]
        bad = np.argwhere(outside(positions, limit))
        if bad.size:
            i, j = (int(x) for x in bad[0])
            raise GoalRejected(
                INVALID_GOAL,
                f'point {i} puts {names[j]} at {positions[i, j]:g} rad, beyond '
                f'position_limits.{name} {limit[j]:g} rad',
            )
    offsets = times + (goal.start - now if goal.start != 0.0 else 0.0)
    if offsets[-1] <= 0.0:
        if goal.start != 0.0:
            raise GoalRejected(
                OLD_HEADER_TIMESTAMP,
                f'the trajectory ends {-offsets[-1]:.3f} s before now (header.stamp '
                f'{goal.start:.3f} s plus the last time_from_start {times[-1]:g} s)',
            )
        raise GoalRejected(
            INVALID_GOAL,
            'the last point is due at once (time_from_start 0): a torque controller does not '
            'jump to a position',
        )
    keep = offsets > 0.0
    full = [np.full((int(keep.sum()), n), np.nan) for _ in range(3)]
    for target, source in zip(full, (positions, velocities, accelerations)):
        target[:, index] = source[keep]
    return PlannedGoal(offsets[keep], full[0], full[1], full[2], dropped=int(k - keep.sum()))


# -- tolerances ----------------------------------------------------------------------------
@dataclass
class Tolerances:
    """Bounds on |error| per joint, 0 where none (JTC's SegmentTolerances).

    Attributes:
        path: (n, 3) position rad, velocity rad/s, acceleration rad/s² while moving.
        goal: (n, 3) the same at the end.
        goal_time: s past the last point within which the goal must be reached (0: no limit).
    """

    path: FloatArray
    goal: FloatArray
    goal_time: float

    @classmethod
    def defaults(cls, settings: ActionSettings) -> 'Tolerances':
        """Return the tolerances of the ``constraints.*`` parameters."""
        n = settings.trajectory.size
        path = np.zeros((n, 3))
        goal = np.zeros((n, 3))
        path[:, 0] = settings.trajectory
        goal[:, 0] = settings.goal
        goal[:, 1] = settings.stopped_velocity_tolerance
        return cls(path, goal, settings.goal_time)


def _resolve(default: float, given: float) -> float:
    """JTC's resolve_tolerance_source: > 0 given, 0 default, -1 none; else ValueError."""
    if given > 0.0:
        return given
    if abs(given - ERASE) < FLOAT_EPSILON:
        return 0.0
    if given < 0.0 or math.isnan(given):
        raise ValueError(f'illegal tolerance {given!r}')
    return default


#: a JointTolerance as (name, position, velocity, acceleration)
JointTolerance = Tuple[str, float, float, float]


def resolve_tolerances(
    defaults: Tolerances,
    joints: Sequence[str],
    path_tolerance: Sequence[JointTolerance],
    goal_tolerance: Sequence[JointTolerance],
    goal_time_tolerance: float,
) -> Tuple[Tolerances, Optional[str]]:
    """Merge a goal's tolerances into ``defaults`` (JTC's get_segment_tolerances).

    Returns:
        The tolerances, and a warning when the goal's were refused (an unknown joint or an
        illegal value: then every default applies, as in JTC), else ``None``.
    """
    result = Tolerances(defaults.path.copy(), defaults.goal.copy(), defaults.goal_time)
    try:
        result.goal_time = _resolve(defaults.goal_time, goal_time_tolerance)
    except ValueError:
        return defaults, (
            f'illegal goal_time_tolerance {goal_time_tolerance:g} s: the default tolerances apply'
        )
    for what, given, table, base in (
        ('path_tolerance', path_tolerance, result.path, defaults.path),
        ('goal_tolerance', goal_tolerance, result.goal, defaults.goal),
    ):
        for name, *values in given:
            if name not in joints:
                return defaults, (
                    f"joint {name!r} of goal.{what} is not one of the controller's: the "
                    'default tolerances apply'
                )
            i = list(joints).index(name)
            kinds = ('position', 'velocity', 'acceleration')
            for j, (kind, value) in enumerate(zip(kinds, values)):
                try:
                    table[i, j] = _resolve(float(base[i, j]), float(value))
                except ValueError:
                    return defaults, (
                        f'joint {name!r} of goal.{what} has an illegal {kind} tolerance '
                        f'{value!r}: the default tolerances apply'
                    )
    return result, None


def violations(error: FloatArray, bounds: FloatArray, joints: Sequence[str]) -> List[str]:
    """Describe each |error| above its bound (> 0): 'joint2 position error 0.31 > 0.1'.

    Args:
        error: (n, 3) position, velocity, acceleration errors (NaN: not known, not judged).
        bounds: (n, 3) the tolerances (0: none).
    """
    out = []
    for i, j in np.argwhere((bounds > 0.0) & (np.abs(np.nan_to_num(error)) > bounds)):
        kind = ('position', 'velocity', 'acceleration')[j]
        out.append(f'{joints[i]} {kind} error {error[i, j]:.4g} > {bounds[i, j]:.4g}')
    return out


# -- the running goal ----------------------------------------------------------------------
@dataclass
class Verdict:
    """How a goal ended: its error code and text; ``code == SUCCESSFUL`` for success."""

    code: int
    text: str

    @property
    def succeeded(self) -> bool:
        """Whether the goal was reached."""
        return self.code == SUCCESSFUL


@dataclass
class GoalSample:
    """What a command saw, for feedback: reference time, desired and actual state.

    Attributes:
        time: reference time since the goal's start, s.
        desired: (3, n) q_ref, dq_ref, ddq_ref.
        actual: (2, n) q, dq (measured, or the observer's estimate).
    """

    time: float
    desired: FloatArray
    actual: FloatArray

    @property
    def error(self) -> FloatArray:
        """(2, n) desired − actual, as JTC (positions, velocities; no acceleration is measured)."""
        return self.desired[:2] - self.actual


class GoalMonitor:
    """Judges each command of an accepted goal against its tolerances (JTC's update).

    Args:
        joints: the controller's joints (names for the verdict's text).
        tolerances: the goal's tolerances.
        start: reference time (s) at which the goal started.
        end: reference time (s) of the goal's last point.

    :meth:`check` returns a :class:`Verdict` once (then the goal is over) or ``None``. No
    acceleration is measured: acceleration tolerances are taken and never violated, as in JTC
    without an acceleration state interface.
    """

    def __init__(self, joints: Sequence[str], tolerances: Tolerances, start: float, end: float):
        self.joints = list(joints)
        self.tolerances = tolerances
        self.start = start
        self.end = end
        self.last: Optional[GoalSample] = None
        self._first = True
        self.verdict: Optional[Verdict] = None

    def check(
        self, tau: float, desired: Sequence[FloatArray], q: FloatArray, dq: FloatArray
    ) -> Optional[Verdict]:
        """Judge the command at reference time ``tau``.

        Args:
            tau: reference time, s.
            desired: (q_ref, dq_ref, ddq_ref), each (n,).
            q, dq: (n,) the measured position and the velocity (measured or estimated).
        """
        if self.verdict is not None:
            return None
        sample = GoalSample(
            tau - self.start,
            np.vstack([np.asarray(d, dtype=float) for d in desired]),
            np.vstack([q, dq]),
        )
        self.last = sample
        error = np.zeros((len(self.joints), 3))
        error[:, :2] = sample.error.T
        before_end = tau < self.end
        if before_end or self._first:
            bad = violations(error, self.tolerances.path, self.joints)
            if bad:
                self._first = False
                self.verdict = Verdict(
                    PATH_TOLERANCE_VIOLATED,
                    'Aborted due to path tolerance violation: ' + '; '.join(bad),
                )
                return self.verdict
        self._first = False
        if before_end:
            return None
        outside = violations(error, self.tolerances.goal, self.joints)
        if not outside:
            self.verdict = Verdict(SUCCESSFUL, 'Goal successfully reached!')
            return self.verdict
        late = tau - self.end
        if self.tolerances.goal_time > 0.0 and late > self.tolerances.goal_time:
            self.verdict = Verdict(
                GOAL_TOLERANCE_VIOLATED,
                f'Aborted due to goal_time_tolerance exceeding by {late:.6f} seconds: '
                + '; '.join(outside),
            )
            return self.verdict
        return None


__all__ = [
    'ActionSettings',
    'GOAL_TOLERANCE_VIOLATED',
    'GoalMonitor',
    'GoalRejected',
    'GoalSample',
    'GoalTrajectory',
    'INVALID_GOAL',
    'INVALID_JOINTS',
    'OLD_HEADER_TIMESTAMP',
    'PATH_TOLERANCE_VIOLATED',
    'PlannedGoal',
    'SUCCESSFUL',
    'Tolerances',
    'Verdict',
    'action_settings_from',
    'plan_goal',
    'resolve_tolerances',
    'violations',
]
