"""The manager: splice at t2, continuity, every rejection reason, phases, watchdog safe stop."""

import numpy as np
import pytest
from h7_description import JOINT_NAMES, reset_pose_array

from trajectory_manager import (
    ManagerParams, MalformedTrajectory, Phase, Reason, ScheduleParams, TrajectoryManager,
    WatchdogParams,
    make_trajectory, parse_info)
from trajectory_manager.synthetic import arm_bump, arm_bump_arrays, arm_bump_trajectory

J = JOINT_NAMES.index("r_shoulder_pitch")
TICK = 0.001


class Sim:
    """Steps a manager at 1 kHz, feeding joint-state feedback unless told not to."""

    def __init__(self, mgr=None):
        self.mgr = mgr or TrajectoryManager()
        self.now = 0.0
        self.requests = []
        self.feedback = True

    def run_until(self, t_end):
        while self.now < t_end - 1e-9:
            if self.feedback:
                self.mgr.feedback(self.now, self.now)
            for req in self.mgr.update(self.now, self.now):
                self.requests.append((self.now, req))
            self.now = round(self.now + TICK, 9)
        return self


def _first_request(sim):
    sim.run_until(0.01)
    (t1, req), = sim.requests
    return req


def test_standing_start_holds_reset_pose_and_requests_now_plus_budget():
    sim = Sim()
    req = _first_request(sim)
    assert req.t2 == pytest.approx(0.25) and req.connected_to == ""
    ref = sim.mgr.reference_chunk(0.0, 20)
    np.testing.assert_allclose(ref.positions, np.tile(reset_pose_array(), (20, 1)))
    assert not ref.velocities.any()
    assert sim.mgr.phase is Phase.STANDING


def test_no_request_while_no_generator_is_present_so_none_goes_missing():
    mgr = TrajectoryManager()
    for k in range(600):                          # 0.6 s without a generator
        t = k * TICK
        mgr.feedback(t, t)
        assert mgr.update(t, t, generator_present=False) == []
    assert not [e for e in mgr.drain_events() if e.kind == "missing"]
    (req,) = mgr.update(0.6, 0.6, generator_present=True)   # then at once
    assert req.t2 == pytest.approx(0.85) and req.connected_to == ""


def test_accepted_trajectory_takes_over_exactly_at_t2():
    sim = Sim()
    req = _first_request(sim)
    traj = arm_bump_trajectory("g1", req.t2, duration=1.0, next_connection_time=req.t2 + 0.5)
    d = sim.mgr.offer(traj, arrival_time=0.1)
    assert d.accepted and d.reason is Reason.ACCEPTED
    assert d.jump.position == pytest.approx(0.0, abs=1e-12)
    chunk = sim.mgr.reference_chunk(0.24, 40)
    p_exp, v_exp = arm_bump(chunk.times, req.t2, 0.6, 0.3)
    before = chunk.times < req.t2 - 1e-9
    np.testing.assert_allclose(chunk.positions[before], np.tile(reset_pose_array(),
                                                                (before.sum(), 1)))
    np.testing.assert_allclose(chunk.positions, p_exp, atol=1e-7)
    np.testing.assert_allclose(chunk.velocities, v_exp, atol=1e-4)
    assert chunk.positions[-1, J] > reset_pose_array()[J] + 1e-3  # it really moves


def _walking(sim):
    """Accept g1 from standing; run to just before g1's next request is due."""
    req = _first_request(sim)
    g1 = arm_bump_trajectory("g1", req.t2, duration=2.0, motion_duration=1.5,
                             next_connection_time=1.25)
    assert sim.mgr.offer(g1, 0.1).accepted
    sim.run_until(1.0)
    return g1


def _continuation(trajectory_id, t2, connected_to="g1", offset=0.0, duration=1.0, nct=None):
    """A trajectory from t2 sampled from g1's motion (so it connects), optionally offset."""
    tfs, pos, vel = arm_bump_arrays(t2, duration, 0.25, 1.5)
    pos = pos.copy()
    pos[:, J] += offset
    return make_trajectory(trajectory_id, t2, tfs, pos, vel,
                           t2 + 0.5 * duration if nct is None else nct, t2 + duration,
                           connected_to)


