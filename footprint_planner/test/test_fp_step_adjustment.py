"""step_adjustment: a DCM error beyond the ankle's reach moves the landing toward it, by the
pendulum's growth until the landing, and never past the reachability limits."""

import math
from dataclasses import replace

import numpy as np
import pytest

from footprint_planner.errors import InvalidParameter
from footprint_planner.geometry import FootGeometry, relative
from footprint_planner.limits import StepLimits, is_feasible
from footprint_planner.step_adjustment import (StepAdjustmentSettings, adjusted_landing,
                                               ankle_reach, capture_shift)

GEOM = FootGeometry.from_h7()
LIM = StepLimits()
SET = StepAdjustmentSettings()
#: The right foot supports at the origin, turned 0.3 rad; the left one would land beside it.
SUPPORT = np.array([0.0, 0.0, 0.3])
PLANNED = np.array([0.15 * math.cos(0.3) - 0.176 * math.sin(0.3),
                    0.15 * math.sin(0.3) + 0.176 * math.cos(0.3), 0.3])


def _local(v):
    c, s = math.cos(SUPPORT[2]), math.sin(SUPPORT[2])
    return np.array([[c, s], [-s, c]]) @ v


def _odom(v):
    c, s = math.cos(SUPPORT[2]), math.sin(SUPPORT[2])
    return np.array([[c, -s], [s, c]]) @ v


def test_an_error_within_the_ankles_reach_moves_nothing():
    reach = ankle_reach(GEOM, SET)
    assert reach == pytest.approx([GEOM.sole_length / 2 - 0.025, GEOM.sole_width / 2 - 0.025])
    inside = _odom(0.9 * reach)
    assert capture_shift(inside, 0.3, SUPPORT[2], SET, GEOM) == pytest.approx([0.0, 0.0])
    land, shift = adjusted_landing(SUPPORT, PLANNED, "l", inside, 0.3, SET, LIM, GEOM)
    assert land == pytest.approx(PLANNED) and shift == pytest.approx([0.0, 0.0])


def test_the_excess_grows_with_the_pendulum_until_the_landing():
    reach = ankle_reach(GEOM, SET)
    e_local = np.array([0.0, reach[1] + 0.01])          # 1 cm beyond, towards the left
    whole = replace(SET, gain=1.0, max_swing_accel=1e3)
    for t in (0.1, 0.3):
        shift = _local(capture_shift(_odom(e_local), t, SUPPORT[2], whole, GEOM))
        assert shift == pytest.approx([0.0, 0.01 * math.exp(whole.omega * t)], abs=1e-12)
        half = _local(capture_shift(_odom(e_local), t, SUPPORT[2], replace(whole, gain=0.5),
                                    GEOM))
        assert half == pytest.approx(shift / 2, abs=1e-12)
    # Backwards in the sole frame gives a backward shift, forward a forward one.
    for sign in (-1.0, 1.0):
        e = _odom(np.array([sign * (reach[0] + 0.02), 0.0]))
        assert np.sign(_local(capture_shift(e, 0.2, SUPPORT[2], SET, GEOM))[0]) == sign


def test_a_late_move_is_cut_to_what_the_swing_foot_can_do():
    e = _odom(np.array([0.0, 0.3]))
    for t in (0.1, 0.2, 0.4):
        shift = capture_shift(e, t, SUPPORT[2], SET, GEOM)
        cap = min(SET.max_shift, SET.max_swing_accel * t * t / (10 * math.sqrt(3) / 3))
        assert np.hypot(*shift) == pytest.approx(cap, rel=1e-12)
        assert _local(shift)[1] > 0 and abs(_local(shift)[0]) < 1e-12


def test_no_move_when_the_landing_is_too_near_or_the_error_is_not_finite():
    e = _odom(np.array([0.0, 0.2]))
    assert capture_shift(e, SET.min_time_to_landing / 2, SUPPORT[2], SET, GEOM).tolist() == [0, 0]
    assert capture_shift([math.nan, 0.1], 0.3, SUPPORT[2], SET, GEOM).tolist() == [0, 0]


def test_the_moved_landing_goes_toward_the_push_and_stays_reachable():
    reach = ankle_reach(GEOM, SET)
    outward = _odom(np.array([0.0, reach[1] + 0.01]))    # towards the swing (left) side
    land, shift = adjusted_landing(SUPPORT, PLANNED, "l", outward, 0.3, SET, LIM, GEOM)
    assert _local(shift)[1] > 0.01 and abs(_local(shift)[0]) < 1e-9
    assert is_feasible(relative(SUPPORT, land)[None], 1.0, LIM, GEOM).all()
    # A huge error: the move is cut by the reachability limits (the width), not made whole.
    land, shift = adjusted_landing(SUPPORT, PLANNED, "l", _odom(np.array([0.0, 1.0])), 0.5,
                                   SET, LIM, GEOM)
    assert np.hypot(*shift) <= SET.max_shift + 1e-12
    assert is_feasible(relative(SUPPORT, land)[None], 1.0, LIM, GEOM).all()
    assert relative(SUPPORT, land)[1] == pytest.approx(GEOM.neutral_width + LIM.max_width_extra,
                                                       abs=1e-6)


def test_a_push_towards_the_support_side_cannot_cross_the_feet():
    reach = ankle_reach(GEOM, SET)
    inward = _odom(np.array([0.0, -(reach[1] + 0.03)]))
    land, shift = adjusted_landing(SUPPORT, PLANNED, "l", inward, 0.3, SET, LIM, GEOM)
    assert relative(SUPPORT, land)[1] >= GEOM.neutral_width - 1e-9
    assert is_feasible(relative(SUPPORT, land)[None], 1.0, LIM, GEOM).all()


def test_bad_settings_are_refused():
    for kw in ({"gain": -1.0}, {"com_height": 0.0}, {"min_shift": math.nan}):
        with pytest.raises(InvalidParameter):
            StepAdjustmentSettings(**kw)
