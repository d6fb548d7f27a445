# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""What ``arm_sim`` prints on stdout for whoever runs it (``ftde demo``), in one place.

Kept apart from the node so that a runner reads it without importing PyBullet or numba.
"""

#: a simulation with a ``duration`` prints ``progress <t>/<duration> s`` every 0.5 s simulated
PROGRESS = 'progress'
#: then, once it has ended and before it waits for its readers, ``simulation finished at t = ...``
FINISHED = 'simulation finished'
#: seconds a finished simulation waits for reliable subscribers (a recorder that fell behind)
#: to acknowledge what it published, before it exits and its unsent history is gone
ACK_TIMEOUT_S = 10.0


def progress_line(t: float, duration: float) -> str:
    """Return the progress line at simulated time ``t`` of ``duration`` (s)."""
    return f'{PROGRESS} {t:.2f}/{duration:g} s'


def finished_line(t: float) -> str:
    """Return the line that says the simulation ended at simulated time ``t`` (s)."""
    return f'{FINISHED} at t = {t:.3f} s'
