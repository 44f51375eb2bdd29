"""Degrade, don't drop: milder plans (scale, stretch), the search order and budget, and a real
plan that fails validation and comes back walkable with a shorter step."""

import math
import subprocess
import sys

import numpy as np
import pytest
from dataclasses import replace

from pattern_generator.degrade import (Attempt, DegradeSettings, Relaxation, neutral_width,
                                       relaxed_plan, scale_plan, search, stretch_plan)
from pattern_generator.footprints import Footprint
from pattern_generator.generator import PatternGenerator, generate_from_standing, standing_state
from pattern_generator.validation import validate

from pg_helpers import forward_steps

W = neutral_width()
FEET = {"l": Footprint("l", 0.0, W / 2, 0.0), "r": Footprint("r", 0.0, -W / 2, 0.0)}


def _rel(support, fp):
    c, s = math.cos(support.yaw), math.sin(support.yaw)
    dx, dy = fp.x - support.x, fp.y - support.y
    return np.array([c * dx + s * dy, -s * dx + c * dy, fp.yaw - support.yaw])


def _plan():
    """Left step 0.2 m forward, 0.04 m left, 0.3 rad turn; a right step 0.2 m; the stop."""
    a = Footprint("l", 0.2, W / 2 + 0.04, 0.3)
    c, s = math.cos(0.3), math.sin(0.3)
    b = Footprint("r", a.x + c * 0.2 + s * W, a.y + s * 0.2 - c * W, 0.3)
    stop = Footprint("l", b.x - s * W, b.y + c * W, 0.3)
    return [(a, 10.8), (b, 11.8), (stop, 12.8)]


def test_neutral_width_is_the_h7_hip_spacing():
    assert W == pytest.approx(0.176, abs=1e-3)


def test_scale_plan_scales_each_step_relative_to_its_support():
    plan = _plan()
    assert scale_plan(plan, FEET, 1.0) == plan
    half = scale_plan(plan, FEET, 0.5)
    supports = [FEET["r"], half[0][0], half[1][0]]
    rel = [_rel(s, fp) for s, (fp, _) in zip(supports, half)]
    np.testing.assert_allclose(rel[0], [0.1, W + 0.02, 0.15], atol=1e-12)   # half of it all
    np.testing.assert_allclose(rel[1], [0.1, -W, 0.0], atol=1e-12)
    np.testing.assert_allclose(rel[2], [0.0, W, 0.0], atol=1e-12)         # the stop: unchanged
    assert [t for _, t in half] == [t for _, t in plan]
    assert [fp.side for fp, _ in half] == ["l", "r", "l"]
    zero = scale_plan(plan, FEET, 0.0)                                    # stepping in place
    np.testing.assert_allclose([zero[0][0].x, zero[0][0].y, zero[0][0].yaw], [0.0, W / 2, 0.0],
                               atol=1e-12)


def test_stretch_plan_lengthens_walking_cycles_up_to_the_cap_and_keeps_the_stop():
    d, t2 = 0.2, 10.0
    cycles = [1.0, 1.6, 1.2]
    plan = [(fp, 0.0) for fp, _ in _plan()]
    out = stretch_plan(plan, cycles, t2, d, 1.5, 2.0)
    new = [1.5, 2.0, 1.2]                                   # 1.6 x 1.5 capped at 2.0
    expect = [t2 + (1 - d / 2) * new[0]]
    expect.append(expect[0] + d * new[0] / 2 + (1 - d / 2) * new[1])
    expect.append(expect[1] + d * new[1] / 2 + (1 - d / 2) * new[2])
    np.testing.assert_allclose([t for _, t in out], expect, atol=1e-12)
    assert [fp for fp, _ in out] == [fp for fp, _ in plan]
    # Never shortened: a cycle already above the cap stays.
    out = stretch_plan(plan, [2.2, 1.0, 1.2], t2, d, 1.5, 2.0)
    assert out[0][1] == pytest.approx(t2 + (1 - d / 2) * 2.2)


def test_relaxation_reasons_and_what_was_given_up():
    assert Relaxation().nominal and Relaxation().reason == ""
    assert Relaxation(0.5).reason == "command_scaled"
    assert Relaxation(0.5, 1.5).reason == "longer_cycle"
    assert Relaxation(0.5, 1.5, True).reason == "posture_deferred"
    assert Relaxation(0.5, 1.5, True).given_up() == \
        "command scaled to 0.5, step cycle x1.5, torso posture and arm move deferred"


class FakeClock:
    def __init__(self, step):
        self.t, self.step = 0.0, step

    def __call__(self):
        return self.t


def _attempts(valid, clock=None):
    """attempt(relaxation) valid iff valid(relaxation); each attempt advances ``clock``."""
    tried = []

    def attempt(r):
        tried.append(r)
        if clock is not None:
            clock.t += clock.step
        return Attempt(r, trajectory=object()) if valid(r) else \
            Attempt(r, trajectory=object(), failure="joint_range", detail="l_hip_roll")
    return attempt, tried


