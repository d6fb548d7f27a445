# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""PolledSubscription over real DDS: the newest sample at each read, the others counted."""

import time

import rclpy.node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from ftde_msgs_py.conversions import header_stamp_of_serialized, seconds_to_time
from ftde_msgs_py.polled import PolledSubscription

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE)


def _publish(publisher, first, count):
    for k in range(first, first + count):
        msg = JointState()
        msg.header.stamp = seconds_to_time(1.0 + k)
        publisher.publish(msg)


def test_take_newest_returns_the_newest_and_counts_the_ones_it_never_returned(ros_context):
    node = rclpy.node.Node('polled_test', context=ros_context)
    publisher = node.create_publisher(JointState, '/polled_test', QOS)
    polled = PolledSubscription(node, JointState, '/polled_test', QOS)
    try:
        deadline = time.monotonic() + 10.0
        while publisher.get_subscription_count() < 1:
            assert time.monotonic() < deadline, 'the polled reader never matched'
            time.sleep(0.01)
        assert polled.take_newest() is None  # nothing published yet
        _publish(publisher, 0, 1)

        def newest():
            end = time.monotonic() + 5.0
            while (taken := polled.take_newest()) is None:
                assert time.monotonic() < end, 'nothing came'
                time.sleep(0.005)
            return taken

        data, received_ns = newest()
        assert header_stamp_of_serialized(data) == 1.0 and received_ns > 0
        assert polled.superseded == 0
        _publish(publisher, 1, 20)  # depth 1: DDS keeps the newest
        time.sleep(0.2)
        data, _ = newest()
        assert header_stamp_of_serialized(data) == 21.0
        assert polled.superseded == 19  # the 19 between the two it returned
    finally:
        polled.destroy()
        node.destroy_node()
