"""command.py: sanitising, dead band, ramp."""

import math

import numpy as np

import pytest

from footprint_planner.command import (CommandConditioner, CommandLimits, Velocity, ZERO, ramp,
                                       sanitize_step_cycle, sanitize_velocity)
from footprint_planner.errors import InvalidParameter
from footprint_planner.timing import GaitTiming, landing_times

LIM = CommandLimits()


@pytest.mark.parametrize("raw,expected,warn", [
    ((0.1, 0.05, -0.2), Velocity(0.1, 0.05, -0.2), None),
    ((math.nan, 0.0, 0.0), ZERO, "non-finite"),
    ((0.0, math.inf, 0.0), ZERO, "non-finite"),
    (("abc", 0.0, 0.0), ZERO, "non-finite"),
    ((6.0, 0.0, 0.0), ZERO, "absurd"),
    ((0.0, 0.0, 11.0), ZERO, "absurd"),
    ((1.0, -1.0, 1.0), Velocity(0.25, -0.1, 0.3), "clamped"),
    ((-1.0, 0.0, 0.0), Velocity(-0.1, 0.0, 0.0), "clamped"),
    ((0.009, -0.009, 0.019), ZERO, None),
])
def test_fp_sanitize_velocity(raw, expected, warn):
    v, warnings = sanitize_velocity(*raw, LIM)
    assert v == expected
    if warn is None:
        assert warnings == []
    else:
        assert warn in warnings[0] and repr(raw[0])[:3] in warnings[0]


def test_fp_sanitize_step_cycle():
    t = GaitTiming()
    assert sanitize_step_cycle(None, t, 1.3) == (1.3, [])
    assert sanitize_step_cycle(1.0, t, 1.3) == (1.0, [])
    assert sanitize_step_cycle(50.0, t, 1.3)[0] == 2.0
    assert "50.0" in sanitize_step_cycle(50.0, t, 1.3)[1][0]
    assert sanitize_step_cycle(math.nan, t, 1.3)[0] == 1.3


def test_fp_ramp_and_conditioner():
    assert ramp(ZERO, Velocity(1.0, -1.0, 1.0), 0.5, LIM) == Velocity(0.05, -0.05, 0.1)
    c = CommandConditioner(LIM)
    assert c.step_velocities(1.0, Velocity(0.25, 0, 0), [1.0, 1.0]) == [
        Velocity(0.1, 0, 0), Velocity(0.2, 0, 0)]
    assert c.committed == Velocity(0.1, 0, 0)
    assert c.step_velocities(1.0, Velocity(0.25, 0, 0), [1.0, 1.0])[0] == Velocity(0.1, 0, 0)
    assert c.step_velocities(2.0, Velocity(0.25, 0, 0), [1.0, 1.0])[0].vx == pytest.approx(0.2)
    c.reset()
    assert c.committed == ZERO


def test_fp_landing_times():
    assert list(landing_times(1.0, [1.0, 2.0, 1.2], 0.2)) == pytest.approx(
        [1.9, 2.0 + 1.8, 4.0 + 1.08])


@pytest.mark.parametrize("kwargs", [{"max_forward_speed": -1.0}, {"reject_speed": 0.1},
                                    {"reject_yaw_rate": 0.1}, {"deadband_yaw": math.inf}])
def test_fp_command_limits_reject_bad_values(kwargs):
    with pytest.raises(InvalidParameter):
        CommandLimits(**kwargs)


@pytest.mark.parametrize("kwargs", [{"double_support_ratio": 1.0}, {"min_step_cycle": 3.0},
                                    {"default_step_cycle": 0.1}, {"stop_step_duration": 0.0}])
def test_fp_gait_timing_rejects_bad_values(kwargs):
    with pytest.raises(InvalidParameter):
        GaitTiming(**kwargs)


# -- command_reference: the rate-limited command, integrated --------------------------------

def test_command_reference_ramps_holds_and_stops():
    from footprint_planner.command import command_reference

    lim = CommandLimits()
    ref = command_reference([10.0], [(0.2, 0.0, 0.0)], lim, dt=0.001)
    # 2 s up at 0.1 m/s^2 (0.2 m), 8 s at 0.2 m/s (1.6 m), 2 s down (0.2 m): 2.0 m in 12 s.
    assert ref[-1, 0] == pytest.approx(12.0, abs=2e-3)
    assert ref[-1, 1] == pytest.approx(2.0, abs=1e-3)
    assert abs(ref[-1, 2]) < 1e-12 and abs(ref[-1, 3]) < 1e-12


def test_command_reference_clamps_turns_and_follows_the_heading():
    from footprint_planner.command import command_reference

    lim = CommandLimits()
    # 0.5 m/s is clamped to max_forward_speed (0.25); the yaw rate 0.2 rad/s for 2 pi / 0.2 s
    # after its 1 s ramp: a circle-ish path that ends facing about its start heading + 2 pi.
    ref = command_reference([5.0, 2.0], [(0.5, 0.0, 0.0), (0.0, 0.0, 0.2)], lim, dt=0.001)
    speeds = np.hypot(*np.diff(ref[:, 1:3], axis=0).T) / 0.001
    assert speeds.max() == pytest.approx(0.25, abs=1e-6)
    # The turn: ramps 1 s up while the speed ramps down; ends at rest.
    yaw = ref[-1, 3]
    assert yaw == pytest.approx(0.2 * 2.0, abs=0.01)
    # A start pose turned by 90 deg turns the whole path.
    turned = command_reference([5.0, 2.0], [(0.5, 0.0, 0.0), (0.0, 0.0, 0.2)], lim,
                               start=(1.0, 2.0, math.pi / 2), dt=0.001)
    assert turned[-1, 1] == pytest.approx(1.0 - ref[-1, 2], abs=1e-9)
    assert turned[-1, 2] == pytest.approx(2.0 + ref[-1, 1], abs=1e-9)


def test_command_reference_rejects_mismatched_shapes():
    from footprint_planner.command import command_reference

    with pytest.raises(InvalidParameter):
        command_reference([1.0, 2.0], [(0.1, 0.0, 0.0)], CommandLimits())
    with pytest.raises(InvalidParameter):
        command_reference([-1.0], [(0.1, 0.0, 0.0)], CommandLimits())
