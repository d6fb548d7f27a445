# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""A subscription that no executor serves: :class:`PolledSubscription`, read when its node wants.

A subscription made with ``Node.create_subscription`` costs its process a callback per message:
the executor takes each message and calls Python for it, in the same queue as the node's
timers. A loop that wants only the newest message at its own tick (a driver's command input)
is then at the mercy of the traffic: 20 000 commands a second into ``arm_sim`` left its 1 kHz
state timer waiting behind them (406 states a second, gaps of 0.12 s). A KEEP_LAST(1) reader
read here at the tick costs nothing per message in Python: DDS overwrites the older sample in
its own threads, and the loop takes the newest, once.

The subscription is the node's own (remapped as the node's others, shown by ``ros2 node
info``); it is made with rclpy's implementation object, as ``Node.create_subscription`` makes
it, but not registered with the node, so that no executor sees it.
"""

from __future__ import annotations

from typing import Any, Optional, Tuple

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.type_support import check_is_valid_msg_type

__all__ = ['PolledSubscription']


class PolledSubscription:
    """A raw subscription of ``node`` to ``topic`` that is read with :meth:`take_newest`.

    Args:
        node: the node it belongs to; destroy it (:meth:`destroy`) before the node.
        msg_type: the message class, e.g. ``std_msgs.msg.Float64MultiArray``.
        topic: the topic name as given (the node's remapping rules apply).
        qos: its QoS; KEEP_LAST(1) keeps only the newest sample between two reads.
    """

    def __init__(self, node: Node, msg_type: Any, topic: str, qos: QoSProfile) -> None:
        """Create the subscription on ``node``'s handle."""
        check_is_valid_msg_type(msg_type)  # imports its type support
        self.msg_type = msg_type
        with node.handle:
            self._handle = _rclpy.Subscription(
                node.handle, msg_type, topic, qos.get_c_qos_profile()
            )
        #: the name the subscription really has (after remapping)
        self.topic_name: str = self._handle.get_topic_name()
        #: samples published between two returned by :meth:`take_newest` that it never
        #: returned (overwritten in DDS's history, or drained with a newer one), counted from
        #: the writer's publication sequence numbers (one writer: a new one's restart at 1 is
        #: not counted)
        self.superseded = 0
        self._last_sequence: Optional[int] = None

    def take_newest(self) -> Optional[Tuple[bytes, int]]:
        """Take every sample DDS holds and return the newest, or ``None`` if there is none.

        Returns:
            (its CDR bytes, when it was received: system time, ns; 0 if DDS did not say).
        """
        newest = None
        with self._handle:
            while True:
                taken = self._handle.take_message(self.msg_type, True)
                if taken is None:
                    break
                newest = taken
        if newest is None:
            return None
        data, info = newest
        sequence = info.get('publication_sequence_number')
        if isinstance(sequence, int):
            last = self._last_sequence
            if last is not None and sequence > last:
                self.superseded += sequence - last - 1
            self._last_sequence = sequence
        return data, int(info.get('received_timestamp', 0))

    def destroy(self) -> None:
        """Destroy the subscription (before its node)."""
        self._handle.destroy_when_not_in_use()
