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
    sched = RequestScheduler(ScheduleParams(generation_budget=0.25, regeneration_period=0.0))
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


def test_regeneration_asks_inside_the_step_on_samples_and_never_overlaps_the_step_request():
    p = ScheduleParams(generation_budget=0.25, regeneration_period=0.2, regeneration_budget=0.25)
    sched = RequestScheduler(p)
    tail = arm_bump_trajectory("a", 1.0, duration=2.0, next_connection_time=2.0, dt=0.02)
    issued = []
    for k in range(1000):
        now = round(1.0 + k * TICK, 9)
        for r in sched.open_requests():       # as the manager expires them
            if r.t2 <= now:
                r.state = r.state.EXPIRED
        req = sched.due(now, tail)
        if req is not None:
            issued.append((now, req))
    inside = [(t, r) for t, r in issued if abs(r.t2 - 2.0) > 1e-9]
    step = [(t, r) for t, r in issued if abs(r.t2 - 2.0) <= 1e-9]
    # Issued every 0.2 s from the start while no other is open (nothing answers here, so
    # each waits until its t2 passes), on the tail's samples at least a budget ahead, and
    # only for t2 before the step's own request goes out.
    assert [round(t, 3) for t, _ in inside] == [1.0, 1.26]
    for t, r in inside:
        assert r.connected_to == "a"
        assert r.t2 >= t + 0.25 - 1e-9 and r.t2 <= 2.0 - 0.25 + 1e-9
        assert abs(round((r.t2 - 1.0) / 0.02) * 0.02 - (r.t2 - 1.0)) < 1e-9
    assert len(step) == 1 and step[0][0] == pytest.approx(1.75)
    # Answered at once (marked accepted), they come every period.
    out = _answered_at_once(RequestScheduler(p), tail)
    assert [round(t, 3) for t, _ in out] == [1.0, 1.2, 1.4, 1.75]


def _answered_at_once(sched, tail, start=1.0, ticks=1000):
    """[(issue time, request)] over ``ticks`` servo ticks from ``start``, each request
    marked accepted as soon as it is issued."""
    out = []
    for k in range(ticks):
        now = round(start + k * TICK, 9)
        req = sched.due(now, tail)
        if req is not None:
            out.append((now, req))
            req.state = req.state.ACCEPTED
    return out


def test_regeneration_off_is_once_per_step():
    sched = RequestScheduler(ScheduleParams(regeneration_period=0.0))
    tail = arm_bump_trajectory("a", 1.0, duration=2.0, next_connection_time=2.0, dt=0.02)
    assert [r.t2 for _, r in _run(sched, tail, 1.0, 2.0)] == [pytest.approx(2.0)]


def test_a_stop_is_not_regenerated():
    """A stop's next connection is its end: asking inside it would chain stop after stop."""
    sched = RequestScheduler(ScheduleParams(regeneration_period=0.2))
    stop = arm_bump_trajectory("s", 1.0, duration=1.5, next_connection_time=2.5, dt=0.02)
    issued = _run(sched, stop, 1.0, 2.5)
    assert [round(r.t2, 6) for _, r in issued] == [2.5]


def test_a_shorter_regeneration_budget_asks_later_into_the_step():
    """regeneration_budget 0.15 s: re-plans connect 0.15 s ahead, so they go on until
    0.4 s before the step's t2 (0.25 s: until 0.5 s before), still never overlapping the
    step's own request."""
    p = ScheduleParams(generation_budget=0.25, regeneration_period=0.2, regeneration_budget=0.15)
    tail = arm_bump_trajectory("a", 1.0, duration=2.0, next_connection_time=2.0, dt=0.01)
    out = _answered_at_once(RequestScheduler(p), tail)
    assert [round(t, 3) for t, _ in out] == [1.0, 1.2, 1.4, 1.6, 1.75]
    for t, r in out[:-1]:
        assert r.t2 >= t + 0.15 - 1e-9 and r.t2 <= 2.0 - 0.25 + 1e-9
    assert out[-1][1].t2 == pytest.approx(2.0)


