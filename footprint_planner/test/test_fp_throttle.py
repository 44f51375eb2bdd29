"""throttle.py: one message per kind per period, suppressed ones counted."""

from footprint_planner.throttle import LogThrottle, message_kind


def test_fp_log_throttle():
    t = LogThrottle(2.0)
    assert t.check("a", 0.0) == (True, 0)
    assert t.check("a", 1.0) == (False, 0)
    assert t.check("a", 1.5) == (False, 0)
    assert t.check("b", 1.5) == (True, 0)
    assert t.check("a", 2.0) == (True, 2)


def test_fp_message_kind_groups_values():
    assert message_kind("step cycle 50.0 s clamped") == message_kind("step cycle 0.1 s clamped")
    assert message_kind("non-finite velocity command (nan, 0, 0)") == \
        "non-finite velocity command"
