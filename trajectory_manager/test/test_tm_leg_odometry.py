"""Leg odometry against forward kinematics: a robot whose stance sole stays put is estimated
exactly, landings are chained, the yaw sources behave as documented, bad inputs raise."""

import math

import numpy as np
import pytest

import h7_description as hd
from trajectory_manager.errors import InvalidParameter
from trajectory_manager.leg_odometry import (SIDES, InvalidMeasurement, LegOdometry,
                                             OdometryParams, SoleKinematics, matrix_to_quat,
                                             rot_z, yaw_of)

WEIGHT = 560.0   # [N] about the H7's weight: what the stance sole carries


@pytest.fixture(scope="module")
def kin():
    with open(hd.urdf_path(), encoding="utf-8") as f:
        return SoleKinematics(f.read(), hd.JOINT_NAMES)


def _rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _legs(rng, scale=0.15):
    """Joint positions near the reset pose with the legs moved (a walking posture)."""
    q = np.array(hd.reset_pose_array(), float)
    lower, upper, _, _ = hd.joint_limit_arrays()
    for name in hd.LEFT_LEG + hd.RIGHT_LEG:
        k = hd.JOINT_NAMES.index(name)
        q[k] = np.clip(q[k] + rng.uniform(-scale, scale), lower[k] + 0.05, upper[k] - 0.05)
    return q


class TrueRobot:
    """Ground truth: the stance sole's pose in odom is given, the base follows from the
    joints (the same kinematics is the truth here, computed independently with Pinocchio)."""

    def __init__(self):
        import pinocchio as pin

        self.pin = pin
        self.model = hd.load_pinocchio()
        self.data = self.model.createData()
        self.fid = {s: self.model.getFrameId(f"{s}_sole") for s in SIDES}
        self.imu = self.model.getFrameId(hd.IMU_FRAME)

    def frames(self, q36):
        """{frame: (p, R)} in base_link from Pinocchio."""
        pin = self.pin
        q = np.zeros(self.model.nq)
        q[6] = 1.0
        for k, name in enumerate(hd.JOINT_NAMES):
            q[self.model.joints[self.model.getJointId(name)].idx_q] = q36[k]
        pin.framesForwardKinematics(self.model, self.data, q)
        out = {s: (self.data.oMf[self.fid[s]].translation.copy(),
                   self.data.oMf[self.fid[s]].rotation.copy()) for s in SIDES}
        out["imu"] = (self.data.oMf[self.imu].translation.copy(),
                      self.data.oMf[self.imu].rotation.copy())
        return out

    def world(self, q36, stance, stance_pos, stance_rot):
        """Base pose, sole poses in odom and the IMU quaternion for the stance sole at
        (stance_pos, stance_rot)."""
        f = self.frames(q36)
        p_bs, r_bs = f[stance]
        r_wb = stance_rot @ r_bs.T
        p_wb = stance_pos - r_wb @ p_bs
        soles = {s: (p_wb + r_wb @ f[s][0], r_wb @ f[s][1]) for s in SIDES}
        imu = matrix_to_quat(r_wb @ f["imu"][1])
        return p_wb, r_wb, soles, imu


@pytest.fixture(scope="module")
def truth():
    return TrueRobot()


def _forces(stance):
    return (WEIGHT, 0.0) if stance == "l" else (0.0, WEIGHT)


@pytest.mark.parametrize("seed", [0, 1])
def test_sole_kinematics_matches_pinocchio(kin, truth, seed):
    q = _legs(np.random.default_rng(seed), scale=0.4)
    ours = kin.solve(q)
    ref = truth.frames(q)
    for side in SIDES:
        p, r = ours[f"{side}_sole"]
        np.testing.assert_allclose(p, ref[side][0], atol=1e-12)
        np.testing.assert_allclose(r, ref[side][1], atol=1e-12)
    np.testing.assert_allclose(kin.solve(q)["imu_link"][1], ref["imu"][1], atol=1e-12)


