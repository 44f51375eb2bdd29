"""The core modules import without rclpy (only node.py may use ROS)."""

import subprocess
import sys

CORE = ["backend", "config", "errors", "fall", "observation", "pybullet_backend", "render",
        "reference_buffer", "standing_demo", "demo", "render_video", "zmp"]


def test_core_modules_do_not_import_rclpy():
    code = ("import sys, importlib\n"
            f"for m in {CORE!r}:\n"
            "    importlib.import_module('h7_sim_bridge.' + m)\n"
            "import h7_sim_bridge\n"
            "h7_sim_bridge.PyBulletBackend\n"
            "bad = [m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rosidl_runtime_py')]\n"
            "assert not bad, bad\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_exception_hierarchy():
    from h7_sim_bridge import errors

    for name in ("InvalidReference", "InvalidPayload", "UnknownLink", "BackendClosed",
                 "InvalidConfig"):
        assert issubclass(getattr(errors, name), errors.SimBridgeError)
    assert str(errors.UnknownLink("link 'x' unknown")) == "link 'x' unknown"
