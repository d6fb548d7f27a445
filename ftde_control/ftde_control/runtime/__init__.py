# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller's message path without ROS, in stages (docs/design.md has the diagram).

- :mod:`.intake`: :class:`SampleIntake`, joint states read by name, gated, limited, counted.
- :mod:`.timeline`: :class:`ReferenceTimeline`, the reference clock, blends, trajectories.
- :mod:`.mixer`: :class:`LawMixer`, the running law and the one it fades from.
- :mod:`.limiter`: :class:`TorqueLimiter`, rate limit, start bound, effort limits.
- :mod:`.command_path`: :class:`CommandPathCheck`, whether the commands reach the arm.
- :mod:`.safe_stop`: :class:`SafeStop`, the phases and a stop's zero torque.
- :mod:`.controller_runtime`: :class:`ControllerRuntime`, which wires them.

The configure-time checks and the supervision parameters are the configuration's
(:mod:`ftde_control.config.checks`, :mod:`ftde_control.config.supervision`); they are
re-exported here for callers of the runtime.
"""

from ..config.checks import paper_arm_contraction, start_checks, urdf_arm_tde_check
from ..config.supervision import Supervision, effort_limits_of, supervision_from
from .command_path import CommandPathCheck
from .controller_runtime import ARRIVAL_SPACING, ERROR, OK, WARN, ControllerRuntime, Output
from .intake import REJECT_REASONS, AcceptedSample, SampleIntake
from .limiter import TorqueLimiter
from .mixer import LawMixer
from .safe_stop import Phase, SafeStop
from .timeline import ReferenceTimeline

__all__ = [
    'ARRIVAL_SPACING',
    'AcceptedSample',
    'CommandPathCheck',
    'ControllerRuntime',
    'ERROR',
    'LawMixer',
    'OK',
    'Output',
    'Phase',
    'REJECT_REASONS',
    'ReferenceTimeline',
    'SafeStop',
    'SampleIntake',
    'Supervision',
    'TorqueLimiter',
    'WARN',
    'effort_limits_of',
    'paper_arm_contraction',
    'start_checks',
    'supervision_from',
    'urdf_arm_tde_check',
]
