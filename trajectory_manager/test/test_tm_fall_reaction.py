"""Fall reaction: safe_stop for good, no more requests or trajectories, the reference held."""

import math

import numpy as np
import pytest

from trajectory_manager import Phase, TrajectoryManager
from trajectory_manager.fall_reaction import is_fall
from trajectory_manager.params import FallParams
from trajectory_manager.synthetic import arm_bump_trajectory

TICK = 0.001


def _quat_about_x(angle):
    return (math.sin(angle / 2), 0.0, 0.0, math.cos(angle / 2))


def test_tilt_and_the_fall_threshold():
    p = FallParams()
    assert is_fall(_quat_about_x(0.3), p) == (False, "")
    fallen, reason = is_fall(_quat_about_x(0.5), p)
    assert fallen and "28.6 deg" in reason
    assert not is_fall(_quat_about_x(0.5), FallParams(fall_reaction=False))[0]
    assert not is_fall((math.nan, 0.0, 0.0, 1.0), p)[0]
    assert not is_fall((0.0, 0.0, 0.0, 0.0), p)[0]


def _rot_x(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def test_the_tilt_is_judged_from_the_referenced_attitude():
    """A base rolled 0.45 rad (25.8 deg) on purpose (a torso posture) is not a fall; 0.45 rad
    against a referenced -0.1 rad is (31.5 deg from it)."""
    p = FallParams()
    assert is_fall(_quat_about_x(0.45), p)[0]                     # upright reference
    assert is_fall(_quat_about_x(0.45), p, _rot_x(0.40)) == (False, "")
    fallen, reason = is_fall(_quat_about_x(0.45), p, _rot_x(-0.1))
    assert fallen and "31.5 deg from its reference" in reason


def _walking_manager():
    mgr = TrajectoryManager()
    now, reqs = 0.0, []
    while now < 0.01:
        mgr.feedback(now, now)
        reqs += mgr.update(now, now)
        now = round(now + TICK, 9)
    traj = arm_bump_trajectory("g1", reqs[0].t2, duration=2.0,
                               next_connection_time=reqs[0].t2 + 1.0)
    assert mgr.offer(traj, arrival_time=0.1).accepted
    return mgr, reqs[0].t2


def test_a_fall_stops_commanding_and_holds_the_reference_of_that_instant():
    mgr, t2 = _walking_manager()
    t_fall = t2 + 0.4
    for k in range(int(round(t_fall / TICK))):
        mgr.feedback(k * TICK, k * TICK)
        mgr.update(k * TICK, k * TICK)
    held = mgr.reference_at(np.array([t_fall])).positions[0]
    mgr.drain_events()
    mgr.fall(t_fall, "IMU tilt 25.0 deg > 20.0 deg")
    events = mgr.drain_events()
    assert [e.kind for e in events] == ["fall"] and events[0].level == "ERROR"
    requests = []
    for k in range(int(round(t_fall / TICK)), int(round((t_fall + 3.0) / TICK))):
        mgr.feedback(k * TICK, k * TICK)
        requests += mgr.update(k * TICK, k * TICK)
    assert requests == [] and mgr.phase is Phase.SAFE_STOP
    ref = mgr.reference_chunk(t_fall, 500)
    np.testing.assert_allclose(ref.positions, np.tile(held, (500, 1)))
    assert not ref.velocities.any()
    late = arm_bump_trajectory("g2", t2 + 1.0, duration=1.0, next_connection_time=t2 + 1.5)
    assert not mgr.offer(late, arrival_time=t_fall).accepted   # nothing is taken in any more
    mgr.fall(t_fall + 1.0, "again")              # latched once
    assert mgr.fallen[0] == pytest.approx(t_fall)
    assert [e.kind for e in mgr.drain_events()].count("fall") == 0
