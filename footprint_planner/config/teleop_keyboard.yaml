# Parameters of teleop_keyboard (footprint_planner/teleop_keys.py). SI units: m/s, rad/s, s, Hz.
teleop_keyboard:
  ros__parameters:
    # A human drives it: real (system) time, not the simulator's.
    use_sim_time: false
    # Initial linear speed [m/s] and turn rate [rad/s] of a movement key.
    speed: 0.1
    turn: 0.2
    # Ceilings of speed and turn (= footprint_planner's command limits max_forward_speed and
    # max_yaw_rate) and their floors, whatever q/z/w/x/e/c are pressed.
    max_speed: 0.25
    max_turn: 0.3
    min_speed: 0.01
    min_turn: 0.02
    # Factor of one speed key press (q/w/e multiply by it, z/x/c divide).
    speed_step: 1.1
    # Dead-man [s]: no key for this long -> zero velocity (hold a key: auto-repeat keeps it).
    key_timeout: 1.0
    # /cmd_vel publishing rate [Hz] (also while zero, so the planner's dead-man stays fed).
    publish_rate: 10.0
