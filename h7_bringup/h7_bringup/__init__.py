"""Bring-up of the H7 walking system: what starts the packages together and reports on them.

- ``launch``: the walking nodes as processes (the stand-in for ``ros2 launch`` on a PyPI-only
  install), each with its package's YAML, on a private ROS_DOMAIN_ID;
- ``walking_demo``: ``make demo`` (scenarios, the monitor node, the metrics and reports);
- ``hosts`` and ``lossy_link``: the system across network namespaces (operator, brain, robot);
- ``bag_video``, ``upper_body_report``, ``progress``, ``scripted_teleop_node``: the demo's
  video, its upper-body report, the live progress line and a scripted /cmd_vel source.
"""
