"""walking_demo.command_following_summary: the measured path's end against the rate-limited
command sequence, and a clear answer instead of a crash when the simulated clock went back."""

import numpy as np
import pytest

from h7_bringup.walking_demo import command_following_summary


class _Monitor:
    def __init__(self, cmd_log, now):
        self.cmd_log = cmd_log
        self.now = now


def _odom(t_end, vx):
    """(N, 5) rows t, x, y, z, yaw [s, m, rad] of a robot moving at vx along x."""
    t = np.linspace(0.0, t_end, 200)
    return np.column_stack([t, vx * t, np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)])


def test_a_robot_that_walked_its_command_follows_it():
    # 0.1 m/s for 20 s: the 0.1 m/s^2 ramp up loses 0.05 m and the ramp down to rest after
    # the last command gives it back, 2.0 m.
    mon = _Monitor([(0.0, 0.1, 0.0, 0.0, 1.0)], 20.0)
    out = command_following_summary(mon, _odom(20.0, 1.99 / 20.0))["command_following"]
    assert out["reference_displacement_m"] == pytest.approx(2.0, abs=1e-3)
    assert out["end_error_ratio"] == pytest.approx(0.005, abs=1e-3)
    behind = command_following_summary(mon, _odom(20.0, 1.5 / 20.0))["command_following"]
    assert behind["end_error_m"] == pytest.approx(0.5, abs=1e-3)


def test_a_clock_that_went_back_gives_a_reason_not_a_crash():
    """Another simulation's /clock on the same domain put the soak's time from 148.8 s back to
    0.4 s: the summary said why it has no figure instead of raising InvalidParameter."""
    mon = _Monitor([(0.0, 0.1, 0.0, 0.0, 1.0), (148.7, 0.2, 0.0, 0.0, 1.0)], 0.4)
    out = command_following_summary(mon, _odom(148.8, 0.1))["command_following"]
    assert "went back" in out["error"] and "not computed" in out["error"]
