"""bench/capture_bound.py: the LIPM capturability bound of the push bench's pushes (what a ZMP
anywhere in the support, and landings moved within Figure 3's limits, could survive)."""

import math
import os
import sys

import numpy as np
import pytest

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")
sys.path.insert(0, BENCH)

import capture_bound as cb  # noqa: E402
from footprint_planner.footprint import side_sign  # noqa: E402
from footprint_planner.geometry import FootGeometry, relative  # noqa: E402
from footprint_planner.limits import StepLimits, is_feasible  # noqa: E402

OMEGA = math.sqrt(cb.GRAVITY / cb.COM_HEIGHT)


def test_discounted_integral_of_a_constant_and_of_a_late_step():
    t = np.arange(0.0, 3.0, 0.005)
    assert cb.discounted(t, np.full(t.size, 0.04), 0.0, OMEGA) == pytest.approx(0.04)
    # A support edge that only comes 0.5 s later counts exp(-omega 0.5) of its width.
    late = np.where(t >= 0.5 - 1e-9, 1.0, 0.0)
    assert cb.discounted(t, late, 0.0, OMEGA) == pytest.approx(math.exp(-OMEGA * 0.5), rel=1e-6)


def test_impulse_of_a_short_push_is_mass_times_omega_times_the_margin():
    assert cb.impulse_of(0.05, 48.8, OMEGA, 0.0) == pytest.approx(48.8 * OMEGA * 0.05)
    # A 0.1 s push lets the ZMP act while it lasts: omega T / (1 - exp(-omega T)) more.
    wt = OMEGA * 0.1
    assert cb.impulse_of(0.05, 48.8, OMEGA) == pytest.approx(
        48.8 * OMEGA * 0.05 * wt / (1.0 - math.exp(-wt)))


def _one_foot_plan(zmp_y):
    """The robot on its left sole at the origin for ever, the plan's ZMP at (0, zmp_y)."""
    plan = cb.Plan.__new__(cb.Plan)
    plan.dt = 0.005
    plan.t = np.arange(0.0, 4.0, plan.dt)
    n = plan.t.size
    plan.zmp = np.column_stack([np.zeros(n), np.full(n, zmp_y)])
    plan.support = np.ones(n, dtype=np.int8)
    plan.soles = {"l": np.zeros((n, 3)), "r": np.tile([0.0, -0.2, 0.0], (n, 1))}
    return plan


@pytest.mark.parametrize("zmp_y", [0.0, 0.02])
def test_one_foot_bound_is_the_sole_edge_beyond_the_planned_zmp(zmp_y):
    plan, geometry = _one_foot_plan(zmp_y), FootGeometry.from_h7()
    mass = cb.robot_mass()
    for u, edge in (((0.0, 1.0), geometry.sole_width / 2 - zmp_y),
                    ((0.0, -1.0), geometry.sole_width / 2 + zmp_y),
                    ((1.0, 0.0), geometry.sole_length / 2)):
        j = cb.bound(plan, 0, u, "ankle", mass, OMEGA, StepLimits(), geometry)
        assert j == pytest.approx(cb.impulse_of(edge, mass, OMEGA), rel=1e-6)


def test_one_foot_sideways_bound_is_near_the_issues_ankle_strategy_figure():
    """The issue puts the ankle strategy's sideways limit at about 10-12 N s for a push at the
    CoM; H7's 135 mm wide sole, 48.8 kg and a 0.75 m pendulum give 14 N s for a 0.1 s push
    with the plan's ZMP at the sole centre."""
    j = cb.bound(_one_foot_plan(0.0), 0, (0.0, 1.0), "ankle", cb.robot_mass(), OMEGA,
                 StepLimits(), FootGeometry.from_h7())
    assert 13.0 < j < 15.0


def test_the_farthest_landing_is_feasible_and_farther():
    limits, geometry = StepLimits(), FootGeometry.from_h7()
    stance = np.array([0.3, -0.088, 0.0])
    landing = np.array([0.45, 0.088, 0.0])
    for u in ((0.0, 1.0), (1.0, 0.0), (0.0, -1.0)):
        move = cb._farthest(stance, landing, "l", np.array(u), limits, geometry)
        moved = landing.copy()
        moved[:2] += move
        assert is_feasible(relative(stance, moved)[None], side_sign("l"), limits, geometry)[0]
        assert move @ np.array(u) >= -1e-9
    # A left foot can go well out to the left, and barely towards the right (no crossing).
    left = cb._farthest(stance, landing, "l", np.array([0.0, 1.0]), limits, geometry)
    right = cb._farthest(stance, landing, "l", np.array([0.0, -1.0]), limits, geometry)
    assert left[1] > 0.1 and -right[1] < 0.05


@pytest.fixture(scope="module")
def table():
    return cb.run([0.0, 0.5], edge_margin=0.0)


def test_more_means_never_lower_the_bound(table):
    for i in range(2):
        for d in cb.DIRECTIONS:
            a, s, st = (table[m]["by_phase"][i][d] for m in cb.MEANS)
            assert a <= s + 0.05 and s <= st + 0.05, (i, d, a, s, st)


def test_a_push_towards_the_stance_foot_early_in_its_single_support_is_bounded(table):
    """Phase 0: the left foot supports, the right swings. Towards the left, the swing foot
    cannot cross, so stepping adds nearly nothing and no means reaches 15 N s; towards the
    right, a moved and sooner landing of the swing foot adds much more."""
    row = {m: table[m]["by_phase"][0] for m in cb.MEANS}
    assert all(row[m]["left"] < 15.0 for m in cb.MEANS)
    assert row["stepping"]["left"] - row["ankle"]["left"] < 0.5
    assert row["stepping_timing"]["right"] - row["ankle"]["right"] > 10.0


def test_measured_limits_are_compared_cell_by_cell(table):
    """--compare: a push table's limits as shares of the ankle bound at the same cell; a
    phase the bound has no row for is left out."""
    b = table["ankle"]["by_phase"]
    measured = {"controllers": {"x": {"by_phase": [
        {"phase": 0.0, "forward": b[0]["forward"], "left": b[0]["left"] / 2},
        {"phase": 0.3, "forward": 1.0}]}}}
    out = cb.compare(table, measured)["x"]
    assert [r["phase"] for r in out["by_phase"]] == [0.0]
    assert out["by_phase"][0]["forward"] == pytest.approx(1.0, abs=1e-3)
    assert out["by_phase"][0]["left"] == pytest.approx(0.5, abs=1e-3)
    assert out["min_share"] == pytest.approx(0.5, abs=1e-3)
