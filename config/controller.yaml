# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The controller node on the paper's arm (the analytic eq. (23) plant): the paper's Section 4
# parameters (the law's are also the node's defaults). Use with
#   ros2 run ftde_control controller --ros-args --params-file config/controller.yaml
# A simulation's file: the paper's sine from t = 0 (start_blend_time 0: no blend from the
# measured pose) and no effort limits (allow_unlimited_effort; the first-sample torques are
# ~3.3 kN m). For a real arm start from config/controller_real_arm.yaml instead. Not set here,
# so the library's default: tde.filter_time_constant (4 ms for ft_tde_ob, needed for
# stability). M-bar = diag(7.5, 6.5) has the (A5) margin 0.361 on this arm
# (nominal_model: paper_two_link checks it at configure).
# The comments come from the schema (docs/parameters.md); after editing a value, regenerate with
#   python -m ftde_control.parameters config controller --values F --out F
controller:
  ros__parameters:
    # the control law: ft_tde_ob, output feedback (positions only); ft_tde, state feedback; fidc,
    # finite-time inverse dynamics on the two-link model; tdc, classic TDE with PD (string, one of
    # ft_tde | ft_tde_ob | fidc | tdc)
    law: ft_tde_ob
    # joint names, in command order, matched by name in JointState (string_array, read-only, not
    # empty, unique, no empty element)
    joints: [joint1, joint2]
    # control rate, Hz (double, read-only, > 0.0, <= 20000.0)
    rate_hz: 1000.0
    # ~/state (reference, error, estimates and torque, 1 + 7 n values) carries every k-th command's
    # state; 1, every command, as a bag for offline analysis needs (ftde analyze). Publishing it at
    # every command of a 1 kHz loop costs about as much as the law itself (int, in [1, 1000000])
    state_decimation: 1
    # let the controller run without effort_limits (a simulation); it warns at configure (bool)
    allow_unlimited_effort: true
    # s (steady clock, also under use_sim_time) without an accepted joint state before the
    # controller stops safely: zero torque, ERROR on /diagnostics (double, > 0.0)
    feedback_timeout: 0.1
    # s over which the reference is blended (a quintic) from the measured pose into the configured
    # one at activation and at every resume; 0, none at activation (the paper's start: for a
    # simulation only), and a resume then blends over change_blend_time. Longer over a wide gap: a
    # blend moves at no more than half of max_joint_speed (double, >= 0.0)
    start_blend_time: 0.0
    # the arm's rigid-body model, if known: paper_two_link, the paper's Table 1 arm (its model
    # checks condition (A5) of M-bar at configure, a warning); urdf, the model of the file urdf, its
    # joints matched to joints by name; not set, none. fidc needs one (on 2 joints it defaults to
    # paper_two_link), and so does tde.inertia model (string, one of paper_two_link | urdf)
    nominal_model: paper_two_link
    # TDE uses JointState.effort as the torque that acted (if the driver reports the applied effort
    # in N m), instead of the last command (bool)
    use_measured_effort: false
    # M-bar of TDE, kg m^2: n values, a diagonal, or n*n, row-major; not set, the paper's two-link
    # M-bar (other joint counts must give one); fidc does not read it (double_array, len(joints) or
    # len(joints)^2 values)
    inertia_bar: [7.5, 6.5]
    ft:
      # exponent xi of Sig^xi (double, > 0.0, < 1.0)
      xi: 0.8
      # L0 diagonal; min(l0) >= lambda1^2/2 (double_array, 1 or len(joints) values, each > 0.0)
      l0: [1.0, 1.0]
      # L1 diagonal (double_array, 1 or len(joints) values, each > 0.0)
      l1: [20.0, 20.0]
      # L2 diagonal (double_array, 1 or len(joints) values, each > 0.0)
      l2: [50.0, 50.0]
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
      # M-bar of TDE: constant, inertia_bar (the paper's); model, M-bar(q) = tde.inertia_scale M(q)
      # of the nominal_model at each sample, so that (A5) holds wherever the model is exact (an
      # extension beyond the paper; docs/design.md); inertia_bar must not be set then (string, one
      # of constant | model)
      inertia: constant
      # s of tde.inertia model's M-bar(q) = s M(q); 0 < s < 2 keeps (A5) on an exact model (double,
      # > 0.0, < 2.0)
      inertia_scale: 1.0
    reference:
      # the reference: hold, the pose measured at activation; sine; multisine; or topic, the
      # trajectory_msgs/JointTrajectory messages on ~/reference (holding the pose until one comes)
      # (string, one of sine | hold | multisine | topic)
      type: sine
      # sine amplitude, rad (double_array, 1 or len(joints) values)
      amplitude: [1.0, 1.0]
      # sine frequency, Hz (double_array, 1 or len(joints) values, each >= 0.0)
      frequency_hz: [1.0, 1.0]
      # sine and multisine offset, rad (double_array, 1 or len(joints) values)
      offset: [0.0, 0.0]
      # sine phase, rad (double_array, 1 or len(joints) values)
      phase: [0.0, 0.0]
