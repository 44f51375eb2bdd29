"""Stamp and orientation conversions (walking_common.messages)."""

import math

import pytest

pytest.importorskip("builtin_interfaces")

from builtin_interfaces.msg import Duration  # noqa: E402
from geometry_msgs.msg import Quaternion  # noqa: E402

from walking_common.messages import (quaternion_from_rpy, quaternion_from_yaw,  # noqa: E402
                                     seconds_to_stamp, stamp_to_seconds, yaw_from_quaternion)


def test_stamps_round_trip_to_the_nanosecond():
    for t in (0.0, 1.5, 123.000000001, 1797412538.633684868):
        s = seconds_to_stamp(t)
        assert 0 <= s.nanosec < 1_000_000_000
        assert stamp_to_seconds(s) == pytest.approx(t, abs=1e-6 if t > 1e6 else 1e-9)
    assert stamp_to_seconds(Duration(sec=2, nanosec=500_000_000)) == 2.5
    assert seconds_to_stamp(0.9999999999).sec == 1      # rounds, never 1e9 nanoseconds


def test_yaw_and_rpy_quaternions():
    for yaw in (0.0, 0.7, -2.9, math.pi - 1e-9):
        q = quaternion_from_yaw(Quaternion(), yaw)
        assert yaw_from_quaternion(q) == pytest.approx(yaw, abs=1e-9)
        assert q.x == 0.0 and q.y == 0.0
    q = quaternion_from_rpy(Quaternion(), 0.4, roll=0.1, pitch=-0.2)
    assert math.hypot(math.hypot(q.x, q.y), math.hypot(q.z, q.w)) == pytest.approx(1.0)
    assert yaw_from_quaternion(q) == pytest.approx(0.4, abs=1e-12)
    # Roll alone about x: (sin(r/2), 0, 0, cos(r/2)).
    q = quaternion_from_rpy(Quaternion(), 0.0, roll=0.3)
    assert (q.x, q.y, q.z, q.w) == pytest.approx((math.sin(0.15), 0.0, 0.0, math.cos(0.15)))
