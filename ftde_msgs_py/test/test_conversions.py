# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Message conversions: joints matched by name, sizes and finiteness checked, schemas complete."""

import numpy as np
import pytest
from sensor_msgs.msg import JointState

from ftde_msgs_py.conversions import (
    ConversionError,
    JointStateReader,
    duration_to_seconds,
    joint_state_msg,
    labelled_array_msg,
    labels_of,
    seconds_to_time,
    time_to_nanoseconds,
    time_to_seconds,
    torque_from_msg,
    torque_msg,
    trajectory_arrays,
)
from ftde_msgs_py.msgdefs import SEPARATOR, MessageDefinitionError, message_definition


def test_reader_matches_by_name_in_any_order_and_ignores_extra_joints():
    reader = JointStateReader(['joint1', 'joint2'])
    msg = joint_state_msg(
        ['gripper', 'joint2', 'joint1'], [9.0, 2.0, 1.0], [0.9, 0.2, 0.1], [90.0, 20.0, 10.0]
    )
    np.testing.assert_array_equal(reader.positions(msg), [1.0, 2.0])
    np.testing.assert_array_equal(reader.velocities(msg), [0.1, 0.2])
    np.testing.assert_array_equal(reader.efforts(msg), [10.0, 20.0])


def test_missing_joint_is_an_error_naming_it():
    with pytest.raises(ConversionError, match='joint2'):
        JointStateReader(['joint1', 'joint2']).positions(joint_state_msg(['joint1'], [1.0]))


def test_a_joint_named_twice_is_refused_and_each_fault_has_a_reason():
    reader = JointStateReader(['joint1', 'joint2'])
    twice = joint_state_msg(['joint1', 'joint2', 'joint1'], [1.0, 2.0, 3.0])
    with pytest.raises(ConversionError, match=r"\['joint1'\] more than once") as raised:
        reader.positions(twice)
    assert raised.value.reason == 'duplicated joint'
    with pytest.raises(ConversionError) as raised:
        reader.positions(joint_state_msg(['joint1'], [1.0]))
    assert raised.value.reason == 'missing joint'
    with pytest.raises(ConversionError) as raised:
        reader.positions(joint_state_msg(['joint1', 'joint2'], [1.0, float('nan')]))
    assert raised.value.reason == 'not finite'
    ragged = joint_state_msg(['joint1', 'joint2'], [1.0, 2.0], velocity=[0.0])
    with pytest.raises(ConversionError) as raised:
        reader.velocities(ragged)
    assert raised.value.reason == 'wrong length'


def test_non_finite_and_ragged_messages_are_refused():
    reader = JointStateReader(['a', 'b'])
    with pytest.raises(ConversionError, match='not finite'):
        reader.positions(joint_state_msg(['a', 'b'], [1.0, float('nan')]))
    ragged = JointState(name=['a', 'b'], position=[1.0])
    with pytest.raises(ConversionError, match='names'):
        reader.positions(ragged)
    assert reader.velocities(joint_state_msg(['a', 'b'], [1.0, 2.0])) is None


def test_torque_round_trip_and_checks():
    msg = torque_msg(np.array([1.5, -2.0]))
    assert msg.layout.dim[0].size == 2
    np.testing.assert_array_equal(torque_from_msg(msg, 2), [1.5, -2.0])
    with pytest.raises(ConversionError, match='expected 3'):
        torque_from_msg(msg, 3)
    with pytest.raises(ConversionError, match='not finite'):
        torque_from_msg(torque_msg(np.array([np.inf, 0.0])), 2)


def test_stamps_round_trip_to_the_nanosecond():
    stamp = seconds_to_time(4.123456789)
    assert (stamp.sec, stamp.nanosec) == (4, 123456789)
    assert time_to_nanoseconds(stamp) == 4123456789
    assert time_to_seconds(stamp) == pytest.approx(4.123456789, abs=1e-12)


def test_labelled_array():
    msg = labelled_array_msg(['t', 'x:a'], [1.0, 2.0])
    assert labels_of(msg) == ('t', 'x:a')
    with pytest.raises(ConversionError):
        labelled_array_msg(['t'], [1.0, 2.0])


def test_joint_state_schema_has_every_dependency_once():
    text = message_definition('sensor_msgs/msg/JointState')
    assert text.startswith('# This is a message that holds data')
    sections = text.split(SEPARATOR + '\n')
    assert [s.splitlines()[0] for s in sections[1:]] == [
        'MSG: std_msgs/Header',
        'MSG: builtin_interfaces/Time',
    ]
    assert 'float64[] position' in sections[0]


