"""Pinocchio and PyBullet load the H7 and agree with the source model and with each other."""

import numpy as np
import pinocchio as pin
import pybullet as p
import pytest

import h7_description as h7


@pytest.fixture(scope="module")
def model():
    return h7.load_pinocchio()


def _q(model, pose):
    q = pin.neutral(model)
    for name, value in pose.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    return q


def test_pinocchio_model(model):
    assert model.nq == 7 + 36 and model.nv == 6 + 36
    assert sum(i.mass for i in model.inertias) == pytest.approx(48.78, rel=0.005)


def test_zero_pose_joint_origins_match_source(model):
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    for src in h7.source_model()["joints"]:
        jid = model.getJointId(h7.SOURCE_TO_URDF_JOINT[src["name"]])
        assert np.linalg.norm(data.oMi[jid].translation - src["origin"]) < 1e-3, src["name"]


def test_reset_pose_hip_height_and_flat_soles(model):
    data = model.createData()
    pin.framesForwardKinematics(model, data, _q(model, h7.reset_pose()))
    for side in "lr":
        sole = data.oMf[model.getFrameId(h7.SOLE_FRAMES[side])]
        hip = data.oMi[model.getJointId(f"{side}_hip_pitch")]
        assert hip.translation[2] - sole.translation[2] == pytest.approx(0.643, abs=0.002)
        assert np.allclose(sole.rotation, np.eye(3), atol=1e-4)


def test_pybullet_loads_with_same_mass():
    client = p.connect(p.DIRECT)
    try:
        body = h7.load_pybullet(client)
        n = p.getNumJoints(body, physicsClientId=client)
        revolute = [i for i in range(n)
                    if p.getJointInfo(body, i, physicsClientId=client)[2] == p.JOINT_REVOLUTE]
        assert len(revolute) == 36
        mass = sum(p.getDynamicsInfo(body, i, physicsClientId=client)[0] for i in range(-1, n))
        assert mass == pytest.approx(48.78, rel=0.005)
    finally:
        p.disconnect(client)


def _pybullet_com(client, body, index_of, pose):
    for name, value in pose.items():
        p.resetJointState(body, index_of[name], value, physicsClientId=client)
    n = p.getNumJoints(body, physicsClientId=client)
    total, weighted = 0.0, np.zeros(3)
    base_pos, _ = p.getBasePositionAndOrientation(body, physicsClientId=client)
    # getBasePositionAndOrientation returns the base's inertial frame (its COM).
    m = p.getDynamicsInfo(body, -1, physicsClientId=client)[0]
    total += m
    weighted += m * np.array(base_pos)
    states = p.getLinkStates(body, list(range(n)), physicsClientId=client)
    for i in range(n):
        m = p.getDynamicsInfo(body, i, physicsClientId=client)[0]
        total += m
        weighted += m * np.array(states[i][0])
    return weighted / total


def test_pinocchio_and_pybullet_com_agree(model):
    rng = np.random.default_rng(7)
    lower, upper, _, _ = h7.joint_limit_arrays()
    data = model.createData()
    client = p.connect(p.DIRECT)
    try:
        body = h7.load_pybullet(client, base_position=(0, 0, 0))
        index_of = {}
        for i in range(p.getNumJoints(body, physicsClientId=client)):
            info = p.getJointInfo(body, i, physicsClientId=client)
            index_of[info[1].decode()] = i
        for _ in range(10):
            pose = dict(zip(h7.JOINT_NAMES, rng.uniform(lower, upper)))
            # loadURDF put base_link's frame at the origin: Pinocchio's neutral root.
            q = _q(model, pose)
            com_pin = pin.centerOfMass(model, data, q)
            com_pb = _pybullet_com(client, body, index_of, pose)
            assert np.linalg.norm(com_pin - com_pb) < 1e-3
    finally:
        p.disconnect(client)
