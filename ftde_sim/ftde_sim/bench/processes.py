# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The nodes a benchmark starts: child processes in sessions of their own, logs in a folder."""

from __future__ import annotations

import os
import signal
import subprocess
from pathlib import Path
from typing import Optional, Sequence

from ftde_control.processes import ends_with_parent, find_executable

#: s a node gets to exit after SIGINT before it is killed
STOP_TIMEOUT_S = 10.0
#: characters of a node's log quoted in an error
LOG_TAIL = 2000


class BenchError(RuntimeError):
    """A benchmark could not run: a node failed to start, exited early or never answered."""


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


class NodeProcess:
    """One node as a child process (own session, so a Ctrl-C reaches the bench alone).

    Args:
        package, executable: found as ``ros2 run`` finds them (:func:`find_executable`).
        domain: the ROS_DOMAIN_ID it runs on.
        log: its stdout and stderr go there.
        parameters: ``name:=value`` items, each passed as ``-p``.
    """

    def __init__(
        self, package: str, executable: str, domain: int, log: Path, parameters: Sequence[str]
    ) -> None:
        """Start the process."""
        self.name = executable
        self.log_path = log
        argv = [find_executable(package, executable), '--ros-args']
        for parameter in parameters:
            argv += ['-p', parameter]
        env = {**os.environ, 'ROS_DOMAIN_ID': str(domain), 'PYTHONUNBUFFERED': '1'}
        with open(log, 'w') as out:
            self.proc = subprocess.Popen(
                argv,
                env=env,
                stdout=out,
                stderr=subprocess.STDOUT,
                start_new_session=True,
                preexec_fn=ends_with_parent(),
            )
        self.returncode: Optional[int] = None

    def tail(self) -> str:
        """Return the end of the node's log."""
        try:
            return self.log_path.read_text(errors='replace')[-LOG_TAIL:]
        except OSError:
            return ''

    def check(self) -> None:
        """Raise :class:`BenchError` if the node has exited."""
        code = self.proc.poll()
        if code is not None:
            raise BenchError(
                f'{self.name} exited early with code {code}; its log {self.log_path}:\n'
                + self.tail()
            )

    def stop(self, timeout: float = STOP_TIMEOUT_S) -> int:
        """SIGINT, wait up to ``timeout`` s, then SIGKILL; returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.returncode = self.proc.returncode
        return self.returncode

    def __enter__(self) -> NodeProcess:
        """Return the process itself."""
        return self

    def __exit__(self, *exc_info: object) -> None:
        """Stop the process (and reap it)."""
        self.stop()
