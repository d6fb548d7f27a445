# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""What /diagnostics says of a runtime: its level, a message, and its counters."""

from __future__ import annotations

from typing import TYPE_CHECKING, List, Tuple

from .safe_stop import Phase

if TYPE_CHECKING:  # the runtime imports this module
    from .controller_runtime import ControllerRuntime

#: diagnostic levels (diagnostic_msgs/DiagnosticStatus)
OK, WARN, ERROR = 0, 1, 2


def diagnostic_status(runtime: ControllerRuntime) -> Tuple[int, str, List[Tuple[str, str]]]:
    """Return (level, message, key/values) for the runtime's DiagnosticStatus.

    OK while tracking or inactive, WARN while waiting for a valid joint state (with the last
    refusal), ERROR in a safe stop (with its reason); the values are the counters of the
    stages (commands, samples accepted, superseded and refused by reason, stops).
    """
    phase = runtime.phase
    intake = runtime.intake
    if phase == Phase.RUNNING:
        level, message = OK, 'tracking'
        if runtime.mixer.fading or runtime.timeline.cross_fading:
            message = 'tracking; blending in changed parameters'
    elif phase == Phase.STOPPED:
        level, message = ERROR, f'safe stop: {runtime.stop_reason}; not commanding'
    elif phase == Phase.WAITING:
        level, message = WARN, 'waiting for joint states'
        if intake.last_refusal:
            message = f'waiting for a valid joint state (last refused: {intake.last_refusal})'
    else:
        level, message = OK, 'inactive: not commanding'
        if runtime.stop_reason:
            message += f' ({runtime.stop_reason}; zero torque sent)'
    values = [
        ('state', phase.value),
        ('commands_sent', str(runtime.counts.commands_sent)),
        ('samples_accepted', str(intake.accepted)),
        ('samples_superseded', str(intake.superseded)),
        ('safe_stops', str(runtime.safe_stop.count)),
        ('last_stop', runtime.stop_reason),
    ]
    values += [(f'rejected: {reason}', str(count)) for reason, count in intake.rejected.items()]
    return level, message, values


__all__ = ['ERROR', 'OK', 'WARN', 'diagnostic_status']
