arm_sim:
  ros__parameters:
    backend: pybullet
    mode: lockstep
    duration: 1.0
    rate_hz: 1000.0
    initial_positions:
    - 0.2
    - 0.2
    disturbance: true
    wait_for_subscribers: 2
    start_delay: 0.5
    use_sim_time: false
controller:
  ros__parameters:
    law: ft_tde_ob
    feedback_timeout: 2.0
    rate_hz: 1000.0
    inertia_bar:
    - 12.0
    - 5.5
    - 5.5
    - 5.5
    use_measured_effort: true
    allow_unlimited_effort: true
    start_blend_time: 0.0
    reference:
      type: sine
    use_sim_time: true
recorder:
  ros__parameters:
    output: out/sample/bag
    use_sim_time: true
