"""A connection inside a step (issue 17, item 3): the new trajectory continues the swing under
way exactly, lands where it is told, keeps the ZMP and the validation, and a connection the
swing can no longer honour is refused."""

import math

import numpy as np
import pytest

import h7_description as h7
from pattern_generator.connection import anchored_to, connection_state
from pattern_generator.errors import InvalidFootprint
from pattern_generator.footprints import Footprint, Step, other
from pattern_generator.validation import ValidationMargins, validate
from pg_helpers import forward_steps, walk_pair

DT = 0.005


@pytest.fixture(scope="module")
def walk():
    gen, _, second = walk_pair(cycle=1.0, length=0.15)
    return gen, second


def _inside(traj, share):
    """The connection time ``share`` of the way through the trajectory's first single
    support, on its grid."""
    ph = next(p for p in traj.timeline.phases if p.kind == "single")
    return traj.start_time + round((ph.start + share * (ph.end - ph.start)) / DT) * DT


def _regenerate(gen, traj, tc, shift=(0.0, 0.0)):
    conn = connection_state(traj, tc)
    first = traj.steps[0]
    f = first.footprint
    landing = Footprint(f.side, f.x + shift[0], f.y + shift[1], f.yaw)
    rest = forward_steps({f.side: landing, other(f.side): conn.feet[other(f.side)]},
                         other(f.side), 1, 0.15, 1.0, cfg=gen.cfg)
    steps = [Step(landing, first.single_support, first.double_support)] + rest
    return conn, gen.generate(conn, steps), landing


def test_the_state_inside_a_step_carries_the_swing_under_way(walk):
    _, traj = walk
    tc = _inside(traj, 0.5)
    conn = connection_state(traj, tc)
    side = traj.steps[0].footprint.side
    assert conn.swing is not None and not conn.standing
    assert conn.next_swing == side == conn.swing.side
    assert conn.swing.landing == traj.steps[0].footprint == conn.previous_next_landing
    k = traj.index_at(tc)
    np.testing.assert_array_equal(conn.swing.path[0], traj.soles[side][k])
    assert conn.swing.path[0, 2] > 0.01                     # the foot is in the air
    assert conn.swing.path[-1, 2] == 0.0                    # the path ends at the landing
    assert conn.swing.elapsed == pytest.approx(0.5 * conn.swing.duration, abs=DT)


@pytest.mark.parametrize("share", [0.2, 0.5, 0.7])
def test_the_same_landing_continues_the_executing_trajectory(walk, share):
    gen, traj = walk
    tc = _inside(traj, share)
    conn, new, _ = _regenerate(gen, traj, tc)
    k = traj.index_at(tc)
    side = conn.swing.side
    m = conn.swing.path.shape[0]
    # The swing sole follows the executing path to the landing, sample for sample.
    np.testing.assert_allclose(new.soles[side][:m], traj.soles[side][k:k + m], atol=1e-12)
    assert np.abs(new.q[0] - traj.q[k]).max() < 1e-12
    assert np.abs(new.qd[0] - traj.qd[k]).max() < 1e-4
    assert new.zmp_error.mean() < 0.5e-3
    assert validate(new, ValidationMargins()).ok


