# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The controller node's parameters (ftde_control.nodes.controller); the format is described in
# ftde_control/parameters/schema.py. ftde_control.config builds the law from them; the library
# (ftde_control.core) checks what a schema cannot, such as min(ft.l0) >= ft.lambda1^2/2.
controller:
  autostart:
    type: bool
    default_value: true
    read_only: true
    description: >-
      configure and activate at start (for a simulator); false, the node starts unconfigured
      and waits for its lifecycle transitions (ftde lifecycle controller configure, activate)
  law:
    type: string
    default_value: ft_tde_ob
    description: >-
      the control law: ft_tde_ob, output feedback (positions only); ft_tde, state feedback;
      fidc, finite-time inverse dynamics on the two-link model; tdc, classic TDE with PD
    validation:
      one_of: [[ft_tde, ft_tde_ob, fidc, tdc]]
  joints:
    type: string_array
    default_value: [joint1, joint2]
    read_only: true
    description: joint names, in command order, matched by name in JointState
    validation:
      not_empty: []
      unique: []
      element_not_empty: []
  rate_hz:
    type: double
    default_value: 1000.0
    read_only: true
    description: control rate, Hz
    validation:
      gt: [0.0]
      lt_eq: [20000.0]
  thread_priority:
    type: int
    default_value: 0
    read_only: true
    description: >-
      SCHED_FIFO priority (1-99) for every thread of the node's process, as ros2_control's
      thread_priority (50 there) gives its update loop; 0, normal scheduling. Refused by the
      system (no CAP_SYS_NICE, no rtprio limit), a warning and normal scheduling
    validation:
      bounds: [0, 99]
  state_decimation:
    type: int
    default_value: 10
    description: >-
      ~/state (reference, error, estimates and torque, 1 + 7 n values) carries every k-th
      command's state; 1, every command, as a bag for offline analysis needs (ftde analyze).
      Publishing it at every command of a 1 kHz loop costs about as much as the law itself
    validation:
      bounds: [1, 1000000]
  effort_limits:
    type: double_array
    description: >-
      torque limit per joint, N m; not set (or inf), unlimited, and configure fails unless
      allow_unlimited_effort
    validation:
      per_joint: [joints]
      gt: [0.0]
  allow_unlimited_effort:
    type: bool
    default_value: false
    description: >-
      let the controller run without effort_limits (a simulation); it warns at configure
  max_torque_rate:
    type: double_array
    description: >-
      limit of the torque's rate of change per joint, N m/s; not set, none
    validation:
      per_joint: [joints]
      gt: [0.0]
  position_limits:
    lower:
      type: double_array
      description: >-
        lowest joint position, rad; a sample below it stops the controller safely (zero
        torque); not set, none
      validation:
        per_joint: [joints]
    upper:
      type: double_array
      description: >-
        highest joint position, rad; a sample above it stops the controller safely; not set,
        none
      validation:
        per_joint: [joints]
  max_joint_speed:
    type: double
    default_value: 100.0
    description: >-
      rad/s; a sample whose position moved faster since the last accepted one is refused as a
      glitch (and stops a commanding controller safely)
    validation:
      gt: [0.0]
  feedback_timeout:
    type: double
    default_value: 0.1
    description: >-
      s (steady clock, also under use_sim_time) without an accepted joint state before the
      controller stops safely: zero torque, ERROR on /diagnostics
    validation:
      gt: [0.0]
  stop_hold_time:
    type: double
    default_value: 0.5
    description: >-
      s for which a safe stop repeats its zero torque, at the control rate; the controller
      resumes (from a fresh sample) only after it
    validation:
      gt_eq: [0.0]
  start_blend_time:
    type: double
    default_value: 2.0
    description: >-
      s over which the reference is blended (a quintic) from the measured pose into the
      configured one at activation and at every resume; 0, none at activation (the paper's
      start: for a simulation only), and a resume then blends over change_blend_time. Longer
      over a wide gap: a blend moves at no more than half of max_joint_speed
    validation:
      gt_eq: [0.0]
  change_blend_time:
    type: double
    default_value: 0.5
    description: >-
      s over which a runtime change of the law's or the reference's parameters is blended in
      (torque and reference cross-fade from the old to the new; the reference clock runs on).
      A reference's fade is longer over a wide gap: it moves at no more than half of
      max_joint_speed
    validation:
      gt: [0.0]
  effort_mismatch_timeout:
    type: double
    default_value: 0.05
    description: >-
      s; with use_measured_effort and effort limits, a controller whose arm reports for this
      long (and at least 5 samples) an effort that matches no torque sent in the last as many
      seconds stops safely: the commands do not reach the arm (its effort controller not
      active, a command path down), and its torque would otherwise rise to the limits, which
      the arm would get at once when the path comes back; after each start the torque stays
      within twice effort_mismatch_tolerance until the arm reports an effort that shows a
      command applied (beyond the tolerance and matching a torque sent); the stop of a start
      of which the arm applied no command also puts the command topic on a new DDS writer
      (at the 1st, 4th, 16th, ... such start in a row; the stop's zeros go out on both);
      0, no such check
    validation:
      gt_eq: [0.0]
  effort_mismatch_tolerance:
    type: double
    default_value: 0.05
    description: >-
      how far a reported effort may be from a torque sent and still match it, as a fraction of
      each joint's effort limit (for effort_mismatch_timeout)
    validation:
      gt: [0.0]
  nominal_model:
    type: string
    description: >-
      the arm's rigid-body model, if known: paper_two_link, the paper's Table 1 arm (its model
      checks condition (A5) of M-bar at configure, a warning); urdf, the model of the file
      urdf, its joints matched to joints by name; not set, none. fidc needs one (on 2 joints
      it defaults to paper_two_link), and so does tde.inertia model
    validation:
      one_of: [[paper_two_link, urdf]]
  urdf:
    type: string
    read_only: true
    description: the arm's URDF file, for nominal_model urdf; not set, none
    validation:
      not_empty: []
  nominal_gravity:
    type: double_array
    default_value: [0.0, 0.0, -9.81]
    read_only: true
    description: >-
      gravity in the URDF's root frame, m/s^2, for nominal_model urdf (fidc's G(q))
    validation:
      fixed_size: [3]
  use_measured_effort:
    type: bool
    default_value: false
    description: >-
      TDE uses JointState.effort as the torque that acted (if the driver reports the applied
      effort in N m), instead of the last command
  command_delay:
    type: double
    description: >-
      s from a joint state's stamp until the torque that answers it acts on the arm, for TDE to
      take the torque that did act (docs/live_loop.md: FT-TDE and TDC diverge from a delay of
      about 0.7 period without it, or without use_measured_effort); a ros2_control arm, the
      controller outside the controller_manager: one controller_manager period (the command
      is written at its next cycle); do not pad it (1.5 times the true delay diverges); not
      set, at once (lockstep, a simulation)
    validation:
      gt_eq: [0.0]
  inertia_bar:
    type: double_array
    description: >-
      M-bar of TDE, kg m^2: n values, a diagonal, or n*n, row-major; not set, the paper's
      two-link M-bar (other joint counts must give one); fidc does not read it
    validation:
      per_joint_matrix: [joints]
  ft:
    xi:
      type: double
      default_value: 0.8
      description: exponent xi of Sig^xi
      validation:
        gt: [0.0]
        lt: [1.0]
    l0:
      type: double_array
      default_value: [1.0]
      description: L0 diagonal; min(l0) >= lambda1^2/2
      validation:
        per_joint: [joints]
        gt: [0.0]
    l1:
      type: double_array
      default_value: [20.0]
      description: L1 diagonal
      validation:
        per_joint: [joints]
        gt: [0.0]
    l2:
      type: double_array
      default_value: [50.0]
      description: L2 diagonal
      validation:
        per_joint: [joints]
        gt: [0.0]
    gamma:
      type: double
      default_value: 1.0
      description: L2-gain bound gamma
      validation:
        gt: [0.0]
    lambda1:
      type: double
      default_value: 1.0
      description: weight lambda1 of the performance output z
      validation:
        gt: [0.0]
    lambda2:
      type: double
      default_value: 1.0
      description: weight lambda2 of the performance output z
      validation:
        gt: [0.0]
    zeta:
      type: double
      default_value: 0.001
      description: band zeta of the singularity-free derivative, eq. (20), rad
      validation:
        gt: [0.0]
    delta:
      type: double
      default_value: 0.001
      description: value Delta used inside that band, eq. (20), rad
      validation:
        gt: [0.0]
  observer:
    h1:
      type: double
      default_value: 1.0
      description: coefficient h1 of ft_tde_ob's high-gain observer
      validation:
        gt: [0.0]
    h2:
      type: double
      default_value: 1.0
      description: coefficient h2 of ft_tde_ob's high-gain observer
      validation:
        gt: [0.0]
    epsilon:
      type: double
      default_value: 0.001
      description: time constant epsilon of ft_tde_ob's high-gain observer, s
      validation:
        gt: [0.0]
  tde:
    filter_time_constant:
      type: double
      description: >-
        time constant T_w of the TDE low-pass, s; not set, the law's default (4 ms for
        ft_tde_ob, which needs one to be stable; else 0, no filter)
      validation:
        gt_eq: [0.0]
    inertia:
      type: string
      default_value: constant
      description: >-
        M-bar of TDE: constant, inertia_bar (the paper's); model, M-bar(q) = tde.inertia_scale
        M(q) of the nominal_model at each sample, so that (A5) holds wherever the model is
        exact (an extension beyond the paper; docs/design.md); inertia_bar must not be set then
      validation:
        one_of: [[constant, model]]
    inertia_scale:
      type: double
      default_value: 1.0
      description: s of tde.inertia model's M-bar(q) = s M(q); 0 < s < 2 keeps (A5) on an exact model
      validation:
        gt: [0.0]
        lt: [2.0]
  fidc:
    kp:
      type: double_array
      default_value: [100.0]
      description: FIDC gain k_p per joint
      validation:
        per_joint: [joints]
        gt: [0.0]
    kd:
      type: double_array
      default_value: [50.0]
      description: FIDC gain k_d per joint
      validation:
        per_joint: [joints]
        gt: [0.0]
    beta1:
      type: double
      default_value: 0.7
      description: FIDC exponent beta1 of the position term
      validation:
        gt: [0.0]
        lt: [1.0]
    beta2:
      type: double
      description: FIDC exponent beta2 of the velocity term; not set, 2 beta1/(beta1 + 1)
      validation:
        gt: [0.0]
        lt: [1.0]
  tdc:
    kp:
      type: double_array
      default_value: [100.0]
      description: TDC gain k_p per joint
      validation:
        per_joint: [joints]
        gt: [0.0]
    kd:
      type: double_array
      default_value: [20.0]
      description: TDC gain k_d per joint
      validation:
        per_joint: [joints]
        gt: [0.0]
  action:
    allow_partial_joints_goal:
      type: bool
      default_value: false
      description: >-
        ~/follow_joint_trajectory (reference.type topic) takes goals that name only some of
        the joints; the others hold where the reference is (JTC's allow_partial_joints_goal)
    allow_nonzero_velocity_at_trajectory_end:
      type: bool
      default_value: false
      description: >-
        take goals whose last point has a velocity; false, they are rejected (as JTC's
        parameter of the same name)
    monitor_rate:
      type: double
      default_value: 20.0
      read_only: true
      description: >-
        Hz at which ~/follow_joint_trajectory publishes feedback (desired, actual, error) and
        delivers a goal's result, on the steady clock (JTC's action_monitor_rate)
      validation:
        gt_eq: [0.1]
        lt_eq: [1000.0]
  constraints:
    trajectory:
      type: double_array
      description: >-
        path tolerance per joint, rad: a goal of ~/follow_joint_trajectory whose error
        |q_ref - q| exceeds it before its last point aborts (PATH_TOLERANCE_VIOLATED) and the
        arm holds where it is; not set or 0, none. A goal's path_tolerance overrides it (JTC's
        constraints.<joint>.trajectory)
      validation:
        per_joint: [joints]
        gt_eq: [0.0]
    goal:
      type: double_array
      description: >-
        goal tolerance per joint, rad: a goal succeeds once every |q_ref - q| is within it
        (and the velocity within stopped_velocity_tolerance) after its last point; not set or
        0, none. A goal's goal_tolerance overrides it (JTC's constraints.<joint>.goal)
      validation:
        per_joint: [joints]
        gt_eq: [0.0]
    stopped_velocity_tolerance:
      type: double
      default_value: 0.01
      description: >-
        rad/s; the default goal tolerance on each joint's velocity error (0: none)
      validation:
        gt_eq: [0.0]
    goal_time:
      type: double
      default_value: 0.0
      description: >-
        s after a goal's last point by which it must be within its goal tolerance, else it
        aborts (GOAL_TOLERANCE_VIOLATED) and the arm holds; 0, it waits without limit. A
        goal's goal_time_tolerance overrides it
      validation:
        gt_eq: [0.0]
  reference:
    type:
      type: string
      default_value: hold
      description: >-
        the reference: hold, the pose measured at activation; sine; multisine; or topic, the
        trajectory_msgs/JointTrajectory messages on ~/reference (holding the pose until one
        comes)
      validation:
        one_of: [[sine, hold, multisine, topic]]
    amplitude:
      type: double_array
      default_value: [1.0]
      description: sine amplitude, rad
      validation:
        per_joint: [joints]
    frequency_hz:
      type: double_array
      default_value: [1.0]
      description: sine frequency, Hz
      validation:
        per_joint: [joints]
        gt_eq: [0.0]
    offset:
      type: double_array
      default_value: [0.0]
      description: sine and multisine offset, rad
      validation:
        per_joint: [joints]
    phase:
      type: double_array
      default_value: [0.0]
      description: sine phase, rad
      validation:
        per_joint: [joints]
    components_amplitude:
      type: double_array
      default_value: [0.5, 0.3, 0.2]
      description: multisine component amplitudes, rad, as many as the frequencies
      validation:
        not_empty: []
    components_frequency_hz:
      type: double_array
      default_value: [0.2, 0.5, 1.1]
      description: multisine component frequencies, Hz
      validation:
        not_empty: []
        gt_eq: [0.0]
