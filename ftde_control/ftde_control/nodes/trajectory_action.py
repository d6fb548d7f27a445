# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``~/follow_joint_trajectory``: control_msgs/action/FollowJointTrajectory, as JTC serves it.

Glue between rclpy's :class:`~rclpy.action.ActionServer` and the controller's runtime; the
rules live in :mod:`ftde_control.runtime.trajectory_goal` (validation, tolerances, verdicts)
and :meth:`ftde_control.runtime.ControllerRuntime.follow_goal` (sampling through the
reference timeline, from the current reference state).

- A goal is accepted while the controller commands with ``reference.type: topic`` and its
  trajectory is valid; else it is rejected, and the reason is logged (an action's goal
  response carries no text; JTC logs it too).
- An accepted goal preempts the active one (aborted with INVALID_GOAL, "Current goal
  preempted by new incoming action.", as JTC), and a trajectory on ``~/reference`` preempts
  it the same way. A cancel of the active goal brings the reference to rest where the arm is
  (blended, not a safe stop) and the goal ends CANCELED.
- Every ``1 / action.monitor_rate`` s (steady clock) the active goal gets feedback (desired,
  actual and error of the last command) and, once the runtime judged it, its result:
  SUCCESSFUL, PATH_TOLERANCE_VIOLATED or GOAL_TOLERANCE_VIOLATED with JTC's texts, or
  INVALID_GOAL when the controller stopped commanding.

control_msgs is optional: :func:`serve` returns ``None`` (and logs once) where it cannot be
imported; ``~/reference`` works without it.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.action.server import ServerGoalHandle
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.task import Future
from trajectory_msgs.msg import JointTrajectoryPoint

from ftde_msgs_py import topics
from ftde_msgs_py.conversions import duration_to_seconds

from ..runtime import Phase
from ..runtime.trajectory_goal import (
    INVALID_GOAL,
    GoalRejected,
    GoalTrajectory,
    PlannedGoal,
    Tolerances,
    Verdict,
    action_settings_from,
    plan_goal,
    resolve_tolerances,
)

try:
    from control_msgs.action import FollowJointTrajectory
except ImportError:  # a ROS install without control_msgs, or a venv without the build
    FollowJointTrajectory = None

#: what a cancelled goal's future is resolved with
_CANCELED = Verdict(INVALID_GOAL, 'canceled')


def available() -> bool:
    """Whether control_msgs can be imported (the action can be served)."""
    return FollowJointTrajectory is not None


def serve(node: Any) -> Optional['TrajectoryAction']:
    """Serve ``~/follow_joint_trajectory`` on controller ``node``; ``None`` if no control_msgs."""
    if not available():
        node.get_logger().info(
            f'control_msgs is not importable: {topics.FOLLOW_JOINT_TRAJECTORY} '
            '(FollowJointTrajectory) is not served; install ros-jazzy-control-msgs for it. '
            f'{topics.REFERENCE} takes trajectories without it'
        )
        return None
    return TrajectoryAction(node)


def _point(q: np.ndarray, dq: np.ndarray, ddq: Optional[np.ndarray], t: float) -> Any:
    point = JointTrajectoryPoint()
    point.positions, point.velocities = q.tolist(), dq.tolist()
    if ddq is not None:
        point.accelerations = ddq.tolist()
    point.time_from_start = Duration(seconds=max(t, 0.0)).to_msg()
    return point


class TrajectoryAction:
    """The action server of one controller node (see the module docstring).

    Args:
        node: the :class:`~ftde_control.nodes.controller.ControllerNode`; read for its
            ``runtime``, ``config``, ``supervision``, ``parameters`` and ROS clock.
    """

    def __init__(self, node: Any) -> None:
        self.node = node
        self._active: Optional[ServerGoalHandle] = None
        self._outcomes: Dict[bytes, Future] = {}
        self.server = ActionServer(
            node,
            FollowJointTrajectory,
            topics.FOLLOW_JOINT_TRAJECTORY,
            execute_callback=self._execute,
            goal_callback=self._on_goal,
            handle_accepted_callback=self._on_accepted,
            cancel_callback=self._on_cancel,
        )
        rate = float(node.parameters['action.monitor_rate'])
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        # runs only while a goal is active: an idle timer's wakes cost the control loop CPU
        self._timer = node.create_timer(1.0 / rate, self._monitor, clock=steady)
        self._timer.cancel()

    def destroy(self) -> None:
        """Destroy the server and its timer (before the node)."""
        self.node.destroy_timer(self._timer)
        self.server.destroy()

    # -- goals ---------------------------------------------------------------------------------
    def _plan(self, goal: Any) -> Tuple[Optional[Tuple[PlannedGoal, Tolerances]], str]:
        """Validate a goal now: ((planned, tolerances), '') or (None, why it is refused)."""
        node = self.node
        runtime = node.runtime
        if runtime is None:
            return None, f'the controller is {node.lifecycle_state}, not active'
        if node.config.reference_type != 'topic':
            return None, f'reference.type is {node.config.reference_type!r}, not "topic"'
        if runtime.phase != Phase.RUNNING:
            return None, f'the controller is not commanding ({runtime.phase.value})'
        joints = node.config.joints
        settings = action_settings_from(node.parameters.values, len(joints))
        msg = goal.trajectory
        trajectory = GoalTrajectory(
            list(msg.joint_names),
            msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9,
            [duration_to_seconds(p.time_from_start) for p in msg.points],
            [p.positions for p in msg.points],
            [p.velocities for p in msg.points],
            [p.accelerations for p in msg.points],
            [p.effort for p in msg.points],
        )
        supervision = node.supervision
        try:
            planned = plan_goal(
                trajectory,
                joints,
                settings,
                node._ros_now(),
                supervision.position_lower,
                supervision.position_upper,
            )
        except GoalRejected as rejected:
            return None, f'{rejected.reason} (error code {rejected.code})'
        tolerances, warning = resolve_tolerances(
            Tolerances.defaults(settings),
            joints,
            [(t.name, t.position, t.velocity, t.acceleration) for t in goal.path_tolerance],
            [(t.name, t.position, t.velocity, t.acceleration) for t in goal.goal_tolerance],
            duration_to_seconds(goal.goal_time_tolerance),
        )
        if warning is not None:
            node.get_logger().error(f'FollowJointTrajectory goal: {warning}')
        return (planned, tolerances), ''

    def _on_goal(self, goal: Any) -> GoalResponse:
        plan, why = self._plan(goal)
        if plan is None:
            self.node.get_logger().error(f'FollowJointTrajectory goal rejected: {why}')
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _on_accepted(self, handle: ServerGoalHandle) -> None:
        outcome = Future()
        self._outcomes[bytes(handle.goal_id.uuid)] = outcome
        if self._active is not None:
            self._finish(
                self._active,
                Verdict(INVALID_GOAL, 'Current goal preempted by new incoming action.'),
            )
        plan, why = self._plan(handle.request)  # again: time has passed since the goal came
        problem = why if plan is None else self.node.runtime.follow_goal(*plan)
        if problem or plan is None:
            outcome.set_result(Verdict(INVALID_GOAL, f'not started: {problem}'))
        else:
            self._active = handle
            if self._timer.is_canceled():
                self._timer.reset()
            planned = plan[0]
            self.node.get_logger().info(
                f'FollowJointTrajectory goal accepted: {planned.offsets.size} points over '
                f'{planned.offsets[-1]:.3f} s'
                + (f' ({planned.dropped} already past dropped)' if planned.dropped else '')
            )
        handle.execute()

    def _on_cancel(self, handle: ServerGoalHandle) -> CancelResponse:
        if handle is self._active:
            runtime = self.node.runtime
            if runtime is not None:
                runtime.cancel_goal()
            self._active = None
            self._resolve(handle, _CANCELED)
            self.node.get_logger().info('FollowJointTrajectory goal canceled: holding here')
        return CancelResponse.ACCEPT

    async def _execute(self, handle: ServerGoalHandle) -> Any:
        outcome = self._outcomes[bytes(handle.goal_id.uuid)]
        verdict: Verdict = await outcome
        del self._outcomes[bytes(handle.goal_id.uuid)]
        result = FollowJointTrajectory.Result()
        if verdict is _CANCELED and handle.is_cancel_requested:
            handle.canceled()
            return result
        result.error_code, result.error_string = verdict.code, verdict.text
        if verdict.succeeded:
            handle.succeed()
        else:
            handle.abort()
        return result

    # -- the active goal -------------------------------------------------------------------------
    def _resolve(self, handle: ServerGoalHandle, verdict: Verdict) -> None:
        outcome = self._outcomes.get(bytes(handle.goal_id.uuid))
        if outcome is not None and not outcome.done():
            outcome.set_result(verdict)

    def _finish(self, handle: ServerGoalHandle, verdict: Verdict) -> None:
        if handle is self._active:
            self._active = None
        self._resolve(handle, verdict)
        log = self.node.get_logger()
        if verdict.succeeded:
            log.info(f'FollowJointTrajectory goal succeeded: {verdict.text}')
        else:
            log.warn(f'FollowJointTrajectory goal aborted ({verdict.code}): {verdict.text}')

    def _monitor(self) -> None:
        """Feedback of the active goal, and its result once the runtime judged it."""
        handle = self._active
        if handle is None:
            self._timer.cancel()
            return
        runtime = self.node.runtime
        verdict = None if runtime is None else runtime.take_goal_verdict()
        if verdict is not None:
            self._finish(handle, verdict)
            return
        if runtime is None or runtime.goal is None:  # reconfigured: the goal is gone
            self._finish(handle, Verdict(INVALID_GOAL, 'Aborted: the controller was reconfigured'))
            return
        sample = runtime.goal.last
        if sample is None:
            return
        feedback = FollowJointTrajectory.Feedback()
        feedback.header.stamp = self.node.get_clock().now().to_msg()
        feedback.joint_names = list(self.node.config.joints)
        desired, actual, error = sample.desired, sample.actual, sample.error
        feedback.desired = _point(desired[0], desired[1], desired[2], sample.time)
        feedback.actual = _point(actual[0], actual[1], None, sample.time)
        feedback.error = _point(error[0], error[1], None, sample.time)
        handle.publish_feedback(feedback)


__all__ = ['FollowJointTrajectory', 'TrajectoryAction', 'available', 'serve']
