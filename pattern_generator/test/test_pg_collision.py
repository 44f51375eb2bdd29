"""Leg self-collision: URDF shapes, vectorised distances against fcl, the choice of pairs."""

import itertools

import fcl
import numpy as np
import pytest

import h7_description as h7
from pattern_generator.collision import (ALL_PAIRS, PAIRS, REDUCED_PAIRS_MAX_MARGIN,
                                         CollisionModelError, LegCollisionChecker,
                                         leg_collision_shapes, segment_distances)
from pattern_generator.errors import PatternGeneratorError
from pattern_generator.leg_ik import LegIK
from pattern_generator.rotations import rpy_to_matrix, yaw_to_matrix

MARGIN = 0.01
LEG_COLS = {s: [h7.JOINT_NAMES.index(n) for n in (h7.LEFT_LEG if s == "l" else h7.RIGHT_LEG)]
            for s in "lr"}
LOWER, UPPER, _, _ = h7.joint_limit_arrays()


def _random_rotations(rng, n):
    v = rng.normal(size=(n, 3))
    th = np.linalg.norm(v, axis=1)
    k = v / th[:, None]
    kx = np.zeros((n, 3, 3))
    kx[:, 0, 1], kx[:, 0, 2], kx[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    kx = kx - kx.transpose(0, 2, 1)
    s, c = np.sin(th)[:, None, None], np.cos(th)[:, None, None]
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


def _random_leg_poses(rng, n):
    """Random leg joint angles within the limits, root upright at the origin."""
    q = np.zeros((n, 36))
    for j in LEG_COLS["l"] + LEG_COLS["r"]:
        q[:, j] = rng.uniform(LOWER[j], UPPER[j], n)
    return np.zeros((n, 3)), np.broadcast_to(np.eye(3), (n, 3, 3)).copy(), q


def _walking_envelope(rng, n):
    """The walking-like poses of the collision module's study (its docstring)."""
    g = h7.leg_geometry()
    rpy = np.column_stack([rng.uniform(-0.1, 0.1, n), rng.uniform(-0.3, 0.3, n), np.zeros(n)])
    root_rot = rpy_to_matrix(rpy)
    hip_above_ankle = rng.uniform(0.40, 0.60, n)
    root_z = hip_above_ankle - g.hip_for("l")[2] - g.ankle_to_sole[2]
    root_pos = np.column_stack([np.zeros(n), np.zeros(n), root_z])
    q = np.zeros((n, 36))
    ok = np.ones(n, bool)
    for side, sign in (("l", 1.0), ("r", -1.0)):
        inward = rng.uniform(-0.10, 0.25, n)
        sole = np.column_stack([rng.uniform(-0.3, 0.3, n), sign * (g.hip[1] - inward),
                                rng.uniform(0.0, 0.1, n)])
        res = LegIK(side).solve(root_pos, root_rot, sole, yaw_to_matrix(rng.uniform(-.6, .6, n)))
        q[:, LEG_COLS[side]] = res.q
        ok &= res.ok
    legs = LEG_COLS["l"] + LEG_COLS["r"]
    ok &= np.all((q[:, legs] >= LOWER[legs]) & (q[:, legs] <= UPPER[legs]), axis=1)
    return root_pos[ok], root_rot[ok], q[ok]


# ---------------------------------------------------------------------------------- shapes
def test_shapes_follow_the_urdf():
    shapes = leg_collision_shapes()
    assert set(shapes) == set(h7.LEG_LINKS["l"]) | set(h7.LEG_LINKS["r"])
    for side in "lr":
        thigh, shank = shapes[f"{side}_thigh_link"], shapes[f"{side}_shank_link"]
        assert thigh.kind == shank.kind == "capsule"
        assert (thigh.radius, thigh.length) == (0.055, 0.23)
        np.testing.assert_allclose(thigh.origin, [-0.015, 0.0, -0.16])
        np.testing.assert_allclose(thigh.segment, [[-0.015, 0, -0.275], [-0.015, 0, -0.045]])
        assert (shank.radius, shank.length) == (0.05, 0.255)
        for link in ("hip_yaw_link", "hip_roll_link", "ankle_link", "foot_link", "toe_link"):
            assert shapes[f"{side}_{link}"].kind == "box"
        np.testing.assert_allclose(shapes[f"{side}_foot_link"].size, [0.1955, 0.135, 0.03])


def test_every_box_lies_inside_its_bounding_capsule():
    for shape in leg_collision_shapes().values():
        if shape.kind != "box":
            continue
        corners = np.array(list(itertools.product(*[(-h, h) for h in 0.5 * shape.size])))
        corners = shape.origin + corners @ shape.rot.T
        p, q = shape.segment
        d = segment_distances(corners, corners, np.broadcast_to(p, corners.shape),
                              np.broadcast_to(q, corners.shape))
        assert d.max() <= shape.segment_radius + 1e-12, shape.link
        # The bound is tight across the legs (y): 1.6 mm for the foot plates.
        if shape.link.endswith("foot_link"):
            assert shape.segment_radius - 0.5 * shape.size[1] == pytest.approx(0.0016, abs=1e-4)


def test_malformed_collision_elements_are_rejected(tmp_path):
    urdf = open(h7.urdf_path()).read().replace('name="l_thigh_link_capsule"',
                                               'name="l_thigh_link_tube"')
    path = tmp_path / "bad.urdf"
    path.write_text(urdf)
    with pytest.raises(CollisionModelError, match="l_thigh_link") as err:
        leg_collision_shapes(str(path))
    assert isinstance(err.value, PatternGeneratorError)


def test_unknown_link_and_bad_slack_are_rejected():
    with pytest.raises(ValueError, match="l_knee"):
        LegCollisionChecker([("l_knee", "r_shank_link")])
    with pytest.raises(ValueError, match="slack"):
        LegCollisionChecker(slack=-1.0)


# ------------------------------------------------------------------------------- distances
def test_segment_distances_against_dense_sampling():
    rng = np.random.default_rng(3)
    n = 300
    p1, q1, p2, q2 = (rng.uniform(-1, 1, (n, 3)) for _ in range(4))
    # Parallel, collinear, crossing and degenerate (point) cases.
    q2[:50] = p2[:50] + (q1[:50] - p1[:50]) * rng.uniform(-2, 2, (50, 1))
    p2[50:60], q2[50:60] = p1[50:60] + 0.3 * (q1[50:60] - p1[50:60]), q1[50:60] + 0.1
    q1[60:70] = p1[60:70]
    q2[65:75] = p2[65:75]
    d = segment_distances(p1, q1, p2, q2)
    s = np.linspace(0, 1, 201)
    a = p1[:, None] + s[None, :, None] * (q1 - p1)[:, None]
    b = p2[:, None] + s[None, :, None] * (q2 - p2)[:, None]
    brute = np.linalg.norm(a[:, :, None] - b[:, None, :], axis=-1).min(axis=(1, 2))
    assert np.all(d <= brute + 1e-12)
    # The sampling step bounds the brute-force error: half a step along each segment.
    step = 0.5 / 200 * (np.linalg.norm(q1 - p1, axis=1) + np.linalg.norm(q2 - p2, axis=1))
    assert np.all(brute - d <= step + 1e-12)


def test_capsule_distances_equal_fcl_and_box_bounds_never_exceed_it():
    rng = np.random.default_rng(7)
    checker = LegCollisionChecker(ALL_PAIRS)
    root_pos, root_rot, q = _random_leg_poses(rng, 150)
    # Spread the right leg around so the pairs see many relative poses and distances.
    pos, rot = checker.link_poses(root_pos, root_rot, q)
    right = np.array([n.startswith("r_") for n in checker.links])
    shift = rng.uniform(-0.3, 0.3, (150, 1, 3))
    turn = _random_rotations(rng, 150)[:, None]
    pos = np.where(right[None, :, None], pos + shift, pos)
    rot = np.where(right[None, :, None, None], turn @ rot, rot)
    bound = checker.bound_distances(pos, rot)
    exact_pairs = [i for i, (a, b) in enumerate(ALL_PAIRS)
                   if checker.shapes[a].exact and checker.shapes[b].exact]
    assert len(exact_pairs) == 4
    n_cap = 0
    for k in range(150):
        for p in range(len(ALL_PAIRS)):
            f = checker.fcl_distance(p, pos[k], rot[k])
            if p in exact_pairs:
                if f > 0:
                    assert bound[k, p] == pytest.approx(f, abs=1e-6)
                    n_cap += 1
                else:
                    assert bound[k, p] <= 1e-6
            else:
                assert bound[k, p] <= f + 1e-6
    assert n_cap > 300


def test_check_refines_only_entries_near_the_margin():
    checker = LegCollisionChecker()
    rng = np.random.default_rng(11)
    root_pos, root_rot, q = _walking_envelope(rng, 600)
    report = checker.check(root_pos, root_rot, q, MARGIN)
    pos, rot = checker.link_poses(root_pos, root_rot, q)
    bound = checker.bound_distances(pos, rot)
    boxes = ~np.array([checker.shapes[a].exact and checker.shapes[b].exact for a, b in PAIRS])
    near = (bound < MARGIN + checker.slack) & boxes[None]
    assert report.fcl_calls == near.sum() > 0
    assert np.all(report.exact == (near | ~boxes[None]))
    ks, ps = np.nonzero(near)
    for k, p in list(zip(ks, ps))[:50]:
        assert report.distance[k, p] == pytest.approx(checker.fcl_distance(p, pos[k], rot[k]))
    assert np.all(report.distance >= bound - 1e-9)
    k, p = report.min_entry()
    assert report.min_distance == report.distance[k, p] < 0
    assert report.min_pair == "/".join(PAIRS[p])


def test_standing_feet_clearance_is_the_sole_gap():
    """Reset pose: feet side by side at 0.176 m, soles 0.135 m wide -> 0.041 m apart."""
    checker = LegCollisionChecker()
    q = h7.reset_pose_array()[None]
    report = checker.check(np.zeros((1, 3)), np.eye(3)[None], q, margin=0.05)
    i = PAIRS.index(("l_foot_link", "r_foot_link"))
    gap = 2 * h7.leg_geometry().hip[1] - h7.leg_geometry().sole_width
    assert report.distance[0, i] == pytest.approx(gap, abs=1e-6)
    assert report.exact[0, i]


# ---------------------------------------------------------------------------- pair choice
def test_pairs_are_the_ones_of_the_docstring():
    assert len(PAIRS) == 23 and len(set(PAIRS)) == 23 and len(ALL_PAIRS) == 49
    assert set(PAIRS) <= set(ALL_PAIRS)
    for a, b in PAIRS:
        assert a.startswith("l_") and b.startswith("r_")
        assert "hip_roll" not in a + b
        if "hip_yaw" in a + b:
            assert "thigh" in a + b


def test_hip_link_bounds_over_the_whole_joint_range():
    """The geometric reasons for dropping the hip-hip pairs, recomputed from the URDF."""
    shapes = leg_collision_shapes()
    yaw, roll = shapes["l_hip_yaw_link"], shapes["l_hip_roll_link"]
    corners = np.array(list(itertools.product(*[(-h, h) for h in 0.5 * yaw.size]))) + yaw.origin
    r_yaw = np.hypot(corners[:, 0], corners[:, 1]).max()     # about the (z) yaw axis
    r_roll = np.linalg.norm(0.5 * roll.size)                  # about the hip point
    np.testing.assert_allclose(roll.origin, 0.0)
    spacing = 2 * h7.leg_geometry().hip[1]
    assert spacing == pytest.approx(0.176)
    assert (r_yaw, r_roll) == (pytest.approx(0.0869, abs=1e-4), pytest.approx(0.0574, abs=1e-4))
    assert spacing - 2 * r_roll == pytest.approx(0.0613, abs=1e-4)
    assert spacing - r_yaw - r_roll == pytest.approx(0.0317, abs=1e-4)
    assert spacing - 2 * r_yaw == pytest.approx(0.0022, abs=1e-4)
    # Exact distances on a grid of both hip yaws (and random rolls) agree with the bounds.
    pairs = [("l_hip_yaw_link", "r_hip_yaw_link"), ("l_hip_yaw_link", "r_hip_roll_link"),
             ("l_hip_roll_link", "r_hip_yaw_link"), ("l_hip_roll_link", "r_hip_roll_link")]
    checker = LegCollisionChecker(pairs)
    grid = np.linspace(LOWER[0], UPPER[0], 121)
    ya, yb = (g.ravel() for g in np.meshgrid(grid, grid, indexing="ij"))
    n = ya.size
    q = np.zeros((n, 36))
    q[:, LEG_COLS["l"][0]], q[:, LEG_COLS["r"][0]] = ya, yb
    rng = np.random.default_rng(5)
    for j in (LEG_COLS["l"][1], LEG_COLS["r"][1]):
        q[:, j] = rng.uniform(LOWER[j], UPPER[j], n)
    report = checker.check(np.zeros((n, 3)), np.broadcast_to(np.eye(3), (n, 3, 3)).copy(), q,
                           margin=0.1)
    d = report.distance.min(0)
    assert d[0] >= spacing - 2 * r_yaw - 1e-9 and d[0] < 0.005
    assert d[1] >= spacing - r_yaw - r_roll - 1e-9 and d[2] >= spacing - r_yaw - r_roll - 1e-9
    assert d[3] >= spacing - 2 * r_roll - 1e-9
    # Yaw-yaw only gets within the margin with both hips turned outward by > 0.86 rad.
    close = report.distance[:, 0] < MARGIN
    assert close.any() and np.minimum(ya[close], yb[close]).min() > 0.86
    small = (np.abs(ya) <= 0.6) & (np.abs(yb) <= 0.6)
    assert report.distance[small, 0].min() > 0.029


@pytest.mark.parametrize("margin", [MARGIN, REDUCED_PAIRS_MAX_MARGIN])
def test_removed_pairs_never_decide_a_walking_like_pose(margin):
    """Where the checked pairs clear the margin, the 26 others do too (the study)."""
    root_pos, root_rot, q = _walking_envelope(np.random.default_rng(1), 12000)
    assert root_pos.shape[0] > 4000
    # A slack this large makes every distance below margin + 0.025 m exact.
    checker = LegCollisionChecker(ALL_PAIRS, slack=REDUCED_PAIRS_MAX_MARGIN)
    report = checker.check(root_pos, root_rot, q, margin)
    kept = [i for i, p in enumerate(ALL_PAIRS) if p in PAIRS]
    removed = [i for i, p in enumerate(ALL_PAIRS) if p not in PAIRS]
    passing = report.distance[:, kept].min(1) >= margin
    assert 1000 < passing.sum() < passing.size  # the envelope does contain collisions
    assert report.distance[passing][:, removed].min() >= REDUCED_PAIRS_MAX_MARGIN


def test_fcl_is_the_python_fcl_binding():
    assert hasattr(fcl, "Capsule") and hasattr(fcl, "distance")


@pytest.mark.parametrize("every", [2, 4, 9])
def test_sparse_check_decides_like_the_full_one(every):
    """Capsule distances on every few samples plus the displacement bound in between: the
    same entries below margin + slack (so the same failures and fcl calls), and a true
    lower bound elsewhere."""
    checker = LegCollisionChecker()
    rng = np.random.default_rng(3)
    root_pos, root_rot, q = _walking_envelope(rng, 500)
    # A continuous motion (the bound needs neighbouring samples close to each other).
    order = np.argsort(q[:, LEG_COLS["l"][3]])
    root_pos, root_rot, q = root_pos[order], root_rot[order], q[order]
    full = checker.check(root_pos, root_rot, q, MARGIN)
    sparse = checker.check(root_pos, root_rot, q, MARGIN, every=every)
    near = full.distance < MARGIN + checker.slack
    assert near.any() and (~near).any()
    np.testing.assert_array_equal(sparse.distance < MARGIN + checker.slack, near)
    np.testing.assert_allclose(sparse.distance[near], full.distance[near], atol=1e-5)
    assert sparse.fcl_calls == full.fcl_calls
    assert np.all(sparse.distance <= full.distance + 1e-5)  # fcl: ~1e-6 with other poses
    skipped = ~sparse.computed
    assert skipped.any() and np.all(sparse.distance[skipped] >= MARGIN + checker.slack)
    assert not sparse.exact[skipped].any()
    assert sparse.min_distance == pytest.approx(full.min_distance, abs=1e-5)
