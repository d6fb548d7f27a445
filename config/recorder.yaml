# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The recorder. Not set here: output (bags/ftde_<local time>).
# The comments come from the schema (docs/parameters.md); after editing a value, regenerate with
#   python -m ftde_control.parameters config recorder --values F --out F
recorder:
  ros__parameters:
    # topics to record, of any installed message type (string_array, read-only, not empty, unique,
    # no empty element)
    topics:
    - /joint_states
    - /effort_controller/commands
    - /controller/state
    - /arm_sim/ground_truth
    - /clock
    # chunk compression (string, read-only, one of zstd | lz4 | none)
    compression: zstd
    # seconds (wall clock) a chunk stays open at most, also on quiet topics: a crash loses at most
    # this much, plus a tenth of a second (double, read-only, > 0.0)
    max_chunk_duration: 0.5
