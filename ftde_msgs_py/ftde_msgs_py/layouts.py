# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The layouts of ftde's labelled Float64MultiArray topics: one definition for writer and reader.

A labelled message (:func:`~ftde_msgs_py.conversions.labelled_array_msg`) carries its entry
labels in its one dimension's label: the time ``t``, then for each field of the layout one value
per joint, ``<field>:<joint>``, field by field. The controller's ``~/state`` and the simulator's
``~/ground_truth`` are such messages; their labels are what recorded bags hold, so they must not
change. A reader finds the joints in the labels and matches them by name. Counters that are
not per joint (ftde_sim's driver_arm ``~/stats``) are :class:`LabelledCounters`: ``t``, then one
value per name.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np
from std_msgs.msg import Float64MultiArray

from .conversions import ConversionError, labelled_array_msg, labels_of

#: the label of the time entry, first in every labelled message
TIME_LABEL = 't'


@functools.lru_cache(maxsize=32)
def _labels(fields: Tuple[str, ...], joints: Tuple[str, ...]) -> Tuple[str, ...]:
    if not joints or len(set(joints)) != len(joints) or any(',' in joint for joint in joints):
        raise ConversionError(
            f'joint names must be non-empty, unique and free of commas, got {list(joints)}'
        )
    return (TIME_LABEL,) + tuple(f'{field}:{joint}' for field in fields for joint in joints)


@dataclass(frozen=True)
class LabelledRows:
    """Messages of one layout and one joint list, as arrays.

    Attributes:
        joints: the joints, in the order of the columns.
        t: the time of each message, shape (N,).
        values: per field, shape (N, n): one row per message, one column per joint.
    """

    joints: Tuple[str, ...]
    t: np.ndarray
    values: Dict[str, np.ndarray]

    def field(self, name: str, joints: Optional[Sequence[str]] = None) -> np.ndarray:
        """Values (N, len(joints)) of field ``name`` for ``joints`` by name (default: all).

        Raises:
            ConversionError: no such field, or the messages lack some of ``joints``.
        """
        if name not in self.values:
            raise ConversionError(f'no field {name!r}; the layout has {list(self.values)}')
        if joints is None:
            return self.values[name]
        missing = [joint for joint in joints if joint not in self.joints]
        if missing:
            raise ConversionError(f'{name} lacks joint(s) {missing}; it has {list(self.joints)}')
        return self.values[name][:, [self.joints.index(joint) for joint in joints]]


@dataclass(frozen=True)
class LabelledLayout:
    """A labelled Float64MultiArray: ``t``, then ``<field>:<joint>`` for each field and joint.

    Args:
        fields: the fields, in the order they are written.
    """

    fields: Tuple[str, ...]

    def labels(self, joints: Sequence[str]) -> Tuple[str, ...]:
        """Return the labels of a message for ``joints``, in the order of its values.

        Raises:
            ConversionError: no joints, a repeated joint, or one whose name holds ``,``.
        """
        return _labels(self.fields, tuple(joints))

    def message(
        self, joints: Sequence[str], t: float, values: Mapping[str, np.ndarray]
    ) -> Float64MultiArray:
        """Make the message of time ``t`` with ``values[field]`` (n,) in the order of ``joints``.

        Raises:
            ConversionError: a field missing or unknown, or values not one per joint.
        """
        return labelled_array_msg(self.labels(joints), self.data(joints, t, values))

    def data(self, joints: Sequence[str], t: float, values: Mapping[str, np.ndarray]) -> np.ndarray:
        """Return the values of :meth:`message`, shape (1 + fields·n,), in its label order.

        To refill a message already made for ``joints`` (its layout is the same), as a node
        publishing at the control rate does: ``msg.data = layout.data(...).tolist()``.

        Raises:
            ConversionError: a field missing or unknown, or values not one per joint.
        """
        if values.keys() != set(self.fields):
            raise ConversionError(
                f'values for fields {sorted(values)}, the layout has {list(self.fields)}'
            )
        parts = [np.asarray(values[field], dtype=float) for field in self.fields]
        for field, part in zip(self.fields, parts):
            if part.shape != (len(joints),):
                raise ConversionError(
                    f'{field} has shape {part.shape}, expected one value per joint {list(joints)}'
                )
        return np.concatenate([[t], *parts])

    def joints_of(self, labels: Sequence[str]) -> Tuple[str, ...]:
        """Return the joints of a message's labels, in their order.

        Raises:
            ConversionError: the labels are not this layout's (for any joints).
        """
        labels = tuple(labels)
        size = len(self.fields)
        if len(labels) < 1 + size or (len(labels) - 1) % size:
            joints: Tuple[str, ...] = ()
        else:
            count = (len(labels) - 1) // size
            joints = tuple(label.partition(':')[2] for label in labels[1 : 1 + count])
        try:
            if joints and self.labels(joints) == labels:
                return joints
        except ConversionError:
            pass
        raise ConversionError(
            f'labels {list(labels)} are not {TIME_LABEL!r} and then {list(self.fields)} '
            f'per joint (<field>:<joint>)'
        )

    def split(self, msg: Float64MultiArray) -> Tuple[float, Dict[str, np.ndarray]]:
        """Return the time and, per field, the values (n,) of one message.

        The values are in the order of the message's joints (:meth:`joints_of` its labels).

        Raises:
            ConversionError: the message is not of this layout, or its size is not its labels'.
        """
        rows = self.rows([msg])
        return float(rows.t[0]), {field: values[0] for field, values in rows.values.items()}

    def rows(self, messages: Sequence[Float64MultiArray]) -> LabelledRows:
        """Stack messages of this layout; the first one's joints decide, others are left out.

        Raises:
            ConversionError: no messages, the first is not of this layout, or a message's size
                is not its labels'.
        """
        if not messages:
            raise ConversionError('no messages to read')
        labels = labels_of(messages[0])
        joints = self.joints_of(labels)
        kept = [m.data for m in messages if labels_of(m) == labels]
        for data in kept:
            if len(data) != len(labels):
                raise ConversionError(f'a message has {len(data)} values for {len(labels)} labels')
        data = np.array(kept, dtype=float).reshape(len(kept), len(labels))
        n = len(joints)
        return LabelledRows(
            joints=joints,
            t=data[:, 0],
            values={
                field: data[:, 1 + i * n : 1 + (i + 1) * n] for i, field in enumerate(self.fields)
            },
        )


#: the controller's ``~/state``: reference q_d, q̇_d, q̈_d, error q − q_d, estimated velocity,
#: TDE estimate ŵ and torque, one per joint, at each sample time
CONTROLLER_STATE_LAYOUT = LabelledLayout(
    (
        'q_ref',
        'dq_ref',
        'ddq_ref',
        'error',
        'velocity_estimate',
        'uncertainty_estimate',
        'torque',
    )
)
#: the simulator's ``~/ground_truth``: true acceleration, disturbance and applied torque per
#: joint, at the start of each period
GROUND_TRUTH_LAYOUT = LabelledLayout(('ddq', 'tau_d', 'tau'))


@dataclass(frozen=True)
class LabelledCounters:
    """A labelled Float64MultiArray of named scalars: ``t``, then one value per name.

    Args:
        names: the scalars, in the order they are written.
    """

    names: Tuple[str, ...]

    @property
    def labels(self) -> Tuple[str, ...]:
        """The labels of a message, in the order of its values."""
        return (TIME_LABEL,) + self.names

    def message(self, t: float, values: Mapping[str, float]) -> Float64MultiArray:
        """Make the message of time ``t`` with ``values[name]`` for each of :attr:`names`.

        Raises:
            ConversionError: a name missing or unknown.
        """
        if set(values) != set(self.names):
            raise ConversionError(f'values for {sorted(values)}, the layout has {list(self.names)}')
        return labelled_array_msg(self.labels, np.array([t, *(values[n] for n in self.names)]))

    def read(self, msg: Float64MultiArray) -> Tuple[float, Dict[str, float]]:
        """Return the time and every labelled value of one message, by name.

        Raises:
            ConversionError: the message lacks some of :attr:`names`, or its size is not its
                labels'.
        """
        labels = labels_of(msg)
        if len(msg.data) != len(labels) or not labels or labels[0] != TIME_LABEL:
            raise ConversionError(f'labels {list(labels)} for {len(msg.data)} values')
        values = dict(zip(labels[1:], (float(v) for v in msg.data[1:])))
        missing = [name for name in self.names if name not in values]
        if missing:
            raise ConversionError(f'the message lacks {missing}; it has {list(values)}')
        return float(msg.data[0]), values


#: ftde_sim's driver_arm ``~/stats``: its counters since it started, at ``t`` (its clock, s).
#: Every tick is one of fresh (a command arrived since the last tick), held (the last one,
#: younger than the command timeout), timeout (zero torque: the last one is older) or idle
#: (zero torque: no command yet); a rejected command is counted by its reason; a late tick
#: came more than two periods after the one before; max_tick_interval is in s
DRIVER_STATS_LAYOUT = LabelledCounters(
    (
        'ticks',
        'fresh_command_ticks',
        'held_command_ticks',
        'timeout_ticks',
        'idle_ticks',
        'commands_accepted',
        'rejected_wrong_length',
        'rejected_non_finite',
        'rejected_over_limit',
        'late_ticks',
        'max_tick_interval',
    )
)
