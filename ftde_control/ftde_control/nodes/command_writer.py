# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller's command writer: torques out as serialized bytes, and a writer's renewal.

A plain publisher, not a lifecycle one: the zero torque of a stop goes out in any state. The
command's layout is fixed, so each torque is packed after its layout's bytes
(:class:`~ftde_msgs_py.serialized.Float64ArraySerializer`) instead of a message converted and
serialized field by field. When the runtime asks (a start of which the arm applied no command,
:meth:`~ftde_control.runtime.ControllerRuntime.take_command_writer_renewal`), the commands go
out on a new DDS writer; the old one sends the stop's zeros too and is destroyed once the
stop's hold is over and its readers have all of it (or :data:`ACK_TIMEOUT` after the renewal:
a killed arm's reader never acknowledges).
"""

from __future__ import annotations

import copy
import math
import time
from typing import Optional, Sequence

import numpy as np
from rclpy.duration import Duration
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos_overriding_options import QoSOverridingOptions
from std_msgs.msg import Float64MultiArray

from ftde_msgs_py import topics
from ftde_msgs_py.conversions import torque_msg
from ftde_msgs_py.qos import COMMAND_QOS
from ftde_msgs_py.serialized import Float64ArraySerializer

#: s that shutdown waits at most for the subscribers of ``~/state`` and of the commands to
#: acknowledge the last ones (a dead reader, a killed arm, never does), and after which a
#: retired writer goes whatever its readers have. Longer than Fast DDS's heartbeat period
#: (3 s), at which a reliable writer learns what a reader missed and sends it again: a reader
#: SIGSTOPped for 1 s got every sample, 1050 of them up to 2.7 s late. When the commands had
#: 0.5 s, a demo whose recorder was stopped for 1 s recorded 639 of 3000.
ACK_TIMEOUT = 4.0


class CommandWriter:
    """Publish the controller's torques on the command topic (one writer, two in a renewal).

    Args:
        node: the node the writers belong to.
        n: joints: values per command.
    """

    def __init__(self, node: Node, n: int) -> None:
        self._node = node
        self._serializer = Float64ArraySerializer(torque_msg(np.zeros(n)).layout, n)
        #: the writer the commands go out on
        self.publisher: Publisher = self._create()
        #: a writer replaced by a new one (and when), kept for the stop's zeros
        self.retired: Optional[Publisher] = None
        self._retired_at = -math.inf

    def _create(self) -> Publisher:
        # a driver's QoS may differ from ours: qos_overrides.<topic>.<publisher|subscription>.*
        # parameters (reliability, depth, ...) adapt the feedback and command endpoints; rclpy
        # writes them into the profile it is given, hence a copy
        return self._node.create_publisher(
            Float64MultiArray,
            topics.EFFORT_COMMANDS,
            copy.copy(COMMAND_QOS),
            qos_overriding_options=QoSOverridingOptions.with_default_policies(),
        )

    def publish(self, torque: Sequence[float], stop: bool) -> None:
        """Publish one command, n N·m; a stop's zeros go out on a retired writer too."""
        command = self._serializer.serialize(torque)
        self.publisher.publish(command)
        if stop and self.retired is not None:
            self.retired.publish(command)  # it may reach the arm after all

    def renew(self) -> None:
        """Publish the commands on a new writer; the old one sends the stop's zeros too."""
        log = self._node.get_logger()
        try:
            new = self._create()
        except _rclpy.RCLError as error:  # the stop goes on, on the old writer
            log.error(f'no new command writer: {error}; the old one stays')
            return
        self.release_retired(holding=False, force=True)
        self.retired, self._retired_at = self.publisher, time.monotonic()
        self.publisher = new
        log.warn(
            f'the arm applied no command of this start: {topics.EFFORT_COMMANDS} now goes out '
            'on a new DDS writer, in case the old one, though matched with the arm, delivers '
            'nothing to it (seen after an arm was restarted); the zero torque goes out on both'
        )

    def release_retired(self, holding: bool, force: bool = False) -> None:
        """Destroy a replaced writer once the hold is over and its readers have it all.

        Args:
            holding: a stop's zeros are still being repeated.
            force: destroy it now.
        """
        retired = self.retired
        if retired is None:
            return
        if not force:
            if holding:
                return
            acked = retired.wait_for_all_acked(Duration(seconds=0))
            if not acked and time.monotonic() - self._retired_at < ACK_TIMEOUT:
                return
        self.retired = None
        self._node.destroy_publisher(retired)


__all__ = ['ACK_TIMEOUT', 'CommandWriter']
