# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Closed-loop simulation, metrics and figures; runs rebuilt from bags.

:mod:`.simulate`, :mod:`.metrics` and :mod:`.plots` (matplotlib) need no ROS, and importing
this package loads only the first two. :mod:`.bags` and :mod:`.rerun` read bags with rclpy's
serialization and the ROS message packages. The paper reproduction, which needs a simulated
arm, is ``ftde_sim.reproduce``.
"""

from .metrics import RunRecord, compute_metrics, response_time
from .simulate import simulate

__all__ = ['RunRecord', 'compute_metrics', 'response_time', 'simulate']