def test_walking_request_at_t2_minus_budget_names_the_executing_trajectory():
    sim = Sim()
    _walking(sim)
    sim.run_until(1.1)
    t1, req = sim.requests[-1]
    assert t1 == pytest.approx(1.0) and req.t2 == pytest.approx(1.25)
    assert req.connected_to == "g1"
    assert len([r for _, r in sim.requests if abs(r.t2 - 1.25) < 1e-9]) == 1


def test_splice_old_before_t2_new_from_t2_and_jump_reported():
    sim = Sim()
    _walking(sim)
    sim.run_until(1.1)
    g2 = _continuation("g2", 1.25, offset=5e-4)  # below the 1e-3 rad limit: accepted
    d = sim.mgr.offer(g2, 1.1)
    assert d.accepted
    assert d.jump.position == pytest.approx(5e-4, rel=1e-6)
    assert d.jump.position_joint == "r_shoulder_pitch"
    assert d.jump.velocity == pytest.approx(0.0, abs=1e-9)
    chunk = sim.mgr.reference_chunk(1.24, 20)
    p_exp, _ = arm_bump(chunk.times, 0.25, 1.5, 0.3)
    err = chunk.positions[:, J] - p_exp[:, J]
    old = chunk.times < 1.25 - 1e-9
    assert np.abs(err[old]).max() < 1e-7
    np.testing.assert_allclose(err[~old], 5e-4, atol=1e-7)


@pytest.mark.parametrize("make, arrival, reason", [
    (lambda: _continuation("g2", 1.25), 1.25, Reason.LATE),
    (lambda: _continuation("g2", 1.25), 1.3, Reason.LATE),
    (lambda: _continuation("g2", 1.26), 1.1, Reason.NOT_REQUESTED),
    (lambda: _continuation("g2", 1.25, connected_to="g0"), 1.1, Reason.WRONG_CONNECTION),
    (lambda: _continuation("g2", 1.25, connected_to=""), 1.1, Reason.WRONG_CONNECTION),
    (lambda: _continuation("g2", 1.25, offset=2e-3), 1.1, Reason.DISCONTINUOUS),
])
def test_rejections_keep_the_executing_trajectory(make, arrival, reason):
    sim = Sim()
    g1 = _walking(sim)
    sim.run_until(1.1)
    d = sim.mgr.offer(make(), arrival)
    assert not d.accepted and d.reason is reason
    assert np.isfinite(d.jump.position)  # measured whatever the verdict
    assert [t.trajectory_id for t in sim.mgr.trajectories] == ["g1"]
    events = sim.mgr.drain_events()
    assert any(e.kind == "rejected" and e.values["reason"] == reason.value for e in events)
    # The robot runs g1 to its end and stops there: 'stopping' after its connection time.
    sim.run_until(1.3)
    assert sim.mgr.phase is Phase.STOPPING
    sim.run_until(g1.end_time + 0.01)
    assert sim.mgr.phase is Phase.STANDING
    ref = sim.mgr.reference_chunk(g1.end_time + 0.5, 1)
    np.testing.assert_allclose(ref.positions[0], g1.positions[-1])


def test_discontinuous_velocity_is_rejected_with_the_measured_jump():
    sim = Sim()
    _walking(sim)
    sim.run_until(1.1)
    tfs, pos, vel = arm_bump_arrays(1.25, 1.0, 0.25, 1.5)
    vel = vel.copy()
    vel[0, 5] = 0.2
    g2 = make_trajectory("g2", 1.25, tfs, pos, vel, 1.75, 2.25, "g1")
    d = sim.mgr.offer(g2, 1.1)
    assert d.reason is Reason.DISCONTINUOUS
    assert d.jump.velocity == pytest.approx(0.2) and d.jump.velocity_joint == JOINT_NAMES[5]


def test_second_answer_for_the_same_t2_is_stale():
    sim = Sim()
    _walking(sim)
    sim.run_until(1.1)
    assert sim.mgr.offer(_continuation("g2", 1.25), 1.1).accepted
    d = sim.mgr.offer(_continuation("g2b", 1.25), 1.12)
    assert d.reason is Reason.STALE