@pytest.mark.parametrize("share", [0.2, 0.5])
def test_a_moved_landing_is_reached_continuously(walk, share):
    gen, traj = walk
    tc = _inside(traj, share)
    side = traj.steps[0].footprint.side
    outward = 0.04 if side == "l" else -0.04        # away from the support foot
    conn, new, landing = _regenerate(gen, traj, tc, (0.02, outward))
    k = traj.index_at(tc)
    m = conn.swing.path.shape[0]
    sole = new.soles[side]
    # At the connection the swing sole's position is the executing one, and its velocity and
    # acceleration (central differences through the executing sample before) differ only by
    # smoothstep5's third-order start: the move begins with zero velocity and acceleration.
    old = traj.soles[side]
    np.testing.assert_array_equal(sole[0], old[k])
    vel = (sole[1] - old[k - 1]) / (2 * DT) - (old[k + 1] - old[k - 1]) / (2 * DT)
    acc = (sole[1] - old[k + 1]) / DT ** 2
    assert np.abs(vel).max() < 2e-3 and np.abs(acc).max() < 0.5
    np.testing.assert_allclose(sole[m - 1], [landing.x, landing.y, 0.0, landing.yaw],
                               atol=1e-12)
    # It comes down vertically: the last vertical share of the swing has no horizontal move.
    v = gen.cfg.swing_vertical_share
    tail = int(round(v * conn.swing.duration / DT)) - 1
    assert np.ptp(sole[m - tail:m, :2], axis=0).max() < 1e-9
    # The joints splice, the ZMP follows, and the trajectory is valid.
    assert np.abs(new.q[0] - traj.q[k]).max() < 1e-12
    assert np.abs(new.qd[0] - traj.qd[k]).max() < 1e-2
    assert new.zmp_error.mean() < 3e-3
    assert validate(new, ValidationMargins()).ok
    # The support foot does not move.
    sup = other(side)
    np.testing.assert_allclose(new.soles[sup][:m], traj.soles[sup][k:k + m], atol=1e-12)


def test_a_late_move_takes_the_rest_of_the_swing_and_a_finished_one_is_refused(walk):
    gen, traj = walk
    v = gen.cfg.swing_vertical_share
    tc = _inside(traj, 1.0 - v / 2)                     # the foot is coming down
    conn, new, landing = _regenerate(gen, traj, tc, (0.01, 0.0))
    side, m = conn.swing.side, conn.swing.path.shape[0]
    x = new.soles[side][:m, 0]
    assert x[-1] == pytest.approx(landing.x, abs=1e-12)
    assert np.all(np.diff(x) >= -1e-12) and x[m - 2] < landing.x - 1e-6   # to the end
    assert new.soles[side][m - 1, 2] == 0.0
    ph = next(p for p in traj.timeline.phases if p.kind == "single")
    with pytest.raises(InvalidFootprint, match="has ended"):
        _regenerate(gen, traj, traj.start_time + ph.end - DT, (0.01, 0.0))


def test_anchoring_moves_the_swing_with_the_state(walk):
    _, traj = walk
    conn = connection_state(traj, _inside(traj, 0.5))
    sup = other(conn.swing.side)
    f = conn.feet[sup]
    moved, _ = anchored_to(conn, sup, f.x + 0.01, f.y - 0.02, f.yaw + math.radians(1.0))
    c, s = math.cos(math.radians(1.0)), math.sin(math.radians(1.0))
    rel0 = conn.swing.path[:, :2] - [f.x, f.y]
    rel1 = moved.swing.path[:, :2] - [f.x + 0.01, f.y - 0.02]
    np.testing.assert_allclose(rel1, rel0 @ np.array([[c, -s], [s, c]]).T, atol=1e-12)
    assert moved.swing.landing.yaw == pytest.approx(conn.swing.landing.yaw + math.radians(1.0))
    assert moved.swing.lift_off == moved.feet[conn.swing.side]


def test_a_connection_in_the_first_double_support_swings_the_first_step(walk):
    """Between a trajectory's own start (mid double support) and its first lift-off."""
    gen, traj = walk
    tc = traj.start_time + 2 * DT
    conn = connection_state(traj, tc)
    assert conn.swing is None and conn.next_swing == traj.steps[0].footprint.side
    assert conn.previous_next_landing == traj.steps[0].footprint
    new = gen.generate(conn, list(traj.steps))
    k = traj.index_at(tc)
    assert np.abs(new.q[0] - traj.q[k]).max() < 1e-12
    assert np.abs(new.q[:200] - traj.q[k:k + 200]).max() < 2e-3
    assert validate(new, ValidationMargins()).ok


