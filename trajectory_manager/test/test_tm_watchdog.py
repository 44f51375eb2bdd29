"""Feedback watchdog: trips on sim-time or wall-time age, clears on fresh feedback."""

import pytest

from trajectory_manager import FeedbackWatchdog, InvalidParameter, WatchdogParams


def test_no_feedback_yet_is_not_ok_unless_not_required():
    assert not FeedbackWatchdog().check(0.0, 0.0).ok
    assert FeedbackWatchdog(WatchdogParams(require_feedback=False)).check(0.0, 0.0).ok


def test_sim_time_age_trips_and_fresh_feedback_clears():
    wd = FeedbackWatchdog(WatchdogParams(feedback_timeout=0.1, feedback_timeout_wall=0.5))
    wd.feed(1.0, 100.0)
    assert wd.check(1.09, 100.2).ok
    state = wd.check(1.1001, 100.2)
    assert not state.ok and "sim" in state.reason and state.sim_age == pytest.approx(0.1001)
    wd.feed(1.2, 100.3)
    assert wd.check(1.2, 100.3).ok


def test_lockstep_clock_burst_ahead_of_the_states_does_not_trip():
    # The failure seen in CI: after a hold the manager processed 101 ms of /clock before the
    # /joint_states sampled at those ticks (feedback age 0.101 s (sim)), 30 ms of wall time.
    wd = FeedbackWatchdog(WatchdogParams(feedback_timeout=0.1, feedback_timeout_wall=2.5))
    wd.feed(3.000, 50.000, sample_time=3.000)
    state = wd.check(3.101, 50.030)
    assert state.ok and state.sim_age == pytest.approx(0.101)
    # The states then come, stamped with their sample times, some before their /clock.
    for k in range(1, 21):
        wd.feed(3.101, 50.031, sample_time=3.0 + 0.005 * k)
    wd.feed(3.101, 50.031, sample_time=3.2)      # ahead of the clock: counts as the clock
    state = wd.check(3.101, 50.032)
    assert state.ok and state.sim_age == 0.0
    # An old state arriving late does not make the feedback older.
    wd.feed(3.101, 50.033, sample_time=2.9)
    assert wd.check(3.101, 50.034).sim_age == 0.0


def test_clock_running_without_states_trips_once_silent_in_wall_time_too():
    # A simulator that ticks but publishes no state: tripped after feedback_timeout of both.
    wd = FeedbackWatchdog(WatchdogParams(feedback_timeout=0.1, feedback_timeout_wall=2.5))
    wd.feed(1.0, 10.0)
    assert wd.check(1.5, 10.09).ok
    state = wd.check(1.5, 10.11)
    assert not state.ok and "sim" in state.reason and state.sim_age == pytest.approx(0.5)


def test_stamps_use_the_sample_time_not_the_arrival_clock():
    wd = FeedbackWatchdog(WatchdogParams(feedback_timeout=0.1, feedback_timeout_wall=2.5))
    wd.feed(2.0, 10.0, sample_time=1.85)         # a state 150 ms behind the clock
    state = wd.check(2.0, 10.2)
    assert not state.ok and state.sim_age == pytest.approx(0.15)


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
