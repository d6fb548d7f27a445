# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
recorder:
  ros__parameters:
    output: ''                  # empty: bags/ftde_<local time>
    topics: [/joint_states, /effort_controller/commands, /controller/state, /arm_sim/ground_truth, /clock]
    compression: zstd           # zstd | lz4 | none
