# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Conversions between ROS messages and numpy arrays: the one place that defines them.

Joints are matched by *name*, never by position: a JointState (or JointTrajectory) may list
the joints in any order and carry extra joints (ignored); a missing joint is an error. The
layouts of ftde's labelled arrays (controller state, ground truth) are in :mod:`.layouts`.
"""

from __future__ import annotations

import math
import struct
from typing import Dict, Optional, Protocol, Sequence, Tuple

import numpy as np
from builtin_interfaces.msg import Duration, Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from trajectory_msgs.msg import JointTrajectory


class ConversionError(ValueError):
    """A message does not match what the receiver expects (joints, sizes, finiteness).

    Args:
        message: what is wrong, for a log.
        reason: the kind of fault, short and fixed, for counting (e.g. ``'missing joint'``,
            ``'duplicated joint'``, ``'wrong length'``, ``'not finite'``; ``'malformed'`` by
            default).
    """

    def __init__(self, message: str, reason: str = 'malformed') -> None:
        super().__init__(message)
        self.reason = reason


def seconds_to_time(seconds: float) -> Time:
    """Convert a time in seconds (≥ 0) to a ``builtin_interfaces/Time``."""
    nanoseconds = int(round(seconds * 1e9))
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def time_to_seconds(stamp: Time) -> float:
    """Seconds of a ``builtin_interfaces/Time``."""
    return stamp.sec + stamp.nanosec * 1e-9


def duration_to_seconds(duration: Duration) -> float:
    """Seconds of a ``builtin_interfaces/Duration`` (``nanosec`` is always >= 0)."""
    return duration.sec + duration.nanosec * 1e-9


def time_to_nanoseconds(stamp: Time) -> int:
    """Integer nanoseconds of a ``builtin_interfaces/Time``."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


#: the CDR encapsulation's first two bytes -> the struct byte order of what follows
_CDR_BYTE_ORDER = {b'\x00\x00': '>', b'\x00\x01': '<', b'\x00\x02': '>', b'\x00\x03': '<'}


def header_stamp_of_serialized(data: bytes) -> float:
    """Seconds of ``header.stamp`` of a serialized message whose first field is its header.

    For a raw subscription (``sensor_msgs/JointState``, ...): reads the 8 bytes of the stamp
    from the CDR data without deserializing the rest (a JointState costs microseconds to
    deserialize; this, a fraction of one).

    Raises:
        ConversionError: the data is too short or not CDR (plain or parameter-list).
    """
    order = _CDR_BYTE_ORDER.get(bytes(data[:2]))
    if order is None or len(data) < 12:
        raise ConversionError(f'not a CDR message with a header: {bytes(data[:12])!r}')
    sec, nanosec = struct.unpack_from(order + 'iI', data, 4)
    return sec + nanosec * 1e-9


class JointStateLike(Protocol):
    """What :class:`JointStateReader` reads: a ``sensor_msgs/JointState``, or plain sequences."""

    @property
    def name(self) -> Sequence[str]:
        """Joint names."""
        ...

    @property
    def position(self) -> Sequence[float]:
        """Positions, rad (one per name)."""
        ...

    @property
    def velocity(self) -> Sequence[float]:
        """Velocities, rad/s (one per name, or none)."""
        ...

    @property
    def effort(self) -> Sequence[float]:
        """Efforts, N·m (one per name, or none)."""
        ...


class JointStateReader:
    """Extracts one arm's joints, in a fixed order, from JointState messages.

    A message that names a joint twice is refused (which of its values would be the joint's?),
    as is one that lacks a wanted joint; joints it has beyond the wanted ones are ignored.

    Args:
        joint_names: the joints this reader wants, in the order of the arrays it returns.
    """

    def __init__(self, joint_names: Sequence[str]) -> None:
        if len(set(joint_names)) != len(joint_names) or not joint_names:
            raise ConversionError(
                f'joint names must be non-empty and unique, got {list(joint_names)}'
            )
        self.joint_names = tuple(joint_names)
        self._index_cache: Dict[Tuple[str, ...], Optional[np.ndarray]] = {}

    def _indices(self, names: Sequence[str]) -> Optional[np.ndarray]:
        """Where the wanted joints are in ``names``; ``None`` if exactly there, in order."""
        key = tuple(names)
        try:
            return self._index_cache[key]
        except KeyError:
            pass
        where = {name: i for i, name in enumerate(key)}
        if len(where) != len(key):
            repeated = sorted({name for name in key if key.count(name) > 1})
            raise ConversionError(
                f'JointState names joint(s) {repeated} more than once', 'duplicated joint'
            )
        missing = [name for name in self.joint_names if name not in where]
        if missing:
            raise ConversionError(
                f'JointState lacks joint(s) {missing}; it has {list(key)}', 'missing joint'
            )
        indices: Optional[np.ndarray] = np.array([where[name] for name in self.joint_names])
        if key == self.joint_names:
            indices = None  # the common case, read without an index (a third of the cost)
        if len(self._index_cache) > 16:
            self._index_cache.clear()
        self._index_cache[key] = indices
        return indices

    def positions(self, msg: JointStateLike) -> np.ndarray:
        """Positions (n,) rad of the wanted joints; ConversionError if missing or not finite."""
        return self._field(msg, 'position')

    def velocities(self, msg: JointStateLike) -> Optional[np.ndarray]:
        """Velocities (n,) rad/s, or ``None`` when the message carries none."""
        return self._field(msg, 'velocity') if len(msg.velocity) else None

    def efforts(self, msg: JointStateLike) -> Optional[np.ndarray]:
        """Efforts (n,) N·m, or ``None`` when the message carries none."""
        return self._field(msg, 'effort') if len(msg.effort) else None

    def _field(self, msg: JointStateLike, field: str) -> np.ndarray:
        values = getattr(msg, field)
        if len(values) != len(msg.name):
            raise ConversionError(
                f'JointState has {len(msg.name)} names but {len(values)} {field} values',
                'wrong length',
            )
        indices = self._indices(msg.name)
        if indices is None:
            array = np.array(values, dtype=float)
        else:
            array = np.asarray(values, dtype=float)[indices]
        floats = array.tolist()
        # a finite sum means finite entries; only one that overflows needs each checked
        if not (math.isfinite(sum(floats)) or all(map(math.isfinite, floats))):
            raise ConversionError(
                f'JointState {field} is not finite for {list(self.joint_names)}: {array.tolist()}',
                'not finite',
            )
        return array


