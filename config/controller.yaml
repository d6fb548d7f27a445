# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The controller node on the paper's arm (the analytic eq. (23) plant): the paper's Section 4
# parameters, which are also the node's defaults. Use with
#   ros2 run ftde_control controller --ros-args --params-file config/controller.yaml
# and remap /joint_states and /effort_controller/commands for a real arm.
controller:
  ros__parameters:
    law: ft_tde_ob              # ft_tde_ob (positions only) | ft_tde | fidc | tdc
    joints: [joint1, joint2]
    rate_hz: 1000.0
    effort_limits: [0.0]        # N m per joint; 0: unlimited
    feedback_timeout: 0.1       # s
    inertia_bar: [7.5, 6.5]     # M-bar diagonal, kg m^2; (A5) margin 0.361 on this arm
    ft:
      xi: 0.8
      l0: [1.0, 1.0]
      l1: [20.0, 20.0]
      l2: [50.0, 50.0]
      gamma: 1.0
      lambda1: 1.0
      lambda2: 1.0
    observer:
      h1: 1.0
      h2: 1.0
      epsilon: 0.001
    tde:
      filter_time_constant: -1.0  # -1: law default (4 ms for ft_tde_ob, needed for stability)
    reference:
      type: sine                # sine | hold | multisine | topic
      amplitude: [1.0, 1.0]
      frequency_hz: [1.0, 1.0]
