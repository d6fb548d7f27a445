# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Message conversions: joints matched by name, sizes and finiteness checked, schemas complete."""

import numpy as np
import pytest
from sensor_msgs.msg import JointState

from ftde_msgs_py.conversions import (
    ConversionError,
    JointStateReader,
    joint_state_msg,
    labelled_array_msg,
    labels_of,
    seconds_to_time,
    time_to_nanoseconds,
    time_to_seconds,
    torque_from_msg,
    torque_msg,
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
