"""Vectorised FK agrees with Pinocchio; leg IK round-trips to 1e-6 m; unreachable is reported."""

import numpy as np
import pinocchio as pin
import pytest

import h7_description as h7
from pattern_generator.kinematics import forward_kinematics, frame_positions, load_robot_model
from pattern_generator.leg_ik import LegIK
from pattern_generator.rotations import rpy_to_matrix


@pytest.fixture(scope="module")
def model():
    return load_robot_model()


def _random_legs(n, rng):
    q = np.tile(h7.reset_pose_array(), (n, 1))
    for leg in (h7.LEFT_LEG, h7.RIGHT_LEG):
        cols = [h7.JOINT_NAMES.index(j) for j in leg]
        q[:, cols[:6]] += rng.uniform(-0.3, 0.3, (n, 6))
        q[:, cols[3]] = np.abs(q[:, cols[3]]) + 0.2
    return q


def test_fk_matches_pinocchio(model):
    rng = np.random.default_rng(3)
    pm = h7.load_pinocchio()
    data = pm.createData()
    lower, upper, _, _ = h7.joint_limit_arrays()
    q = rng.uniform(lower, upper, (5, 36))
    root = rng.normal(size=(5, 3))
    rot = rpy_to_matrix(rng.uniform(-0.5, 0.5, (5, 3)))
    pos, r = forward_kinematics(model, root, rot, q)
    for k in range(5):
        qq = pin.neutral(pm)
        qq[:3] = root[k]
        qq[3:7] = pin.Quaternion(rot[k]).coeffs()
        for i, name in enumerate(h7.JOINT_NAMES):
            qq[pm.joints[pm.getJointId(name)].idx_q] = q[k, i]
        pin.framesForwardKinematics(pm, data, qq)
        for i, b in enumerate(model.bodies):
            f = data.oMf[pm.getFrameId(b.name)]
            assert np.allclose(f.translation, pos[k, i], atol=1e-12)
            assert np.allclose(f.rotation, r[k, i], atol=1e-12)
        sole = data.oMf[pm.getFrameId("l_sole")].translation
        assert np.allclose(frame_positions(model, pos, r, "l_sole")[k], sole, atol=1e-12)
    assert model.total_mass == pytest.approx(48.775, abs=0.01)


@pytest.mark.parametrize("side", ["l", "r"])
def test_ik_round_trip(model, side):
    rng = np.random.default_rng(5)
    n = 500
    q = _random_legs(n, rng)
    root = rng.normal(size=(n, 3))
    rot = rpy_to_matrix(rng.uniform(-0.3, 0.3, (n, 3)))
    pos, r = forward_kinematics(model, root, rot, q)
    foot = model.body_index(h7.FOOT_LINKS[side])
    sole_p = frame_positions(model, pos, r, h7.SOLE_FRAMES[side])
    res = LegIK(side).solve(root, rot, sole_p, r[:, foot])
    assert res.ok.all()
    cols = [h7.JOINT_NAMES.index(j) for j in (h7.LEFT_LEG if side == "l" else h7.RIGHT_LEG)]
    q2 = q.copy()
    q2[:, cols] = res.q
    pos2, r2 = forward_kinematics(model, root, rot, q2)
    assert np.abs(frame_positions(model, pos2, r2, h7.SOLE_FRAMES[side]) - sole_p).max() < 1e-6
    assert np.abs(r2[:, foot] - r[:, foot]).max() < 1e-6
    assert np.abs(res.q - q[:, cols]).max() < 1e-9


def test_ik_reports_unreachable_soles():
    ik = LegIK("l")
    n = 3
    root = np.tile([0.0, 0.0, 0.52], (n, 1))
    rot = np.tile(np.eye(3), (n, 1, 1))
    sole = np.array([[0.0, 0.088, 0.0], [0.0, 0.088, -0.2], [0.6, 0.088, 0.0]])
    res = ik.solve(root, rot, sole, rot)
    assert res.ok.tolist() == [True, False, False]
    assert np.all(np.isfinite(res.q))
