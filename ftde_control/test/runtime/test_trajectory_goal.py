# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""FollowJointTrajectory goals without ROS: validation, tolerances, verdicts, and the runtime.

The rules are joint_trajectory_controller's (Jazzy: validate_trajectory_msg, tolerances.hpp,
update); the runtime tests close the loop on the test arm of :mod:`arms`.
"""

import numpy as np
import pytest
from arms import DT, JOINTS, Arm, feed, make

from ftde_control.runtime import Phase
from ftde_control.runtime.trajectory_goal import (
    GOAL_TOLERANCE_VIOLATED,
    INVALID_GOAL,
    INVALID_JOINTS,
    OLD_HEADER_TIMESTAMP,
    PATH_TOLERANCE_VIOLATED,
    SUCCESSFUL,
    GoalMonitor,
    GoalRejected,
    GoalTrajectory,
    Tolerances,
    action_settings_from,
    plan_goal,
    resolve_tolerances,
)

SETTINGS = action_settings_from({}, 2)
PARTIAL = action_settings_from({'action.allow_partial_joints_goal': True}, 2)


def goal(names=JOINTS, times=(1.0, 2.0), positions=None, velocities=(), start=0.0, **kw):
    positions = positions if positions is not None else [[0.1] * len(names) for _ in times]
    return GoalTrajectory(
        list(names),
        start,
        list(times),
        positions,
        list(velocities) or [[] for _ in times],
        [[] for _ in times],
        **kw,
    )


def rejected(trajectory, settings=SETTINGS, now=100.0, **kw):
    with pytest.raises(GoalRejected) as info:
        plan_goal(trajectory, JOINTS, settings, now, **kw)
    return info.value.code, info.value.reason


# -- validation ----------------------------------------------------------------------------
def test_a_full_goal_is_planned_in_the_controllers_joint_order():
    planned = plan_goal(
        goal(names=('joint2', 'joint1'), positions=[[0.2, 0.1], [0.4, 0.3]]),
        JOINTS,
        SETTINGS,
        100.0,
    )
    np.testing.assert_array_equal(planned.offsets, [1.0, 2.0])
    np.testing.assert_array_equal(planned.positions, [[0.1, 0.2], [0.3, 0.4]])
    assert np.all(np.isnan(planned.velocities))  # not given: the interpolation fills them


def test_wrong_joints_are_rejected_with_invalid_joints():
    code, why = rejected(goal(names=('joint1', 'elbow')))
    assert code == INVALID_JOINTS and "['elbow']" in why
    code, why = rejected(goal(names=('joint1',), positions=[[0.1], [0.2]]))
    assert code == INVALID_JOINTS and 'allow_partial_joints_goal' in why
    code, why = rejected(goal(names=('joint1', 'joint1')), settings=PARTIAL)
    assert code == INVALID_JOINTS and 'twice' in why


def test_times_must_increase_strictly():
    code, why = rejected(goal(times=(1.0, 1.0)))
    assert code == INVALID_GOAL and 'strictly increasing' in why and 'point 1' in why
    code, _ = rejected(goal(times=(2.0, 1.0)))
    assert code == INVALID_GOAL


@pytest.mark.parametrize(
    'trajectory, words',
    [
        (goal(times=()), 'no points'),
        (goal(positions=[[0.1], [0.1, 0.2]]), 'point 0 has 1 positions'),
        (goal(positions=[[0.1, np.nan], [0.1, 0.2]]), 'not finite'),
        (goal(velocities=[[0.0, 0.0], [0.1, 0.0]]), 'last point has a velocity'),
        (goal(efforts=[[1.0, 1.0], []]), 'efforts'),
        (goal(times=(0.0,), positions=[[0.1, 0.1]]), 'due at once'),
    ],
)
def test_malformed_goals_are_rejected_with_the_reason(trajectory, words):
    code, why = rejected(trajectory)
    assert code == INVALID_GOAL and words in why


def test_positions_beyond_the_position_limits_are_rejected():
    code, why = rejected(
        goal(positions=[[0.1, 0.1], [0.1, 2.5]]),
        lower=np.array([-2.0, -2.0]),
        upper=np.full(2, 2.0),
    )
    assert code == INVALID_GOAL and 'joint2' in why and 'position_limits.upper' in why


def test_a_start_stamp_times_the_points_and_drops_the_past_ones():
    planned = plan_goal(goal(times=(1.0, 2.0, 3.0), start=98.5), JOINTS, SETTINGS, 100.0)
    np.testing.assert_allclose(planned.offsets, [0.5, 1.5])  # 99.5 s is past: dropped
    assert planned.dropped == 1
    future = plan_goal(goal(start=101.0), JOINTS, SETTINGS, 100.0)
    np.testing.assert_allclose(future.offsets, [2.0, 3.0])
    code, why = rejected(goal(start=90.0))
    assert code == OLD_HEADER_TIMESTAMP and 'before now' in why


def test_a_partial_goal_leaves_the_other_joints_unknown_to_hold():
    planned = plan_goal(goal(names=('joint2',), positions=[[0.5], [0.6]]), JOINTS, PARTIAL, 0.0)
    assert np.all(np.isnan(planned.positions[:, 0]))
    np.testing.assert_array_equal(planned.positions[:, 1], [0.5, 0.6])


def test_a_nonzero_last_velocity_is_taken_when_allowed():
    settings = action_settings_from({'action.allow_nonzero_velocity_at_trajectory_end': True}, 2)
    planned = plan_goal(goal(velocities=[[0.0, 0.0], [0.1, 0.0]]), JOINTS, settings, 0.0)
    assert planned.velocities[-1, 0] == 0.1


# -- tolerances ----------------------------------------------------------------------------
def test_tolerances_follow_jtcs_rules():
    settings = action_settings_from(
        {'constraints.trajectory': [0.1, 0.2], 'constraints.goal': [0.01, 0.02]}, 2
    )
    defaults = Tolerances.defaults(settings)
    np.testing.assert_array_equal(defaults.path[:, 0], [0.1, 0.2])
    np.testing.assert_array_equal(defaults.goal[:, 1], [0.01, 0.01])  # stopped velocity
    merged, warning = resolve_tolerances(
        defaults,
        JOINTS,
        [('joint2', 0.5, 0.0, 0.0), ('joint1', -1.0, 0.3, 0.0)],
        [('joint1', 0.0, -1.0, 0.0)],
        2.0,
    )
    assert warning is None
    np.testing.assert_array_equal(merged.path[:, 0], [0.0, 0.5])  # -1: erased; 0.5: given
    assert merged.path[0, 1] == 0.3
    assert merged.goal[0, 0] == 0.01 and merged.goal[0, 1] == 0.0  # 0: default; -1: erased
    assert merged.goal_time == 2.0
    for path in ([('elbow', 0.1, 0, 0)], [('joint1', -2.0, 0, 0)]):
        again, warning = resolve_tolerances(defaults, JOINTS, path, [], 0.0)
        assert again is defaults and 'default tolerances apply' in warning


# -- the verdict ---------------------------------------------------------------------------
def monitor(path=0.1, goal_tolerance=0.01, goal_time=0.5, end=1.0):
    tolerances = Tolerances(np.zeros((2, 3)), np.zeros((2, 3)), goal_time)
    tolerances.path[:, 0] = path
    tolerances.goal[:, 0] = goal_tolerance
    return GoalMonitor(JOINTS, tolerances, 0.0, end)


def desired(q):
    return (np.asarray(q, dtype=float), np.zeros(2), np.zeros(2))


def test_the_path_tolerance_aborts_before_the_end():
    watch = monitor()
    assert watch.check(0.1, desired([0.0, 0.0]), np.array([0.05, 0.0]), np.zeros(2)) is None
    verdict = watch.check(0.2, desired([0.3, 0.0]), np.array([0.05, 0.0]), np.zeros(2))
    assert (
        verdict.code == PATH_TOLERANCE_VIOLATED
        and 'joint1 position error 0.25 > 0.1' in verdict.text
    )
    assert watch.check(0.3, desired([0.0, 0.0]), np.zeros(2), np.zeros(2)) is None  # once
    np.testing.assert_allclose(watch.last.error[0], [0.25, 0.0])


def test_success_within_the_goal_tolerance_after_the_last_point():
    watch = monitor()
    assert watch.check(1.0, desired([0.3, 0.0]), np.array([0.25, 0.0]), np.zeros(2)) is None
    verdict = watch.check(1.1, desired([0.3, 0.0]), np.array([0.295, 0.0]), np.zeros(2))
    assert verdict.code == SUCCESSFUL and verdict.succeeded


def test_the_goal_time_aborts_outside_the_goal_tolerance():
    watch = monitor(goal_time=0.5)
    assert watch.check(1.4, desired([0.3, 0.0]), np.array([0.2, 0.0]), np.zeros(2)) is None
    verdict = watch.check(1.6, desired([0.3, 0.0]), np.array([0.2, 0.0]), np.zeros(2))
    assert verdict.code == GOAL_TOLERANCE_VIOLATED and 'exceeding by 0.6' in verdict.text
    patient = monitor(goal_time=0.0)  # 0: it waits
    assert patient.check(100.0, desired([0.3, 0.0]), np.array([0.2, 0.0]), np.zeros(2)) is None


# -- in the runtime ------------------------------------------------------------------------
TOPIC = {'reference.type': 'topic', 'start_blend_time': 0.1}


def started(**values):
    runtime = make(**TOPIC, **values)
    arm = Arm(q=(0.0, 0.0))
    _, now = feed(runtime, arm, 300, 0.0)
    assert runtime.phase == Phase.RUNNING
    return runtime, arm, now


def run_until_verdict(runtime, arm, now, steps):
    for _ in range(steps):
        outputs, now = feed(runtime, arm, 1, now)
        assert all(np.all(np.abs(o.torque) <= 300.0) for o in outputs)
        verdict = runtime.take_goal_verdict()
        if verdict is not None:
            return verdict, now
    return None, now


def test_a_goal_is_followed_from_the_reference_and_succeeds():
    runtime, arm, now = started()
    planned = plan_goal(goal(positions=[[0.2, -0.1], [0.4, -0.2]]), JOINTS, SETTINGS, arm.t)
    tolerances = Tolerances.defaults(action_settings_from({'constraints.trajectory': [0.05]}, 2))
    q_ref = runtime.timeline.last_q_ref.copy()
    assert runtime.follow_goal(planned, tolerances) is None
    begun = arm.t
    outputs, now = feed(runtime, arm, 1, now)
    assert np.abs(outputs[0].state['q_ref'] - q_ref).max() < 1e-3  # no jump
    verdict, now = run_until_verdict(runtime, arm, now, 3000)
    assert verdict is not None and verdict.code == SUCCESSFUL, verdict
    assert arm.t - begun >= 2.0 - DT  # not before the last point's time
    np.testing.assert_allclose(arm.q, [0.4, -0.2], atol=0.01)


def test_a_violated_path_tolerance_aborts_and_the_reference_rests_at_the_arm():
    runtime, arm, now = started(**{'effort_limits': [8.0, 300.0]})  # joint1 cannot keep up
    planned = plan_goal(goal(times=(0.3,), positions=[[1.5, 0.0]]), JOINTS, SETTINGS, arm.t)
    tolerances = Tolerances.defaults(action_settings_from({'constraints.trajectory': [0.1]}, 2))
    assert runtime.follow_goal(planned, tolerances) is None
    verdict, now = run_until_verdict(runtime, arm, now, 1000)
    assert verdict is not None and verdict.code == PATH_TOLERANCE_VIOLATED, verdict
    where = runtime.goals.last_q.copy()  # the measured pose the verdict was judged at
    outputs, now = feed(runtime, arm, 2000, now)
    assert runtime.phase == Phase.RUNNING  # held, not stopped: the arm does not fall
    refs = np.array([o.state['q_ref'] for o in outputs])
    np.testing.assert_array_equal(refs, np.tile(where, (len(refs), 1)))  # held there at once
    np.testing.assert_allclose(arm.q, where, atol=0.02)  # and the arm came back to it


def test_a_topic_trajectory_and_a_stop_end_the_goal():
    runtime, arm, now = started()
    planned = plan_goal(goal(), JOINTS, SETTINGS, arm.t)
    tolerances = Tolerances.defaults(SETTINGS)
    assert runtime.follow_goal(planned, tolerances) is None
    no = np.full((1, 2), np.nan)
    assert runtime.set_trajectory(np.array([1.0]), np.zeros((1, 2)), no, no) is None
    verdict = runtime.take_goal_verdict()
    assert verdict.code == INVALID_GOAL and 'preempted' in verdict.text
    assert runtime.follow_goal(planned, tolerances) is None
    stop = runtime.deactivate(now)
    assert stop[0].stop and np.all(stop[0].torque == 0.0)
    verdict = runtime.take_goal_verdict()
    assert verdict.code == INVALID_GOAL and 'stopped commanding' in verdict.text
    assert runtime.follow_goal(planned, tolerances).startswith('not commanding')


def test_a_partial_goal_holds_the_other_joint_and_cancel_rests_the_arm():
    runtime, arm, now = started()
    q1 = runtime.timeline.last_q_ref[0]
    planned = plan_goal(goal(names=('joint2',), positions=[[0.2], [0.3]]), JOINTS, PARTIAL, arm.t)
    assert runtime.follow_goal(planned, Tolerances.defaults(PARTIAL)) is None
    outputs, now = feed(runtime, arm, 1500, now)
    refs = np.array([o.state['q_ref'] for o in outputs])
    assert np.abs(refs[:, 0] - q1).max() < 1e-9  # joint1 held
    assert refs[-1, 1] > 0.2
    where = arm.q.copy()
    runtime.cancel_goal()
    assert runtime.goal is None and runtime.take_goal_verdict() is None
    outputs, now = feed(runtime, arm, 1500, now)
    last = outputs[-1].state
    np.testing.assert_allclose(last['dq_ref'], 0.0, atol=1e-9)  # at rest, where the arm was
    np.testing.assert_allclose(last['q_ref'], where, atol=1e-3)
    assert last['q_ref'][1] < 0.3 - 0.01  # not at the goal's end: it stopped on the way
