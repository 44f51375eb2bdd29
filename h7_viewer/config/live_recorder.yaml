# The live.* parameters of the recorder with the live Foxglove server in its process
# (h7_viewer.live_recorder_node, node name recorder; `walking_demo --live` runs it as the
# demo's recorder). Its other parameters are the recorder's:
# trajectory_manager/config/recorder.yaml. Every value below is the default declared in code
# (h7_viewer/live.py, LiveConfig); SI units.
# Run: python -m h7_viewer.live_recorder_node --ros-args
#        --params-file trajectory_manager/config/recorder.yaml
#        --params-file h7_viewer/config/live_recorder.yaml
recorder:
  ros__parameters:
    live:
      # Address the WebSocket server binds to; 0.0.0.0 serves other machines too.
      host: 127.0.0.1
      # TCP port (foxglove_bridge's): connect the Foxglove app to ws://<host>:8765.
      port: 8765
      # Recorded topics also served live, as the CDR bytes the recorder received (with the
      # bag's log times). /imu and /walking/executed are left out (200 and 100 Hz); add them
      # to see them. The scene (/tf, /tf_static, /robot_description, /walking/markers) is
      # served whenever the recorder derives it (its `scene` parameter).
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
      # Each forwarded topic at most this often [Hz, message time]; 0 = every message.
      max_rate: 50.0
      # Latched messages (/tf_static, /robot_description) go again to a new subscriber
      # within this period [s, wall].
      latch_period: 0.2
