# Parameters of the browser view (h7_viewer.meshcat_node, node name meshcat_view).
# Run: python -m h7_viewer.meshcat_node --ros-args --params-file config/meshcat_view.yaml
# Every value below is the default declared in code (h7_viewer/meshcat_node.py).
meshcat_view:
  ros__parameters:
    use_sim_time: true
    # Redraws at most this often [Hz, wall time], when new /joint_states or /odom arrived.
    rate: 30.0
    # The camera follows the robot's root (x, y).
    follow: true
    # If set, the page's address is written into this file (the demo: out/demo/view_url.txt).
    url_file: ""
