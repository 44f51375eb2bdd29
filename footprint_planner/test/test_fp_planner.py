"""FootprintPlanner: Figure 3b, acceleration limits, foot alternation, stop/standing, timing."""

import math

import numpy as np
import pytest
from fp_helpers import to_frame

from footprint_planner.command import Command, CommandLimits
from footprint_planner.errors import InvalidStance
from footprint_planner.footprint import Footprint, FootPose, Stance
from footprint_planner.planner import FootprintPlanner

W0 = 0.176  # H7 neutral width = 2 * leg_geometry().hip[1]


def standing_stance(swing="l", t2=10.0):
    return Stance(t2, swing, FootPose(0.0, W0 / 2, 0.0), FootPose(0.0, -W0 / 2, 0.0))


def rel(fps, k, stance):
    """Footprint k relative to its support foot."""
    if k == 0:
        sup = stance.support.as_tuple()
    else:
        sup = (fps[k - 1].x, fps[k - 1].y, fps[k - 1].yaw)
    return to_frame(sup, (fps[k].x, fps[k].y, fps[k].yaw))


def test_fp_neutral_width_is_h7_hip_spacing():
    assert FootprintPlanner().geometry.neutral_width == pytest.approx(W0, abs=1e-12)


def test_fp_figure_3b_first_landing_limited_to_q_prime():
    """Feet at A (left, swings next) and B (right); the previous plan landed the left foot at P.
    The new command asks for Q = (0.1, 0.188): it lands at Q' = P + 0.04 (Q - P)/|Q - P|."""
    planner = FootprintPlanner(command_limits=CommandLimits(max_linear_accel=100.0,
                                                            max_yaw_accel=100.0))
    stance = Stance(5.0, "l", FootPose(-0.2, 0.088, 0.0), FootPose(0.0, -0.088, 0.0))
    p = Footprint("l", 0.2, 0.088, 0.0, 5.9)
    # without P: Q itself (dx = vx T = 0.1, dy = 2 vy T = 0.1 for the left foot)
    q = planner.plan(stance, Command(0.1, 0.05, 0.0, 1.0), None).footprints[0]
    assert (q.x, q.y, q.yaw) == pytest.approx((0.1, 0.188, 0.0), abs=1e-12)
    planner.reset()
    plan = planner.plan(stance, Command(0.1, 0.05, 0.0, 1.0), p)
    first = plan.footprints[0]
    s = 0.04 / math.sqrt(2.0)
    assert (first.x, first.y, first.yaw) == pytest.approx((0.2 - s, 0.088 + s, 0.0), abs=1e-12)
    assert (first.x, first.y) == pytest.approx((0.171716, 0.116284), abs=1e-6)
    assert plan.info["first_landing_limited"]
    assert plan.warnings == ()


def test_fp_figure_3b_yaw_shift_limited():
    planner = FootprintPlanner(command_limits=CommandLimits(max_yaw_accel=100.0))
    stance = standing_stance("l")
    p = Footprint("l", 0.0, W0 / 2 + 0.03, 0.0, 10.9)
    plan = planner.plan(stance, Command(0.0, 0.0, 0.2, 1.0), p)   # asks dyaw = 0.4
    assert plan.footprints[0].yaw == pytest.approx(0.1, abs=1e-12)  # first_landing_max_yaw_shift


def test_fp_p_inside_the_limit_is_not_moved():
    planner = FootprintPlanner()
    stance = standing_stance("l")
    plan = planner.plan(stance, Command(0.1, 0.0, 0.0, 1.0), standing=True)
    p = plan.footprints[0]
    stance2 = Stance(11.0, "r", FootPose(p.x, p.y, p.yaw), stance.right)
    again = planner.plan(stance2, Command(0.1, 0.0, 0.0, 1.0), plan.footprints[1])
    assert again.footprints[0] == Footprint("r", *[pytest.approx(v) for v in (
        plan.footprints[1].x, plan.footprints[1].y, plan.footprints[1].yaw)],
        pytest.approx(11.0 + 0.9))


def test_fp_acceleration_limit_from_standing_and_between_plans():
    """0 -> 0.25 m/s: 0.1 m/s more per 1 s step (max_linear_accel 0.1 m/s^2)."""
    planner = FootprintPlanner()
    stance = standing_stance("l")
    plan = planner.plan(stance, Command(1.0, 0.0, 0.0, 1.0), standing=True)  # clamped to 0.25
    assert [v[0] for v in plan.velocities] == pytest.approx([0.1, 0.2])
    assert rel(plan.footprints, 0, stance)[0] == pytest.approx(0.1)   # step = vx T
    assert rel(plan.footprints, 1, stance)[0] == pytest.approx(0.2)
    assert any("clamped" in w for w in plan.warnings)
    f0 = plan.footprints[0]
    nxt = Stance(11.0, "r", FootPose(f0.x, f0.y, f0.yaw), stance.right)
    plan2 = planner.plan(nxt, Command(0.25, 0.0, 0.0, 1.0), plan.footprints[1])
    assert [v[0] for v in plan2.velocities] == pytest.approx([0.2, 0.25])
    # a repeated request for the same t2 gives the same plan (the ramp state is per t2)
    plan3 = planner.plan(nxt, Command(0.25, 0.0, 0.0, 1.0), plan.footprints[1])
    assert plan3.footprints == plan2.footprints
    # yaw: 0.2 rad/s^2
    planner.reset()
    turn = planner.plan(stance, Command(0.0, 0.0, 0.3, 1.0), standing=True)
    assert [v[2] for v in turn.velocities] == pytest.approx([0.2, 0.3])