def test_search_keeps_a_valid_nominal_plan():
    attempt, tried = _attempts(lambda r: True)
    out = search(attempt)
    assert out.best.relaxation.nominal and not out.degraded and len(tried) == 1


def test_search_bisects_to_the_largest_valid_scale():
    attempt, tried = _attempts(lambda r: r.scale <= 0.3)
    out = search(attempt, DegradeSettings(bisections=3))
    assert [r.scale for r in tried] == [1.0, 0.5, 0.25, 0.375]
    assert out.degraded and out.best.relaxation == Relaxation(0.25)
    attempt, tried = _attempts(lambda r: r.scale <= 0.8)
    out = search(attempt, DegradeSettings(bisections=3))
    assert [r.scale for r in tried] == [1.0, 0.5, 0.75, 0.875]
    assert out.best.relaxation.scale == 0.75 and out.best.relaxation.reason == "command_scaled"


def test_search_then_lengthens_the_cycle_then_defers_the_posture():
    attempt, tried = _attempts(lambda r: r.cycle_factor > 1.0)
    out = search(attempt, DegradeSettings(bisections=2, cycle_factor=1.4))
    assert tried[-1] == Relaxation(0.25, 1.4) and out.best.relaxation.reason == "longer_cycle"
    attempt, tried = _attempts(lambda r: r.posture_deferred)
    out = search(attempt, DegradeSettings(bisections=2, cycle_factor=1.4))
    assert tried[-2:] == [Relaxation(0.25, 1.4), Relaxation(0.25, 1.4, True)]
    assert out.best.relaxation.reason == "posture_deferred"


def test_search_refuses_when_nothing_is_valid_or_disabled():
    attempt, tried = _attempts(lambda r: False)
    out = search(attempt, DegradeSettings(bisections=3))
    assert out.best is None and len(tried) == 6 and not out.degraded
    attempt, tried = _attempts(lambda r: r.scale < 1.0)
    out = search(attempt, DegradeSettings(enabled=False))
    assert out.best is None and len(tried) == 1


def test_search_starts_no_attempt_after_the_budget():
    clock = FakeClock(0.25)
    attempt, tried = _attempts(lambda r: False, clock)
    out = search(attempt, DegradeSettings(budget=0.8, bisections=3), clock=clock)
    # 0.25 s per attempt: attempts end at 0.25, 0.5 and 0.75 s; a fourth would end at 1.0 s.
    assert len(tried) == 3 and out.best is None
    clock = FakeClock(0.25)
    attempt, tried = _attempts(lambda r: r.scale <= 0.5, clock)
    out = search(attempt, DegradeSettings(budget=0.6, bisections=3), clock=clock)
    assert out.best.relaxation.scale == 0.5 and len(tried) == 2


def test_search_stops_when_too_late():
    attempt, tried = _attempts(lambda r: False)
    out = search(attempt, DegradeSettings(budget=60.0), too_late=lambda: len(tried) >= 2)
    assert len(tried) == 2 and out.best is None


def test_a_step_too_fast_to_walk_comes_back_shorter_and_valid():
    # 0.3 m steps at a 0.7 s cycle from standing: the knee is 1.9 rad/s too fast.
    g, st = PatternGenerator(), standing_state()
    steps = forward_steps(st.feet, "r", 2, 0.3, 0.7, cfg=g.cfg)
    plan = [(s.footprint, 0.0) for s in steps]     # (times unused: no stretch here)
    nominal = validate(generate_from_standing(g, st, steps))
    assert not nominal.ok and nominal.failures[0].check == "joint_velocity"

    def attempt(r):
        p = relaxed_plan(plan, st.feet, [0.7, 0.7, 1.2], 0.0, 0.2, replace(r, cycle_factor=1.0),
                         2.0)
        scaled = [type(s)(fp, s.single_support, s.double_support)
                  for s, (fp, _) in zip(steps, p)]
        traj = generate_from_standing(g, st, scaled)
        res = validate(traj)
        return Attempt(r, traj, res, "" if res.ok else res.failures[0].check)

    out = search(attempt, DegradeSettings(budget=60.0))
    assert out.degraded and out.best.relaxation.reason == "command_scaled"
    assert 0.0 < out.best.relaxation.scale < 1.0
    assert out.best.result.ok
    first = out.best.trajectory.steps[0].footprint
    length = first.x - st.feet["l"].x
    # Visibly milder: the first step is the scaled share of 0.3 m.
    assert length == pytest.approx(0.3 * out.best.relaxation.scale, abs=1e-9)


def test_degrade_does_not_import_rclpy():
    code = ("import sys, pattern_generator.degrade; "
            "assert 'rclpy' not in sys.modules, 'rclpy imported'")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
