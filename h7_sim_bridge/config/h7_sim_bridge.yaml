# Parameters of the h7_sim_bridge node (PyBullet H7). SI units; defaults shown.
h7_sim_bridge:
  ros__parameters:
    # lockstep: advance a tick only when /joint_commands holds its reference (before the first
    #   chunk ever arrives: hold the reset pose at real_time_factor x wall time).
    # realtime: tick at real_time_factor x wall time, hold the last reference when dry.
    # (fixed at start)
    mode: lockstep
    gui: false                 # open the PyBullet window (fixed at start)
    timestep: 0.001            # [s] physics and servo tick, 1 kHz (fixed at start)
    solver_iterations: 50      # PyBullet contact/motor solver iterations (fixed at start)
    real_time_factor: 1.0      # pacing target: simulated s per wall s
    # [Hz] /clock (1000 = every tick; also published whenever lockstep waits). Every node on
    # sim time wakes for each /clock message: at 1 kHz that fan-out held the real-time mode at
    # RTF 0.37 on two cores, at 200 Hz 0.66 (bench/loop_timing.py). 5 ms is finer than every
    # use of sim time here (200 Hz states, 20 ms chunks sent 50 ms ahead, 0.1 s watchdog).
    clock_rate: 200.0
    state_rate: 200.0          # [Hz] /joint_states, /imu, sole wrenches, /zmp/measured, /odom
    diagnostics_rate: 1.0      # [Hz] status on /diagnostics (events are sent when they happen)
    wait_timeout: 0.001        # [s] executor wait while lockstep waits for references
    spin_every_ticks: 5        # callbacks are served at least every this many ticks
    max_reference_lead: 10.0   # [s] chunks starting further ahead of sim time are rejected
    # Hold tick 0 (publishing /clock at 0 once, no state) until the service /sim/unpause
    # (std_srvs/Trigger) is called, as Gazebo's paused start: the demo and the soak start the
    # clock once every node is in the graph, so that nothing of the first seconds is lost to
    # DDS discovery (fixed at start).
    start_paused: false
    # The servo references (trajectory_msgs/JointTrajectory; a joint_trajectory_controller's
    # message shape, docs/ros2_control.md): /joint_commands, or <controller>/joint_trajectory
    # to stand in for a ros2_control robot. Fixed at start.
    command_topic: /joint_commands
    # Servos: PyBullet POSITION_CONTROL gains (dimensionless, see README), torque limit =
    # effort_scale x h7_description effort limits.
    servo:
      position_gain: 0.1
      velocity_gain: 1.0
      effort_scale: 1.0
    # Ground contact (fixed at start): friction coefficient of sole/ground pairs.
    contact:
      lateral_friction: 1.0
      spinning_friction: 0.0   # [m]
      restitution: 0.0
      min_normal_force: 10.0   # [N] below: foot not in contact, ZMP not published
    # Fall criteria (project definition).
    fall:
      max_root_drop: 0.15      # [m] below the standing height
      max_tilt: 0.3490658504   # [rad] (20 deg) between base z and world z
      leg_self_collision_is_fall: false
    # Accepted /walking/payload (fixed at start).
    payload:
      max_mass: 20.0           # [kg]
      max_offset: 1.0          # [m] from the link origin
    # Robot-side sole feedback (sole_feedback.py, fixed at start): a measured sole tilt turns
    # that foot's ankle pitch/roll references towards a flat sole,
    # d/dt offset = -gain * (tilt minus deadband) - offset / leak_time. gain 0 = pure playback.
    sole_feedback:
      gain: 20.0               # [1/s]
      leak_time: 0.5           # [s] the offset returns to 0 with this time constant
      limit: 0.15              # [rad] largest offset per ankle joint
      deadband: 0.001          # [rad] tilt ignored (a flat foot's contact jitter is ~0.0005)
    # Pushes: /sim/external_wrench (geometry_msgs/WrenchStamped; header.frame_id = link,
    # force/torque in odom at the link's centre of mass) act this long from their receipt.
    external_wrench_duration: 0.1   # [s]
    # /balancer/correction (what the balancer added to the leg references) rate [Hz].
    balancer_rate: 100.0
    # [s] without a /balancer/reference sample this close, the balancer regulates about the
    # referenced CoM's ground projection (standing) instead of the plan's desired ZMP.
    balancer_reference_max_gap: 0.05
    # The Online Balancer, run by the simulated robot in its 1 kHz servo loop (fixed at start
    # but enabled; online_balancer/config/online_balancer.yaml documents every gain).
    # enabled: false = pure playback of the references (the sole_feedback above then runs if
    # its gain > 0). enabled can be set at run time (ros2 param set /h7_sim_bridge
    # balancer.enabled true): the corrections' weight ramps over switch_time, and the sole
    # feedback (gain > 0) runs scaled by 1 - that weight, so it hands the ankles over.
    balancer:
      enabled: false           # not yet the default: see README "Balance and disturbances"
      switch_time: 0.5         # [s] a run-time on/off ramps the corrections over this
      dcm_gain: 2.0            # commanded ZMP = reference + dcm_gain x DCM error
      dcm_filter_hz: 20.0      # [Hz] low-pass of the CoM velocity error
      dcm_deadband: 0.005       # [m] DCM error ignored per axis (noise; near plan, play it)
      attitude_filter_time: 0.2 # [s] IMU attitude fused with the gyro; 0 = unfiltered
      com_height: 0.75         # [m] LIPM height (omega = sqrt(g / com_height))
      zmp_margin: 0.015        # [m] CoP targets this far inside the sole edges
      damping_gain: 0.02       # [rad/(N m s)] foot damping: sole rotation rate per N m error
      damping_leak_time: 0.3   # [s]
      cop_deadband: 0.005      # [m] CoP error ignored (a position-controlled foot's mm)
      damping_limit: 0.2       # [rad]
      servo_latency: 0.0       # [s] the robot's servo reference-to-motor delay; the foot
                               # damping gain is divided by 1 + servo_latency / damping_latency
      damping_latency: 0.0025  # [s] the loop latency damping_gain is tuned for
      push_dcm_error: 0.02     # [m] DCM error (either axis) from which a push lifts that
                               # division, linearly over push_ramp more
      push_ramp: 0.01          # [m]
      swing_leak_time: 0.1     # [s] a foot in the air returns to its reference
      force_gain: 2.0e-5       # [m/(N s)] leg length difference rate per N force error
      force_leak_time: 1.0     # [s]
      force_limit: 0.03        # [m]
      # Landing control: a foot the reference has down but that carries < contact_force
      landing_clearance: 2.0e-4 # [m] referenced sole this close to the other's height: down
      landing_wait: 0.02       # [s] down this long and still unloaded: late
      landing_speed: 0.3       # [m/s] a late foot's leg lengthens at this rate
      landing_window: 0.5      # [s] only a foot the reference put down this recently is late
      touchdown_gain: 0.0      # [m/m] a foot still coming down in the reference that
                               # carries > contact_force is raised by this share of
                               # the further descent (1: stops where it touched; 0: off)
      posture_gain: 4.0        # [1/s] torso attitude error to base rotation rate
      posture_deadband: 0.002   # [rad] attitude error ignored
      posture_leak_time: 1.0   # [s]
      posture_limit: 0.15      # [rad]
      contact_force: 25.0      # [N] a sole carrying less is out of contact
      ik_damping: 0.001        # damping of the leg Jacobian inverse
    # How the simulated robot differs from the model (model_error.py; fixed at start). preset:
    # none (the simulator is the model) or realistic (every error below on at the magnitudes
    # of model_error.py); a field set away from its default here overrides the preset.
    model_error:
      preset: none
      seed: 0
      mass_scale: 0.0          # links' masses x U(1 -/+ this)
      com_offset: 0.0          # [m] links' centres of mass moved up to this far
      servo_delay: 0.0         # [s]
      stiffness_scale: 1.0     # x servo.position_gain
      encoder_noise: 0.0       # [rad] std
      encoder_bias: 0.0        # [rad] up to
      imu_noise: 0.0           # [rad] roll/pitch std
      imu_bias: 0.0            # [rad] up to
      gyro_noise: 0.0          # [rad/s] std
      accel_noise: 0.0         # [m/s^2] std
      force_noise: 0.0         # [N] std
      force_bias: 0.0          # [N] up to
      torque_noise: 0.0        # [N m] std
      torque_bias: 0.0         # [N m] up to
      friction: 0.0            # sole/ground friction coefficient (0: contact.lateral_friction)
      floor_step: 0.0          # [m] floor tiles at heights up to +/- this
      floor_tile: 0.5          # [m] tile size
      floor_extent: 10.0       # [m] tiles cover +/- this around the start
