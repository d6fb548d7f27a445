# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# A TEMPLATE for an arm under ros2_control with effort_controllers/JointGroupEffortController
# (config/ros2_controllers_effort.yaml is the controller_manager's side; docs/real_arm.md the
# guide). It starts inactive (autostart: false) and commands only once configured and
# activated. Topics and remaps:
#   reads  /joint_states                  sensor_msgs/JointState, joint_state_broadcaster's
#                                         (positions by joint name; effort if use_measured_effort)
#   writes /effort_controller/commands    std_msgs/Float64MultiArray, N m in `joints` order: the
#                                         ~/commands of a JointGroupEffortController named
#                                         effort_controller
# With other names, remap both (-r FROM:=TO):
#   ros2 run ftde_control controller --ros-args \
#     --params-file config/controller_ros2_control.yaml \
#     -r /joint_states:=/<namespace>/joint_states \
#     -r /effort_controller/commands:=/<controller_name>/commands
#   ftde lifecycle controller configure    # validates; refuses without effort_limits
#   ftde lifecycle controller activate     # holds the pose measured now, blended in
#   ftde lifecycle controller deactivate   # zero torque, then no more commands
# JointGroupEffortController holds the last command while it is active (no timeout,
# ros2_controllers issue #95): the hardware interface must zero the torque when commands stop.
# PLACEHOLDERS, every one to be replaced by your arm's values before use: joints (until they are
# the arm's, no joint state is accepted; `-p joints:=[...]` overrides them), effort_limits (at
# or below the hardware's), position_limits, max_joint_speed, inertia_bar (a
# full constant M-bar for a coupled arm, checked in closed loop; see docs/real_arm.md) and the
# gains ft.*, observer.*, tde.* (the paper's, for its arm at 1 kHz). use_measured_effort: true
# if the hardware's effort state interface reports the applied torque in N m. command_delay: one
# controller_manager period (update_rate 1000: 1 ms): JointGroupEffortController writes a command
# at its next cycle, and TDE must know it (docs/live_loop.md). max_torque_rate
# is not set: a rate limit below the law's own sample-to-sample torque change (tens of N m per
# period when TDE works from the last command) made the hold diverge (docs/real_arm.md).
# The gains are one value for every joint (ft.l0, ft.l1, ft.l2: lists of 1 value), so the file
# works for any number of joints once joints, effort_limits, position_limits and inertia_bar
# have that many values; `ftde setup --urdf FILE` writes such a file, complete, for one arm.
# The comments come from the schema (docs/parameters.md); after editing a value, regenerate with
#   python -m ftde_control.parameters config controller --values F --out F
controller:
  ros__parameters:
    # configure and activate at start (for a simulator); false, the node starts unconfigured and
    # waits for its lifecycle transitions (ftde lifecycle controller configure, activate) (bool,
    # read-only)
    autostart: false
    # the control law: ft_tde_ob, output feedback (positions only); ft_tde, state feedback; fidc,
    # finite-time inverse dynamics on the two-link model; tdc, classic TDE with PD (string, one of
    # ft_tde | ft_tde_ob | fidc | tdc)
    law: ft_tde_ob
    # joint names, in command order, matched by name in JointState (string_array, read-only, not
    # empty, unique, no empty element)
    joints: [PLACEHOLDER_joint1, PLACEHOLDER_joint2]
    # control rate, Hz (double, read-only, > 0.0, <= 20000.0)
    rate_hz: 1000.0
    # SCHED_FIFO priority (1-99) for every thread of the node's process, as ros2_control's
    # thread_priority (50 there) gives its update loop; 0, normal scheduling. Refused by the system
    # (no CAP_SYS_NICE, no rtprio limit), a warning and normal scheduling (int, read-only, in [0,
    # 99])
    thread_priority: 50
    # torque limit per joint, N m; not set (or inf), unlimited, and configure fails unless
    # allow_unlimited_effort (double_array, 1 or len(joints) values, each > 0.0)
    effort_limits: [20.0, 10.0]
    # let the controller run without effort_limits (a simulation); it warns at configure (bool)
    allow_unlimited_effort: false
    position_limits:
      # lowest joint position, rad; a sample below it stops the controller safely (zero torque); not
      # set, none (double_array, 1 or len(joints) values)
      lower: [-2.5, -2.0]
      # highest joint position, rad; a sample above it stops the controller safely; not set, none
      # (double_array, 1 or len(joints) values)
      upper: [2.5, 2.0]
    # rad/s; a sample whose position moved faster since the last accepted one is refused as a glitch
    # (and stops a commanding controller safely) (double, > 0.0)
    max_joint_speed: 3.0
    # s (steady clock, also under use_sim_time) without an accepted joint state before the
    # controller stops safely: zero torque, ERROR on /diagnostics (double, > 0.0)
    feedback_timeout: 0.05
    # s for which a safe stop repeats its zero torque, at the control rate; the controller resumes
    # (from a fresh sample) only after it (double, >= 0.0)
    stop_hold_time: 0.5
    # s over which the reference is blended (a quintic) from the measured pose into the configured
    # one at activation and at every resume; 0, none at activation (the paper's start: for a
    # simulation only), and a resume then blends over change_blend_time. Longer over a wide gap: a
    # blend moves at no more than half of max_joint_speed (double, >= 0.0)
    start_blend_time: 3.0
    # s over which a runtime change of the law's or the reference's parameters is blended in (torque
    # and reference cross-fade from the old to the new; the reference clock runs on). A reference's
    # fade is longer over a wide gap: it moves at no more than half of max_joint_speed (double, >
    # 0.0)
    change_blend_time: 1.0
    # TDE uses JointState.effort as the torque that acted (if the driver reports the applied effort
    # in N m), instead of the last command (bool)
    use_measured_effort: false
    # s from a joint state's stamp until the torque that answers it acts on the arm, for TDE to take
    # the torque that did act (docs/live_loop.md: FT-TDE and TDC diverge from a delay of about 0.7
    # period without it, or without use_measured_effort); a ros2_control arm, the controller outside
    # the controller_manager: one controller_manager period (the command is written at its next
    # cycle); do not pad it (1.5 times the true delay diverges); not set, at once (lockstep, a
    # simulation) (double, >= 0.0)
    command_delay: 0.001
    # M-bar of TDE, kg m^2: n values, a diagonal, or n*n, row-major; not set, the paper's two-link
    # M-bar (other joint counts must give one); fidc does not read it (double_array, len(joints) or
    # len(joints)^2 values)
    inertia_bar: [0.5, 0.0, 0.0, 0.2]
    ft:
      # exponent xi of Sig^xi (double, > 0.0, < 1.0)
      xi: 0.8
      # L0 diagonal; min(l0) >= lambda1^2/2 (double_array, 1 or len(joints) values, each > 0.0)
      l0: [1.0]
      # L1 diagonal (double_array, 1 or len(joints) values, each > 0.0)
      l1: [20.0]
      # L2 diagonal (double_array, 1 or len(joints) values, each > 0.0)
      l2: [50.0]
      # L2-gain bound gamma (double, > 0.0)
      gamma: 1.0
      # weight lambda1 of the performance output z (double, > 0.0)
      lambda1: 1.0
      # weight lambda2 of the performance output z (double, > 0.0)
      lambda2: 1.0
      # band zeta of the singularity-free derivative, eq. (20), rad (double, > 0.0)
      zeta: 0.001
      # value Delta used inside that band, eq. (20), rad (double, > 0.0)
      delta: 0.001
    observer:
      # coefficient h1 of ft_tde_ob's high-gain observer (double, > 0.0)
      h1: 1.0
      # coefficient h2 of ft_tde_ob's high-gain observer (double, > 0.0)
      h2: 1.0
      # time constant epsilon of ft_tde_ob's high-gain observer, s (double, > 0.0)
      epsilon: 0.001
    tde:
      # time constant T_w of the TDE low-pass, s; not set, the law's default (4 ms for ft_tde_ob,
      # which needs one to be stable; else 0, no filter) (double, >= 0.0)
      filter_time_constant: 0.004
    reference:
      # the reference: hold, the pose measured at activation; sine; multisine; or topic, the
      # trajectory_msgs/JointTrajectory messages on ~/reference (holding the pose until one comes)
      # (string, one of sine | hold | multisine | topic)
      type: hold
