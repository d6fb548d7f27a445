# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The ROS 2 nodes of ftde_control: thin glue over ``ftde_control.core`` and ``ftde_msgs_py``."""

import signal
from typing import Callable, List, Optional, Sequence

import rclpy
from rclpy.node import Node

from ..parameters import Schema, render_help
from ..realtime import RealtimeError, set_fifo_priority


def init_with_stop_signals(args=None) -> Callable[[], bool]:
    """Initialise rclpy for a node that finishes its work on SIGINT/SIGTERM.

    Such a node (closing a bag, flushing a replay) must not be interrupted mid-write; returns
    ``stopped()``, true once a signal arrived.
    """
    rclpy.init(args=args, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    signalled: List[int] = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda number, _frame: signalled.append(number))
    return lambda: bool(signalled)


def wants_help(argv: Sequence[str]) -> bool:
    """Whether a node's own arguments (those before ``--ros-args``) ask for its usage."""
    own = list(argv[1:])
    if '--ros-args' in own:
        own = own[: own.index('--ros-args')]
    return '-h' in own or '--help' in own


def node_usage(synopsis: str, schema: Optional[Schema], examples: Sequence[str]) -> str:
    """Return a node's ``--help`` text: ``synopsis``, its parameters, then ``examples``.

    Args:
        synopsis: the ``usage:`` line and what the node does (its topics, exit codes).
        schema: the node's parameter schema, listed with types, defaults and constraints
            (:func:`ftde_control.parameters.render_help`); ``None`` for a node without one,
            whose synopsis then describes its parameters.
        examples: command lines, one each, listed under ``examples:``.

    A node's ``main`` prints it and returns 0 when :func:`wants_help`, before ``rclpy.init``:
    no node is created and nothing is written.
    """
    parts = [synopsis.rstrip('\n') + '\n']
    if schema is not None:
        parts.append(render_help(schema))
    parts.append('\n'.join(['examples:'] + [f'  {example}' for example in examples]) + '\n')
    return '\n'.join(parts)


def apply_thread_priority(node: Node) -> None:
    """Give the node's process its ``thread_priority`` parameter (0: normal scheduling).

    A refusal is logged as a warning and the node runs on at normal priority, as ros2_control's
    controller_manager does (see :mod:`ftde_control.realtime`).
    """
    priority = node.get_parameter('thread_priority').value
    if not priority:
        return
    try:
        threads = set_fifo_priority(priority)
    except RealtimeError as error:
        node.get_logger().warning(f'{error}; running at normal priority')
        return
    node.get_logger().info(f'SCHED_FIFO priority {priority}: {threads} threads')
