"""meshcat_scene: the URDF's shapes and the robot drawn in a real meshcat server."""

import numpy as np
import pytest

import h7_description as hd
from h7_viewer.meshcat_scene import MeshcatScene, pose_matrix, urdf_visuals
from trajectory_manager.kinematic_tree import quat_from_rpy
from trajectory_manager.scene import SceneParams, h7_scene


def _urdf():
    with open(hd.urdf_path(), encoding="utf-8") as f:
        return f.read()


def test_every_visual_shape_and_colour_of_the_urdf():
    vis = urdf_visuals(_urdf())
    assert len(vis) == 45
    assert {v.kind for v in vis} == {"box", "cylinder", "sphere"}
    base = [v for v in vis if v.link == "base_link"][0]
    assert base.kind == "box" and base.size == pytest.approx((0.259, 0.394, 0.458))
    assert base.rgba == pytest.approx((0.6, 0.6, 0.65, 1.0))  # material "grey"
    assert {v.rgba for v in vis} >= {(0.2, 0.3, 0.7, 1.0)}     # "blue"


def test_pose_matrix_is_the_rotation_of_the_quaternion():
    q = quat_from_rpy(0.0, 0.0, np.pi / 2)
    m = pose_matrix((1.0, 2.0, 3.0), q)
    assert np.allclose(m[:3, :3] @ [1, 0, 0], [0, 1, 0])
    assert np.allclose(m[:3, 3], [1, 2, 3]) and np.allclose(m[3], [0, 0, 0, 1])


def test_draws_into_a_real_meshcat_server():
    import meshcat

    vis = meshcat.Visualizer()
    try:
        scene = h7_scene(SceneParams(tf_period=0.0))
        view = MeshcatScene(vis, scene)
        view.build()
        assert view.draw() is False  # nothing to draw before a sample
        scene.on_odom(0, (0.0, 0.0, 0.8), (0, 0, 0, 1))
        scene.on_joint_states(0, list(hd.JOINT_NAMES), hd.reset_pose_array())
        assert view.draw() is True and view.frames_drawn == 1
        view.follow_camera((0.0, 0.0, 0.6))
        assert vis.url().startswith("http://127.0.0.1:")
    finally:
        vis.window.server_proc.kill()
        vis.window.server_proc.wait()
