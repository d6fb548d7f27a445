# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# Controller parameters of the paper's Section 4, per law, as `ftde reproduce --params` reads
# them (these are also the library's defaults). Copy and edit to study other gains; any key that
# make_controller() takes for that law is accepted, and anything else is an error. Not a ROS
# parameter file: the keys are the library's keyword names (tde_filter_time_constant, not the
# controller node's tde.filter_time_constant), and ftde_sim/test/test_reproduce_cli.py holds
# the values to the library's defaults.
ft_tde:
  xi: 0.8
  l0: [1.0, 1.0]
  l1: [20.0, 20.0]
  l2: [50.0, 50.0]
  gamma: 1.0
  lambda1: 1.0
  lambda2: 1.0
  inertia_bar: [7.5, 6.5]        # M̄, kg·m² (diagonal); (A5) margin 0.361 on the Table 1 arm
ft_tde_ob:
  xi: 0.8
  l0: [1.0, 1.0]
  l1: [20.0, 20.0]
  l2: [50.0, 50.0]
  gamma: 1.0
  lambda1: 1.0
  lambda2: 1.0
  inertia_bar: [7.5, 6.5]
  h1: 1.0
  h2: 1.0
  epsilon: 0.001
  tde_filter_time_constant: 0.004   # s; needed for a stable observer/TDE loop (core/observer.py)
fidc:
  kp: 100.0
  kd: 50.0
  beta1: 0.7
