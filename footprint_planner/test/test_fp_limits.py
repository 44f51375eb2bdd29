"""limits.py: the clamps make any landing feasible, feasible landings stay, each check fires."""

import math

import numpy as np
import pytest

from footprint_planner.errors import InvalidParameter
from footprint_planner.geometry import FootGeometry
from footprint_planner.limits import (StepLimits, clamp_landing, hip_ankle_distances,
                                      is_feasible, min_lateral_distance, validate_limits,
                                      violations)

GEOM = FootGeometry.from_h7()
LIM = StepLimits()


def test_fp_min_lateral_distance_grows_with_yaw():
    d = min_lateral_distance(np.array([0.0, 0.2, -0.2, 0.4, 0.5]), LIM, GEOM)
    assert d[0] == pytest.approx(GEOM.neutral_width)   # the narrowest is the neutral one
    assert d[1] == d[2]
    # 0.4 rad: W/2 + L/2 sin + W/2 cos + gap
    w, ln = GEOM.sole_width, GEOM.sole_length
    assert d[3] == pytest.approx(w / 2 + ln / 2 * math.sin(0.4) + w / 2 * math.cos(0.4) + 0.02)
    assert d[4] > d[3] > GEOM.neutral_width


def test_fp_clamp_landing_vectorised_makes_everything_feasible():
    rng = np.random.default_rng(3)
    rel = np.column_stack([rng.uniform(-2, 2, 4000), rng.uniform(-2, 2, 4000),
                           rng.uniform(-4, 4, 4000)])
    rel[::97, 1] = np.nan
    sign = rng.choice([-1.0, 1.0], 4000)
    assert not np.all(is_feasible(rel, sign, LIM, GEOM))
    out = clamp_landing(rel, sign, LIM, GEOM)
    assert np.all(np.isfinite(out))
    assert np.all(is_feasible(out, sign, LIM, GEOM))
    # feasible inputs are untouched
    again = clamp_landing(out, sign, LIM, GEOM)
    assert np.max(np.abs(again - out)) < 1e-12


def test_fp_hip_height_limit_shrinks_long_steps():
    wide = StepLimits(reach_radius=0.65, max_width_extra=0.4)
    a_max = wide.max_hip_ankle_distance(GEOM)
    l0 = 0.97 * GEOM.max_hip_to_ankle
    assert a_max == pytest.approx(math.sqrt(l0 ** 2 - 0.5 ** 2))
    assert a_max == pytest.approx(0.2991, abs=1e-4)
    out = clamp_landing(np.array([[0.64, 0.176, 0.0]]), 1.0, wide, GEOM)
    a = hip_ankle_distances(out, 1.0, GEOM)[0]
    assert a == pytest.approx(a_max, abs=2e-4) and a <= a_max
    assert out[0, 0] == pytest.approx(2 * a_max, abs=1e-3)   # x step = 2 a with hips over feet
    assert out[0, 1] == pytest.approx(0.176)


@pytest.mark.parametrize("rel,sign,name", [
    ((0.0, 0.176, 0.6), 1.0, "yaw"),
    ((0.0, -0.176, 0.2), -1.0, "yaw"),        # right foot toe-in 0.2 > 0.1
    ((0.25, 0.176, 0.0), 1.0, "reach"),
    ((0.0, 0.176 + 0.16, 0.0), 1.0, "width"),
    ((0.0, 0.15, 0.0), 1.0, "collision"),
    ((0.0, 0.18, 0.4), 1.0, "collision"),
    ((0.0, 0.176, 0.0), -1.0, "collision"),   # the right foot on the left side: crossing
    ((math.nan, 0.176, 0.0), 1.0, "finite"),
])
def test_fp_violations_names_the_broken_limit(rel, sign, name):
    v = violations(np.array([rel]), sign, LIM, GEOM)
    assert v[name][0]
    assert not is_feasible(np.array([rel]), sign, LIM, GEOM)[0]


def test_fp_hip_height_violation():
    wide = StepLimits(reach_radius=0.65, max_width_extra=0.4)
    v = violations(np.array([[0.64, 0.176, 0.0]]), 1.0, wide, GEOM)
    assert v["hip_height"][0] and not v["reach"][0]


def test_fp_neutral_is_feasible_both_sides():
    assert np.all(is_feasible(np.array([[0, 0.176, 0], [0, -0.176, 0]]),
                              np.array([1.0, -1.0]), LIM, GEOM))


@pytest.mark.parametrize("kwargs,name", [
    ({"reach_radius": -0.1}, "reach_radius"),
    ({"min_hip_height": 0.6}, "min_hip_height"),
    ({"leg_length_ratio": 1.5}, "leg_length_ratio"),
    ({"max_yaw_outward": math.nan}, "max_yaw_outward"),
])
def test_fp_step_limits_reject_bad_values(kwargs, name):
    with pytest.raises(InvalidParameter, match=name):
        StepLimits(**kwargs)


def test_fp_validate_limits_rejects_inconsistent_sets():
    with pytest.raises(InvalidParameter, match="max_width_extra"):
        validate_limits(StepLimits(max_width_extra=0.3, reach_radius=0.2), GEOM)
    with pytest.raises(InvalidParameter, match="max_width_extra"):
        validate_limits(StepLimits(max_width_extra=0.01, max_yaw_outward=0.5), GEOM)
    with pytest.raises(InvalidParameter, match="max_turn_per_step"):
        validate_limits(StepLimits(max_turn_per_step=0.6), GEOM)
    validate_limits(LIM, GEOM)
