"""Trajectory validation: each check fails where it must, with the exact failure, and normal
walking passes."""

import os
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
import yaml

import h7_description as h7
from pattern_generator.bench import connected_case
from pattern_generator.collision import PAIRS, LegCollisionChecker
from pattern_generator.connection import connection_state
from pattern_generator.errors import ValidationFailed
from pattern_generator.generator import PatternGenerator, generate_from_standing, standing_state
from pattern_generator.leg_ik import LegIK
from pattern_generator.rotations import yaw_to_matrix
from pattern_generator.validation import (Failure, ValidationMargins, validate,
                                          validate_or_raise)
from pg_helpers import forward_steps

GEN = PatternGenerator()
MARGINS = ValidationMargins()
LOWER, UPPER, VELOCITY, _ = h7.joint_limit_arrays()
COL = {n: i for i, n in enumerate(h7.JOINT_NAMES)}
LEFT_COLS = [COL[n] for n in h7.LEFT_LEG]


@pytest.fixture(scope="module")
def walk():
    _, conn, steps = connected_case(GEN, 1.0)
    return GEN.generate(conn, steps)


def _with(traj, **arrays):
    return replace(traj, **arrays)


# ------------------------------------------------------------------------- normal walk
def test_connected_forward_walk_passes(walk):
    result = validate(walk)
    assert result.ok and result.failures == () and result.first is None
    assert result.fcl_calls == 0
    # Feet side by side: the bound of the foot plates (0.041 m true gap, 0.0377 bound).
    assert 0.03 < result.min_distance < 0.045 and not result.min_distance_exact
    assert result.min_distance_pair in {"/".join(p) for p in PAIRS}
    assert walk.t[0] <= result.min_distance_time <= walk.t[-1]
    assert set(result.timing) == {"ik", "finite", "zmp_error", "joint_range", "joint_velocity",
                                  "self_collision", "total"}
    assert validate_or_raise(walk).ok


def test_a_torso_path_that_misses_the_desired_zmp_is_refused(walk):
    """A correction that did not converge (re-plans rotated 0.1 rad inside a step gave 50 mm
    mean, 690 mm max, and were accepted) is not the walk that was asked for."""
    import dataclasses

    bad = dataclasses.replace(walk, zmp=walk.zmp.copy())
    k = bad.zmp.shape[0] // 2
    bad.zmp[k] += [0.0, 0.06]
    result = validate(bad)
    assert not result.ok and result.first.check == "zmp_error"
    assert result.first.time == pytest.approx(bad.t[k])
    assert result.first.amount == pytest.approx(0.06 - 0.05, abs=1e-3)
    assert validate(bad, dataclasses.replace(ValidationMargins(), zmp_error_max=0.0)).ok
    assert validate(walk).ok


# ------------------------------------------------------------------------- joint range
def test_joint_past_its_range(walk):
    q = walk.q.copy()
    j = COL["l_hip_roll"]
    q[100:121, j] = UPPER[j] + 0.03           # 0.03 past the limit, 0.05 past limit - margin
    k = COL["r_ankle_pitch"]
    q[300:305, k] = LOWER[k] - 0.01 * np.arange(1, 6)   # worst 0.05 past, at sample 304
    result = validate(_with(walk, q=q), replace(MARGINS, check_collision=False))
    assert not result.ok
    assert [(f.check, f.detail) for f in result.failures] == [
        ("joint_range", "l_hip_roll"), ("joint_range", "r_ankle_pitch")]
    hip, ankle = result.failures
    assert hip.time == pytest.approx(walk.t[100]) and hip.amount == pytest.approx(0.05)
    assert ankle.time == pytest.approx(walk.t[300])
    assert ankle.amount == pytest.approx(0.05 + MARGINS.joint_range_margin)
    assert ankle.worst_time == pytest.approx(walk.t[304])
    with pytest.raises(ValidationFailed) as err:
        validate_or_raise(_with(walk, q=q), replace(MARGINS, check_collision=False))
    assert (err.value.check, err.value.detail) == ("joint_range", "l_hip_roll")
    assert err.value.time == pytest.approx(walk.t[100])
    assert err.value.amount == pytest.approx(0.05)
    assert "l_hip_roll" in str(err.value)
    # A joint that is not checked does not fail.
    others = tuple(n for n in h7.JOINT_NAMES if n not in ("l_hip_roll", "r_ankle_pitch"))
    assert validate(_with(walk, q=q), replace(MARGINS, joints=others,
                                              check_collision=False)).ok


