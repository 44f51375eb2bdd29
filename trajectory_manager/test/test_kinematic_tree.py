"""KinematicTree: the URDF's parent -> child transforms against Pinocchio's forward kinematics."""

import numpy as np
import pytest

import h7_description as hd
from trajectory_manager.kinematic_tree import KinematicTree, quat_from_rpy, quat_multiply
from trajectory_manager.recorder_errors import InvalidUrdf


@pytest.fixture(scope="module")
def tree():
    with open(hd.urdf_path(), encoding="utf-8") as f:
        return KinematicTree(f.read())


def _world_poses(tree, q, base_xyz, base_quat):
    import pinocchio as pin

    def se3(xyz, quat):
        return pin.SE3(pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix(), np.asarray(xyz))

    world = {tree.root: se3(base_xyz, base_quat)}
    edges = {c: (p, xyz, quat) for p, c, xyz, quat in
             tree.static_transforms() + tree.moving_transforms(q)}

    def resolve(link):
        if link not in world:
            p, xyz, quat = edges[link]
            world[link] = resolve(p) * se3(xyz, quat)
        return world[link]

    return {link: resolve(link) for link in tree.links}


def test_h7_tree_shape(tree):
    assert tree.root == hd.BASE_LINK
    assert len(tree.links) == 44 and len(tree.moving) == 36 and len(tree.fixed) == 7
    assert set(tree.moving_names) == set(hd.JOINT_NAMES)
    assert {j.child for j in tree.fixed} >= {"l_sole", "r_sole", "imu_link"}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_matches_pinocchio_forward_kinematics(tree, seed):
    import pinocchio as pin

    rng = np.random.default_rng(seed)
    lower, upper, _, _ = hd.joint_limit_arrays()
    q36 = rng.uniform(lower, upper)
    base_xyz = rng.normal(size=3)
    base_quat = rng.normal(size=4)
    base_quat /= np.linalg.norm(base_quat)
    model = hd.load_pinocchio()
    data = model.createData()
    q = np.zeros(model.nq)
    q[:3], q[3:7] = base_xyz, base_quat
    for k, name in enumerate(hd.JOINT_NAMES):
        q[model.joints[model.getJointId(name)].idx_q] = q36[k]
    pin.framesForwardKinematics(model, data, q)
    poses = _world_poses(tree, q36[tree.index_of(hd.JOINT_NAMES)], base_xyz, base_quat)
    for link, pose in poses.items():
        fk = data.oMf[model.getFrameId(link)]
        assert np.abs(pose.translation - fk.translation).max() < 1e-12, link
        assert np.abs(pose.rotation - fk.rotation).max() < 1e-12, link


def test_quaternion_helpers():
    # rpy is fixed-axis X then Y then Z: Rz(yaw) Ry(pitch) Rx(roll)
    q = quat_from_rpy(0.3, -0.2, 1.1)
    expected = quat_multiply(quat_multiply(quat_from_rpy(0, 0, 1.1), quat_from_rpy(0, -0.2, 0)),
                             quat_from_rpy(0.3, 0, 0))
    assert np.allclose(q, expected)
    assert np.isclose(np.linalg.norm(q), 1.0)


PRISMATIC = """<robot name="r"><link name="a"/><link name="b"/>
<joint name="j" type="prismatic"><parent link="a"/><child link="b"/>
<origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/><axis xyz="1 0 0"/></joint></robot>"""


def test_prismatic_joint_moves_along_its_rotated_axis():
    t = KinematicTree(PRISMATIC)
    (_, _, xyz, quat), = t.moving_transforms([0.5])
    assert np.allclose(xyz, [1.0, 0.5, 0.0])
    assert np.allclose(quat, quat_from_rpy(0, 0, np.pi / 2))


@pytest.mark.parametrize("text, words", [
    ("not xml <", "not XML"),
    ("<model/>", "not <robot>"),
    ("<robot><link name='a'/><joint name='j' type='fixed'><parent link='a'/></joint></robot>",
     "lacks"),
    (PRISMATIC.replace('xyz="1 0 0" rpy', 'xyz="1 0" rpy'), "expected 3 numbers"),
    (PRISMATIC.replace('<axis xyz="1 0 0"/>', '<axis xyz="0 0 0"/>'), "zero axis"),
    ("<robot><link name='a'/><link name='b'/></robot>", "one root"),
])
def test_invalid_urdf(text, words):
    with pytest.raises(InvalidUrdf, match=words):
        KinematicTree(text)


def test_positions_must_match_the_tree(tree):
    with pytest.raises(ValueError, match="36 joints"):
        tree.moving_transforms(np.zeros(5))
    with pytest.raises(KeyError, match="missing"):
        tree.index_of(list(hd.JOINT_NAMES)[:-1])
