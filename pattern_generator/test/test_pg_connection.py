"""connection.anchored_to: a trajectory planned from a measured sole continues the executing
one exactly in its joints, and its soles, root and footprints sit where the sole is measured."""

import math

import numpy as np
import pytest

from pattern_generator.bench import connected_case
from pattern_generator.connection import anchored_to
from pattern_generator.generator import PatternGenerator
from pg_helpers import forward_steps

GEN = PatternGenerator()
#: The measured sole: 20 mm forward, 12 mm right and 2 deg off the plan.
OFFSET = (0.02, -0.012, math.radians(2.0))


def _relative(base, pose):
    """pose (x, y, yaw) in the frame of base (x, y, yaw)."""
    c, s = math.cos(base[2]), math.sin(base[2])
    dx, dy = pose[0] - base[0], pose[1] - base[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy,
                     math.remainder(pose[2] - base[2], 2 * math.pi)])


@pytest.fixture(scope="module")
def case():
    first, conn, _ = connected_case(GEN, 1.0)
    side = conn.next_swing
    f = conn.feet[side]
    measured = (f.x + OFFSET[0], f.y + OFFSET[1], f.yaw + OFFSET[2])
    moved, correction = anchored_to(conn, side, *measured)
    return first, conn, moved, side, measured, correction


def test_the_anchor_sole_is_where_it_is_measured(case):
    _, conn, moved, side, measured, correction = case
    f = moved.feet[side]
    assert (f.x, f.y, f.yaw) == pytest.approx(measured, abs=1e-12)
    assert correction == pytest.approx(OFFSET, abs=1e-12)


def test_the_move_is_rigid_and_leaves_the_joints_alone(case):
    _, conn, moved, side, _, _ = case
    other = "l" if side == "r" else "r"
    for a, b in ((conn, moved),):
        anchor_a = (a.feet[side].x, a.feet[side].y, a.feet[side].yaw)
        anchor_b = (b.feet[side].x, b.feet[side].y, b.feet[side].yaw)
        for getter in (lambda s: (s.feet[other].x, s.feet[other].y, s.feet[other].yaw),
                       lambda s: (s.root_pos[0], s.root_pos[1], s.root_rpy[2]),
                       lambda s: (s.previous_next_landing.x, s.previous_next_landing.y,
                                  s.previous_next_landing.yaw)):
            np.testing.assert_allclose(_relative(anchor_b, getter(b)),
                                       _relative(anchor_a, getter(a)), atol=1e-12)
    for name in ("q", "qd", "qdd", "root_rpy_rate", "root_rpy_acc"):
        np.testing.assert_array_equal(getattr(moved, name), getattr(conn, name))
    assert moved.root_pos[2] == conn.root_pos[2]
    assert moved.root_rpy[:2].tolist() == conn.root_rpy[:2].tolist()
    # Velocities turn with the frame: the same speed, the heading 2 deg further.
    for name in ("root_vel", "root_acc"):
        a, b = getattr(conn, name), getattr(moved, name)
        assert np.linalg.norm(b[:2]) == pytest.approx(np.linalg.norm(a[:2]), abs=1e-12)
        if np.linalg.norm(a[:2]) > 1e-6:
            turn = math.atan2(b[1], b[0]) - math.atan2(a[1], a[0])
            assert math.remainder(turn, 2 * math.pi) == pytest.approx(OFFSET[2], abs=1e-9)


def test_a_trajectory_from_the_measured_sole_is_continuous_and_lands_relative_to_it(case):
    """The new trajectory: its joints continue the executing one's (what the robot executes),
    its soles at t2 are the measured ones, and its landings are those planned relative to the
    measured sole (the steps are made from the moved feet, as the planner does)."""
    first, conn, moved, side, measured, _ = case
    cfg = GEN.cfg
    steps = forward_steps(moved.feet, moved.next_swing, 2, 0.2, 1.0, cfg=cfg)
    traj = GEN.generate(moved, steps)
    k = first.index_at(traj.start_time)
    assert np.abs(traj.q[0] - first.q[k]).max() <= 1e-9
    assert np.abs(traj.qd[0] - first.qd[k]).max() <= 1e-3
    sole = traj.soles[side][0]
    assert (sole[0], sole[1], sole[3]) == pytest.approx(measured, abs=1e-6)
    assert traj.zmp_error.mean() <= 0.5e-3 and traj.zmp_error.max() <= 5e-3
    # The first landing is planned relative to the measured sole: the same landing the plan
    # from the unmoved state has relative to its own (planned) sole.
    plain = forward_steps(conn.feet, conn.next_swing, 2, 0.2, 1.0, cfg=cfg)
    for new, old in zip(steps, plain):
        np.testing.assert_allclose(
            _relative(measured, (new.footprint.x, new.footprint.y, new.footprint.yaw)),
            _relative((conn.feet[side].x, conn.feet[side].y, conn.feet[side].yaw),
                      (old.footprint.x, old.footprint.y, old.footprint.yaw)), atol=1e-12)
    # ...and so is where the robot's root goes: its path moved with the sole, not continued.
    root_end = (traj.root_pos[-1, 0], traj.root_pos[-1, 1], traj.root_rpy[-1, 2])
    plain_traj = GEN.generate(conn, plain)
    plain_end = (plain_traj.root_pos[-1, 0], plain_traj.root_pos[-1, 1],
                 plain_traj.root_rpy[-1, 2])
    np.testing.assert_allclose(
        _relative(measured, root_end),
        _relative((conn.feet[side].x, conn.feet[side].y, conn.feet[side].yaw), plain_end),
        atol=2e-4)
