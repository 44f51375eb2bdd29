"""The demo's latency from a command change to the first footprints after it."""

import pytest

from h7_bringup.walking_demo import command_footprint_latencies


def test_footprints_in_the_same_clock_period_as_the_change_count_by_arrival():
    """A re-plan on a change arrives within the change's 5 ms /clock period, at its sim time:
    it answers the change because it came after it, not because its time is later."""
    footprints = [0.5, 1.0, 2.0, 2.0, 3.05]
    # Changes at 0.2 (the start), 2.0 after two footprints, 3.0 after four.
    changes = [(0.2, 0), (2.0, 2), (3.0, 4)]
    assert command_footprint_latencies(changes, footprints) == [pytest.approx(0.0),
                                                              pytest.approx(0.05)]


def test_a_change_no_footprints_followed_has_no_latency():
    assert command_footprint_latencies([(0.0, 0), (1.0, 1)], [0.5]) == []