@pytest.mark.parametrize("yaw_source", ["kinematics", "imu"])
def test_a_walk_on_fixed_stance_soles_is_estimated_exactly(kin, truth, yaw_source):
    """Six steps: each stance sole stays where it landed while the legs move (random joint
    paths, the base tilted and turning as the kinematics makes it); at each change of stance
    the estimate chains the landed sole. Every sole and the base are estimated to 1e-9 in x, y
    and orientation (z: the estimate puts each stance sole on the floor)."""
    rng = np.random.default_rng(3)
    odo = LegOdometry(kin, OdometryParams(yaw_source=yaw_source, initial_x=0.3,
                                          initial_y=-0.2, initial_yaw=0.4))
    q = _legs(rng)
    # The start: the base at (0.3, -0.2) facing 0.4 rad, the left sole loaded.
    f = truth.frames(q)
    r_wb = f["l"][1].T                      # the left sole flat on the floor
    r_wb = rot_z(0.4 - yaw_of(r_wb)) @ r_wb  # the base facing 0.4 rad
    stance = "l"
    s_pos = np.array([0.3, -0.2, 0.0]) + r_wb @ f["l"][0]
    s_rot = r_wb @ f["l"][1]
    s_pos[2] = 0.0
    _, _, _, imu = truth.world(q, stance, s_pos, s_rot)
    odo.update(0.0, q, imu, _forces(stance))
    worst = 0.0
    t = 0.01
    for step in range(6):
        for _ in range(15):
            q = q + rng.uniform(-0.01, 0.01, q.shape) * np.isin(
                hd.JOINT_NAMES, hd.LEFT_LEG + hd.RIGHT_LEG)
            p_wb, r_wb, soles, imu = truth.world(q, stance, s_pos, s_rot)
            est = odo.update(t, q, imu, _forces(stance))
            t += 0.01
            assert est.stance == stance
            for i, side in enumerate(SIDES):
                worst = max(worst, np.abs(est.sole_positions[i][:2] - soles[side][0][:2]).max(),
                            np.abs(est.sole_rotations[i] - soles[side][1]).max())
                x, y, yaw = est.soles[side]
                assert abs(x - soles[side][0][0]) < 1e-9 and abs(y - soles[side][0][1]) < 1e-9
                assert abs(math.remainder(yaw - yaw_of(soles[side][1]), 2 * math.pi)) < 1e-9
            np.testing.assert_allclose(est.base_position[:2], p_wb[:2], atol=1e-9)
            np.testing.assert_allclose(est.base_rotation, r_wb, atol=1e-9)
        # Landing: the other sole takes the load where it is (same joints, same truth); the
        # truth is anchored on it from now on, as it really is (its height above the floor
        # included: the estimate puts it on the floor, which moves only z).
        other = "r" if stance == "l" else "l"
        est = odo.update(t, q, imu, _forces(other))
        t += 0.01
        assert est.stance == other and est.landings == step + 1
        stance = other
        s_pos, s_rot = soles[other]
    assert worst < 1e-9


def test_landings_follow_the_sole_forces_with_hysteresis(kin, truth):
    odo = LegOdometry(kin, OdometryParams(contact_force=50.0, switch_margin=20.0))
    q = np.array(hd.reset_pose_array(), float)
    _, _, _, imu = truth.world(q, "l", np.zeros(3), np.eye(3))
    assert odo.update(0.0, q, imu, (300.0, 260.0)).stance == "l"
    # The right sole carries more, but by less than the margin: no change.
    assert odo.update(0.01, q, imu, (270.0, 285.0)).stance == "l"
    # A light sole never takes over, however the other reads.
    assert odo.update(0.02, q, imu, (-10.0, 40.0)).stance == "l"
    est = odo.update(0.03, q, imu, (250.0, 300.0))
    assert est.stance == "r" and est.landings == 1


def test_a_turning_stance_sole_is_seen_only_through_the_imu(kin, truth):
    """The stance sole turns 3 deg about its own origin on the floor (a rotational slip):
    the IMU yaw source follows it, the kinematic one keeps the sole's yaw (documented)."""
    q = np.array(hd.reset_pose_array(), float)
    by_source = {}
    for source in ("kinematics", "imu"):
        odo = LegOdometry(kin, OdometryParams(yaw_source=source))
        f = truth.frames(q)
        r_wb0 = f["l"][1].T                          # the left sole flat,
        r_wb0 = rot_z(-yaw_of(r_wb0)) @ r_wb0        # the base at the origin facing +x
        s_pos = r_wb0 @ f["l"][0]
        s_rot = r_wb0 @ f["l"][1]
        _, _, _, imu = truth.world(q, "l", s_pos, s_rot)
        odo.update(0.0, q, imu, _forces("l"))
        turned = rot_z(math.radians(3.0)) @ s_rot
        _, _, soles, imu = truth.world(q, "l", s_pos, turned)
        est = odo.update(0.01, q, imu, _forces("l"))
        by_source[source] = (est, soles)
    est, soles = by_source["imu"]
    for i, side in enumerate(SIDES):
        np.testing.assert_allclose(est.sole_positions[i][:2], soles[side][0][:2], atol=1e-9)
        assert abs(est.soles[side][2] - yaw_of(soles[side][1])) < 1e-9
    est, soles = by_source["kinematics"]
    assert abs(est.soles["l"][2] - yaw_of(soles["l"][1])) == pytest.approx(math.radians(3.0),
                                                                            abs=1e-9)
    # The other sole is then estimated 3 deg about the stance sole off (width 0.176 m: ~9 mm).
    off = np.linalg.norm(est.sole_positions[1][:2] - soles["r"][0][:2])
    assert off == pytest.approx(math.radians(3.0) * np.linalg.norm(
        soles["r"][0][:2] - soles["l"][0][:2]), rel=0.02)


