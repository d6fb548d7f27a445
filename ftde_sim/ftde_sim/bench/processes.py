# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The nodes a benchmark starts: :class:`ftde_control.processes.NodeProcess`, logs in a folder."""

from __future__ import annotations

import signal

from ftde_control import processes
from ftde_control.processes import LOG_TAIL, STOP_TIMEOUT_S, NodeExited

__all__ = [
    'LOG_TAIL',
    'STOP_TIMEOUT_S',
    'BenchError',
    'BenchInterrupted',
    'NodeProcess',
]


class BenchError(NodeExited):
    """A benchmark could not run: a node failed to start, exited early or never answered."""


class NodeProcess(processes.NodeProcess):
    """A benchmark's node: a :class:`ftde_control.processes.NodeProcess` raising BenchError."""

    exited_error = BenchError


class BenchInterrupted(Exception):
    """SIGINT or SIGTERM stopped the benchmark; raised where it ran, so its nodes are stopped.

    Args:
        signum: the signal's number.
    """

    def __init__(self, signum: int) -> None:
        """Record the signal; :attr:`exit_code` is the shell's convention, 128 + its number."""
        self.signum = signum
        self.exit_code = 128 + signum
        super().__init__(f'stopped by {signal.Signals(signum).name}; its nodes were stopped')
