# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""read_joint_state against rclpy: the bytes rclpy writes read back as rclpy reads them."""

import math
import struct

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout

from ftde_msgs_py.conversions import ConversionError, torque_msg
from ftde_msgs_py.serialized import Float64ArraySerializer, JointStateArrays, read_joint_state

#: what a float64 field may hold, NaN and the infinities included
DOUBLES = st.floats(allow_nan=True, allow_infinity=True, width=64)
#: names without NUL (a ROS string cannot carry one), of any script
NAMES = st.text(
    st.characters(blacklist_characters='\x00', blacklist_categories=('Cs',)), max_size=12
)


def _message(stamp, frame_id, names, position, velocity, effort) -> JointState:
    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    msg.header.frame_id = frame_id
    msg.name, msg.position, msg.velocity, msg.effort = names, position, velocity, effort
    return msg


def _as_rclpy_reads(data: bytes) -> JointStateArrays:
    msg = deserialize_message(data, JointState)
    return JointStateArrays(
        msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9,
        tuple(msg.name),
        tuple(msg.position),
        tuple(msg.velocity),
        tuple(msg.effort),
    )


def _same(a: JointStateArrays, b: JointStateArrays) -> bool:
    """Equal field by field, NaN equal to NaN (bit patterns aside)."""
    return (
        a.stamp == b.stamp
        and a.name == b.name
        and all(_same_floats(x, y) for x, y in zip(a[2:], b[2:]))
    )


def _same_floats(x, y) -> bool:
    return len(x) == len(y) and all(
        u == v or (math.isnan(u) and math.isnan(v)) for u, v in zip(x, y)
    )


@st.composite
def joint_states(draw):
    n = draw(st.integers(0, 8))
    array = st.lists(DOUBLES, min_size=n, max_size=n)
    return _message(
        (draw(st.integers(-(2**31), 2**31 - 1)), draw(st.integers(0, 999_999_999))),
        draw(NAMES),
        draw(st.lists(NAMES, min_size=n, max_size=n)),
        draw(array),
        draw(st.one_of(st.just([]), array)),  # velocity and effort: empty or one per name
        draw(st.one_of(st.just([]), array)),
    )


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(joint_states())
def test_every_joint_state_rclpy_writes_reads_back_as_rclpy_reads_it(msg):
    data = serialize_message(msg)
    first = read_joint_state(data)
    assert _same(first, _as_rclpy_reads(data))


def test_states_read_with_their_own_names_and_arrays():
    a = serialize_message(_message((5, 1), 'base', ['j1', 'j2'], [0.1, 0.2], [], []))
    b = serialize_message(_message((6, 1), 'base', ['j1', 'j2'], [0.3, 0.4], [1.0, 2.0], []))
    other = serialize_message(_message((7, 1), '', ['j2', 'j1'], [0.5, 0.6], [], [3.0, 4.0]))
    assert read_joint_state(a) == JointStateArrays(5.000000001, ('j1', 'j2'), (0.1, 0.2), (), ())
    assert read_joint_state(b).velocity == (1.0, 2.0)
    assert read_joint_state(other) == JointStateArrays(
        7.000000001, ('j2', 'j1'), (0.5, 0.6), (), (3.0, 4.0)
    )


@settings(max_examples=100, deadline=None)
@given(joint_states(), st.data())
def test_a_truncated_or_corrupted_state_is_refused_as_malformed_or_read_as_rclpy_reads_it(
    msg, data
):
    """Nothing but ConversionError leaves; what is read is what rclpy reads of the same bytes."""
    serialized = bytearray(serialize_message(msg))
    if data.draw(st.booleans()):
        serialized = serialized[: data.draw(st.integers(0, len(serialized)))]
    else:
        for _ in range(data.draw(st.integers(1, 4))):
            if len(serialized) > 4:  # the encapsulation kept: the bytes are read here
                at = data.draw(st.integers(4, len(serialized) - 1))
                serialized[at] = data.draw(st.integers(0, 255))
    try:
        read = read_joint_state(bytes(serialized))
    except ConversionError:
        return
    assert _same(read, _as_rclpy_reads(bytes(serialized)))


def test_counts_beyond_the_end_are_refused_without_reading_them():
    valid = serialize_message(_message((1, 0), '', ['a'], [1.0], [], []))
    # the name count (after the 4-byte encapsulation, 8-byte stamp, 4-byte length, 1-byte
    # empty frame_id and its padding) set to 2**32 - 1
    forged = valid[:20] + struct.pack('<I', 2**32 - 1) + valid[24:]
    with pytest.raises(ConversionError):
        read_joint_state(forged)
    with pytest.raises(ConversionError):
        read_joint_state(b'\x00\x01\x00\x00')  # an encapsulation, no body


def test_other_encapsulations_go_to_rclpy():
    """Big-endian CDR is not read here but by rclpy: its refusal is a ConversionError too."""
    with pytest.raises(ConversionError):
        read_joint_state(b'\x00\x00\x00\x00' + bytes(3))
    with pytest.raises(ConversionError):
        read_joint_state(b'')


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.tuples(NAMES, st.integers(0, 2**32 - 1), st.integers(0, 2**32 - 1)), max_size=3),
    st.integers(0, 2**32 - 1),
    st.lists(DOUBLES, max_size=9),
)
def test_a_float64_array_serialized_here_is_the_message_rclpy_reads(dims, data_offset, values):
    layout = MultiArrayLayout(
        dim=[
            MultiArrayDimension(label=label, size=size, stride=stride)
            for label, size, stride in dims
        ],
        data_offset=data_offset,
    )
    serializer = Float64ArraySerializer(layout, len(values))
    read = deserialize_message(serializer.serialize(values), Float64MultiArray)
    assert read.layout == layout
    assert _same_floats(read.data.tolist(), values)
    # the bytes rclpy writes for the same message read the same
    expected = deserialize_message(
        serialize_message(Float64MultiArray(layout=layout, data=values)), Float64MultiArray
    )
    assert expected.layout == read.layout and _same_floats(expected.data.tolist(), values)


def test_the_controllers_command_serializes_as_torque_msg_would():
    torque = [1.5, -2.25, 3.0]
    template = torque_msg(np.zeros(3))
    data = Float64ArraySerializer(template.layout, 3).serialize(torque)
    assert deserialize_message(data, Float64MultiArray) == torque_msg(np.array(torque))
