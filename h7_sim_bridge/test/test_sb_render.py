"""Offscreen rendering and the render_video entry point."""

import numpy as np
import pytest

import h7_description as hd
from h7_sim_bridge import InvalidReference
from h7_sim_bridge.pybullet_backend import PyBulletBackend
from h7_sim_bridge.render import Camera, render_frames, render_image, write_gif
from h7_sim_bridge import render_video


def test_render_image_shows_the_robot():
    with PyBulletBackend() as b:
        img = render_image(b, Camera(width=80, height=60))
        assert img.shape == (60, 80, 3) and img.dtype == np.uint8
        # The blue legs are in the picture (not just sky and floor).
        blue = (img[..., 2] > 120) & (img[..., 0] < 80)
        assert blue.sum() > 20


def test_render_frames_follows_script(tmp_path):
    with PyBulletBackend() as b:
        q = np.tile(hd.reset_pose_array(), (100, 1))
        q[:, hd.JOINT_NAMES.index("l_shoulder_pitch")] = np.linspace(0, 0.2, 100)
        frames = render_frames(b, q, fps=100, camera=Camera(width=40, height=30))
        assert len(frames) == 10
        assert b.time == pytest.approx(0.1)
        assert b.observe().joint_positions[hd.JOINT_NAMES.index("l_shoulder_pitch")] > 0.15
        with pytest.raises(InvalidReference, match=r"\(3, 4\)"):
            render_frames(b, np.zeros((3, 4)))
    path = write_gif(frames, str(tmp_path / "a.gif"), fps=10)
    assert open(path, "rb").read(3) == b"GIF"
    with pytest.raises(InvalidReference, match="no frames"):
        write_gif([], str(tmp_path / "b.gif"))


def test_render_video_cli_with_script(tmp_path):
    q, dq = render_video.wave_script(0.2)
    np.savez(tmp_path / "s.npz", positions=q, velocities=dq, dt=1e-3)
    out = tmp_path / "v.gif"
    assert render_video.main(["--out", str(out), "--script", str(tmp_path / "s.npz"),
                              "--fps", "20", "--width", "40", "--height", "30"]) == 0
    from PIL import Image

    # (PIL merges identical consecutive frames, the arm only starts moving)
    assert 2 <= Image.open(out).n_frames <= 4
