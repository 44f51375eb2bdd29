"""CommandTrack, following the commanded path: the reference is the /cmd_vel sequence
integrated as command_reference integrates it, the dead-man ends a command, the correction
closes a pose error over tracking_time within its bounds, and the planner steps further for a
robot behind the path (and exactly as before with the tracking off)."""

import math

import numpy as np
import pytest

from footprint_planner.command import (ZERO, Command, CommandLimits, Velocity,
                                       command_reference)
from footprint_planner.command_track import (CommandTrack, TrackingParams, corrected,
                                             torso_pose)
from footprint_planner.errors import InvalidParameter
from footprint_planner.footprint import FootPose, Stance
from footprint_planner.geometry import compose, relative
from footprint_planner.planner import FootprintPlanner

LIMITS = CommandLimits()


def test_the_reference_is_the_command_sequence_integrated_at_the_rate_limits():
    durations = [3.0, 2.5, 4.0]
    commands = [(0.15, 0.0, 0.2), (0.1, 0.05, -0.25), (-0.05, 0.0, 0.0)]
    expected = command_reference(durations, commands, LIMITS)
    track = CommandTrack(LIMITS)
    t0 = 7.0                                  # the track runs on the node's sim time
    starts = t0 + np.concatenate([[0.0], np.cumsum(durations)])
    for start, c in zip(starts, commands):
        track.command(start, Velocity(*c), valid_until=math.inf)
    track.command(starts[-1], ZERO, valid_until=math.inf)
    for t, x, y, yaw in expected[::97]:
        assert track.local_pose_at(t0 + t) == pytest.approx([x, y, yaw], abs=1e-9)
    # and back in time, from the history (a plan stamped at an earlier t2)
    t, x, y, yaw = expected[300]
    assert track.local_pose_at(t0 + t) == pytest.approx([x, y, yaw], abs=1e-9)


def test_a_command_counts_until_the_dead_man_then_the_reference_stops():
    track, held = CommandTrack(LIMITS), CommandTrack(LIMITS)
    track.command(0.0, Velocity(0.1, 0.0, 0.0), valid_until=2.0)     # then silence
    held.command(0.0, Velocity(0.1, 0.0, 0.0), valid_until=math.inf)
    held.command(2.0, ZERO, valid_until=math.inf)
    for t in (1.0, 2.0, 2.5, 5.0):
        assert track.local_pose_at(t) == pytest.approx(held.local_pose_at(t), abs=1e-12)
    assert track.local_pose_at(5.0) == pytest.approx(track.local_pose_at(9.0))   # at rest


def test_a_zero_command_while_idle_starts_nothing():
    track = CommandTrack(LIMITS)
    track.command(0.0, ZERO, valid_until=1.0)
    track.command(0.5, Velocity(float("nan"), 0.0, 0.0), valid_until=1.5)   # a bad one: zero
    assert not track.active and track.correction(1.0, (0.0, 0.0, 0.0)) == ZERO


def test_the_correction_closes_the_error_over_tracking_time_within_its_bounds():
    params = TrackingParams(start_time=0.0)                 # the soft start: below
    start = np.array([1.0, 2.0, math.pi / 2])               # the robot faces +y in odom

    def track():
        track = CommandTrack(LIMITS, params)
        track.command(0.0, Velocity(0.1, 0.0, 0.0), valid_until=math.inf)
        assert track.correction(0.0, start) == ZERO         # placed where the robot stands
        return track

    ref = track().local_pose_at(3.0)                        # 0.255 m ahead in its frame
    behind = start + np.array([0.0, ref[0] - 0.06, 0.0])    # 6 cm short of it, along +y
    v = track().correction(3.0, behind)
    assert v.vx == pytest.approx(0.06 / params.tracking_time) and abs(v.vy) < 1e-9
    far = start + np.array([0.0, ref[0] - 0.15, 0.02])      # 15 cm short, turned 0.02 rad
    v = track().correction(3.0, far)
    assert math.hypot(v.vx, v.vy) == pytest.approx(params.max_speed)
    assert v.yaw_rate == pytest.approx(-0.02 / params.tracking_time, abs=1e-6)


def test_the_bounds_grow_over_start_time_after_the_path_starts():
    params = TrackingParams()
    track = CommandTrack(LIMITS, params)
    track.command(0.0, Velocity(0.1, 0.0, 0.0), valid_until=math.inf)
    assert track.correction(0.0, np.zeros(3)) == ZERO
    # 0.2 m behind and turned 0.3 rad: the full correction would be 0.05 m/s and 0.1 rad/s
    for t in (1.0, 0.25 * params.start_time, params.start_time, 2 * params.start_time):
        grown = min(1.0, t / params.start_time)
        v = track.correction(t, np.array([track.local_pose_at(t)[0] - 0.2, 0.0, -0.3]))
        assert math.hypot(v.vx, v.vy) == pytest.approx(params.max_speed * grown)
        assert v.vx > 0.0
        assert v.yaw_rate == pytest.approx(params.max_yaw_rate * grown)


