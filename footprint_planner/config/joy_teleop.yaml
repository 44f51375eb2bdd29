# Parameters of joy_teleop (footprint_planner/teleop_joy.py). The default mapping is the paper's
# (section 4.5) on a flight stick such as a Logitech Extreme 3D (sensor_msgs/Joy from joy_node):
# stick forward/sideward -> torso translation, stick twist -> rotation; thrust lever + a held
# button -> one torso posture angle; buttons -> arm presets; two buttons -> step cycle.
joy_teleop:
  ros__parameters:
    # A human drives it: real (system) time.
    use_sim_time: false
    mapping:
      # Axis indices into Joy.axes (-1 = unused) and their signs (+1 when pushing forward /
      # left / twisting counter-clockwise / lever up reads positive, as joy_node reports).
      axis_forward: 1
      axis_sideward: 0
      axis_twist: 2
      axis_thrust: 3
      forward_sign: 1.0
      sideward_sign: 1.0
      twist_sign: 1.0
      thrust_sign: 1.0
      # Button indices into Joy.buttons (-1 = unused). With button_enable >= 0 the velocity is
      # zero unless that button is held (an extra dead-man switch).
      button_enable: -1
      # Hold one of these and move the thrust lever: torso roll / pitch / yaw offset follows the
      # lever (the value is kept when the button is released); reset zeroes all three.
      button_torso_roll: 2
      button_torso_pitch: 3
      button_torso_yaw: 4
      button_torso_reset: 5
      # Arm presets (/walking/arm_posture), on press.
      button_arms_down: 6
      button_arms_forward: 7
      button_right_hand_raised: 8
      button_carrying: 9
      # Step cycle -/+ step_cycle_increment per press.
      button_step_cycle_shorter: 10
      button_step_cycle_longer: 11
    limits:
      # Velocity at full deflection, never exceeded [m/s, rad/s] (= footprint_planner's
      # command limits).
      max_forward_speed: 0.25
      max_backward_speed: 0.10
      max_sideward_speed: 0.10
      max_yaw_rate: 0.30
      # Axis dead zone [-]: |axis| below it reads 0; the rest is rescaled to reach full scale.
      deadzone: 0.05
      # Torso posture at full lever [rad]: roll (Vector3.x), pitch (.y), yaw offset (.z).
      max_torso_roll: 0.1
      max_torso_pitch: 0.3
      max_torso_yaw: 0.3
      # Initial step cycle [s], change per button press [s] and its range [s] (paper: 0.7-2.0).
      step_cycle: 1.0
      step_cycle_increment: 0.1
      min_step_cycle: 0.7
      max_step_cycle: 2.0
      # Dead-man [s]: no /joy for this long -> zero velocity (joy_node publishes at >= 20 Hz
      # with autorepeat; an unplugged stick stops the robot).
      joy_timeout: 0.5
      # /cmd_vel rate [Hz]; posture, arm preset and step cycle are re-sent every
      # refresh_period [s] besides on change.
      publish_rate: 10.0
      refresh_period: 1.0
