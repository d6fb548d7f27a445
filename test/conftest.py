# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Fixtures shared by the tests over real DDS: domains, nodes (:mod:`ftde_msgs_py.testing`, ...)."""

from ftde_control.testing import node_process
from ftde_msgs_py.testing import domain_id, ros_context, spin_until

__all__ = ['domain_id', 'node_process', 'ros_context', 'spin_until']