@pytest.mark.parametrize("yaw_rate,first", [(0.2, "l"), (-0.2, "r")])
@pytest.mark.parametrize("swing", ["l", "r"])
def test_fp_turn_is_opened_by_the_inner_foot(yaw_rate, first, swing):
    planner = FootprintPlanner()
    stance = standing_stance(swing)
    plan = planner.plan(stance, Command(0.0, 0.0, yaw_rate, 1.0), standing=True)
    fps = plan.footprints
    assert [f.side for f in fps] == [swing, "r" if swing == "l" else "l", swing]
    yaws = [rel(fps, k, stance)[2] for k in range(3)]
    turning = 0 if swing == first else 1
    assert yaws[turning] == pytest.approx(2 * yaw_rate * 1.0)   # 0.4 rad, toe out
    assert yaws[1 - turning] == pytest.approx(0.0, abs=1e-12)    # the wrong foot: parallel
    assert yaws[2] == pytest.approx(0.0, abs=1e-12)              # stop: parallel


@pytest.mark.parametrize("yaw_rate,first", [(0.25, "l"), (-0.25, "r")])
@pytest.mark.parametrize("swing", ["l", "r"])
def test_fp_turn_beyond_one_step_closes_with_a_toe_in(yaw_rate, first, swing):
    """0.25 rad/s at 1 s steps: 0.5 rad per two steps, 0.4 (max_turn_per_step) toe out on the
    opening foot and 0.1 (max_yaw_inward) toe in on the other."""
    planner = FootprintPlanner(command_limits=CommandLimits(max_yaw_accel=100.0))
    stance = standing_stance(swing)
    fps = planner.plan(stance, Command(0.0, 0.0, yaw_rate, 1.0), standing=True).footprints
    yaws = [rel(fps, k, stance)[2] for k in range(2)]
    opening = 0 if swing == first else 1
    sign = math.copysign(1.0, yaw_rate)
    assert yaws[opening] == pytest.approx(sign * 0.4, abs=1e-12)
    assert yaws[1 - opening] == pytest.approx(sign * 0.1, abs=1e-12)


@pytest.mark.parametrize("vy,first", [(0.05, "l"), (-0.05, "r")])
@pytest.mark.parametrize("swing", ["l", "r"])
def test_fp_side_step_is_taken_by_the_foot_on_that_side(vy, first, swing):
    planner = FootprintPlanner(command_limits=CommandLimits(max_linear_accel=100.0))
    stance = standing_stance(swing)
    fps = planner.plan(stance, Command(0.0, vy, 0.0, 1.0), standing=True).footprints
    lateral = [abs(rel(fps, k, stance)[1]) for k in range(3)]
    moving = 0 if swing == first else 1
    assert lateral[moving] == pytest.approx(W0 + 2 * abs(vy) * 1.0)
    assert lateral[1 - moving] == pytest.approx(W0)
    assert lateral[2] == pytest.approx(W0)


def test_fp_zero_command_walking_plans_only_the_stop_step():
    planner = FootprintPlanner()
    stance = Stance(3.0, "r", FootPose(0.2, 0.1, 0.3), FootPose(0.05, -0.05, 0.1))
    plan = planner.plan(stance, Command(0.004, -0.003, 0.01, 1.0))   # inside the dead band
    assert len(plan.footprints) == 1
    fp = plan.footprints[0]
    assert fp.side == "r"
    r = to_frame((0.2, 0.1, 0.3), (fp.x, fp.y, fp.yaw))
    assert r == pytest.approx((0.0, -W0, 0.0), abs=1e-12)
    assert fp.landing_time == pytest.approx(3.0 + (1 - 0.2 / 2) * 1.2)
    assert plan.step_durations == (1.2,)


def test_fp_zero_command_standing_gives_empty_plan():
    plan = FootprintPlanner().plan(standing_stance(), Command(0.0, 0.0, 0.0), standing=True)
    assert plan.footprints == ()