def test_a_regeneration_budget_longer_than_the_generation_budget_is_refused():
    from trajectory_manager.errors import InvalidParameter

    with pytest.raises(InvalidParameter):
        ScheduleParams(generation_budget=0.25, regeneration_budget=0.3).validate()


# --------------------------------------------------------------- regeneration on command


def _with_commands(sched, tail, commands, start=1.0, ticks=1000, answer=True):
    """Like ``_answered_at_once`` (answer=False: requests stay open), with ``commands`` =
    {tick: (kind, values)} given to the scheduler before that tick's ``due``; returns
    [(issue time, request)] and the changes it reported [(time, bool)]."""
    out, changed = [], []
    for k in range(ticks):
        now = round(start + k * TICK, 9)
        if k in commands:
            changed.append((now, sched.command(*commands[k])))
        req = sched.due(now, tail)
        if req is not None:
            out.append((now, req))
            if answer:
                req.state = req.state.ACCEPTED
    return out, changed


def _on_command(period=0.2, **kw):
    return ScheduleParams(generation_budget=0.25, regeneration_period=period,
                          regeneration_budget=0.15, regenerate_on_command=True, **kw)


def _step_tail():
    return arm_bump_trajectory("a", 1.0, duration=2.0, next_connection_time=2.0, dt=0.001)


def test_a_changed_command_asks_inside_the_step_at_once():
    """Periodic re-plans at 1.0, 1.2, ...; a /cmd_vel change at 1.07 s is asked for at
    1.07 s (not at 1.2 s) with t2 0.15 s ahead, and the period restarts from it."""
    out, changed = _with_commands(RequestScheduler(_on_command()), _step_tail(),
                                  {70: ("twist", (0.2, 0.0, 0.1))})
    assert changed == [(pytest.approx(1.07), True)]
    assert [round(t, 3) for t, _ in out] == [1.0, 1.07, 1.27, 1.47, 1.75]
    assert out[1][1].t2 == pytest.approx(1.07 + 0.15)


def test_with_no_period_only_command_changes_ask_inside_the_step():
    """regeneration_period 0 (the paper's once per step) with regenerate_on_command: the
    step's own request, plus one re-plan per command change."""
    cmds = {300: ("twist", (0.1, 0.0, 0.0)), 500: ("step_cycle", 0.9)}
    out, _ = _with_commands(RequestScheduler(_on_command(period=0.0)), _step_tail(), cmds)
    assert [round(t, 3) for t, _ in out] == [1.3, 1.5, 1.75]
    assert [r.t2 for _, r in out][-1] == pytest.approx(2.0)


def test_a_re_sent_or_slightly_moved_command_is_no_change():
    """A teleop re-sending its stick position (and drifting less than command_change_min)
    asks for nothing; drift that adds up past it does, once."""
    sched = RequestScheduler(_on_command(period=0.0, command_change_min=0.01))
    cmds = {k: ("twist", (vx, 0.0, 0.0))
            for k, vx in zip((100, 200, 300, 400), (0.1, 0.1, 0.104, 0.108))}
    out, changed = _with_commands(sched, _step_tail(), cmds)
    # 0.1 (change from 0), 0.1 (re-sent), 0.104, 0.108 (< 0.01 from 0.1), then nothing more.
    assert [c for _, c in changed] == [True, False, False, False]
    cmds[500] = ("twist", (0.112, 0.0, 0.0))
    out, changed = _with_commands(RequestScheduler(sched.params), _step_tail(), cmds)
    assert [c for _, c in changed] == [True, False, False, False, True]
    assert [round(t, 3) for t, _ in out] == [1.1, 1.5, 1.75]