def test_within_margin_of_a_leg_limit_fails_but_arm_at_its_limit_passes(walk):
    q = walk.q.copy()
    j = COL["l_knee_pitch"]
    q[50, j] = UPPER[j] - 0.005                 # inside the range, inside the margin
    f = validate(_with(walk, q=q), replace(MARGINS, check_collision=False)).first
    assert (f.check, f.detail, f.time) == ("joint_range", "l_knee_pitch", pytest.approx(
        walk.t[50]))
    assert f.amount == pytest.approx(MARGINS.joint_range_margin - 0.005)
    # The reset pose's elbows sit exactly at their upper limit (0): allowed, no margin there.
    assert walk.q[:, COL["l_elbow_pitch"]].max() == UPPER[COL["l_elbow_pitch"]]
    assert validate(walk).ok


# ---------------------------------------------------------------------- joint velocity
def test_joint_too_fast(walk):
    qd = walk.qd.copy()
    j = COL["r_knee_pitch"]
    k0, k1 = 200, 260
    tt = walk.t[k0:k1] - walk.t[k0]
    qd[k0:k1, j] += 6.0 * np.sin(2 * np.pi * 10.0 * tt)   # a 10 Hz, 6 rad/s oscillation
    result = validate(_with(walk, qd=qd), replace(MARGINS, check_collision=False))
    allowed = MARGINS.joint_velocity_fraction * VELOCITY[j]
    over = np.abs(qd[:, j]) - allowed
    assert [(f.check, f.detail) for f in result.failures] == [("joint_velocity", "r_knee_pitch")]
    f = result.first
    assert f.time == pytest.approx(walk.t[np.argmax(over > 0)])
    assert k0 < np.argmax(over > 0) < k0 + 10
    assert f.amount == pytest.approx(over.max()) and f.amount > 1.0
    assert f.worst_time == pytest.approx(walk.t[np.argmax(over)])


def test_velocity_fraction_applies_to_legs(walk):
    peak = np.abs(walk.qd[:, LEFT_COLS]).max(0) / VELOCITY[LEFT_COLS]
    fraction = float(peak.max()) * 0.95       # just below the fastest leg joint's share
    f = validate(walk, replace(MARGINS, joint_velocity_fraction=fraction)).first
    assert f.check == "joint_velocity" and f.detail in h7.LEFT_LEG + h7.RIGHT_LEG


# ----------------------------------------------------------------------- self-collision
def _left_foot_through_right_leg(traj, inward=0.15):
    """Moves the left sole inward (toward the right leg) by ``inward`` [m] in the middle of
    the left swing, and re-solves the left leg's IK so q stays consistent."""
    swing = np.nonzero(traj.support == 2)[0]          # right foot supports: left swings
    swing = swing[: np.argmax(np.diff(swing) > 1) + 1] if np.any(np.diff(swing) > 1) else swing
    k0, k1 = swing[0], swing[-1] + 1
    s = np.zeros(traj.t.size)
    s[k0:k1] = np.sin(np.pi * np.linspace(0, 1, k1 - k0)) ** 2
    sole = traj.soles["l"].copy()
    yaw = sole[:, 3]
    sole[:, 0] += inward * s * np.sin(yaw)
    sole[:, 1] -= inward * s * np.cos(yaw)
    res = LegIK("l").solve(traj.root_pos, traj.root_rot, sole[:, :3], yaw_to_matrix(yaw))
    q = traj.q.copy()
    q[:, LEFT_COLS] = res.q
    soles = dict(traj.soles)
    soles["l"] = sole
    return _with(traj, q=q, soles=soles, ik_ok=traj.ik_ok & res.ok), (k0, k1)


def test_foot_through_the_other_leg(walk):
    bad, (k0, k1) = _left_foot_through_right_leg(walk)
    assert bad.ik_ok.all()
    result = validate(bad)
    assert not result.ok
    assert {f.check for f in result.failures} == {"self_collision"}
    # Reference: fcl on every sample and every pair.
    checker = LegCollisionChecker()
    pos, rot = checker.link_poses(bad.root_pos, bad.root_rot, bad.q)
    ref = np.array([[checker.fcl_distance(p, pos[k], rot[k]) for p in range(len(PAIRS))]
                    for k in range(k0, k1)])
    m = MARGINS.collision_distance
    first = k0 + int(np.argmax((ref < m).any(axis=1)))
    f = result.first
    assert f.time == pytest.approx(bad.t[first])
    failing = {"/".join(PAIRS[p]) for p in np.nonzero((ref < m).any(axis=0))[0]}
    assert {x.detail for x in result.failures} == failing
    assert "l_foot_link/r_shank_link" in failing or "l_foot_link/r_foot_link" in failing
    for x in result.failures:
        p = ["/".join(pp) for pp in PAIRS].index(x.detail)
        # Penetration depths: exact for capsule pairs, fcl's EPA estimate (~1e-6 m) in ref.
        assert x.amount == pytest.approx(m - ref[:, p].min(), abs=1e-5)
    assert result.min_distance == pytest.approx(ref.min(), abs=1e-5) and ref.min() < 0
    assert result.min_distance_exact
    assert max(x.amount for x in result.failures) > m         # the legs interpenetrate
    assert result.fcl_calls > 0
    with pytest.raises(ValidationFailed) as err:
        validate_or_raise(bad)
    assert err.value.check == "self_collision" and "/" in err.value.detail


