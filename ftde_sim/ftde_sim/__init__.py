# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""ftde_sim: simulated arms for ftde. ``plants`` is pure Python; the node is thin ROS glue."""