def test_refused_and_malformed_answers_are_reported_and_close_the_request():
    sim = Sim()
    _walking(sim)
    sim.run_until(1.1)
    info = parse_info(2, {"start_time": "1.25", "reason": "joint_range", "check": "l_knee",
                          "time": "2.1", "amount": "0.03"})
    d = sim.mgr.offer_answer(info, 1.1)
    assert d.reason is Reason.REFUSED_BY_GENERATOR and "joint_range" in d.detail
    # a trajectory for the refused request is now stale
    assert sim.mgr.offer(_continuation("g2", 1.25), 1.15).reason is Reason.STALE
    d = sim.mgr.offer_malformed(MalformedTrajectory("non_finite", "positions"), 1.25, 1.2)
    assert d.reason is Reason.MALFORMED and "non_finite" in d.detail


def test_warn_answer_is_not_a_rejection():
    sim = Sim()
    req = _first_request(sim)
    assert sim.mgr.offer_answer(parse_info(1, {"start_time": f"{req.t2}",
                                               "reason": "no_motion_commanded"}), 0.05) is None
    assert sim.mgr.decisions == []
    sim.run_until(0.3)
    assert not any(e.kind == "missing" for e in sim.mgr.drain_events())


def test_unanswered_request_is_reported_missing_after_t2():
    sim = Sim()
    sim.run_until(0.26)
    missing = [e for e in sim.mgr.drain_events() if e.kind == "missing"]
    assert len(missing) == 1 and missing[0].values["start_time"] == "0.250000"


def test_accepting_cancels_the_other_open_standing_requests():
    params = ManagerParams(schedule=ScheduleParams(generation_budget=0.4))
    sim = Sim(TrajectoryManager(params))
    sim.run_until(0.3)
    assert [r.t2 for _, r in sim.requests] == pytest.approx([0.4, 0.65])
    assert sim.mgr.offer(arm_bump_trajectory("g1", 0.65), 0.3).accepted
    assert any(e.kind == "cancelled" and e.values["start_time"] == "0.400000"
               for e in sim.mgr.drain_events())
    assert sim.mgr.offer(arm_bump_trajectory("g0", 0.4), 0.31).reason is Reason.STALE


def test_phases_through_a_walk_and_its_stop():
    sim = Sim()
    req = _first_request(sim)
    g1 = arm_bump_trajectory("g1", req.t2, duration=2.0, next_connection_time=1.25)
    sim.mgr.offer(g1, 0.1)
    phases = []
    for t in (0.2, 0.3, 1.2, 1.3, 2.2, 2.3):
        sim.run_until(t)
        phases.append(sim.mgr.phase)
    assert phases == [Phase.STANDING, Phase.WALKING, Phase.WALKING, Phase.STOPPING,
                      Phase.STOPPING, Phase.STANDING]
    # standing again after g1's end: requests resume with an empty connection
    t1, req = sim.requests[-1]
    assert t1 == pytest.approx(g1.end_time) and req.connected_to == ""


def test_watchdog_safe_stop_keeps_executing_and_resumes_on_feedback():
    sim = Sim(TrajectoryManager(ManagerParams(watchdog=WatchdogParams(feedback_timeout=0.1))))
    req = _first_request(sim)
    g1 = arm_bump_trajectory("g1", req.t2, duration=2.0, motion_duration=1.5,
                             next_connection_time=1.5)
    assert sim.mgr.offer(g1, 0.1).accepted
    sim.run_until(1.0)
    sim.feedback = False
    sim.run_until(1.11)
    assert sim.mgr.phase is Phase.SAFE_STOP
    n_before = len(sim.requests)
    sim.run_until(1.45)                      # t1 = 1.25 passes without a request
    assert len(sim.requests) == n_before
    d = sim.mgr.offer(_continuation("g2", 1.5), 1.3)
    assert d.reason is Reason.NOT_REQUESTED
    chunk = sim.mgr.reference_chunk(1.45, 10)  # references still follow g1
    p_exp, _ = arm_bump(chunk.times, 0.25, 1.5, 0.3)
    np.testing.assert_allclose(chunk.positions, p_exp, atol=1e-7)
    sim.feedback = True
    sim.run_until(1.46)
    assert sim.mgr.phase is Phase.WALKING
    t1, req = sim.requests[-1]               # the delayed request for 1.5 goes out now
    assert t1 == pytest.approx(1.45) and req.t2 == pytest.approx(1.5)
    watchdog = [e.level for e in sim.mgr.drain_events() if e.kind == "watchdog"]
    assert watchdog[-2:] == ["ERROR", "OK"]