def test_a_connection_early_in_the_start_carries_the_starts_zmp_bump():
    """Early in the double support from standing, the executing trajectory's desired ZMP
    carries the start's bump (centimetres, solved with its correction). The new trajectory
    goes on with the rest of it: its desired ZMP starts where the executing one is, and its
    torso follows it (without it: 6.7 mm mean, 83 mm max)."""
    gen, first, _ = walk_pair(cycle=1.0, length=0.15)
    tc = first.start_time + 0.2
    conn = connection_state(first, tc)
    assert conn.ds_elapsed is not None and conn.zmp_shift is not None
    assert np.linalg.norm(conn.zmp_shift, axis=1).max() > 0.02
    new = gen.generate(conn, list(first.steps))
    k = first.index_at(tc)
    np.testing.assert_allclose(new.zmp_desired[0], first.zmp_desired[k], atol=1e-6)
    assert new.zmp_error.mean() < 0.3e-3, new.zmp_error.mean()
    assert new.zmp_error.max() < 1e-3, new.zmp_error.max()
    assert validate(new, ValidationMargins()).ok
    # Anchored to a measured sole, the bump still under way turns with the state.
    f = conn.feet["l"]
    moved, _ = anchored_to(conn, "l", f.x + 0.01, f.y - 0.02, f.yaw + math.radians(1.0))
    c, s = math.cos(math.radians(1.0)), math.sin(math.radians(1.0))
    np.testing.assert_allclose(moved.zmp_shift, conn.zmp_shift @ np.array([[c, -s], [s, c]]).T,
                               atol=1e-15)


@pytest.mark.parametrize("share, shift", [(0.3, (0.03, 0.0)), (0.7, (0.03, 0.0)),
                                          (0.7, (-0.03, 0.0)), (0.7, (0.0, 0.02))])
def test_a_moved_landing_follows_its_desired_zmp_with_a_bounded_shift(walk, share, shift):
    """The torso inside a step carries the executing plan's landings: moved late in the
    single support, its desired ZMP alone left 1.1-1.7 mm mean, 10-15 mm max at the
    connection. The connection's bump on the stance sole takes it."""
    gen, traj = walk
    tc = _inside(traj, share)
    conn, new, _ = _regenerate(gen, traj, tc, shift)
    assert new.zmp_error.mean() < 0.3e-3, new.zmp_error.mean()
    assert new.zmp_error.max() < 1.5e-3, new.zmp_error.max()
    bump = new.info["start_zmp_shift_m"]
    assert 1e-3 < np.hypot(*bump) <= gen.cfg.inside_step_zmp_shift_max + 1e-12, bump
    # 0 at the connection: the desired ZMP starts where the executing one is.
    k = traj.index_at(tc)
    np.testing.assert_allclose(new.zmp_desired[0], traj.zmp_desired[k], atol=1e-9)
    # Until the landing the desired ZMP stays on the stance sole, 3 cm inside its edges.
    sup = other(conn.swing.side)
    m = conn.swing.path.shape[0]
    f = new.soles[sup][0]
    c, s = math.cos(f[3]), math.sin(f[3])
    d = new.zmp_desired[:m] - f[:2]
    local = np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])
    g = h7.leg_geometry()
    half = np.array([g.sole_length, g.sole_width]) / 2 - 0.03
    assert (np.abs(local) <= half).all(), np.abs(local).max(axis=0)
    assert validate(new, ValidationMargins()).ok


def test_the_same_landing_adds_next_to_no_shift(walk):
    gen, traj = walk
    _, new, _ = _regenerate(gen, traj, _inside(traj, 0.7))
    assert np.hypot(*new.info["start_zmp_shift_m"]) < 1e-3


