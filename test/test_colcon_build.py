"""Every package builds with colcon and their executables land where `ros2 run` looks."""

import os
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
from test_cores_without_ros import PACKAGES  # noqa: E402


def test_colcon_build_installs_entry_points(tmp_path):
    colcon = os.path.join(os.path.dirname(sys.executable), "colcon")
    if not os.path.exists(colcon):
        pytest.fail("colcon (colcon-core + colcon-ros) is not installed in the venv")
    env = dict(os.environ)
    env.pop("AMENT_PREFIX_PATH", None)
    # Build copies of the packages so the source tree stays clean.
    src = tmp_path / "src"
    for p in PACKAGES:
        shutil.copytree(os.path.join(ROOT, p), src / p,
                        ignore=shutil.ignore_patterns("*.egg-info", "__pycache__", "test"))
    out = subprocess.run(
        [colcon, "build", "--base-paths", str(src), "--build-base", str(tmp_path / "build"),
         "--install-base", str(tmp_path / "install"), "--event-handlers", "console_direct-"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    install = tmp_path / "install"
    for pkg, exe in (("h7_description", "describe"),
                     ("pattern_generator", "pattern_generator_node"),
                     ("footprint_planner", "footprint_planner_node"),
                     ("trajectory_manager", "trajectory_manager_node"),
                     ("h7_sim_bridge", "h7_sim_bridge_node"),
                     ("h7_viewer", "foxglove_server"), ("h7_viewer", "meshcat_view"),
                     ("h7_bringup", "walking_demo")):
        path = install / pkg / "lib" / pkg / exe
        assert path.is_file(), f"{path} missing"
        marker = install / pkg / "share" / "ament_index" / "resource_index" / "packages" / pkg
        assert marker.is_file()
        assert (install / pkg / "share" / pkg / "package.xml").is_file()
    assert (install / "h7_description" / "share" / "h7_description" / "urdf" / "h7.urdf").is_file()
    assert (install / "h7_bringup" / "share" / "h7_bringup" / "config"
            / "fastdds_robot.xml").is_file()
    # Run an installed executable the way `ros2 run h7_description describe` would, with the
    # installed package found through the ament index (not the source tree).
    env["AMENT_PREFIX_PATH"] = os.pathsep.join(str(install / p) for p in PACKAGES)
    exe = install / "h7_description" / "lib" / "h7_description" / "describe"
    run = subprocess.run([sys.executable, str(exe)], env=env, capture_output=True, text=True,
                         timeout=120, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "l_hip_yaw" in run.stdout and "48.775" in run.stdout
