# Parameters of pattern_generator_node. SI units: m, s, rad, kg. Every value equals the default
# in the code (GeneratorConfig in pattern_generator/config.py, ValidationMargins in
# validation.py, NodeSettings in node.py); a test checks that they agree.
pattern_generator:
  ros__parameters:
    use_sim_time: true

    # Share of each step cycle in double support; MUST MATCH footprint_planner's
    # timing.double_support_ratio.
    double_support_share: 0.2
    # Torso posture commands (/walking/torso_posture) are clamped to these magnitudes [rad].
    max_torso_roll: 0.2
    max_torso_pitch: 0.25
    max_torso_yaw: 0.3
    # Heaviest payload (/walking/payload) accepted [kg].
    max_payload_mass: 3.0
    # Footprint plans are refused (generation_failed) with more landings than this or a
    # walking step cycle, recovered from the landing times, outside [min, max] [s] (the
    # planner sends 3 landings, cycles 0.7-2.0 s).
    max_footprints: 3
    min_step_cycle: 0.6
    max_step_cycle: 2.2
    # Generation requests for a t2 more than this ahead of sim time are refused
    # (future_request) [s]; the manager asks generation_budget (0.25 s) ahead.
    max_request_lead: 5.0
    # Trajectories kept to connect to.
    history: 8
    # A plan request unanswered this long [s, wall time] is refused as no_footprints (the
    # planner is gone; in lockstep simulated time waits for our answer, up to the manager's
    # generation_wait_timeout of 2 s); meanwhile it is sent again every
    # footprint_resend_wall [s] (a request can be lost while discovery is under way).
    footprint_timeout_wall: 1.0
    footprint_resend_wall: 0.2
    # At most one log line per kind of warning in this period [s].
    log_throttle: 2.0
    # Spacing of the published JointTrajectory points [s] (the next connection and the end
    # are always points; the manager samples Hermite splines through them): 20 ms leaves
    # < 1e-4 rad against the validated 5 ms grid in a 4x smaller message.
    publish_period: 0.02
    # Plan from the measured soles (/walking/measured_soles, the trajectory manager's leg
    # odometry): the state at t2 is moved rigidly (a shift and a turn about z; no joint
    # changes, so the splice stays continuous) so that the sole planted from the request to t2
    # (the next swing foot) is where it is measured; the footprints are then planned from it.
    plan_from_measured_soles: true
    # [s, sim time] an estimate further than this from the request's time is not used (the
    # planned soles then): the anchor sole has been on the floor for about 0.5 s or more at
    # the request (0.7 s cycle), so a 0.4 s old sample still measures it.
    measured_soles_max_age: 0.4
    # [m], [rad] a correction larger than this is not used (planned soles, warning).
    max_sole_correction: 0.25
    max_sole_correction_yaw: 0.5
    # [m/s^2] a landing re-planned inside its step moves from the executing one by at most
    # what the swing foot can still add at this acceleration before its vertical landing.
    inside_step_swing_accel_max: 4.0
    # Test hooks: hold results back until t2 + debug_publish_delay [s] (makes them late), and
    # fail validation on purpose. Off in normal use.
    debug_publish_delay: 0.0
    debug_force_invalid: false

    generator:
      # Sample step of the trajectory [s] (the paper: 50 ms on H7's 2002 CPU).
      dt: 0.005
      # Iteration cap of the ZMP correction (bounds the generation time) ...
      max_iterations: 6
      # ... which stops once the mean |desired - multibody ZMP| is below this [m] and its
      # largest sample below zmp_max_tolerance [m].
      zmp_tolerance: 0.0002
      zmp_max_tolerance: 0.001
      # Correction held at zero on the first 1 (paper) or 2 samples (position and velocity
      # continuous at the connection; the end is then at rest with a free position).
      boundary_fixed_samples: 2
      # Swing foot apex [m] and the share of single support at each end spent moving only
      # vertically (lift off and touch down flat).
      swing_height: 0.04
      swing_vertical_share: 0.15
      # Nominal hip height above the ankle [m] and l0 = leg_length_ratio x stretched leg for
      # the hip-height limit h <= sqrt(l0^2 - a^2) (Figure 4); MUST MATCH footprint_planner's
      # step_limits.nominal_hip_height and leg_length_ratio.
      hip_height: 0.54
      leg_length_ratio: 0.97
      # Width of the min/mean filters that keep the torso under that limit [s].
      hip_height_window: 0.3
      # Forward offset of the single-support desired ZMP from the sole centre [m].
      zmp_offset_x: 0.0
      # The stopping step: 1.2 s from mid double support to standing still (paper), with this
      # single support and this time for the ZMP to move between the feet [s]. Its single
      # support is at least stopping_swing_share [-] of the walking step's before it (so the
      # stopping swing, about half a walking swing, is never faster; the stop then lasts
      # longer than 1.2 s after steps with more than 1.0 s single support).
      stopping_step_duration: 1.2
      stopping_single_support: 0.5
      stopping_swing_share: 0.5
      stopping_zmp_transfer: 0.3
      # Least rest after that transfer [s], in which the stop's momentum is taken so that it
      # ends with the COM above the centre of the feet (longer stops after long steps).
      stopping_min_rest: 0.3
      # Largest shift of the desired ZMP [m] a one-step stop connected from walking adds
      # between t2 and its landing to take the walk's momentum (5-30 mm from 0.1-0.25 m/s).
      stop_zmp_shift_max: 0.04
      # Largest shift of the desired ZMP [m] a plan connected inside a step adds between the
      # connection and the end of the double support after its landing, to reach moved
      # landings from the torso state there (2-22 mm for moves of 2-3 cm).
      inside_step_zmp_shift_max: 0.03
      # Double support before the first step from standing [s].
      start_double_support: 0.8
      # Blend of torso height/posture and joints from the connection state [s].
      transition_duration: 0.4
      # Upper-body moves start this long after the connection and take this long [s]
      # (a later start leaves less ZMP error where the new trajectory connects).
      upper_body_delay: 0.5
      upper_body_move_duration: 1.0
      # Torso posture changes start this long after the connection [s].
      posture_delay: 0.15

    degrade:
      # Degrade, don't drop: when the commanded plan's trajectory fails validation (or its
      # generation fails), try milder plans and publish the best valid one marked degraded:
      # the steps' displacement and turn scaled by bisection, then longer step cycles, then
      # the torso posture and arm move deferred. false: refuse at once.
      enabled: true
      # Every attempt must end within this time [s, wall] from the first one's start: one
      # starts only if, as long as the longest so far, it would (in lockstep the manager
      # holds simulated time up to 2 s wall from the request for the answer).
      budget: 1.2
      # Bisection attempts on the command scale (0.5, then 0.25 or 0.75, ...).
      bisections: 3
      # The longer-cycle attempt multiplies the walking steps' cycles by this [-], up to
      # max_step_cycle [s] (footprint_planner's timing.max_step_cycle).
      cycle_factor: 1.5
      max_step_cycle: 2.0

    validation:
      # Every joint's range and speed is checked; the leg joints (which the generator computes
      # and sensor feedback later modifies) with this margin inside their limits [rad] ...
      joint_range_margin: 0.02
      # ... joint speeds against this share of the velocity limits ...
      joint_velocity_fraction: 0.9
      # ... and the legs must stay this far apart [m] (python-fcl on the URDF capsules/boxes);
      # pairs within collision_distance + collision_slack of it get the exact fcl distance.
      collision_distance: 0.01
      collision_slack: 0.01
      # Off only for studies.
      check_collision: true
      # [m] the multibody ZMP must stay this close to the desired one on every sample: a
      # torso correction that did not converge is refused (the worst accepted kinds, payload
      # switches, reach 22-24 mm); 0: no check.
      zmp_error_max: 0.05
