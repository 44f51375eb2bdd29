"""Every module of online_balancer imports without rclpy (found by walking the package)."""

import os
import pkgutil
import subprocess
import sys

import online_balancer


def test_every_module_imports_without_rclpy():
    mods = [m.name for m in pkgutil.iter_modules([os.path.dirname(online_balancer.__file__)])]
    assert {"balancer", "gains", "kinematics", "zmp_distribution"} <= set(mods)
    code = ("import sys, importlib\n"
            f"for m in {mods!r}:\n"
            "    importlib.import_module('online_balancer.' + m)\n"
            "bad = [m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rosidl_runtime_py')]\n"
            "assert not bad, bad\n")
    subprocess.run([sys.executable, "-c", code], check=True)