def test_no_collision_check_means_no_collision_failure(walk):
    bad, _ = _left_foot_through_right_leg(walk)
    result = validate(bad, replace(MARGINS, check_collision=False))
    assert result.ok and result.min_distance == float("inf") and result.fcl_calls == 0


# -------------------------------------------------------------------- IK and bad data
def test_unreachable_sole(walk):
    ik_ok = walk.ik_ok.copy()
    ik_ok[300:310] = False
    result = validate(_with(walk, ik_ok=ik_ok))
    assert [(f.check, f.time, f.amount) for f in result.failures] == [
        ("ik", pytest.approx(walk.t[300]), 10.0)]
    with pytest.raises(ValidationFailed, match="ik"):
        validate_or_raise(_with(walk, ik_ok=ik_ok))


def test_failures_are_sorted_by_time(walk):
    ik_ok = walk.ik_ok.copy()
    ik_ok[400] = False
    q = walk.q.copy()
    q[20, COL["neck_yaw"]] = UPPER[COL["neck_yaw"]] + 0.1
    result = validate(_with(walk, ik_ok=ik_ok, q=q))
    assert [f.check for f in result.failures] == ["joint_range", "ik"]
    times = [f.time for f in result.failures]
    assert times == sorted(times)
    with pytest.raises(ValidationFailed) as err:
        validate_or_raise(_with(walk, ik_ok=ik_ok, q=q))
    assert (err.value.check, err.value.detail) == ("joint_range", "neck_yaw")


def test_non_finite_values_fail_without_crashing(walk):
    q = walk.q.copy()
    q[50, COL["l_knee_pitch"]] = np.nan
    root = walk.root_pos.copy()
    root[60, 2] = np.inf
    result = validate(_with(walk, q=q, root_pos=root))
    finite = [f for f in result.failures if f.check == "finite"]
    assert [(f.detail, f.amount) for f in finite] == [("q", 1.0), ("root_pos", 1.0)]
    assert finite[0].time == pytest.approx(walk.t[50])
    assert finite[1].time == pytest.approx(walk.t[60])
    assert {f.check for f in result.failures} == {"finite"}
    assert np.isfinite(result.min_distance)


def test_malformed_trajectory_is_a_failure(walk):
    result = validate(_with(walk, qd=walk.qd[:, :12]))
    assert not result.ok and result.first.check == "malformed" and "qd" in result.first.detail
    assert validate(object()).first.check == "malformed"
    with pytest.raises(ValidationFailed, match="malformed"):
        validate_or_raise(_with(walk, q=walk.q[:-1]))


def test_failure_record_makes_the_exception():
    e = Failure("joint_velocity", 1.25, 0.5, "l_knee_pitch").exception()
    assert isinstance(e, ValidationFailed)
    assert (e.check, e.time, e.amount, e.detail) == ("joint_velocity", 1.25, 0.5,
                                                       "l_knee_pitch")


# ---------------------------------------------------------------------------- margins
@pytest.mark.parametrize("kw, match", [
    (dict(joint_range_margin=-0.1), "joint_range_margin"),
    (dict(collision_distance=float("nan")), "collision_distance"),
    (dict(joint_velocity_fraction=1.5), "1.5"),
    (dict(joints=("l_knee",)), "l_knee"),
    (dict(margin_joints=("elbow",)), "elbow"),
    (dict(joints=()), "joints"),
])
def test_bad_margins_are_rejected(kw, match):
    with pytest.raises(ValueError, match=match):
        ValidationMargins(**kw)


def test_margins_from_dict_and_the_documented_defaults():
    m = ValidationMargins.from_dict({"joint_range_margin": 0.05, "joints": ["l_knee_pitch"]})
    assert m.joint_range_margin == 0.05 and m.joints == ("l_knee_pitch",)
    with pytest.raises(ValueError, match="bogus"):
        ValidationMargins.from_dict({"bogus": 1})
    path = os.path.join(os.path.dirname(__file__), "..", "config", "pattern_generator.yaml")
    with open(path) as f:
        params = yaml.safe_load(f)["pattern_generator"]["ros__parameters"]["validation"]
    d = ValidationMargins()
    assert params == {"joint_range_margin": d.joint_range_margin,
                      "joint_velocity_fraction": d.joint_velocity_fraction,
                      "collision_distance": d.collision_distance,
                      "collision_slack": d.collision_slack,
                      "check_collision": d.check_collision,
                      "zmp_error_max": d.zmp_error_max}