def test_an_error_beyond_the_bound_is_given_up_so_a_held_robot_does_not_run():
    params = TrackingParams()
    track = CommandTrack(LIMITS, params)
    track.command(0.0, Velocity(0.2, 0.0, 0.25), valid_until=math.inf)
    track.correction(0.0, (0.0, 0.0, 0.0))
    # the robot stood still for 10 s while the command ran on (2 m and 2.5 rad ahead)
    track.correction(10.0, (0.0, 0.0, 0.0))
    # the reference now lies at the bounded error from the robot, in its frame
    err = relative(np.zeros(3), compose(track.anchor, track.local_pose_at(10.0)))
    assert math.hypot(err[0], err[1]) == pytest.approx(params.max_error)
    assert err[2] == pytest.approx(params.max_yaw_error)
    v = track.correction(10.0, (0.0, 0.0, 0.0))
    assert math.hypot(v.vx, v.vy) <= params.max_speed + 1e-12


def test_a_commanded_component_keeps_its_sign_and_the_limits_hold():
    v = corrected(Velocity(0.03, 0.0, 0.1), Velocity(-0.05, 0.02, -0.2), LIMITS)
    assert v == Velocity(0.0, 0.02, 0.0)
    v = corrected(Velocity(0.24, 0.0, -0.29), Velocity(0.05, -0.05, -0.1), LIMITS)
    assert v == Velocity(LIMITS.max_forward_speed, -0.05, -LIMITS.max_yaw_rate)


def test_the_torso_of_two_soles_is_their_mid_point_and_mean_yaw():
    x, y, yaw = torso_pose((0.0, 0.1, 0.3), (0.2, -0.1, 0.1))
    assert (x, y, yaw) == pytest.approx((0.1, 0.0, 0.2))
    # across the +-pi cut the mean is pi, not 0
    assert abs(torso_pose((0.0, 0.1, 3.1), (0.2, -0.1, -3.1))[2]) == pytest.approx(math.pi)


def _stance(t2, x=0.0):
    return Stance(t2, "l", FootPose(x, 0.088, 0.0), FootPose(x, -0.088, 0.0))


def test_the_planner_steps_further_for_a_robot_behind_the_commanded_path():
    command = Command(0.1, 0.0, 0.0, step_cycle=1.0)
    plain = FootprintPlanner()
    tracked = FootprintPlanner(tracking=TrackingParams())
    for planner in (plain, tracked):
        planner.track.command(0.0, command.velocity, math.inf)
        planner.plan(_stance(0.5), command, standing=True)       # the walk starts here
    later = _stance(6.0, x=0.3)                                  # the path is at 0.53 m
    p0, p1 = plain.plan(later, command), tracked.plan(later, command)
    assert p1.footprints[0].x > p0.footprints[0].x + 1e-3
    assert p1.info["tracking"][0] > 0.0 and p0.info["tracking"] == (0.0, 0.0, 0.0)
    # with the tracking off (the default of the core) the plan is the velocity's alone
    again = FootprintPlanner()
    again.plan(_stance(0.5), command, standing=True)
    assert again.plan(later, command).footprints == p0.footprints


def test_standing_with_a_zero_command_resets_the_path():
    planner = FootprintPlanner(tracking=TrackingParams())
    planner.track.command(0.0, Velocity(0.1, 0.0, 0.0), math.inf)
    planner.plan(_stance(0.5), Command(0.1, 0.0, 0.0), standing=True)
    assert planner.track.active
    planner.plan(_stance(8.0), Command(), standing=True)
    assert not planner.track.active and planner.track.anchor is None


def test_the_stopping_step_lands_towards_where_the_path_comes_to_rest():
    command = Command(0.1, 0.0, 0.0, step_cycle=1.0)
    params = TrackingParams()
    tracked, plain = FootprintPlanner(tracking=params), FootprintPlanner()
    for planner in (tracked, plain):
        planner.track.command(0.0, command.velocity, math.inf)
        planner.plan(_stance(0.5), command, standing=True)
        planner.track.command(5.0, ZERO, math.inf)               # the operator lets go
    # the path comes to rest at 0.5 - 0.05 + 0.05 = 0.5 m (ramps of 0.1 m/s^2); the robot's
    # feet are at 0.47 m, so the stop step lands 2 x 3 cm ahead of side by side
    stance = _stance(5.5, x=0.47)
    (stop,) = tracked.plan(stance, Command()).footprints
    (side_by_side,) = plain.plan(stance, Command()).footprints
    rest = tracked.track.rest_pose()
    assert rest[0] == pytest.approx(0.5, abs=2e-3) and rest[1] == pytest.approx(0.0, abs=1e-9)
    assert side_by_side.x == pytest.approx(0.47) and side_by_side.y == pytest.approx(0.088)
    assert (stop.x + 0.47) / 2 == pytest.approx(rest[0], abs=1e-9)
    assert stop.y == pytest.approx(0.088) and stop.yaw == pytest.approx(0.0)
    # far behind, without the closing step: the landing moves max_stop_shift at most
    tracked.track.params = TrackingParams(closing_step=False)
    (far,) = tracked.plan(_stance(5.5, x=0.2), Command()).footprints
    assert far.x - 0.2 == pytest.approx(params.max_stop_shift)