def test_answer_during_safe_stop_is_dropped():
    sim = Sim()
    _walking(sim)
    sim.run_until(1.05)                       # request for 1.25 issued at 1.0
    sim.feedback = False
    sim.run_until(1.2)
    d = sim.mgr.offer(_continuation("g2", 1.25), 1.2)
    assert d.reason is Reason.SAFE_STOP


def test_desired_zmp_attached_and_interpolated():
    sim = Sim()
    req = _first_request(sim)
    g1 = arm_bump_trajectory("g1", req.t2)
    sim.mgr.offer(g1, 0.1)
    times = req.t2 + np.array([0.0, 1.0])
    assert sim.mgr.attach_zmp(req.t2, times, np.array([[0.0, 0.1], [0.2, -0.1]]))
    z = sim.mgr.zmp_at(np.array([0.1, req.t2 + 0.5]))
    assert np.isnan(z[0]).all()
    np.testing.assert_allclose(z[1], [0.1, 0.0], atol=1e-12)


def test_a_refused_or_rejected_update_inside_a_step_leaves_the_executing_trajectory_alone():
    """Regeneration inside a step (regeneration_period): a refused answer and a discontinuous
    one change no reference; an accepted one takes over at its t2, and the step's own request
    still goes out, continuing it."""
    sim = Sim(TrajectoryManager(ManagerParams(schedule=ScheduleParams(
        regeneration_period=0.2))))
    req = _first_request(sim)
    g1 = arm_bump_trajectory("g1", req.t2, duration=2.0, motion_duration=1.5,
                             next_connection_time=1.25)
    assert sim.mgr.offer(g1, 0.1).accepted
    window = (0.3, 1.6)
    before = sim.mgr.reference_chunk(window[0], int(round((window[1] - window[0]) / TICK)))

    def next_inside():
        n = len(sim.requests)
        while len(sim.requests) == n:
            sim.run_until(sim.now + TICK)
        t_issue, r = sim.requests[-1]
        assert r.connected_to == "g1" and r.t2 < 1.25 - 0.25 + 1e-9
        assert r.t2 >= t_issue + ScheduleParams.regeneration_budget - 1e-9
        return r

    r1 = next_inside()
    d = sim.mgr.offer_answer(parse_info(2, {"start_time": f"{r1.t2}", "reason":
                                            "validation_failed", "check": "joint_range"}),
                             sim.now)
    assert d.reason is Reason.REFUSED_BY_GENERATOR
    r2 = next_inside()
    assert r2.t2 > r1.t2
    d = sim.mgr.offer(_continuation("bad", r2.t2, offset=0.05, nct=1.25), sim.now)
    assert d.reason is Reason.DISCONTINUOUS
    after = sim.mgr.reference_chunk(window[0], before.times.size)
    np.testing.assert_array_equal(after.positions, before.positions)
    np.testing.assert_array_equal(after.velocities, before.velocities)
    r3 = next_inside()
    good = _continuation("g2", r3.t2, nct=1.25, duration=1.5)
    assert sim.mgr.offer(good, sim.now).accepted
    assert sim.mgr.executing_id_at(r3.t2) == "g2" and sim.mgr.executing_id_at(r3.t2 - TICK) == "g1"
    sim.run_until(1.1)
    step = [r for _, r in sim.requests if abs(r.t2 - 1.25) < 1e-9]
    assert len(step) == 1 and step[0].connected_to == "g2"