def test_the_inside_step_shift_is_bounded(walk):
    import dataclasses

    from pattern_generator.config import GeneratorConfig
    from pattern_generator.generator import PatternGenerator

    gen, traj = walk
    g = PatternGenerator(dataclasses.replace(GeneratorConfig(), inside_step_zmp_shift_max=0.005))
    _, new, _ = _regenerate(g, traj, _inside(traj, 0.7), (0.03, 0.0))
    assert np.hypot(*new.info["start_zmp_shift_m"]) == pytest.approx(0.005, abs=1e-9)
    assert new.zmp_error.mean() > 0.5e-3        # the rest stays as error


def test_shifts_of_successive_re_plans_stay_bounded_together(walk):
    """Re-plans every 0.2 s while a command ramps move the landings the same way each time:
    each carries the rest of the one before, and the sum is bounded, not each part."""
    gen, traj = walk
    limit = gen.cfg.inside_step_zmp_shift_max
    _, first, _ = _regenerate(gen, traj, _inside(traj, 0.55), (0.03, 0.0))
    _, second, _ = _regenerate(gen, first, _inside(traj, 0.8), (0.03, 0.0))
    assert np.hypot(*first.zmp_shift.T).max() > 0.005
    assert np.hypot(*second.zmp_shift.T).max() <= limit + 1e-9
    # And the bump is 0 at each connection: the desired ZMP continues.
    k = first.index_at(second.t[0])
    np.testing.assert_allclose(second.zmp_desired[0], first.zmp_desired[k], atol=1e-9)


def test_a_landing_re_planned_late_moves_only_what_the_swing_can_still_add(walk):
    """Re-plans every 0.2 s each moved the landing by up to the planner's 4 cm: 15 cm over one
    step in the exact-model soak, the last 4 cm 0.2 s before the touch-down, and the swing
    foot's corner hit the floor. The move from the executing landing is limited to what the
    swing foot can still add at the acceleration bound before its vertical landing."""
    from pattern_generator.gait import LATE_MOVE
    from pattern_generator.online import SMOOTHSTEP5_PEAK_ACCEL, limited_landing_move

    gen, traj = walk
    v = gen.cfg.swing_vertical_share
    f = traj.steps[0].footprint
    later = traj.steps[1].footprint
    plan = [(Footprint(f.side, f.x + 0.03, f.y + 0.04, f.yaw), 1.0),
            (Footprint(later.side, later.x + 0.03, later.y + 0.04, later.yaw), 2.0)]
    for share, expect_cut in ((0.1, False), (0.6, True), (0.8, True)):
        conn = connection_state(traj, _inside(traj, share))
        out, cut = limited_landing_move(plan, conn.swing, v, 4.0)
        sw = conn.swing
        horizontal = (1.0 - v) * sw.duration - sw.elapsed
        if horizontal < LATE_MOVE:     # (the move then ends at the touch-down)
            horizontal = sw.duration - sw.elapsed
        reach = 4.0 * horizontal ** 2 / SMOOTHSTEP5_PEAK_ACCEL
        moved = math.hypot(out[0][0].x - sw.landing.x, out[0][0].y - sw.landing.y)
        assert (cut > 0.0) == expect_cut, (share, cut, reach)
        assert moved == pytest.approx(min(0.05, reach), abs=1e-12)
        # The later step goes with it, and the landing times stay.
        assert out[1][0].x - out[0][0].x == pytest.approx(later.x - f.x, abs=1e-12)
        assert out[1][0].y - out[0][0].y == pytest.approx(later.y - f.y, abs=1e-12)
        assert [t for _, t in out] == [1.0, 2.0]
    # The limited move is still reached continuously and validated.
    tc = _inside(traj, 0.8)
    conn = connection_state(traj, tc)
    out, _ = limited_landing_move(plan, conn.swing, v, 4.0)
    first = out[0][0]
    _, new, _ = _regenerate(gen, traj, tc, (first.x - f.x, first.y - f.y))
    assert validate(new, ValidationMargins()).ok
