"""PyBulletBackend: grounded reset, standing, servo tracking, sensors, payload, falls."""

import math

import numpy as np
import pybullet as p
import pytest

import h7_description as hd
from h7_sim_bridge import (
    BackendClosed,
    InvalidPayload,
    InvalidReference,
    SimConfig,
    UnknownLink,
)
from h7_sim_bridge.pybullet_backend import PyBulletBackend

G = 9.81
J = {n: i for i, n in enumerate(hd.JOINT_NAMES)}


def _total_mass(b):
    c, r = b.client_id, b.robot_id
    return sum(p.getDynamicsInfo(r, i, physicsClientId=c)[0]
               for i in range(-1, p.getNumJoints(r, physicsClientId=c)))


def _com_xy(b):
    c, r = b.client_id, b.robot_id
    m = [p.getDynamicsInfo(r, -1, physicsClientId=c)[0]]
    x = [p.getBasePositionAndOrientation(r, physicsClientId=c)[0]]
    for i in range(p.getNumJoints(r, physicsClientId=c)):
        m.append(p.getDynamicsInfo(r, i, physicsClientId=c)[0])
        x.append(p.getLinkState(r, i, computeForwardKinematics=1, physicsClientId=c)[0])
    m, x = np.array(m), np.array(x)
    return (m[:, None] * x).sum(0)[:2] / m.sum()


@pytest.fixture(scope="module")
def backend():
    b = PyBulletBackend(SimConfig())
    yield b
    b.close()


def test_reset_puts_soles_on_the_ground(backend):
    obs = backend.reset()
    np.testing.assert_allclose(obs.sole_positions[:, 2], 0.0, atol=1e-6)
    # h7_description: in the reset pose the soles are 0.543 m below base_link.
    assert obs.base_position[2] == pytest.approx(0.543, abs=1e-3)
    assert backend.standing_height == pytest.approx(obs.base_position[2])
    assert obs.time == 0.0
    lower = hd.joint_limit_arrays()[0]
    upper = hd.joint_limit_arrays()[1]
    expected = np.clip(hd.reset_pose_array(), lower, upper)  # finger3 0 is out of range
    np.testing.assert_allclose(obs.joint_positions, expected, atol=1e-9)


def test_standing_still_sensors(backend):
    backend.reset()
    heights = []
    for _ in range(20):
        backend.step(100)
        obs = backend.observe()
        heights.append(obs.base_position[2])
    assert obs.time == pytest.approx(2.0)
    assert np.ptp(heights) < 0.01
    assert not obs.fall.fallen and math.degrees(obs.fall.tilt) < 2.0
    assert obs.foot_contact.all()
    assert set(obs.ground_links) <= set(hd.FOOT_LINKS.values()) | set(hd.TOE_LINKS.values())
    # The feet carry the whole weight; the ZMP of a static robot is under its centre of mass.
    assert obs.sole_forces[:, 2].sum() == pytest.approx(_total_mass(backend) * G, rel=0.02)
    assert obs.zmp_valid
    # PyBullet's solver redistributes the load between the feet from tick to tick (about 1 cm
    # of ZMP jitter in double support): compare the mean over 0.2 s.
    zmp = []
    for _ in range(200):
        backend.step()
        zmp.append(backend.observe().zmp[:2])
    np.testing.assert_allclose(np.mean(zmp, axis=0), _com_xy(backend), atol=0.003)
    # IMU at rest: specific force +g up in the (upright) imu frame, no rotation.
    np.testing.assert_allclose(obs.imu_linear_acceleration, [0, 0, G], atol=0.3)
    np.testing.assert_allclose(obs.imu_angular_velocity, 0.0, atol=0.02)
    np.testing.assert_allclose(np.abs(obs.imu_orientation[3]), 1.0, atol=1e-3)
    assert obs.leg_self_collisions == () and obs.self_collisions == ()


def test_servo_tracking_of_moving_references(backend):
    """Arm swing and a knee bend (feet flat): the measured error stays below 0.5 deg."""
    backend.reset()
    q0 = backend.joint_references[0]
    n, dt = 1000, backend.timestep
    t = dt * np.arange(1, n + 1)
    w = 2 * np.pi * 0.5
    q = np.tile(q0, (n, 1))
    dq = np.zeros_like(q)
    # Smooth from rest (a velocity step would be a servo transient, not a tracking error).
    q[:, J["l_shoulder_pitch"]] += 0.5 * (1 - np.cos(w * t))
    dq[:, J["l_shoulder_pitch"]] = 0.5 * w * np.sin(w * t)
    bend, dbend = 0.2 * (1 - np.cos(w * t)), 0.2 * w * np.sin(w * t)
    for s in "lr":
        q[:, J[f"{s}_knee_pitch"]] += bend
        dq[:, J[f"{s}_knee_pitch"]] += dbend
        for jn in ("hip_pitch", "ankle_pitch"):
            q[:, J[f"{s}_{jn}"]] -= bend / 2
            dq[:, J[f"{s}_{jn}"]] -= dbend / 2
    err = np.zeros((n, 36))
    for k in range(n):
        backend.set_joint_references(q[k], dq[k])
        backend.step()
        err[k] = backend.observe().joint_positions - q[k]
    err = np.abs(err)
    # The unreachable finger3 reference (clamped) is not a tracking error.
    assert np.degrees(err[:, :14].max()) < 0.5
    assert np.degrees(err[:, 14:28].max()) < 0.5
    assert not backend.observe().fall.fallen


