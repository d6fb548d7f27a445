# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Closed-loop simulation, metrics, figures and the paper reproduction (no ROS needed)."""

from .metrics import RunRecord, compute_metrics, response_time
from .simulate import simulate

__all__ = ['RunRecord', 'compute_metrics', 'response_time', 'simulate']
