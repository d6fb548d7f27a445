# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Fixtures shared by ftde_msgs_py's DDS tests: a claimed domain and a ROS context on it."""

from ftde_msgs_py.testing import domain_id, ros_context

__all__ = ['domain_id', 'ros_context']