def test_bad_references_raise_and_keep_previous(backend):
    backend.reset()
    before = backend.joint_references
    q = np.array(before[0])
    q[3] = np.nan
    with pytest.raises(InvalidReference, match="l_knee_pitch"):
        backend.set_joint_references(q)
    with pytest.raises(InvalidReference, match=r"\(35,\)"):
        backend.set_joint_references(np.zeros(35))
    np.testing.assert_array_equal(backend.joint_references[0], before[0])
    # Out-of-range references are clamped to the joint limits.
    lower, upper, vmax, _ = hd.joint_limit_arrays()
    backend.set_joint_references(upper + 1.0, vmax * 10)
    np.testing.assert_array_equal(backend.joint_references[0], upper)
    np.testing.assert_array_equal(backend.joint_references[1], vmax)
    backend.reset()


def test_observation_is_read_only(backend):
    obs = backend.reset()
    with pytest.raises(ValueError):
        obs.joint_positions[0] = 1.0


def _mean_vertical_load(b, ticks=100):
    f = []
    for _ in range(ticks):
        b.step()
        f.append(b.observe().sole_forces[:, 2].sum())
    return float(np.mean(f))


def test_payload_adds_its_weight(backend):
    backend.reset()
    backend.step(300)
    try:
        f0 = _mean_vertical_load(backend)
        backend.attach_payload(5.0, hd.HAND_LINKS["r"], (0.0, 0.0, -0.18))
        assert backend.payload == (5.0, "r_hand_link", (0.0, 0.0, -0.18))
        backend.step(300)
        assert _mean_vertical_load(backend) - f0 == pytest.approx(5.0 * G, rel=0.05)
        assert not backend.observe().fall.fallen
    finally:
        backend.attach_payload(0.0, hd.HAND_LINKS["r"], (0, 0, 0))  # m = 0 clears
    assert backend.payload is None
    backend.step(300)
    assert _mean_vertical_load(backend) == pytest.approx(f0, rel=0.02)


@pytest.mark.parametrize("mass, link, pos, exc, text", [
    (-1.0, "r_hand_link", (0, 0, 0), InvalidPayload, "-1"),
    (float("nan"), "r_hand_link", (0, 0, 0), InvalidPayload, "nan"),
    (1e3, "r_hand_link", (0, 0, 0), InvalidPayload, "1000"),
    (1.0, "r_hand_link", (5, 0, 0), InvalidPayload, "5"),
    (1.0, "r_hand_link", (0, 0), InvalidPayload, "0"),
    (1.0, "no_such_link", (0, 0, 0), UnknownLink, "no_such_link"),
])
def test_bad_payload_rejected(backend, mass, link, pos, exc, text):
    with pytest.raises(exc, match=text):
        backend.attach_payload(mass, link, pos)
    assert backend.payload is None


def test_lying_robot_is_a_fall():
    with PyBulletBackend() as b:
        a = math.pi / 4  # pitched 90 deg: lying on its back/front
        b.reset(base_position=(0.0, 0.0, 0.25), base_orientation=(0, math.sin(a), 0, math.cos(a)))
        b.step(400)
        obs = b.observe()
        assert obs.fall.fallen
        assert any("tilt" in r for r in obs.fall.reasons)
        assert any("ground contact" in r for r in obs.fall.reasons)


def test_leg_self_collision_reported():
    with PyBulletBackend() as b:
        b.reset(base_position=(0.0, 0.0, 1.5))
        # Hold the base in the air and swing both legs inwards (adduction).
        p.createConstraint(b.robot_id, -1, -1, -1, p.JOINT_FIXED, (0, 0, 0), (0, 0, 0),
                           p.getBasePositionAndOrientation(b.robot_id,
                                                           physicsClientId=b.client_id)[0],
                           physicsClientId=b.client_id)
        q = np.array(b.joint_references[0])
        q[J["l_hip_roll"]] = -0.2
        q[J["r_hip_roll"]] = -0.2  # the right roll axis is mirrored (-x)
        b.set_joint_references(q)
        b.step(600)
        obs = b.observe()
        assert obs.leg_self_collisions
        assert all(a.startswith(("l_", "r_")) for pair in obs.leg_self_collisions for a in pair)
        # Neither the default thresholds count it as a fall, nor does the robot touch ground.
        assert not obs.fall.fallen


def test_step_time_and_close():
    b = PyBulletBackend()
    b.step(10)
    assert b.time == pytest.approx(0.01)
    assert b.ticks == 10
    b.close()
    with pytest.raises(BackendClosed):
        b.step()
    b.close()  # idempotent
