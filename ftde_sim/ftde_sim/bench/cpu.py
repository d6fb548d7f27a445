# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The CPU time another process has used (user + system, every thread), without psutil.

Linux gives every process a CPU-time clock that any process may read with ``clock_gettime``:
its id is what glibc's ``clock_getcpuclockid(pid)`` returns, ``(~pid << 3) | 2``
(``CPUCLOCK_SCHED``: the scheduler's on-CPU time of the whole thread group, in ns, the
threads that have ended included). Reading it costs about a microsecond, so a benchmark may
read it between two states of a 1 kHz loop. Where that clock cannot be read (not Linux), the
process's ``utime + stime`` from ``/proc/<pid>/stat`` stands in: the same figure in clock ticks
(10 ms here), coarse over a window of a few seconds.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Optional

#: Linux's CPU-clock type of a process's clock id that counts its scheduled time (user + sys)
_CPUCLOCK_SCHED = 2
#: 0-based positions of utime and stime among /proc/<pid>/stat's fields after the command name
_UTIME, _STIME = 11, 12


class CpuReadError(RuntimeError):
    """The CPU time of a process cannot be read (it has exited, or no source exists)."""


def process_clock_id(pid: int) -> int:
    """Return the clock id of process ``pid``'s CPU-time clock (Linux's encoding, as glibc's)."""
    return ((~pid) << 3) | _CPUCLOCK_SCHED


def stat_cpu_ticks(text: str) -> int:
    """Return ``utime + stime`` (clock ticks) from the text of a ``/proc/<pid>/stat`` file.

    The command name, field 2, is in parentheses and may hold spaces and parentheses itself:
    the fields are counted from the last ``)``.

    Raises:
        CpuReadError: the text is not such a file's.
    """
    _head, bracket, rest = text.rpartition(')')
    fields = rest.split()
    if not bracket or len(fields) <= _STIME:
        raise CpuReadError(f'not a /proc/<pid>/stat line: {text[:80]!r}')
    try:
        return int(fields[_UTIME]) + int(fields[_STIME])
    except ValueError:
        raise CpuReadError(f'not a /proc/<pid>/stat line: {text[:80]!r}') from None


class ProcessCpu:
    """Read the CPU time (s, user + system) process ``pid`` has used since it started.

    Args:
        pid: the process (a node's ``NodeProcess.proc.pid``).
        proc: where procfs is mounted (a test passes a folder of its own).
        use_clock: read the process's CPU-time clock where it can be read (else ``/proc``).

    Attributes:
        source: ``'clock'`` (ns resolution) or ``'proc_stat'`` (clock ticks).
        resolution_s: the source's resolution, s.

    Raises:
        CpuReadError: neither source can be read (the process has exited).
    """

    def __init__(self, pid: int, proc: Path = Path('/proc'), use_clock: bool = True) -> None:
        """Choose the source: the clock if it can be read now, else ``/proc/<pid>/stat``."""
        self.pid = pid
        self._stat = proc / str(pid) / 'stat'
        self._clock: Optional[int] = None
        if use_clock and hasattr(time, 'clock_gettime'):
            try:
                time.clock_gettime(process_clock_id(pid))
                self._clock = process_clock_id(pid)
            except OSError:
                pass
        if self._clock is not None:
            self.source, self.resolution_s = 'clock', 1e-9
        else:
            self.source, self.resolution_s = 'proc_stat', 1.0 / os.sysconf('SC_CLK_TCK')
        self.seconds()  # raises now if the process cannot be read at all

    def seconds(self) -> float:
        """Return the process's CPU time so far, s.

        Raises:
            CpuReadError: it has exited (or was never there).
        """
        if self._clock is not None:
            try:
                return time.clock_gettime(self._clock)
            except OSError:
                raise CpuReadError(f'process {self.pid} has exited') from None
        try:
            text = self._stat.read_text()
        except OSError:
            raise CpuReadError(f'process {self.pid} has exited ({self._stat})') from None
        return stat_cpu_ticks(text) * self.resolution_s