# ----------------------------------------------------------------------- normal walking
def _walk(length, cycle, **kw):
    """A walk from standing and the trajectory connected to it (each validated)."""
    first_swing = "l" if kw.get("turn", 0) > 0 or kw.get("lateral", 0) > 0 else "r"
    st = standing_state()
    first = generate_from_standing(GEN, st, forward_steps(st.feet, first_swing, 2, length,
                                                          cycle, cfg=GEN.cfg, **kw))
    c = connection_state(first)
    second = GEN.generate(c, forward_steps(c.feet, c.next_swing, 2, length, cycle, cfg=GEN.cfg,
                                           **kw))
    return first, second


def _sidestep(direction, width, cycle):
    """Proper sideways walk from standing: the leading foot steps ``width`` [m] out, the
    trailing foot closes to the nominal spacing (0.5 * width per step on average)."""
    st = standing_state()
    lead = "l" if direction > 0 else "r"
    nominal = 2 * h7.leg_geometry().hip[1]
    feet = dict(st.feet)
    steps = []
    template = forward_steps(st.feet, lead, 2, 0.0, cycle, cfg=GEN.cfg)
    for i, s in enumerate(template):
        fp = s.footprint
        other = feet["r" if fp.side == "l" else "l"]
        shift = direction * width if fp.side == lead and i < len(template) - 1 else 0.0
        y = other.y + (nominal if fp.side == "l" else -nominal) + shift
        steps.append(replace(s, footprint=replace(fp, x=other.x, y=y)))
        feet[fp.side] = steps[-1].footprint
    return generate_from_standing(GEN, st, steps)


NORMAL = [
    ("forward", 0.15, 0.7, {}), ("forward", 0.2, 2.0, {}),
    ("backward", -0.15, 0.7, {}), ("backward", -0.2, 2.0, {}),
    ("turn_left", 0.1, 0.7, dict(turn=0.25)), ("turn_right", 0.1, 2.0, dict(turn=-0.25)),
]


@pytest.mark.parametrize("name, length, cycle, kw", NORMAL, ids=[f"{n}-{c}" for n, _, c, _
                                                                  in NORMAL])
def test_normal_walking_passes(name, length, cycle, kw):
    for traj in _walk(length, cycle, **kw):
        result = validate(traj)
        assert result.ok, result.failures
        assert result.min_distance > MARGINS.collision_distance


@pytest.mark.parametrize("direction, cycle", [(1, 0.7), (-1, 2.0)])
def test_sideways_walking_passes(direction, cycle):
    result = validate(_sidestep(direction, 0.1, cycle))
    assert result.ok, result.failures


# Known failures of the check on walks the helpers generate (reported to the generator's
# owner; the check is right, the footprints or speeds are not realizable with the margins).
KNOWN = [
    # forward_steps(lateral=...) puts every landing at 0.176 +- 0.05 m from the support foot:
    # the closing step lands the soles (0.135 m wide) 0.126 m apart, 9 mm of overlap.
    pytest.param(0.0, 0.7, dict(lateral=0.05), "self_collision", id="lateral+0.05-0.7"),
    pytest.param(0.0, 2.0, dict(lateral=-0.05), "self_collision", id="lateral-0.05-2.0"),
    # 0.3 rad relative yaw at the nominal 0.176 m width: toe plate 4.9 mm from the other
    # foot (margin 10 mm); the footprint planner must widen the step (paper 4.2 item 3).
    pytest.param(0.1, 0.7, dict(turn=0.3), "self_collision", id="turn+0.3-0.7"),
    pytest.param(0.1, 2.0, dict(turn=-0.3), "self_collision", id="turn-0.3-2.0"),
    # 0.2 m steps in 0.7 s: hip pitch at 4.54 rad/s > 0.9 * 5 rad/s.
    pytest.param(0.2, 0.7, {}, "joint_velocity", id="forward0.2-0.7"),
]


@pytest.mark.parametrize("length, cycle, kw, check", KNOWN)
def test_known_unrealizable_walks_fail_the_right_check(length, cycle, kw, check):
    results = [validate(t) for t in _walk(length, cycle, **kw)]
    assert all(not r.ok for r in results)
    assert {f.check for r in results for f in r.failures} == {check}


def test_core_modules_do_not_import_rclpy():
    code = ("import sys, pattern_generator.validation, pattern_generator.collision, "
            "pattern_generator.validation_bench; print('rclpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"
