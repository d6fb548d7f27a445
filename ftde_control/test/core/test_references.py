# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""References: the paper's sine, multi-sine, hold, and quintic trajectories through waypoints."""

import math

import numpy as np
import pytest

from ftde_control.core import (
    HoldReference,
    MultiSineReference,
    ParameterError,
    SineReference,
    TrajectoryReference,
    paper_reference,
)


def _numeric_derivative(function, t, h=1e-6):
    return (function(t + h) - function(t - h)) / (2.0 * h)


def test_paper_reference_is_sin_2_pi_t_on_every_joint():
    q, dq, ddq = paper_reference(3).sample(0.1)
    w = 2.0 * math.pi
    np.testing.assert_allclose(q, [math.sin(w * 0.1)] * 3)
    np.testing.assert_allclose(dq, [w * math.cos(w * 0.1)] * 3)
    np.testing.assert_allclose(ddq, [-w * w * math.sin(w * 0.1)] * 3)


@pytest.mark.parametrize(
    'reference',
    [
        SineReference(
            2, amplitude=[1.0, 0.5], frequency_hz=[1.0, 0.3], phase=[0.0, 1.0], offset=[0.1, -0.2]
        ),
        MultiSineReference(
            2, amplitudes=[0.3, 0.1], frequencies_hz=[0.5, 2.0], phases=[0.0, 0.4], offset=0.2
        ),
    ],
    ids=['sine', 'multisine'],
)
def test_analytic_references_are_consistent_and_broadcast(reference):
    t = 0.37
    q, dq, ddq = reference.sample(t)
    np.testing.assert_allclose(
        dq, _numeric_derivative(lambda s: reference.sample(s)[0], t), rtol=1e-6
    )
    np.testing.assert_allclose(
        ddq, _numeric_derivative(lambda s: reference.sample(s)[1], t), rtol=1e-6
    )
    grid = np.array([[0.0], [t]])  # a column of times gives one row per time
    np.testing.assert_allclose(reference.sample(grid)[0][1], q)


def test_hold_reference_holds():
    q, dq, ddq = HoldReference(2, position=[0.3, -0.1]).sample(12.0)
    np.testing.assert_array_equal(q, [0.3, -0.1])
    np.testing.assert_array_equal(dq, [0.0, 0.0])
    np.testing.assert_array_equal(ddq, [0.0, 0.0])


def _trajectory():
    times = [0.0, 0.5, 1.5]
    positions = [[0.0, 1.0], [0.4, 0.8], [1.0, 0.0]]
    velocities = [[0.3, 0.0], [0.5, -0.6], [0.0, 0.1]]
    accelerations = [[1.0, 0.0], [0.0, 0.2], [-0.5, 0.0]]
    return times, positions, velocities, accelerations


def test_trajectory_passes_through_its_waypoints_with_their_derivatives():
    times, positions, velocities, accelerations = _trajectory()
    reference = TrajectoryReference(times, positions, velocities, accelerations)
    for i in (1,):  # interior waypoint, reached from both sides
        for side in (-1e-12, 1e-12):
            q, dq, ddq = reference.sample(times[i] + side)
            np.testing.assert_allclose(q, positions[i], atol=1e-9)
            np.testing.assert_allclose(dq, velocities[i], atol=1e-9)
            np.testing.assert_allclose(ddq, accelerations[i], atol=1e-8)
    q, dq, ddq = reference.sample(1e-12)  # the start keeps its given velocity and acceleration
    np.testing.assert_allclose(dq, velocities[0], atol=1e-9)
    np.testing.assert_allclose(ddq, accelerations[0], atol=1e-8)


def test_trajectory_derivatives_are_derivatives():
    reference = TrajectoryReference(*_trajectory())
    for t in (0.2, 0.9, 1.3):
        np.testing.assert_allclose(
            reference.sample(t)[1],
            _numeric_derivative(lambda s: reference.sample(s)[0], t),
            rtol=1e-6,
            atol=1e-8,
        )
        np.testing.assert_allclose(
            reference.sample(t)[2],
            _numeric_derivative(lambda s: reference.sample(s)[1], t),
            rtol=1e-5,
            atol=1e-6,
        )


def test_trajectory_holds_outside_its_span():
    times, positions, velocities, accelerations = _trajectory()
    reference = TrajectoryReference(times, positions, velocities, accelerations)
    np.testing.assert_array_equal(reference.sample(-1.0)[0], positions[0])
    q, dq, ddq = reference.sample(5.0)
    np.testing.assert_array_equal(q, positions[-1])
    np.testing.assert_array_equal(dq, [0.0, 0.0])


def test_unknown_velocities_are_central_differences_inside_and_zero_at_the_ends():
    times, positions, _, _ = _trajectory()
    reference = TrajectoryReference(times, positions)
    expected_middle = (np.array(positions[2]) - positions[0]) / (times[2] - times[0])
    np.testing.assert_allclose(reference.velocities, [[0.0, 0.0], expected_middle, [0.0, 0.0]])
    np.testing.assert_array_equal(reference.accelerations, np.zeros((3, 2)))


def test_known_velocities_are_kept_and_only_nan_ones_filled_in():
    """The controller prepends the current reference state: its velocity must survive."""
    times, positions, _, _ = _trajectory()
    nan = math.nan
    velocities = [[0.7, -0.2], [nan, 0.25], [nan, nan]]
    accelerations = [[3.0, nan], [nan, nan], [nan, nan]]
    reference = TrajectoryReference(times, positions, velocities, accelerations)
    expected_middle_joint1 = (positions[2][0] - positions[0][0]) / (times[2] - times[0])
    np.testing.assert_allclose(
        reference.velocities, [[0.7, -0.2], [expected_middle_joint1, 0.25], [0.0, 0.0]]
    )
    np.testing.assert_allclose(reference.accelerations, [[3.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    _, dq, ddq = reference.sample(1e-12)
    np.testing.assert_allclose(
        dq, [0.7, -0.2], atol=1e-9
    )  # continuous with the state it started from
    np.testing.assert_allclose(ddq, [3.0, 0.0], atol=1e-8)


@pytest.mark.parametrize(
    'times, positions, velocities, message',
    [
        ([0.0, 0.0], [[0.0], [1.0]], None, 'increase strictly'),
        ([0.0, 1.0], [[0.0], [math.nan]], None, 'finite'),
        ([0.0, 1.0], [[0.0], [1.0]], [[0.0], [math.inf]], 'finite'),
        ([0.0, 1.0], [[0.0], [1.0]], [[0.0, 0.0], [0.0, 0.0]], 'shape'),
        ([0.0, 1.0], [0.0, 1.0], None, r'positions \(m, n\)'),
    ],
)
def test_invalid_trajectories_are_refused(times, positions, velocities, message):
    with pytest.raises(ParameterError, match=message):
        TrajectoryReference(times, positions, velocities)
