# Gains of the Online Balancer (online_balancer/gains.py; a test checks they equal the code's
# defaults). The balancer is not a node: its host declares these as parameters (the simulated
# robot's are `balancer.*` of h7_sim_bridge/config/h7_sim_bridge.yaml, checked against this
# file too; a robot's RT controller would load them from here). SI units.
gains:
  enabled: true            # false: the references pass unchanged (pure playback); the
                           # state at start, switched at run time by the host
  switch_time: 0.5         # [s] an on/off ramps the corrections' weight over this (0: at once)
  # DCM feedback (Englsberger 2015, Caron et al. ICRA 2019)
  dcm_gain: 2.0            # commanded ZMP = reference ZMP + dcm_gain x DCM error [m/m]
  dcm_filter_hz: 20.0      # [Hz] first-order low-pass of the CoM velocity error
  dcm_deadband: 0.005       # [m] DCM error ignored per axis (noise; near plan, play it)
  attitude_filter_time: 0.2 # [s] IMU attitude fused with the gyro; 0 = unfiltered
  com_height: 0.75         # [m] LIPM height: omega = sqrt(9.81 / com_height)
  zmp_margin: 0.015        # [m] CoP targets stay this far inside each sole's edges
  # Foot damping, ankle torque control (Kajita et al. IROS 2010, III-C)
  damping_gain: 0.02       # [rad/(N m s)] sole rotation rate per N m torque error
  damping_leak_time: 0.3   # [s] return to the reference of a loaded foot
  cop_deadband: 0.005      # [m] CoP error ignored (a position-controlled foot's mm)
  damping_limit: 0.2       # [rad] largest sole rotation
  servo_latency: 0.0       # [s] the robot's servo reference-to-motor delay; the foot
                           # damping gain is divided by 1 + servo_latency / damping_latency
  damping_latency: 0.0025  # [s] the loop latency damping_gain is tuned for
  push_dcm_error: 0.02     # [m] DCM error (either axis) from which a push lifts that
                           # division, linearly over push_ramp more
  push_ramp: 0.01          # [m]
  swing_leak_time: 0.1     # [s] return to the reference of a foot in the air
  # Foot force difference control (Kajita 2010, III-D), double support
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
  # Torso attitude control (Kajita 2010, III-E)
  posture_gain: 4.0        # [1/s] base roll/pitch rate per rad of attitude error
  posture_deadband: 0.002   # [rad] attitude error ignored
  posture_leak_time: 1.0   # [s]
  posture_limit: 0.15      # [rad]
  contact_force: 25.0      # [N] a sole carrying less is out of contact
  ik_damping: 0.001        # damping of the leg Jacobian inverse
