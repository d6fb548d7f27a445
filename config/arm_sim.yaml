# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The simulated arm: PyBullet Table 1 arm in lockstep with the paper's disturbance.
arm_sim:
  ros__parameters:
    backend: pybullet           # pybullet | analytic
    mode: lockstep              # lockstep | realtime
    urdf: ''                    # empty: the shipped Table 1 arm
    joints: [joint1, joint2]
    rate_hz: 1000.0
    initial_positions: [0.2, 0.2]
    gravity: 0.0
    disturbance: true
    command_timeout: 0.05
    duration: 0.0               # 0: run until stopped
