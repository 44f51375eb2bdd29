# Parameters of the MCAP recorder (trajectory_manager.recorder_node).
# Run: python -m trajectory_manager.recorder_node --ros-args --params-file config/recorder.yaml
recorder:
  ros__parameters:
    # Log time of every message = its receive time on this clock: simulated (/clock) when true.
    use_sim_time: true
    # Topics to record (docs/interfaces.md); each is subscribed when it appears in the graph,
    # with the QoS its publishers offer.
    topics:
      - /cmd_vel
      - /walking/step_cycle
      - /walking/torso_posture
      - /walking/arm_posture
      - /walking/payload
      - /walking/generation_request
      - /walking/plan_request
      - /walking/footprints
      - /walking/joint_trajectory
      - /walking/trajectory_info
      - /walking/root_trajectory
      - /walking/desired_zmp
      - /walking/planned_footprints
      - /walking/measured_soles
      - /joint_commands
      - /walking/executed
      - /walking/phase
      - /zmp/desired
      - /clock
      - /joint_states
      - /imu
      - /l_sole/wrench
      - /r_sole/wrench
      - /zmp/measured
      - /odom
      - /balancer/reference
      - /balancer/correction
      - /sim/external_wrench
      - /diagnostics
    # true: record every topic in the graph instead of `topics` (minus `exclude`).
    all_topics: false
    # Never recorded in all_topics mode.
    exclude:
      - /parameter_events
    # Output file; {date} = start time YYYY-mm-dd_HH-MM-SS. An existing file is never
    # overwritten (_1, _2, ... is appended). Relative to the working directory.
    output: out/bags/{date}.mcap
    # How often the graph is re-checked for new topics [s] (steady clock).
    discovery_period: 0.25
    # Subscription history depth [messages]: room for bursts of 1 kHz topics.
    queue_depth: 1000
    # A chunk is closed when it holds more than this many uncompressed bytes [bytes].
    chunk_size: 1048576
    # Chunk compression: zstd, lz4 or none.
    compression: zstd
    # Chunks are closed and the file flushed at least this often [s] (steady clock): a killed
    # recorder loses at most about this much data.
    flush_period: 0.5
    # Also write /tf, /tf_static, /robot_description (latched) and /walking/markers, derived
    # from /joint_states, /odom, /walking/footprints, the ZMPs and the sole wrenches
    # (trajectory_manager.scene), so that Foxglove or rviz can draw the walking H7.
    scene: true
    # /tf at most this often [s, sim time]; 0 = every /joint_states sample.
    tf_period: 0.02
    # /walking/markers (footprints, desired and measured ZMP, support polygon) at most this
    # often [s, sim time].
    marker_period: 0.04
    # A sole pressing with more than this vertical force is in the support polygon [N].
    contact_force: 50.0
