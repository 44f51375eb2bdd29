"""Parsing the generator's DiagnosticStatus values."""

import math

import pytest

from trajectory_manager import MalformedTrajectory, parse_info

OK_VALUES = {"trajectory_id": "g7", "connected_to": "g6", "start_time": "12.250",
             "next_connection_time": "13.0", "end_time": "15.4", "iterations": "4",
             "validation": "ok"}


def test_ok_info_parses_times_and_ids():
    info = parse_info(b"\x00", OK_VALUES)
    assert info.ok and info.level == "OK"
    assert (info.trajectory_id, info.connected_to) == ("g7", "g6")
    assert (info.start_time, info.next_connection_time, info.end_time) == (12.25, 13.0, 15.4)
    assert info.values["iterations"] == "4"


def test_warn_needs_only_a_start_time():
    info = parse_info(1, {"start_time": "3.5", "reason": "no_motion_commanded"})
    assert info.level == "WARN" and not info.ok and info.reason == "no_motion_commanded"
    assert math.isnan(info.end_time)


@pytest.mark.parametrize("level, values, check", [
    (0, {k: v for k, v in OK_VALUES.items() if k != "trajectory_id"}, "info_missing"),
    (0, {k: v for k, v in OK_VALUES.items() if k != "end_time"}, "info_missing"),
    (0, dict(OK_VALUES, start_time="tomorrow"), "info_value"),
    (0, dict(OK_VALUES, next_connection_time="nan"), "info_value"),
    (0, {k: v for k, v in OK_VALUES.items() if k != "validation"}, "info_not_validated"),
    (0, dict(OK_VALUES, validation="self_collision"), "info_not_validated"),
    (7, OK_VALUES, "info_level"),
    (b"", OK_VALUES, "info_level"),
])
def test_bad_info_is_malformed(level, values, check):
    with pytest.raises(MalformedTrajectory) as exc:
        parse_info(level, values)
    assert exc.value.check == check
