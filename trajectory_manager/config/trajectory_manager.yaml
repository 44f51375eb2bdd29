# Parameters of the trajectory manager (trajectory_manager.node, node name trajectory_manager).
# Run: python -m trajectory_manager.node --ros-args --params-file config/trajectory_manager.yaml
# Every value below is the default declared in code (trajectory_manager/params.py); SI units.
trajectory_manager:
  ros__parameters:
    # All times are simulated time from /clock (the sim bridge publishes it).
    use_sim_time: true

    # --- schedule (paper section 4.3: generation starts 250 ms before the execution) ---
    # t2 - t1 [s]: how long before a connection time t2 the request goes out.
    generation_budget: 0.25
    # [s] request period while standing still (t2 = now + generation_budget).
    standing_request_period: 0.25
    # [s] servo period: one /joint_commands point per tick; standing t2 are whole ticks.
    # Cannot change at run time.
    tick: 0.001
    # [s] while walking, also ask for a trajectory connecting inside the executing step this
    # often (a command or the measured soles reach the footprints sooner); 0: once per step,
    # at its t2, as in the paper, plus a re-plan on each command change with
    # regenerate_on_command (the default; 0.2 s is not the default yet: README
    # "Regeneration inside a step").
    regeneration_period: 0.0
    # [s] how far ahead a request inside a step connects (its t2 - t1), at most
    # generation_budget: re-plans can go on until regeneration_budget + generation_budget
    # before the step's t2; an answer later than its t2 changes nothing.
    regeneration_budget: 0.15
    # A changed /cmd_vel or /walking/step_cycle makes the next request due at once instead of
    # at the next period: inside the executing step (whatever regeneration_period, with the
    # same t2 rules) and while standing.
    regenerate_on_command: true
    # [m/s, rad/s, s] a command is changed when vx, vy, the yaw rate or the step cycle moved at
    # least this far from the one that last triggered a request.
    command_change_min: 0.01
    # [s] shortest time between two requests inside a step while the command keeps changing.
    command_request_interval: 0.05

    # --- acceptance of a generated trajectory (docs/interfaces.md behaviour contract) ---
    # [s] a start time this close to a requested t2 matches it.
    time_tolerance: 1.0e-6
    # [rad] largest |old(t2) - new(t2)| over all joints at a splice.
    max_position_jump: 1.0e-3
    # [rad/s] the same for joint velocities.
    max_velocity_jump: 0.05
    # [rad] positions may exceed the h7_description joint range by this much (else malformed).
    position_limit_margin: 0.02
    # [-] |velocity| may reach this multiple of the h7_description velocity limit.
    velocity_limit_factor: 1.5

    # --- feedback watchdog (/joint_states) ---
    # [s, sim time] largest feedback age.
    feedback_timeout: 0.1
    # [s, wall time] largest feedback age in wall time: in lockstep the sim clock stops with a
    # stopped simulator, so only the wall-time age shows it.
    feedback_timeout_wall: 4.0
    # No generation request before the first /joint_states.
    require_feedback: true

    # --- /joint_commands streaming ---
    # [s] references are kept at least this far ahead of sim time (a manager stall shorter
    # than this cannot starve the simulator).
    lookahead: 0.05
    # [s] length of one /joint_commands message (20 points at 1 kHz).
    chunk_duration: 0.02
    # Lockstep simulators: no reference at or after an open request's t2 is sent until it is
    # answered (or generation_wait_timeout [s, wall] passed), so simulated time waits for the
    # generator and the 250 ms budget holds in simulated time on any machine. Set false with a
    # real-time simulator.
    wait_for_generation: true
    generation_wait_timeout: 2.0
    # [s] spacing of the desired-ZMP samples (planned base_link frame) sent with every chunk on
    # /balancer/reference for the robot's Online Balancer (5 ms = the generator's grid).
    balancer_reference_period: 0.005
    # Where the chunks go: /joint_commands (the sim bridge's default command_topic), or a
    # ros2_control joint_trajectory_controller's <controller>/joint_trajectory (same message:
    # header.stamp = start, time_from_start per point, a message replaces the rest from its
    # start). Fixed at start.
    command_topic: /joint_commands
    # [s] time between a chunk's points, a whole number of ticks (its last tick is always a
    # point): 1 ms = every tick; a joint_trajectory_controller interpolates coarser points
    # (e.g. 10 ms) with splines from positions and velocities (docs/ros2_control.md).
    point_spacing: 0.001

    # --- publishing and input limits ---
    # [s, sim time] /walking/executed period (<= 100 Hz).
    executed_period: 0.01
    # [s, sim time] /zmp/desired period.
    zmp_period: 0.01
    # [s, wall time] /walking/phase republish period (also published on every change).
    phase_period: 1.0
    # [s, wall time] tick statistics on /diagnostics.
    stats_period: 1.0
    # [s, wall time] backup timer that drives the update when /clock is silent.
    wall_timer_period: 0.005
    # [s, sim time] half an answer (trajectory or info) waits this long after its start time.
    pairing_grace: 0.5
    # [-] larger JointTrajectory messages are malformed (20 s at 5 ms).
    max_trajectory_points: 4000
    # [s, wall time] bad-input warnings at most this often.
    log_throttle_period: 1.0
    # [s, wall time] while sim time stands still this long, resend the buffered references
    # from now (a simulator that started late or lost a chunk would wait forever in lockstep).
    stall_resend_period: 0.2

    # --- fall reaction (fall_reaction.py) ---
    # [rad] /imu tilt from the attitude the references give the base (base z against the
    # referenced one) that is a fall (20 deg, as the simulator's criterion):
    # safe_stop for good, no more requests, the reference of that instant held.
    fall_tilt: 0.3490658504
    # false: no reaction to a fall (the robot keeps being commanded).
    fall_reaction: true


    # --- leg odometry (leg_odometry.py): the measured soles for planning ---
    # From /joint_states (forward kinematics), /imu (roll/pitch; yaw if yaw_source: imu) and
    # the sole wrenches (which sole carries the robot); no ground truth. The stance sole is
    # held fixed on the floor, the other sole and the base follow through the legs; at each
    # change of stance the new stance sole's estimate is chained.
    odometry:
      # Run the estimate and publish /walking/measured_soles.
      enabled: true
      # [s, sim time] a /joint_states sample goes into the estimate, and the estimate out on
      # /walking/measured_soles, at most this often.
      publish_period: 0.01
      # [N] a sole with less normal force never becomes the stance sole.
      contact_force: 50.0
      # [N] the other sole becomes the stance when its normal force exceeds the stance's by
      # this much (hysteresis against the landing impact's flicker).
      switch_margin: 20.0
      # kinematics: the stance sole keeps its yaw (the base's yaw through the legs); imu: the
      # IMU's yaw (offset to agree at the first sample; a turning stance sole is then seen,
      # the gyro's drift too).
      yaw_source: imu
      # [m] z of the flat floor in odom.
      ground_height: 0.0
      # [m, m, rad] base_link's pose in odom at the first sample (the generator's start pose).
      initial_x: 0.0
      initial_y: 0.0
      initial_yaw: 0.0
