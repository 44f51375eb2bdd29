"""Feedback watchdog: trips on sim-time or wall-time age, clears on fresh feedback."""

import pytest

from trajectory_manager import FeedbackWatchdog, InvalidParameter, WatchdogParams


def test_no_feedback_yet_is_not_ok_unless_not_required():
    assert not FeedbackWatchdog().check(0.0, 0.0).ok
    assert FeedbackWatchdog(WatchdogParams(require_feedback=False)).check(0.0, 0.0).ok


def test_sim_time_age_trips_and_fresh_feedback_clears():
    wd = FeedbackWatchdog(WatchdogParams(feedback_timeout=0.1, feedback_timeout_wall=0.5))
    wd.feed(1.0, 100.0)
    assert wd.check(1.09, 100.1).ok
    state = wd.check(1.1001, 100.1)
    assert not state.ok and "sim" in state.reason and state.sim_age == pytest.approx(0.1001)
    wd.feed(1.2, 100.2)
    assert wd.check(1.2, 100.2).ok


def test_wall_time_age_trips_when_the_sim_clock_stops_too():
    # Lockstep: the simulator stopped, so does its clock; only the wall-time age grows.
    wd = FeedbackWatchdog(WatchdogParams(feedback_timeout=0.1, feedback_timeout_wall=0.5))
    wd.feed(5.0, 100.0)
    assert wd.check(5.0, 100.4).ok
    state = wd.check(5.0, 100.6)
    assert not state.ok and "wall" in state.reason and state.sim_age == 0.0


def test_time_going_back_clamps_ages_to_zero():
    wd = FeedbackWatchdog()
    wd.feed(5.0, 100.0)
    state = wd.check(1.0, 99.0)
    assert state.ok and state.sim_age == 0.0 and state.wall_age == 0.0


def test_bad_timeout_raises_with_value():
    with pytest.raises(InvalidParameter, match="-1"):
        FeedbackWatchdog(WatchdogParams(feedback_timeout=-1.0))
