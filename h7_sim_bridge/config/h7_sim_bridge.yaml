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
    clock_rate: 1000.0         # [Hz] /clock (1000 = every tick)
    state_rate: 200.0          # [Hz] /joint_states, /imu, sole wrenches, /zmp/measured, /odom
    diagnostics_rate: 1.0      # [Hz] status on /diagnostics (events are sent when they happen)
    wait_timeout: 0.001        # [s] executor wait while lockstep waits for references
    spin_every_ticks: 5        # callbacks are served at least every this many ticks
    max_reference_lead: 10.0   # [s] chunks starting further ahead of sim time are rejected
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
