# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Realtime scheduling for a node's process: SCHED_FIFO for every one of its threads.

A control loop beside other work on the same cores is late whenever the kernel gives them its
core: beside four CPU-bound processes and a loop of demos, the realtime-arm tests failed on
tracking with normal scheduling and passed with the whole test run at SCHED_FIFO 50 (``chrt``).
ros2_control's ``controller_manager`` asks for the same for its update loop (its
``thread_priority``, 50 by default; a warning if refused).

A Python node's loop is its executor's thread, and what it waits for comes through its DDS
middleware's threads (the receive threads hand each message over), so every thread of the
process gets the priority: those that exist (``/proc/self/task``) and, since a thread inherits
its creator's policy, those made later. Pure Python (no rclpy); Linux only.
"""

from __future__ import annotations

import os
from pathlib import Path

from .core.errors import FtdeError

#: the highest SCHED_FIFO priority Linux gives (``sched_get_priority_max``)
MAX_PRIORITY = 99
#: the priority a realtime loop asks for here: ros2_control's ``thread_priority`` default
LOOP_PRIORITY = 50


class RealtimeError(FtdeError, OSError):
    """The system refused realtime scheduling (no CAP_SYS_NICE, no rtprio limit, not Linux)."""


def set_fifo_priority(priority: int) -> int:
    """Give every thread of this process SCHED_FIFO at ``priority``.

    Args:
        priority: 1 to :data:`MAX_PRIORITY`.

    Returns:
        How many threads were changed.

    Raises:
        ValueError: ``priority`` is out of range.
        RealtimeError: the system refused it; the threads changed before the refusal are put
            back to normal scheduling, so that the process is not left half realtime.
    """
    if not 1 <= priority <= MAX_PRIORITY:
        raise ValueError(f'SCHED_FIFO priority must be 1 to {MAX_PRIORITY}, not {priority}')
    if not hasattr(os, 'sched_setscheduler'):
        raise RealtimeError('realtime scheduling needs Linux (os.sched_setscheduler)')
    changed: list[int] = []
    for tid in sorted(int(entry.name) for entry in Path('/proc/self/task').iterdir()):
        try:
            os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))
        except ProcessLookupError:
            continue  # the thread ended meanwhile
        except OSError as error:
            for done in changed:
                try:
                    os.sched_setscheduler(done, os.SCHED_OTHER, os.sched_param(0))
                except OSError:
                    pass  # ended meanwhile; a thread back at normal priority harms nothing
            raise RealtimeError(
                f'SCHED_FIFO priority {priority} refused: {error.strerror} (it needs '
                'CAP_SYS_NICE or an rtprio limit, e.g. in /etc/security/limits.conf)'
            ) from error
        changed.append(tid)
    return len(changed)
