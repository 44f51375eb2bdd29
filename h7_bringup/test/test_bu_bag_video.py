"""bag_video: a GIF of a bag, 640 x 480, the camera following the robot through a turn."""

import math

import numpy as np
import pytest

import h7_description as hd
from h7_bringup.bag_video import render_bag, smoothed_heading
from trajectory_manager.recorder import BagWriter


def _quat_yaw(yaw):
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)}


@pytest.fixture(scope="module")
def turning_bag(tmp_path_factory):
    """3 s: the robot walks 1.5 m along x while turning 90 degrees left (kinematic only)."""
    path = tmp_path_factory.mktemp("bag_video") / "turn.mcap"
    q = hd.reset_pose_array().tolist()
    with BagWriter(path) as w:
        for k in range(0, 301):
            ns = 10_000_000 * k
            stamp = {"sec": ns // 10**9, "nanosec": ns % 10**9}
            w.write_message("/joint_states", "sensor_msgs/msg/JointState", {
                "header": {"stamp": stamp}, "name": list(hd.JOINT_NAMES), "position": q}, ns)
            w.write_message("/odom", "nav_msgs/msg/Odometry", {
                "header": {"stamp": stamp, "frame_id": "odom"},
                "pose": {"pose": {"position": {"x": 0.005 * k, "y": 0.0, "z": 0.78},
                                  "orientation": _quat_yaw(math.pi / 2 * k / 300)}}}, ns)
    return str(path)


def test_smoothed_heading_follows_the_yaw_without_the_sway():
    t = np.arange(0, 4, 0.01)
    yaw = 0.5 * t + 0.05 * np.sin(2 * np.pi * t)      # a turn plus a 1 Hz sway
    quats = np.array([[0, 0, math.sin(a / 2), math.cos(a / 2)] for a in yaw])
    h = smoothed_heading(t, quats, [1.0, 2.0, 3.0], window=1.0)
    assert h == pytest.approx([0.5, 1.0, 1.5], abs=2e-3)


def test_gif_is_640x480_and_keeps_the_robot_in_the_middle(turning_bag, tmp_path):
    from PIL import Image

    out = render_bag(turning_bag, str(tmp_path / "turn.gif"), fps=1.0)
    gif = Image.open(out)
    assert gif.size == (640, 480) and gif.n_frames == 3
    for k in range(gif.n_frames):
        gif.seek(k)
        img = np.asarray(gif.convert("RGB"), float)
        # the legs are the URDF's blue: where are they in the picture?
        blue = (img[..., 2] > img[..., 0] + 60) & (img[..., 2] > 120)
        assert blue.sum() > 500, k                       # big enough to tell the limbs apart
        cols = np.nonzero(blue)[1]
        assert 0.35 * 640 < cols.mean() < 0.65 * 640, (k, cols.mean())