def test_a_robot_turned_on_both_feet_turns_about_the_centre_of_their_loads(kin, truth):
    """In double support the robot is turned 6 deg on the floor about the point between its
    soles (a yaw slip of both feet, as a torque about z does in the simulator): with the IMU
    the estimate turns both soles about the centre of the normal forces and keeps them to
    1e-9; about the stance sole's origin (single-support model) it would be 9 mm off."""
    q = np.array(hd.reset_pose_array(), float)
    f = truth.frames(q)
    r_wb0 = f["l"][1].T
    r_wb0 = rot_z(-yaw_of(r_wb0)) @ r_wb0
    s_pos, s_rot = r_wb0 @ f["l"][0], r_wb0 @ f["l"][1]
    _, _, soles0, imu = truth.world(q, "l", s_pos, s_rot)
    odo = LegOdometry(kin)
    loads = (280.0, 280.0)
    odo.update(0.0, q, imu, loads)
    mid = (soles0["l"][0] + soles0["r"][0]) / 2
    for k in range(1, 7):
        turn = rot_z(math.radians(k))
        pos = mid + turn @ (soles0["l"][0] - mid)
        _, _, soles, imu = truth.world(q, "l", pos, turn @ s_rot)
        est = odo.update(0.01 * k, q, imu, loads)
    for i, side in enumerate(SIDES):
        np.testing.assert_allclose(est.sole_positions[i][:2], soles[side][0][:2], atol=1e-9)
        assert abs(est.soles[side][2] - yaw_of(soles[side][1])) < 1e-9
    moved = np.linalg.norm(soles["l"][0][:2] - soles0["l"][0][:2])
    assert moved == pytest.approx(math.radians(6) * 0.088, rel=0.05)


def test_a_tilted_base_keeps_the_estimate_on_the_kinematics(kin, truth):
    """The IMU gives roll/pitch: with the base rolled and pitched (the stance sole then on its
    edge, not flat) the estimate takes the tilt from the IMU and the other sole follows
    through the legs."""
    q = np.array(hd.reset_pose_array(), float)
    odo = LegOdometry(kin)
    f = truth.frames(q)
    r_wb = _rot_x(0.05) @ _rot_y(-0.04)
    r_wb = rot_z(-yaw_of(r_wb)) @ r_wb           # base yaw 0, as the estimate starts
    p_wb, r_wb, soles, imu = truth.world(q, "l", r_wb @ f["l"][0], r_wb @ f["l"][1])
    est = odo.update(0.0, q, imu, _forces("l"))
    np.testing.assert_allclose(est.base_rotation, r_wb, atol=1e-12)
    rel_true = soles["r"][0] - soles["l"][0]
    rel_est = est.sole_positions[1] - est.sole_positions[0]
    np.testing.assert_allclose(rel_est, rel_true, atol=1e-12)
    # Leaving the IMU out (an upright base assumed) would put the right sole elsewhere.
    flat = r_wb.T @ (f["r"][0] - f["l"][0])
    assert np.linalg.norm(flat - rel_true) > 5e-3


def test_invalid_inputs_raise(kin):
    odo = LegOdometry(kin)
    q = np.array(hd.reset_pose_array(), float)
    with pytest.raises(InvalidMeasurement):
        odo.update(0.0, q[:-1], (0, 0, 0, 1), (300.0, 300.0))
    bad = q.copy()
    bad[3] = np.nan
    with pytest.raises(InvalidMeasurement):
        odo.update(0.0, bad, (0, 0, 0, 1), (300.0, 300.0))
    with pytest.raises(InvalidMeasurement):
        odo.update(0.0, q, (0, 0, 0, 0), (300.0, 300.0))
    with pytest.raises(InvalidMeasurement):
        odo.update(0.0, q, (0, 0, 0, 1), (math.inf, 300.0))
    with pytest.raises(InvalidParameter):
        LegOdometry(kin, OdometryParams(yaw_source="compass"))
    with pytest.raises(InvalidParameter):
        LegOdometry(kin, OdometryParams(switch_margin=-1.0))
    with pytest.raises(InvalidParameter):
        LegOdometry(kin, OdometryParams(publish_period=0.0))


def test_quaternion_round_trip():
    rng = np.random.default_rng(0)
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        q *= np.sign(q[3])
        np.testing.assert_allclose(matrix_to_quat(hd.quaternion_matrix(q)), q, atol=1e-12)
