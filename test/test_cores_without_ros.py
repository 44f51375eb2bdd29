"""Every core module of every package imports without rclpy: the modules are found by walking
each package (a new module is covered without editing this test). The ROS side is, by naming
rule, the node modules (``node``, ``*_node``), their shared ``node_util``, walking_common's
``messages`` (message field conversions) and h7_bringup's ``walking_demo`` (the system
launcher and its monitor node) and ``start_gate`` (the launcher's paused start)."""

import os
import pkgutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGES = ("walking_common", "h7_description", "online_balancer", "footprint_planner",
            "pattern_generator", "trajectory_manager", "h7_sim_bridge", "h7_viewer", "h7_bringup")
ROS_SIDE = {"node", "node_util", "messages", "walking_demo", "start_gate"}
ROS_MODULES = ("rclpy", "rosidl_runtime_py", "rosidl_parser")


def _is_ros_side(name):
    return name in ROS_SIDE or name.endswith("_node")


def core_modules(package):
    """Dotted names of the package's modules that are not on the ROS side."""
    path = os.path.join(ROOT, package, package)
    return [f"{package}.{m.name}" for m in pkgutil.iter_modules([path])
            if not _is_ros_side(m.name) and not m.name.startswith("_")]


def test_the_makefile_lists_these_packages():
    with open(os.path.join(ROOT, "Makefile")) as f:
        line = next(x for x in f if x.startswith("PACKAGES :="))
    assert set(line.split(":=")[1].split()) == set(PACKAGES)


def test_pytest_collects_every_package_test_folder():
    import configparser

    ini = configparser.ConfigParser()
    ini.read(os.path.join(ROOT, "pytest.ini"))
    paths = set(ini["pytest"]["testpaths"].split())
    folders = {f"{p}/test" for p in PACKAGES if os.path.isdir(os.path.join(ROOT, p, "test"))}
    assert folders - paths == set(), "package tests that `make test` never runs"


@pytest.mark.parametrize("package", PACKAGES)
def test_core_modules_import_without_rclpy(package):
    modules = core_modules(package)
    assert modules, package
    code = ("import importlib, sys\n"
            f"for m in {[package] + modules!r}:\n"
            "    importlib.import_module(m)\n"
            f"bad = sorted(m for m in sys.modules if m.split('.')[0] in {ROS_MODULES!r})\n"
            "print(' '.join(bad))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "", f"{package} core pulls in {out.stdout.strip()}"
