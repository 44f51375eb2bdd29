"""The URDF is what the builder makes from the source numbers, and every tool accepts it."""

import math
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import h7_description as h7
from h7_description import urdf_builder


@pytest.fixture(scope="module")
def urdf():
    return ET.parse(h7.urdf_path()).getroot()


def test_committed_urdf_is_up_to_date():
    with open(h7.urdf_path()) as f:
        assert f.read() == urdf_builder.build_urdf(), "run: python -m h7_description.urdf_builder"


def test_36_revolute_joints_with_source_limits(urdf):
    revolute = [j for j in urdf.findall("joint") if j.get("type") == "revolute"]
    assert len(revolute) == 36
    by_name = {j.get("name"): j for j in revolute}
    assert set(by_name) == set(h7.JOINT_NAMES)
    for src in h7.source_model()["joints"]:
        j = by_name[h7.SOURCE_TO_URDF_JOINT[src["name"]]]
        lim = j.find("limit")
        assert float(lim.get("lower")) == pytest.approx(math.radians(src["lower_deg"]), abs=1e-9)
        assert float(lim.get("upper")) == pytest.approx(math.radians(src["upper_deg"]), abs=1e-9)
        assert float(lim.get("velocity")) > 0
        axis = [float(v) for v in j.find("axis").get("xyz").split()]
        assert axis == pytest.approx(src["axis"])


def test_total_mass_and_valid_inertias(urdf):
    total = 0.0
    for link in urdf.findall("link"):
        inertial = link.find("inertial")
        assert inertial is not None, link.get("name")
        m = float(inertial.find("mass").get("value"))
        total += m
        i = inertial.find("inertia")
        ixx, iyy, izz = (float(i.get(k)) for k in ("ixx", "iyy", "izz"))
        assert min(ixx, iyy, izz) > 0
        # Principal moments of a real body satisfy the triangle inequality.
        assert ixx + iyy >= izz and iyy + izz >= ixx and izz + ixx >= iyy
    assert total == pytest.approx(48.78, rel=0.005)


def test_leg_links_have_capsules_and_sole_plates(urdf):
    links = {link.get("name"): link for link in urdf.findall("link")}
    for side in "lr":
        for name in ("thigh_link", "shank_link"):
            shapes = [c.find("geometry")[0].tag for c in links[f"{side}_{name}"].findall("collision")]
            assert sorted(shapes) == ["cylinder", "sphere", "sphere"]
        for name in ("foot_link", "toe_link"):
            shapes = [c.find("geometry")[0].tag for c in links[f"{side}_{name}"].findall("collision")]
            assert shapes == ["box"]
    for frame in ("l_sole", "r_sole", "imu_link", "l_ankle_ft", "r_ankle_ft"):
        assert frame in links


def test_check_urdf_accepts_it():
    tool = shutil.which("check_urdf") or os.path.join(os.path.dirname(sys.executable), "check_urdf")
    if not os.path.exists(tool):
        pytest.fail("check_urdf (from the cmeel-urdfdom wheel) is not installed")
    out = subprocess.run([tool, h7.urdf_path()], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "Successfully Parsed XML" in out.stdout


def test_paths_exist():
    for path in (h7.urdf_path(), h7.config_path("joint_limits.yaml"),
                 h7.config_path("robot.yaml"), h7.data_path("h7_kinematics.json")):
        assert os.path.isfile(path), path


def test_groups_cover_all_joints_once():
    joined = [n for g in h7.JOINT_GROUPS.values() for n in g]
    assert sorted(joined) == sorted(h7.JOINT_NAMES)
    assert len(set(joined)) == 36


def test_limit_arrays_follow_requested_order():
    lower, upper, vel, eff = h7.joint_limit_arrays(h7.LEFT_LEG)
    assert lower.shape == (7,) and np.all(upper > lower) and np.all(vel > 0) and np.all(eff > 0)
    assert lower[3] == 0.0 and upper[3] == pytest.approx(math.radians(150))


def test_describe_prints_the_mapping(capsys):
    from h7_description import describe

    assert describe.main(["--markdown"]) == 0
    out = capsys.readouterr().out
    assert "| l_hip_yaw | lleg-crotch-y |" in out


def test_reset_pose_is_inside_the_joint_ranges():
    lower, upper, _, _ = h7.joint_limit_arrays()
    q = h7.reset_pose_array()
    assert np.all(q >= lower) and np.all(q <= upper)