def test_a_change_too_late_in_the_step_waits_for_the_steps_own_request():
    """After the last t2 a re-plan may take (next connection - budget), the step's own
    request carries the change, and nothing is asked twice for it."""
    out, _ = _with_commands(RequestScheduler(_on_command(period=0.0)), _step_tail(),
                            {650: ("twist", (0.2, 0.0, 0.0))}, ticks=1400)
    assert [round(t, 3) for t, _ in out] == [1.75]
    assert out[0][1].t2 == pytest.approx(2.0)


def test_a_change_while_a_request_is_open_is_asked_for_after_its_answer():
    sched = RequestScheduler(_on_command(period=0.0))
    tail = _step_tail()
    first = None
    for k in range(400):
        now = round(1.0 + k * TICK, 9)
        if k in (100, 150):
            sched.command("twist", (0.1 * k / 100, 0.0, 0.0))
        if k == 230:
            first.state = first.state.ACCEPTED      # its answer comes
        req = sched.due(now, tail)
        if req is not None:
            assert first is None or k == 230, k
            first = first or req
            last = (now, req)
    assert round(first.issued_at, 3) == 1.1 and round(last[0], 3) == 1.23


def test_a_command_that_keeps_changing_asks_at_most_every_interval():
    cmds = {k: ("twist", (0.02 * (k // 10), 0.0, 0.0)) for k in range(100, 400, 10)}
    out, changed = _with_commands(
        RequestScheduler(_on_command(period=0.0, command_request_interval=0.05)),
        _step_tail(), cmds, ticks=500)
    assert all(c for _, c in changed)
    times = [round(t, 3) for t, _ in out]
    assert times[0] == 1.1 and np.all(np.diff(times) >= 0.05 - 1e-9)
    assert len(times) == 7   # 1.1, 1.15, ..., 1.4 (the last change, at 1.39, asked at 1.4)


def test_a_changed_command_while_standing_asks_without_waiting_for_the_period():
    sched = RequestScheduler(_on_command(standing_request_period=0.25))
    out, _ = _with_commands(sched, None, {100: ("twist", (0.1, 0.0, 0.0))}, start=0.0005,
                            ticks=600)
    assert [round(t, 4) for t, _ in out] == [0.0005, 0.1005, 0.3505]
    assert out[1][1].t2 >= 0.1005 + 0.25 - 1e-12


def test_commands_change_nothing_unless_asked_to_and_bad_values_are_ignored():
    p = ScheduleParams(generation_budget=0.25, regeneration_period=0.0,
                       regenerate_on_command=False)
    out, changed = _with_commands(RequestScheduler(p), _step_tail(),
                                  {70: ("twist", (0.2, 0.0, 0.1))})
    assert changed == [(pytest.approx(1.07), True)] and [round(t, 3) for t, _ in out] == [1.75]
    sched = RequestScheduler(_on_command(period=0.0))
    assert sched.command("twist", (float("nan"), 0.0, 0.0)) is False
    assert sched.command("step_cycle", float("inf")) is False
    with pytest.raises(ValueError):
        sched.command("torso", (0.0, 0.0, 0.0))
    from trajectory_manager.errors import InvalidParameter
    with pytest.raises(InvalidParameter):
        ScheduleParams(regenerate_on_command="yes").validate()
    with pytest.raises(InvalidParameter):
        ScheduleParams(command_request_interval=-0.1).validate()


def test_a_change_while_a_standing_request_is_open_waits_for_its_answer():
    """Standing, a change 5 ms after a periodic request does not race it with a second one:
    it asks as soon as that one is answered (here: nothing to do, the old command)."""
    sched = RequestScheduler(_on_command(standing_request_period=0.25))
    issued = []
    for k in range(200):
        now = round(0.0005 + k * TICK, 9)
        if k == 105:
            sched.command("twist", (0.1, 0.0, 0.0))
        if k == 140:
            issued[-1][1].state = issued[-1][1].state.NO_MOTION
        req = sched.due(now, None)
        if req is not None:
            issued.append((now, req))
    assert [round(t, 4) for t, _ in issued] == [0.0005, 0.1405]
