# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The controller node on the PyBullet Table 1 arm. Its M(q) differs from eq. (23) (link 2's
# inertia also enters m11 and m12), and the analytic arm's M-bar violates (A5) on it
# (||I - M^-1 M-bar|| = 2.2); this full M-bar gives 0.27 over the workspace.
controller:
  ros__parameters:
    law: ft_tde_ob
    joints: [joint1, joint2]
    rate_hz: 1000.0
    inertia_bar: [12.0, 5.5, 5.5, 5.5]   # row-major 2x2, kg m^2
    reference:
      type: sine
      amplitude: [1.0, 1.0]
      frequency_hz: [1.0, 1.0]