def test_fp_landing_times_and_stop_step_last():
    planner = FootprintPlanner()
    plan = planner.plan(standing_stance(t2=2.0), Command(0.2, 0.0, 0.0, 1.5), standing=True)
    times = [f.landing_time for f in plan.footprints]
    assert times == pytest.approx([2.0 + 0.9 * 1.5, 2.0 + 1.5 + 0.9 * 1.5,
                                   2.0 + 3.0 + 0.9 * 1.2])
    assert plan.step_durations == (1.5, 1.5, 1.2)
    last, prev = plan.footprints[2], plan.footprints[1]
    assert to_frame((prev.x, prev.y, prev.yaw), (last.x, last.y, last.yaw)) == pytest.approx(
        (0.0, W0, 0.0), abs=1e-12)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_fp_non_finite_command_is_a_zero_command(bad):
    planner = FootprintPlanner()
    walking = planner.plan(standing_stance(), Command(0.2, bad, 0.0))
    assert len(walking.footprints) == 1 and "non-finite" in walking.warnings[0]
    standing = planner.plan(standing_stance(), Command(bad, 0.0, 0.0), standing=True)
    assert standing.footprints == () and standing.warnings


def test_fp_absurd_command_rejected_large_clamped():
    planner = FootprintPlanner()
    plan = planner.plan(standing_stance(), Command(1e9, 0.0, 0.0), standing=True)
    assert plan.footprints == () and "absurd" in plan.warnings[0]
    plan = planner.plan(standing_stance(), Command(0.0, 0.0, -4.0), standing=True)
    assert plan.velocities[-1][2] == pytest.approx(-0.3)


@pytest.mark.parametrize("cycle,expected", [(50.0, 2.0), (0.1, 0.7), (-3.0, 0.7),
                                            (1.3, 1.3)])
def test_fp_step_cycle_clamped(cycle, expected):
    plan = FootprintPlanner().plan(standing_stance(), Command(0.1, 0.0, 0.0, cycle),
                                   standing=True)
    assert plan.step_cycle == expected
    assert plan.step_durations == (expected, expected, 1.2)
    assert bool(plan.warnings) == (cycle != expected)


def test_fp_a_new_step_cycle_while_walking_starts_with_the_second_step():
    """The first step of a walking plan is the one the executing trajectory planned: it keeps
    the walk's cycle (landing time and length, the velocity times that cycle); the commanded
    cycle starts after it. From standing there is nothing to keep."""
    planner = FootprintPlanner(command_limits=CommandLimits(max_linear_accel=100.0,
                                                            max_yaw_accel=100.0))
    stance = standing_stance()
    plan = planner.plan(stance, Command(0.1, 0.0, 0.0, 0.8), standing=True)
    assert plan.step_durations == (0.8, 0.8, 1.2)
    walking = Stance(12.0, "l", FootPose(0.0, W0 / 2, 0.0), FootPose(0.0, -W0 / 2, 0.0))
    plan = planner.plan(walking, Command(0.1, 0.0, 0.0, 1.4))
    assert plan.step_cycle == 1.4 and plan.step_durations == (0.8, 1.4, 1.2)
    ds = planner.timing.double_support_ratio
    assert plan.footprints[0].landing_time == pytest.approx(12.0 + (1 - ds / 2) * 0.8)
    assert plan.footprints[1].landing_time == pytest.approx(12.0 + 0.8 + (1 - ds / 2) * 1.4)
    assert rel(plan.footprints, 0, walking)[0] == pytest.approx(0.1 * 0.8)
    assert rel(plan.footprints, 1, walking)[0] == pytest.approx(0.1 * 1.4)
    plan = planner.plan(walking, Command(0.1, 0.0, 0.0, 1.4))     # the next step: 1.4 s
    assert plan.step_durations == (1.4, 1.4, 1.2)


def test_fp_non_finite_step_cycle_keeps_the_last_valid_one():
    planner = FootprintPlanner()
    planner.plan(standing_stance(), Command(0.1, 0.0, 0.0, 1.6), standing=True)
    plan = planner.plan(standing_stance(), Command(0.1, 0.0, 0.0, math.nan), standing=True)
    assert plan.step_cycle == 1.6 and "non-finite step cycle" in plan.warnings[0]


def test_fp_previous_landing_of_the_other_foot_is_ignored():
    plan = FootprintPlanner().plan(standing_stance("l"), Command(0.1, 0.0, 0.0),
                                   Footprint("r", 0.3, 0.0, 0.0, 1.0))
    assert any("ignored" in w for w in plan.warnings)


def test_fp_unreachable_previous_landing_is_reported_and_replaced():
    planner = FootprintPlanner()
    plan = planner.plan(standing_stance("l"), Command(0.1, 0.0, 0.0),
                        Footprint("l", 5.0, 5.0, 0.0, 1.0))
    assert any("not reachable" in w for w in plan.warnings)
    assert np.all(np.isfinite([[f.x, f.y, f.yaw] for f in plan.footprints]))


def test_fp_invalid_stance_raises_with_value():
    with pytest.raises(InvalidStance, match="nan"):
        Stance(0.0, "l", FootPose(math.nan, 0.0, 0.0), FootPose(0.0, 0.0, 0.0))
    with pytest.raises(InvalidStance, match="'x'"):
        Stance(0.0, "x", FootPose(0.0, 0.0, 0.0), FootPose(0.0, 0.0, 0.0))
    with pytest.raises(InvalidStance, match="dict"):
        FootprintPlanner().plan({}, Command())
