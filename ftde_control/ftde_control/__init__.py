# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""ftde_control: robust finite-time TDE control for robot arms (Zhang & Zhang 2020).

``ftde_control.core`` is the pure numpy library; ``ftde_control.analysis`` holds the
closed-loop simulation, metrics, plots and bag analysis; the ROS nodes are thin glue over
both. The simulated arms, the paper reproduction and the demo are in ``ftde_sim``.
"""

from .core import make_controller

__all__ = ['make_controller']
