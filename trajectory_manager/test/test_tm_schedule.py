"""Request scheduling: one request at t1 = t2 - budget walking; periodic requests standing."""

import numpy as np
import pytest

from trajectory_manager import Phase, RequestScheduler, ScheduleParams, walking_phase
from trajectory_manager.synthetic import arm_bump_trajectory

TICK = 0.001


def _run(sched, tail, t_from, t_to, enabled=True):
    """Call due() every 1 ms tick; return [(issue time, request)]."""
    out = []
    for k in range(int(round((t_to - t_from) / TICK))):
        now = round(t_from + k * TICK, 9)
        req = sched.due(now, tail, enabled)
        if req is not None:
            out.append((now, req))
    return out


def test_walking_issues_exactly_one_request_at_t2_minus_budget():
    sched = RequestScheduler(ScheduleParams(generation_budget=0.25))
    tail = arm_bump_trajectory("a", 1.0, duration=2.0, next_connection_time=2.1)
    issued = _run(sched, tail, 1.0, 2.5)
    assert len(issued) == 1
    t1, req = issued[0]
    assert t1 == pytest.approx(2.1 - 0.25, abs=1e-9)
    assert req.t2 == pytest.approx(2.1) and req.connected_to == "a"
    assert sched.find(2.1 + 1e-7) is req and sched.find(2.1 + 1e-5) is None


def test_standing_requests_every_period_with_t2_now_plus_budget_on_ticks():
    sched = RequestScheduler(ScheduleParams(generation_budget=0.25, standing_request_period=0.25))
    issued = _run(sched, None, 0.0005, 1.0)
    times = [t for t, _ in issued]
    np.testing.assert_allclose(np.diff(times), 0.25, atol=1.1e-3)
    assert len(issued) == 4
    for t, req in issued:
        assert req.connected_to == ""
        assert req.t2 - t == pytest.approx(0.25, abs=1e-3) and req.t2 >= t + 0.25 - 1e-12
        assert round(req.t2 / TICK) * TICK == pytest.approx(req.t2, abs=1e-12)


def test_a_finished_trajectory_counts_as_standing():
    sched = RequestScheduler()
    tail = arm_bump_trajectory("a", 0.0, duration=1.0, next_connection_time=0.5)
    issued = _run(sched, tail, 0.6, 1.3)
    assert [round(t, 3) for t, _ in issued] == [1.0, 1.25]
    assert all(r.connected_to == "" for _, r in issued)


def test_no_requests_while_disabled_and_a_missed_t1_is_issued_late_before_t2():
    sched = RequestScheduler()
    tail = arm_bump_trajectory("a", 0.0, duration=2.0, next_connection_time=1.0)
    assert _run(sched, tail, 0.7, 0.8, enabled=False) == []
    issued = _run(sched, tail, 0.8, 1.2)
    assert len(issued) == 1 and issued[0][0] == pytest.approx(0.8)


def test_walking_phase():
    traj = arm_bump_trajectory("a", 1.0, duration=1.0, next_connection_time=1.5)
    assert walking_phase(0.5, None, True, True) is Phase.STANDING
    assert walking_phase(1.2, traj, False, True) is Phase.WALKING
    assert walking_phase(1.6, traj, False, True) is Phase.STOPPING
    assert walking_phase(1.6, traj, True, True) is Phase.WALKING
    assert walking_phase(2.0, traj, False, True) is Phase.STANDING
    assert walking_phase(1.2, traj, False, False) is Phase.SAFE_STOP
