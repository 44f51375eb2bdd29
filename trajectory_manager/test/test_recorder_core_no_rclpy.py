"""The recorder's and bag tool's core modules never import rclpy."""

import subprocess
import sys

CORE = ["mcap_schema", "recorder", "recorder_errors", "bag_reader", "bag", "bag_plots",
        "kinematic_tree", "scene"]


def test_core_modules_do_not_import_rclpy():
    code = (
        "import sys\n"
        + "".join(f"import trajectory_manager.{m}\n" for m in CORE)
        + "assert 'rclpy' not in sys.modules, sorted(m for m in sys.modules if 'rcl' in m)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
