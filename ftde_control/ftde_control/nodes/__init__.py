# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The ROS 2 nodes of ftde_control: thin glue over ``ftde_control.core`` and ``ftde_msgs_py``."""

import signal
from typing import Callable, List

import rclpy


def init_with_stop_signals(args=None) -> Callable[[], bool]:
    """``rclpy.init`` for nodes that must finish their work on SIGINT/SIGTERM (close a bag,
    flush a replay) instead of being interrupted; returns ``stopped()``, true once signalled.
    """
    rclpy.init(args=args, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    signalled: List[int] = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda number, _frame: signalled.append(number))
    return lambda: bool(signalled)