def _stopped_planner(rest_x, closing_step=True):
    """A planner whose commanded path walked 0.1 m/s forward and came to rest at about
    ``rest_x`` [m] (the robot's feet at x = 0 when the walk started)."""
    planner = FootprintPlanner(tracking=TrackingParams(closing_step=closing_step))
    command = Command(0.1, 0.0, 0.0, step_cycle=1.0)
    planner.track.command(0.0, command.velocity, math.inf)
    planner.plan(_stance(0.5), command, standing=True)
    planner.track.command(rest_x / 0.1, ZERO, math.inf)
    return planner


@pytest.mark.parametrize("feet_x", [0.3, 0.75])
def test_a_rest_beyond_the_stopping_step_is_reached_by_a_closing_step(feet_x):
    """Behind the rest (0.5 m) by 0.2 m, or ahead of it by 0.25 m (a reversal not made up):
    the swinging foot first steps to beside the rest, the stopping step puts the feet's
    mid-point on it; without closing_step the single stopping step stops short."""
    planner = _stopped_planner(0.5)
    rest = planner.track.rest_pose()
    stance = _stance(5.5, x=feet_x)
    plan = planner.plan(stance, Command())
    closing, stop = plan.footprints
    assert (closing.side, stop.side) == (stance.swing_side, stance.support_side)
    assert closing.y == pytest.approx(stop.y + 0.176, abs=1e-9)      # side by side
    mid = (closing.x + stop.x) / 2.0
    assert mid == pytest.approx(rest[0], abs=1e-9)
    # the closing step takes the walk's cycle; the stop its own duration after it
    assert plan.step_durations == pytest.approx([1.0, planner.timing.stop_step_duration])
    assert closing.landing_time < stop.landing_time
    single = _stopped_planner(0.5, closing_step=False).plan(stance, Command())
    (only,) = single.footprints
    assert abs((only.x + feet_x) / 2.0 - rest[0]) == pytest.approx(
        abs(rest[0] - feet_x) - 0.05, abs=1e-9)      # max_stop_shift / 2 closer, no more


def test_a_closing_step_keeps_the_cycle_the_walk_had():
    """The stop's command comes with another step cycle: the closing step keeps the walk's
    (a cycle change in the last steps costs the generator ZMP accuracy)."""
    planner = _stopped_planner(0.5)
    plan = planner.plan(_stance(5.5, x=0.3), Command(step_cycle=1.6))
    assert len(plan.footprints) == 2
    assert plan.step_durations == pytest.approx([1.0, planner.timing.stop_step_duration])
    assert planner.step_cycle == pytest.approx(1.6)          # in force for the next walk


def test_a_rest_within_reach_keeps_the_single_stopping_step():
    planner = _stopped_planner(0.5)
    rest = planner.track.rest_pose()
    (stop,) = planner.plan(_stance(5.5, x=0.46), Command()).footprints
    assert (stop.x + 0.46) / 2.0 == pytest.approx(rest[0], abs=1e-9)


def test_a_closing_step_stays_within_the_step_limits():
    """A rest 0.6 m ahead (beyond any step): the closing step is the limits' longest, and
    the stop follows from where it landed."""
    planner = _stopped_planner(0.8)
    stance = _stance(8.5, x=0.2)
    closing, stop = planner.plan(stance, Command()).footprints
    limited = planner._limit(np.array([0.6, 0.176, 0.0]), stance.swing_side)
    assert closing.x - 0.2 == pytest.approx(limited[0], abs=1e-9)
    assert closing.x - 0.2 < 0.6 - 0.05
    assert stop.x - closing.x == pytest.approx(planner.track.params.max_stop_shift, abs=1e-9)


def test_closing_step_must_be_a_bool():
    with pytest.raises(InvalidParameter):
        TrackingParams(closing_step=1.0)
    with pytest.raises(InvalidParameter):
        TrackingParams(max_stop_shift=True)


def test_time_going_back_starts_a_new_path():
    track = CommandTrack(LIMITS)
    track.command(50.0, Velocity(0.1, 0.0, 0.0), math.inf)
    track.command(60.0, Velocity(0.1, 0.0, 0.0), math.inf)
    track.command(1.0, Velocity(0.1, 0.0, 0.0), math.inf)     # the simulation restarted
    assert track.local_pose_at(1.0) == pytest.approx([0.0, 0.0, 0.0])
    assert track.local_pose_at(2.0)[0] == pytest.approx(0.05, abs=1e-3)   # 0.1 m/s^2 ramp
