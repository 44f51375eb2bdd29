"""Property test: thousands of random, extreme and non-finite commands, chained plans.

Each plan's stance comes from the previous plan's landings (as the generator would send it):
after a walking plan, the feet at the next connection time are the first landing and the old
support foot, and P is the previous plan's second landing. Every footprint is checked with the
test's own geometry (not the package's limit code) against the four limitations.
"""

import math

import numpy as np
import pytest
from fp_helpers import hip_ankle_distance, rectangle_corners, rectangles_overlap, to_frame

from footprint_planner.command import Command, CommandLimits
from footprint_planner.footprint import FootPose, Stance
from footprint_planner.geometry import FootGeometry
from footprint_planner.limits import StepLimits
from footprint_planner.planner import FootprintPlanner

N_COMMANDS = 1500
TOL = 1e-7
#: Overlap margin of the rectangle test [m]: a little less than the planner's min_sole_gap.
OVERLAP_MARGIN = 0.015


def random_command(rng):
    kind = rng.integers(0, 10)
    cycle = float(rng.choice([rng.uniform(0.7, 2.0), rng.uniform(-5.0, 60.0), np.nan,
                              np.inf, None, 1.0], p=[0.5, 0.15, 0.05, 0.05, 0.15, 0.1]) or 1.0)
    if kind == 0:
        return Command(0.0, 0.0, 0.0, cycle)                      # stop
    if kind == 1:
        bad = [np.nan, np.inf, -np.inf, 1e308, -1e12]
        v = [float(rng.choice(bad)) if rng.random() < 0.5 else rng.uniform(-1, 1)
             for _ in range(3)]
        return Command(*v, cycle)                                  # non-finite / absurd
    if kind == 2:
        return Command(*rng.uniform(-3.0, 3.0, 3), cycle)         # far beyond the limits
    if kind == 3:
        return Command(0.0, 0.0, float(rng.choice([-1, 1]) * rng.uniform(0.05, 0.5)), cycle)
    if kind == 4:
        return Command(0.0, float(rng.choice([-1, 1]) * rng.uniform(0.02, 0.2)), 0.0, cycle)
    if kind == 5:
        return Command(float(rng.uniform(-0.1, 0.3)), 0.0,
                       float(rng.choice([-1, 1]) * rng.uniform(0.1, 0.4)), cycle)
    return Command(float(rng.uniform(-0.15, 0.3)), float(rng.uniform(-0.12, 0.12)),
                   float(rng.uniform(-0.4, 0.4)), cycle)


def check_pair(support, landing, side, lim, geom):
    """Assert the four limitations for ``landing`` of foot ``side`` next to ``support``."""
    s = 1.0 if side == "l" else -1.0
    rx, ry, ryaw = to_frame(support, landing)
    w0 = geom.neutral_width
    # 1. circle around the neutral landing, sideward width
    assert math.hypot(rx, s * ry - w0) <= lim.reach_radius + TOL, (support, landing)
    assert w0 - TOL <= s * ry <= w0 + lim.max_width_extra + TOL, (support, landing)
    # yaw limits relative to the support foot (toe-out positive)
    assert -lim.max_yaw_inward - TOL <= s * ryaw <= lim.max_yaw_outward + TOL
    # 3. the soles never overlap (with margin)
    a = rectangle_corners(*support, geom.sole_length, geom.sole_width)
    b = rectangle_corners(*landing, geom.sole_length, geom.sole_width)
    assert not rectangles_overlap(a, b, OVERLAP_MARGIN), (support, landing)
    # 4. hip height sqrt(l0^2 - a^2) >= min_hip_height
    left, right = (landing, support) if side == "l" else (support, landing)
    a_dist = hip_ankle_distance(left, right, geom)
    l0 = lim.leg_length_ratio * geom.max_hip_to_ankle
    assert l0 ** 2 - a_dist ** 2 >= lim.min_hip_height ** 2 - TOL, (a_dist, support, landing)
    return a_dist


