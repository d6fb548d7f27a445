# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Serialized JointStates read without making a message.

The stamp alone: :func:`~ftde_msgs_py.conversions.header_stamp_of_serialized`.

A raw subscription (``raw=True``) hands over the CDR bytes the middleware received. rclpy's
``deserialize_message`` turns them into a message object, field by field, which for a
two-joint ``sensor_msgs/JointState`` took 16 µs on a warm cache and 30 µs on a cold one here
(a quarter of what the controller spends on a sample, and as much as its law); reading the
same bytes with :mod:`struct` takes 3 and 6 µs. So the controller reads its states with
:func:`read_joint_state`, and anything it does not know how to read (another encapsulation
than plain CDR, which ROS 2's middlewares use for these types) goes to ``deserialize_message``.

Plain little-endian CDR (XCDR version 1), as the OMG's DDS-XTypes (7.4.3) and FastCDR write
it: after the four-byte encapsulation header, each primitive is aligned to its own size (8 at most)
relative to the start of the body; a string is its uint32 length with the terminating NUL
counted, then its bytes; a sequence is its uint32 count, then its elements.
"""

from __future__ import annotations

import struct
from typing import NamedTuple, Sequence, Tuple

from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import MultiArrayLayout

from .conversions import ConversionError

#: plain little-endian CDR, the one encapsulation read here (the others go to rclpy)
_CDR_LE = b'\x00\x01'
#: the encapsulation header's bytes; offsets in the body are aligned relative to its end
_BODY = 4


class JointStateArrays(NamedTuple):
    """What the controller reads of a ``sensor_msgs/JointState``.

    Attributes:
        stamp: ``header.stamp``, s.
        name: the joint names, in the message's order.
        position, velocity, effort: its arrays (rad, rad/s, N·m); velocity and effort may be
            empty.
    """

    stamp: float
    name: Tuple[str, ...]
    position: Tuple[float, ...]
    velocity: Tuple[float, ...]
    effort: Tuple[float, ...]


def read_joint_state(data: bytes) -> JointStateArrays:
    """Read one serialized ``sensor_msgs/JointState``.

    Raises:
        ConversionError: the data is not a JointState (truncated, a count beyond its end, a
            string without its NUL or not UTF-8); as ``deserialize_message`` would refuse it.
    """
    if data[:2] != _CDR_LE:  # big-endian, parameter-list or XCDR2: rclpy reads them
        return _deserialized(data)
    try:
        return _read(data)
    except (struct.error, UnicodeDecodeError) as error:
        raise ConversionError(f'not a serialized JointState: {error}') from error


def _read(data: bytes) -> JointStateArrays:
    """Read plain little-endian CDR (the encapsulation checked)."""
    size = len(data)
    sec, nanosec, length = struct.unpack_from('<iII', data, _BODY)
    offset = _BODY + 12 + length  # header.frame_id's bytes skipped
    offset += -(offset - _BODY) % 4
    (count,) = struct.unpack_from('<I', data, offset)
    offset += 4
    names = []
    for _ in range(min(count, size)):  # (a forged count ends at the data's end)
        (length,) = struct.unpack_from('<I', data, offset)
        offset += 4
        if length == 0:  # no NUL: an empty string as some writers send it
            names.append('')
        elif offset + length > size or data[offset + length - 1] != 0:
            raise ConversionError('not a serialized JointState: a name without its NUL')
        else:
            names.append(bytes(data[offset : offset + length - 1]).decode())
        offset += length
        offset += -(offset - _BODY) % 4
    arrays = []
    for _ in range(3):  # position, velocity, effort: float64 sequences
        offset += -(offset - _BODY) % 4
        (count,) = struct.unpack_from('<I', data, offset)
        offset += 4
        if count:
            offset += -(offset - _BODY) % 8
            if offset + 8 * count > size:
                raise ConversionError('not a serialized JointState: an array beyond its end')
            arrays.append(struct.unpack_from(f'<{count}d', data, offset))
            offset += 8 * count
        else:
            arrays.append(())
    return JointStateArrays(sec + nanosec * 1e-9, tuple(names), arrays[0], arrays[1], arrays[2])


def _deserialized(data: bytes) -> JointStateArrays:
    """Read a JointState through rclpy (an encapsulation not read here)."""
    try:
        msg = deserialize_message(data, JointState)
    except Exception as error:  # noqa: BLE001 - rclpy raises its own kinds for bad data
        raise ConversionError(f'not a serialized JointState: {error}') from error
    stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
    return JointStateArrays(
        stamp, tuple(msg.name), tuple(msg.position), tuple(msg.velocity), tuple(msg.effort)
    )


class Float64ArraySerializer:
    """Serialize ``std_msgs/Float64MultiArray`` messages of one layout, for ``publish(bytes)``.

    A publisher takes serialized bytes as well as a message; for the controller's command (its
    layout fixed, n values a tick) these are its layout's bytes, made once, and the values
    packed after them, instead of a message converted and serialized field by field on every
    publish (3 against 8.6 µs here, without a subscriber).

    Args:
        layout: the message's ``layout`` (its ``dim`` and ``data_offset``), as the message that
            would be published has it.
        size: how many values each message carries.
    """

    def __init__(self, layout: MultiArrayLayout, size: int) -> None:
        body = bytearray()

        def align(boundary: int) -> None:
            body.extend(bytes(-len(body) % boundary))

        body += struct.pack('<I', len(layout.dim))
        for dim in layout.dim:
            label = dim.label.encode()
            align(4)
            body += struct.pack('<I', len(label) + 1) + label + b'\x00'
            align(4)
            body += struct.pack('<II', dim.size, dim.stride)
        align(4)
        body += struct.pack('<II', layout.data_offset, size)
        if size:
            align(8)
        self.size = size
        self._prefix = _CDR_LE + b'\x00\x00' + bytes(body)
        self._values = struct.Struct(f'<{size}d')

    def serialize(self, values: Sequence[float]) -> bytes:
        """Return the serialized message carrying ``values`` (``size`` floats)."""
        return self._prefix + self._values.pack(*values)
