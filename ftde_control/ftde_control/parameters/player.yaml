# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The player node's parameters (ftde_control.nodes.player); the format is described in
# ftde_control/parameters/schema.py. All are read once, at start-up.
player:
  bag:
    type: string
    required: true
    read_only: true
    description: the bag folder or .mcap file to play
    validation:
      not_empty: []
  rate:
    type: double
    default_value: 1.0
    read_only: true
    description: playback speed factor
    validation:
      gt: [0.0]
  start_offset:
    type: double
    default_value: 0.0
    read_only: true
    description: seconds into the bag to start at
    validation:
      gt_eq: [0.0]
  loop:
    type: bool
    default_value: false
    read_only: true
    description: start again at the end, until stopped
  topics:
    type: string_array
    read_only: true
    description: topics to play; not set, every topic of the bag
    validation:
      not_empty: []
      unique: []
      element_not_empty: []
  publish_clock:
    type: bool
    default_value: true
    read_only: true
    description: publish /clock at the recorded times, leaving out a recorded /clock
  wait_for_subscribers:
    type: int
    default_value: 0
    read_only: true
    description: before playing, wait (up to 30 s) until every topic has this many subscribers
    validation:
      gt_eq: [0]
