"""The core modules must not import rclpy (they run without ROS)."""

import subprocess
import sys

CORE = ["footprint_planner", "footprint_planner.planner", "footprint_planner.limits",
        "footprint_planner.command", "footprint_planner.footprint", "footprint_planner.timing",
        "footprint_planner.geometry", "footprint_planner.errors", "footprint_planner.config",
        "footprint_planner.throttle", "footprint_planner.teleop_keys",
        "footprint_planner.teleop_joy"]


def test_fp_core_does_not_import_rclpy():
    code = "import sys\n" + "".join(f"import {m}\n" for m in CORE) + \
        "assert 'rclpy' not in sys.modules, [m for m in sys.modules if 'rcl' in m]\n"
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
