"""Desired ZMP inside the support foot, ZMP continuity, swing feet that land flat."""

import numpy as np
import pytest

import h7_description as h7
from pattern_generator.config import GeneratorConfig
from pattern_generator.errors import InvalidFootprint
from pattern_generator.footprints import Footprint, Step
from pattern_generator.gait import (LEFT_SUPPORT, RIGHT_SUPPORT, build_timeline, desired_zmp,
                                    sample_times, sole_trajectories)
from pattern_generator.profiles import bump7, smoothstep5
from pg_helpers import forward_steps

CFG = GeneratorConfig()
FEET = {"l": Footprint("l", 0.0, 0.088, 0.0), "r": Footprint("r", 0.0, -0.088, 0.0)}


def _inside_sole(p, fp, margin=0.0):
    g = h7.leg_geometry()
    c, s = np.cos(fp.yaw), np.sin(fp.yaw)
    d = p - [fp.x, fp.y]
    lx = c * d[:, 0] + s * d[:, 1]
    ly = -s * d[:, 0] + c * d[:, 1]
    return (np.abs(lx) <= g.sole_length / 2 - margin) & (np.abs(ly) <= g.sole_width / 2 - margin)


def test_desired_zmp_inside_support_foot_and_continuous():
    steps = forward_steps(FEET, "r", 3, 0.25, 1.0, turn=0.2, cfg=CFG)
    tl = build_timeline(FEET, "r", steps, CFG)
    t = sample_times(tl, CFG.dt)
    zmp, support = desired_zmp(tl, t)
    soles = sole_trajectories(tl, FEET, t, CFG)
    for code, side in ((LEFT_SUPPORT, "l"), (RIGHT_SUPPORT, "r")):
        m = support == code
        assert m.sum() > 50
        for k in np.flatnonzero(m)[::10]:
            fp = Footprint(side, *soles[side][k, [0, 1, 3]])
            assert _inside_sole(zmp[k:k + 1], fp, margin=0.03).all()
            assert soles[side][k, 2] == 0.0
    # The ZMP moves smoothly: per-sample steps stay within smoothstep5's top speed (1.875
    # times the mean speed of the double support), and its second difference is small.
    ds = steps[0].double_support
    top = 1.875 * np.linalg.norm(steps[1].footprint.xy - steps[0].footprint.xy) / ds * CFG.dt
    assert np.abs(np.diff(zmp, axis=0)).max() <= 1.05 * top
    assert np.abs(np.diff(zmp, 2, axis=0)).max() < 0.002
    # It ends centred between the feet.
    mid = 0.5 * (soles["l"][-1, :2] + soles["r"][-1, :2])
    assert np.allclose(zmp[-1], mid, atol=1e-9)


def test_swing_foot_lifts_and_lands_flat_with_zero_velocity():
    steps = forward_steps(FEET, "r", 2, 0.2, 1.0, cfg=CFG)
    tl = build_timeline(FEET, "r", steps, CFG)
    t = sample_times(tl, CFG.dt)
    soles = sole_trajectories(tl, FEET, t, CFG)
    z = soles["r"][:, 2]
    assert z.max() == pytest.approx(CFG.swing_height, rel=1e-3)
    v = np.gradient(soles["r"], CFG.dt, axis=0)
    single = [ph for ph in tl.phases if ph.kind == "single" and ph.swing_to.side == "r"][0]
    k_land = int(round(single.end / CFG.dt))
    assert np.abs(v[k_land - 1:k_land + 2]).max() < 1e-3
    assert np.allclose(soles["r"][k_land, :2], [steps[0].footprint.x, steps[0].footprint.y])


def test_wrong_foot_order_is_rejected():
    bad = [Step(Footprint("l", 0.2, 0.088, 0.0), 0.8, 0.2)]
    with pytest.raises(InvalidFootprint):
        build_timeline(FEET, "r", bad, CFG)
    with pytest.raises(InvalidFootprint):
        Footprint("l", float("nan"), 0.0, 0.0)
    with pytest.raises(InvalidFootprint):
        Step(FEET["l"], 0.0, 0.2)


def test_profiles_start_and_end_smoothly():
    s = np.linspace(-0.5, 1.5, 2001)
    h = s[1] - s[0]
    for f, ends in ((smoothstep5, (0.0, 1.0)), (bump7, (0.0, 0.0))):
        y = f(s)
        assert y[0] == ends[0] and y[-1] == ends[1]
        # Continuous value, slope and curvature across both ends (C2).
        assert np.abs(np.diff(y, 3)).max() / h ** 3 < 1e3
    assert bump7(np.array([0.5]))[0] == pytest.approx(1.0)
    assert bump7(s).min() >= 0.0 and bump7(s).max() <= 1.0
