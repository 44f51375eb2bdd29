# Parameters of the live Foxglove server (h7_viewer.foxglove_node, node name foxglove_server).
# Run: python -m h7_viewer.foxglove_node --ros-args --params-file config/foxglove_server.yaml
# Every value below is the default declared in code (h7_viewer/live.py, LiveConfig); SI units.
foxglove_server:
  ros__parameters:
    # Message times are simulated time from the messages: header.stamp where the message has
    # one, else the latest stamp received. The server needs no /clock (its 1 kHz callbacks
    # cost the simulation about 8 % of its speed on two cores), so the node clock is wall time.
    use_sim_time: false
    # Address the WebSocket server binds to; 0.0.0.0 serves other machines too.
    host: 127.0.0.1
    # TCP port (foxglove_bridge's): connect the Foxglove app to ws://<host>:8765.
    port: 8765
    # DDS topics forwarded as they arrive (CDR bytes with their ros2msg schemas). /imu and
    # /walking/executed are left out (200 and 100 Hz: each message costs the simulation's
    # machine); add them to see them.
    topics:
      - /joint_states
      - /odom
      - /zmp/desired
      - /zmp/measured
      - /l_sole/wrench
      - /r_sole/wrench
      - /walking/footprints
      - /walking/planned_footprints
      - /walking/desired_zmp
      - /walking/root_trajectory
      - /walking/phase
      - /cmd_vel
      - /diagnostics
    # How often the graph is checked for new topics [s, wall].
    discovery_period: 0.25
    # Subscription history depth [messages]: room for 200 Hz samples while the machine is busy.
    queue_depth: 200
    # Each forwarded topic at most this often [Hz, message time]; 0 = every message. The
    # derived topics keep their own periods (tf_period, marker_period).
    max_rate: 50.0
    # Latched messages (/tf_static, /robot_description) go again to a new subscriber within
    # this period [s, wall].
    latch_period: 0.2
    # Also serve /tf, /tf_static, /robot_description and /walking/markers
    # (trajectory_manager.scene, the same as the recorder writes into the bag).
    scene: true
    # /tf at most this often [s, sim time]; 0 = every /joint_states sample.
    tf_period: 0.02
    # /walking/markers at most this often [s, sim time].
    marker_period: 0.04
    # A sole pressing with more than this vertical force is in the support polygon [N].
    contact_force: 50.0