def joint_state_msg(
    names: Sequence[str],
    position: np.ndarray,
    velocity: Optional[np.ndarray] = None,
    effort: Optional[np.ndarray] = None,
    stamp: Optional[Time] = None,
) -> JointState:
    """Make a JointState with the given arrays (shape (n,)) in the order of ``names``."""
    msg = JointState()
    if stamp is not None:
        msg.header.stamp = stamp
    msg.name = list(names)
    msg.position = np.asarray(position, dtype=float).tolist()
    msg.velocity = [] if velocity is None else np.asarray(velocity, dtype=float).tolist()
    msg.effort = [] if effort is None else np.asarray(effort, dtype=float).tolist()
    return msg


def torque_msg(torque: np.ndarray, joint_label: str = 'joints') -> Float64MultiArray:
    """Float64MultiArray of torques (n,) N·m, as ros2_control's JointGroupEffortController takes."""
    msg = Float64MultiArray()
    values = np.asarray(torque, dtype=float)
    msg.layout.dim = [MultiArrayDimension(label=joint_label, size=values.size, stride=values.size)]
    msg.data = values.tolist()
    return msg


def torque_from_msg(msg: Float64MultiArray, n_joints: int) -> np.ndarray:
    """Torques (n,) N·m of a command; ConversionError on a wrong size or a non-finite value."""
    values = np.asarray(msg.data, dtype=float)
    if values.shape != (n_joints,):
        raise ConversionError(f'torque command has {values.size} values, expected {n_joints}')
    if not np.all(np.isfinite(values)):
        raise ConversionError(f'torque command is not finite: {values.tolist()}')
    return values


def labelled_array_msg(labels: Sequence[str], values: np.ndarray) -> Float64MultiArray:
    """Make a Float64MultiArray whose one dimension's label lists the entries: ``'a,b,c'``."""
    msg = Float64MultiArray()
    values = np.asarray(values, dtype=float).ravel()
    if values.size != len(labels):
        raise ConversionError(f'{len(labels)} labels for {values.size} values')
    msg.layout.dim = [
        MultiArrayDimension(label=','.join(labels), size=values.size, stride=values.size)
    ]
    msg.data = values.tolist()
    return msg


def labels_of(msg: Float64MultiArray) -> Tuple[str, ...]:
    """Return the entry labels of a :func:`labelled_array_msg`."""
    if not msg.layout.dim:
        return ()
    return tuple(msg.layout.dim[0].label.split(','))


def trajectory_arrays(
    msg: JointTrajectory, joint_names: Sequence[str]
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Arrays of a JointTrajectory's points for ``joint_names``, matched by name.

    Every point must give one position per joint name of the message; its velocities and
    accelerations may be left out (empty), and are then NaN. Extra joints are ignored.

    Returns:
        ``(times, positions, velocities, accelerations)``: ``time_from_start`` of each point
        (m,) s, and (m, n) rad, rad/s, rad/s² in the order of ``joint_names``; m is 0 for a
        message without points.

    Raises:
        ConversionError: the message lacks some of ``joint_names`` (named), or a point (by
            number) has values not one per joint name, or a value that is not finite.
    """
    names = list(msg.joint_names)
    missing = [joint for joint in joint_names if joint not in names]
    if missing:
        raise ConversionError(
            f'JointTrajectory lacks joints {missing}; it names {names}, wanted {list(joint_names)}'
        )
    index = [names.index(joint) for joint in joint_names]
    width, n, m = len(names), len(index), len(msg.points)
    times = np.empty(m)
    arrays = [np.full((m, n), np.nan) for _ in range(3)]
    for number, point in enumerate(msg.points):
        given = (point.positions, point.velocities, point.accelerations)
        lengths = {len(given[0])} | {len(values) for values in given[1:] if len(values)}
        if lengths != {width}:
            raise ConversionError(
                f'point {number} has positions/velocities/accelerations of lengths '
                f'{sorted(lengths)}, not one per joint name ({width})'
            )
        times[number] = duration_to_seconds(point.time_from_start)
        for kind, array, values in zip(('positions', 'velocities', 'accelerations'), arrays, given):
            if len(values):
                picked = np.asarray(values, dtype=float)[index]
                if not np.all(np.isfinite(picked)):
                    raise ConversionError(
                        f'point {number} has {kind} that are not finite: {picked.tolist()}'
                    )
                array[number] = picked
    positions, velocities, accelerations = arrays
    return times, positions, velocities, accelerations
