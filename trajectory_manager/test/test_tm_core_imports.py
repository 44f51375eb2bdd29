"""Every core module imports without rclpy (checked in a fresh interpreter)."""

import pkgutil
import subprocess
import sys

import trajectory_manager

NOT_CORE = ("node", "recorder", "bag", "mcap")


def test_core_modules_do_not_import_rclpy():
    core = [m.name for m in pkgutil.iter_modules(trajectory_manager.__path__)
            if not m.name.startswith(NOT_CORE)]
    assert {"manager", "sampling", "schedule", "store", "watchdog", "streaming"} <= set(core)
    code = ("import sys\n"
            + "".join(f"import trajectory_manager.{m}\n" for m in core)
            + "bad = [m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rcl')]\n"
            + "assert not bad, bad\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert res.returncode == 0, res.stderr
