# Parameters of footprint_planner_node (Nishiwaki et al. 2002, section 4.2). SI units: m, s, rad.
# Every value here equals the default in the code (footprint_planner/{config,limits,timing,
# command}.py); a test checks that they agree.
footprint_planner_node:
  ros__parameters:
    # Every time is simulated time (/clock from h7_sim_bridge).
    use_sim_time: true
    # Dead-man [s]: a /cmd_vel older than this counts as a zero command (the robot stops).
    cmd_timeout: 1.0
    # At most one log line per kind of warning in this period [s].
    log_throttle: 2.0

    step_limits:
      # Item 1 (Figure 3a): the landing lies in a circle of this radius [m] around the neutral
      # landing (side by side with the support foot at the H7 hip spacing 0.176 m) ...
      reach_radius: 0.22
      # ... and at most this much wider than the neutral width [m] (the inner bound is the
      # neutral width itself, or item 3's distance when the feet are turned).
      max_width_extra: 0.15
      # Item 3: gap [m] kept between the two sole rectangles along the support foot's y axis;
      # the smallest sideward distance is max(0.176, W/2 + L/2 |sin yaw| + W/2 cos yaw + gap)
      # (L x W = 0.2455 x 0.135 m sole), so turned feet never cross or touch.
      min_sole_gap: 0.02
      # Yaw of the landing relative to the support foot [rad]: toe-out up to max_yaw_outward,
      # toe-in up to max_yaw_inward.
      max_yaw_outward: 0.5
      max_yaw_inward: 0.1
      # Largest commanded torso yaw change of one step [rad] (2 x yaw rate x step cycle).
      max_turn_per_step: 0.4
      # Item 2 (Figure 3b): the first landing of a new plan moves at most this far [m] / this
      # much [rad] from the previous plan's first landing P.
      first_landing_max_shift: 0.04
      first_landing_max_yaw_shift: 0.1
      # Item 4 (Figure 4): the generator limits the hip height above the ankle to
      # sqrt(l0^2 - a^2), l0 = leg_length_ratio x stretched leg (0.6007 m). leg_length_ratio
      # and nominal_hip_height MUST MATCH pattern_generator's config. No step is planned whose
      # hip-ankle horizontal distance a would force the hip below min_hip_height [m]
      # (a <= sqrt(l0^2 - min_hip_height^2) = 0.299 m with these values).
      leg_length_ratio: 0.97
      nominal_hip_height: 0.54
      min_hip_height: 0.50

    timing:
      # Step cycle [s] until one is commanded on /walking/step_cycle, and its allowed range
      # (commanded cycles outside it are clamped).
      default_step_cycle: 1.0
      min_step_cycle: 0.7
      max_step_cycle: 2.0
      # Share of every step cycle on both feet. A step of cycle T runs from mid double support
      # to mid double support: d T/2 double support, (1 - d) T single support (ends at the
      # landing), d T/2 double support. Landing k = t2 + sum_(j<k) T_j + (1 - d/2) T_k.
      # MUST MATCH pattern_generator's double-support share.
      double_support_ratio: 0.2
      # Cycle of the stopping (last) step [s]; 1.2 s in the paper.
      stop_step_duration: 1.2

    command:
      # Commanded torso velocity limits [m/s, rad/s] (larger finite values are clamped) ...
      max_forward_speed: 0.25
      max_backward_speed: 0.10
      max_sideward_speed: 0.10
      max_yaw_rate: 0.30
      # ... and beyond these [m/s, rad/s] the command is rejected as a glitch (zero command).
      reject_speed: 5.0
      reject_yaw_rate: 10.0
      # Acceleration limits between steps [m/s^2, rad/s^2]: the velocity of a step differs
      # from the previous step's by at most accel x step cycle per component.
      max_linear_accel: 0.10
      max_yaw_accel: 0.20
      # |vx|, |vy| below deadband_linear [m/s] and |yaw rate| below deadband_yaw [rad/s]
      # together = zero command (walking: stopping step; standing: nothing).
      deadband_linear: 0.01
      deadband_yaw: 0.02

    tracking:
      # Following the commanded path (command_track.py): the /cmd_vel sequence integrated at
      # the rate limits above, from the pose where the walk started, is compared at every plan
      # with the torso pose the soles give at t2, and the error is closed over tracking_time
      # [s] (0: the command is a velocity only, as in the paper) ...
      tracking_time: 2.0
      # ... by a velocity added to the command of at most these [m/s, rad/s] (a commanded
      # component keeps its sign; the speed limits above still hold) ...
      max_speed: 0.05
      max_yaw_rate: 0.1
      # ... bounds that grow from zero over start_time [s] after the walk's path starts: a
      # walk from standing lags its path by the first step, and closing that at once would
      # jump the velocity between the first two connected trajectories (generator ZMP
      # accuracy) ...
      start_time: 4.0
      # ... and an error beyond these [m, rad] (the robot was held still while the command
      # ran on) is given up, so the robot never runs to catch up.
      max_error: 0.3
      max_yaw_error: 0.6
      # The stopping step lands at most this far [m] / turned this much [rad] from side by
      # side and parallel, towards where the commanded path comes to rest.
      max_stop_shift: 0.1
      max_stop_turn: 0.4
      # When that rest is farther, the foot that swings next first takes one walking step to
      # beside it (within the step limits) and the stopping step follows; false: the paper's
      # single stopping step.
      closing_step: true
