# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The recorder node's parameters (ftde_control.nodes.recorder); the format is described in
# ftde_control/parameters/schema.py. The default topics are ftde_msgs_py.topics'
# RECORDED_BY_DEFAULT (a test holds them equal). All are read once, at start-up.
recorder:
  output:
    type: string
    read_only: true
    description: the bag folder to write; not set, bags/ftde_<local time>
    validation:
      not_empty: []
  topics:
    type: string_array
    default_value:
      - /joint_states
      - /effort_controller/commands
      - /controller/state
      - /arm_sim/ground_truth
      - /clock
    read_only: true
    description: topics to record, of any installed message type
    validation:
      not_empty: []
      unique: []
      element_not_empty: []
  compression:
    type: string
    default_value: zstd
    read_only: true
    description: chunk compression
    validation:
      one_of: [[zstd, lz4, none]]
  chunk_size:
    type: int
    default_value: 1048576
    read_only: true
    description: uncompressed bytes per chunk; a crash loses at most the chunk being filled
    validation:
      gt_eq: [1024]
  max_chunk_duration:
    type: double
    default_value: 0.5
    read_only: true
    description: >-
      seconds (wall clock) a chunk stays open at most, also on quiet topics: a crash loses at
      most this much, plus a tenth of a second
    validation:
      gt: [0.0]
  max_bag_size:
    type: int
    read_only: true
    description: bytes per .mcap file before a new one is started; not set, no split
    validation:
      gt: [0]
  max_bag_duration:
    type: double
    read_only: true
    description: seconds per .mcap file before a new one is started; not set, no split
    validation:
      gt: [0.0]