#: A second set of limits, wide enough that the hip-height limit (item 4) binds; with the
#: defaults the reach circle keeps the hip-ankle distance far below its limit.
WIDE = (StepLimits(reach_radius=0.65, max_width_extra=0.4),
        CommandLimits(max_forward_speed=0.7, max_backward_speed=0.4, max_sideward_speed=0.4,
                      max_linear_accel=1.0))


@pytest.mark.parametrize("seed,wide", [(7, False), (2002, True)])
def test_fp_random_chained_plans_respect_every_limit(seed, wide):
    """2 x 1500 random commands (3000 plans)."""
    rng = np.random.default_rng(seed)
    lim, cmd_lim = WIDE if wide else (StepLimits(), CommandLimits())
    geom = FootGeometry.from_h7()
    planner = FootprintPlanner(step_limits=lim, command_limits=cmd_lim)
    a_max = lim.max_hip_ankle_distance(geom)
    hip_near_limit = 0
    feet = {"l": (0.0, geom.neutral_width / 2, 0.0), "r": (0.0, -geom.neutral_width / 2, 0.0)}
    swing, t2, standing, previous = "l", 0.0, True, None
    counts = {"walk": 0, "stop": 0, "none": 0, "limited_first": 0, "turn_l": 0, "turn_r": 0}
    for _ in range(N_COMMANDS):
        cmd = random_command(rng)
        stance = Stance(t2, swing, FootPose(*feet["l"]), FootPose(*feet["r"]))
        plan = planner.plan(stance, cmd, previous, standing)
        fps = plan.footprints
        support, side = feet["r" if swing == "l" else "l"], swing
        last_t = t2
        for fp in fps:
            values = (fp.x, fp.y, fp.yaw, fp.landing_time)
            assert all(math.isfinite(v) for v in values), fp
            assert fp.side == side
            assert fp.landing_time > last_t
            a_dist = check_pair(support, (fp.x, fp.y, fp.yaw), side, lim, geom)
            hip_near_limit += a_dist > 0.99 * a_max
            support, side, last_t = (fp.x, fp.y, fp.yaw), ("r" if side == "l" else "l"), \
                fp.landing_time
        if previous is not None and len(fps) == 3:
            # 2. the first landing stays within first_landing_max_shift of P
            shift = math.hypot(fps[0].x - previous.x, fps[0].y - previous.y)
            assert shift <= lim.first_landing_max_shift + TOL
            counts["limited_first"] += plan.info.get("first_landing_limited", False)
        if len(fps) >= 1:
            # the last landing brings the feet side by side, parallel, at the neutral width
            last, prev = fps[-1], (fps[-2].x, fps[-2].y, fps[-2].yaw) if len(fps) > 1 else \
                feet["r" if swing == "l" else "l"]
            rx, ry, ryaw = to_frame(prev, (last.x, last.y, last.yaw))
            assert abs(rx) < 1e-9 and abs(abs(ry) - geom.neutral_width) < 1e-9
            assert abs(ryaw) < 1e-9
        if len(fps) == 3:
            counts["walk"] += 1
            yaw0 = to_frame(feet["r" if swing == "l" else "l"],
                            (fps[0].x, fps[0].y, fps[0].yaw))[2]
            counts["turn_l"] += yaw0 > 0.05 and fps[0].side == "l"
            counts["turn_r"] += yaw0 < -0.05 and fps[0].side == "r"
            feet[fps[0].side] = (fps[0].x, fps[0].y, fps[0].yaw)
            t2 = t2 + plan.step_durations[0]
            swing, previous, standing = fps[1].side, fps[1], False
        elif len(fps) == 1:
            counts["stop"] += 1
            feet[fps[0].side] = (fps[0].x, fps[0].y, fps[0].yaw)
            t2 = fps[0].landing_time + 0.5
            swing, previous, standing = str(rng.choice(["l", "r"])), None, True
        else:
            counts["none"] += 1
            assert standing
            t2 += 0.25
    # the random walk really exercised every branch
    assert counts["walk"] > 500 and counts["stop"] > 100 and counts["none"] > 20
    assert counts["limited_first"] > 20
    assert counts["turn_l"] > 20 and counts["turn_r"] > 20
    if wide:
        assert hip_near_limit > 20   # item 4 really limited some steps