def test_unknown_type_is_a_lookup_error():
    with pytest.raises(MessageDefinitionError):
        message_definition('no_such_pkg/msg/Nothing')


def _trajectory(names, *points):
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    return JointTrajectory(
        joint_names=list(names),
        points=[
            JointTrajectoryPoint(time_from_start=Duration(sec=sec, nanosec=nanosec), **values)
            for (sec, nanosec), values in points
        ],
    )


def test_trajectory_arrays_by_name_with_nan_for_what_a_point_leaves_out():
    msg = _trajectory(
        ['elbow', 'gripper', 'shoulder'],
        ((0, 500_000_000), {'positions': [2.0, 9.0, 1.0]}),
        ((1, 250_000_000), {'positions': [4.0, 9.0, 3.0], 'velocities': [0.2, 9.0, 0.1]}),
        ((2, 0), {'positions': [6.0, 9.0, 5.0], 'accelerations': [-2.0, 9.0, -1.0]}),
    )
    times, positions, velocities, accelerations = trajectory_arrays(msg, ['shoulder', 'elbow'])
    np.testing.assert_array_equal(times, [0.5, 1.25, 2.0])
    np.testing.assert_array_equal(positions, [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    np.testing.assert_array_equal(velocities, [[np.nan] * 2, [0.1, 0.2], [np.nan] * 2])
    np.testing.assert_array_equal(accelerations, [[np.nan] * 2, [np.nan] * 2, [-1.0, -2.0]])


def test_trajectory_without_points_gives_empty_arrays():
    times, positions, velocities, accelerations = trajectory_arrays(_trajectory(['a', 'b']), ['b'])
    assert times.shape == (0,) and positions.shape == velocities.shape == (0, 1)
    assert accelerations.shape == (0, 1)


def test_trajectory_lacking_joints_is_an_error_naming_only_the_missing_ones():
    msg = _trajectory(['elbow', 'gripper'], ((1, 0), {'positions': [0.1, 0.2]}))
    with pytest.raises(ConversionError, match=r"lacks joints \['shoulder'\]; it names") as error:
        trajectory_arrays(msg, ['shoulder', 'elbow'])
    assert "'elbow'" not in str(error.value).split('lacks joints')[1].split(';')[0]
    with pytest.raises(ConversionError, match='lacks joints'):
        trajectory_arrays(_trajectory(['elbow']), ['shoulder'])  # also without points


@pytest.mark.parametrize(
    'values, match',
    [
        ({'positions': [0.5]}, r'point 1 has positions/velocities/accelerations of lengths \[1\]'),
        ({}, r'point 1 .* lengths \[0\], not one per joint name \(2\)'),
        ({'positions': [0.5, 0.5], 'velocities': [1.0]}, r'point 1 .* lengths \[1, 2\]'),
        ({'positions': [0.5, float('nan')]}, 'point 1 has positions that are not finite'),
        ({'positions': [0.5, 0.5], 'velocities': [0.0, np.inf]}, 'point 1 has velocities'),
        ({'positions': [0.5, 0.5], 'accelerations': [np.nan, 0.0]}, 'point 1 has accelerations'),
    ],
)
def test_a_bad_point_is_an_error_naming_it(values, match):
    msg = _trajectory(['a', 'b'], ((1, 0), {'positions': [0.0, 0.0]}), ((2, 0), values))
    with pytest.raises(ConversionError, match=match):
        trajectory_arrays(msg, ['a', 'b'])


def test_durations_in_seconds():
    from builtin_interfaces.msg import Duration

    assert duration_to_seconds(Duration(sec=3, nanosec=250_000_000)) == 3.25
    assert duration_to_seconds(Duration(sec=-1, nanosec=500_000_000)) == -0.5


def test_the_header_stamp_is_read_from_serialized_data_without_deserializing():
    from rclpy.serialization import serialize_message

    from ftde_msgs_py.conversions import header_stamp_of_serialized

    msg = joint_state_msg(['a', 'b'], np.zeros(2), stamp=seconds_to_time(1797931742.754397))
    msg.header.frame_id = 'base'  # what follows the stamp does not matter
    assert header_stamp_of_serialized(serialize_message(msg)) == pytest.approx(
        1797931742.754397, abs=1e-9
    )
    zero = serialize_message(JointState())
    assert header_stamp_of_serialized(zero) == 0.0
    with pytest.raises(ConversionError):
        header_stamp_of_serialized(b'\x00\x01\x00\x00')  # too short
    with pytest.raises(ConversionError):
        header_stamp_of_serialized(b'\x07\x07' + bytes(10))  # not CDR
