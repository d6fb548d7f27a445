# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The simulated arm: PyBullet Table 1 arm in lockstep with the paper's disturbance, horizontal (no
# gravity, as the paper simulates it). Not set here: urdf (the shipped Table 1 arm) and duration
# (run until stopped).
# The comments come from the schema (docs/parameters.md); after editing a value, regenerate with
#   python -m ftde_control.parameters config ftde_sim/ftde_sim/parameters/arm_sim.yaml \
#     --values F --out F
arm_sim:
  ros__parameters:
    # the simulator, pybullet (any URDF) or analytic (the paper's eq. (23) plant) (string,
    # read-only, one of pybullet | analytic)
    backend: pybullet
    # lockstep, one period per torque command, or realtime, one per wall-clock tick (string,
    # read-only, one of lockstep | realtime)
    mode: lockstep
    # joint names, in command order (string_array, read-only, not empty, unique, no empty element)
    joints: [joint1, joint2]
    # simulation rate, Hz; the period is 1/rate_hz (double, read-only, > 0.0)
    rate_hz: 1000.0
    # q(0), rad (double_array, read-only, len(joints) values)
    initial_positions: [0.2, 0.2]
    # gravitational acceleration (x, y, z) in the URDF's root frame, m/s^2; not set, (0, 0, -9.81)
    # for a urdf given, none for the paper's arm (urdf not set, or analytic), which is horizontal:
    # it moves in the x-y plane about z axes, so (0, -9.81, 0) hangs it vertically and z exerts no
    # torque (analytic refuses x and +y components) (double_array, read-only, 3 values)
    gravity: [0.0, 0.0, 0.0]
    # apply the paper's disturbance tau_d = 0.5 dq^2 + 0.2 q + 0.1 (bool, read-only)
    disturbance: true
    # s without a command before realtime mode applies zero torque; lockstep mode re-publishes the
    # state at this period until commands come (double, read-only, > 0.0)
    command_timeout: 0.05
