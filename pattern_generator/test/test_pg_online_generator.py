"""OnlineGenerator, the generator node's logic without ROS: a generation request becomes a plan
request, the planner's answer a validated trajectory that continues the one it was asked for,
and every failure a refusal with its reason (no DDS, no rclpy)."""

import math

import pytest
from walking_common.parameters import build

from pattern_generator.online import parameter_groups
from pattern_generator.online_generator import (ERROR, OK, STANDING, WALKING, WARN, Answer,
                                                OnlineGenerator, PlanAsk, Publish, Statuses)

T2 = 1.0
CYCLE = 1.0       # [s], so that the landings are t2 + 0.9, + 1.9, + 2.9 (double support 0.2)


def _online(**overrides):
    warnings = []
    values = {k: v for k, v in overrides.items()}
    gen = OnlineGenerator(build(parameter_groups(), values),
                          lambda message, key: warnings.append((key, message)))
    return gen, warnings


def _landings(ask, t2, dx=0.1):
    """A three-step plan forward from the soles of ``ask``: the next swing foot ``dx`` ahead,
    the other ``2 dx``, then the first alongside it (the stop)."""
    (s1, x1, y1, _), (s2, x2, y2, _) = ask.poses[:2]
    frame = {"l": "l_sole", "r": "r_sole"}
    return [(frame[s1], x1 + dx, y1, 0.0, t2 + 0.9 * CYCLE),
            (frame[s2], x2 + 2 * dx, y2, 0.0, t2 + 1.9 * CYCLE),
            (frame[s1], x1 + 2 * dx, y1, 0.0, t2 + 2.9 * CYCLE)]


def _only(outputs, kind):
    found = [o for o in outputs if isinstance(o, kind)]
    assert len(found) == 1, outputs
    return found[0]


def test_a_standing_request_asks_the_planner_from_the_standing_soles():
    gen, _ = _online()
    (ask,) = gen.request(T2, "", now=0.5, wall=10.0, planner_present=True)
    assert isinstance(ask, PlanAsk) and ask.frame == STANDING
    assert ask.key == round(T2 * 1e9) and len(ask.poses) == 2
    sides = {p[0] for p in ask.poses}
    assert sides == {"l", "r"}
    left = next(p for p in ask.poses if p[0] == "l")
    right = next(p for p in ask.poses if p[0] == "r")
    assert left[2] - right[2] == pytest.approx(0.2, abs=0.05)    # hip width apart, in y
    assert gen.pending[ask.key].standing


def test_the_footprints_give_a_validated_trajectory_that_later_requests_continue():
    gen, _ = _online()
    (ask,) = gen.request(T2, "", now=0.5, wall=10.0, planner_present=True)
    out = gen.footprints(ask.key, _landings(ask, T2), clock=lambda: 0.5, wall_start=10.1)
    status = _only(out, Statuses).statuses[0]
    assert status[0] == OK and status[2] == ""
    pub = _only(out, Publish)
    traj, values = pub.traj, pub.values
    assert values["validation"] == "ok" and float(values["zmp_error_mean_mm"]) < 1.0
    assert traj.start_time == pytest.approx(T2) and len(traj.steps) == 3
    assert values["connected_to"] == "" and values["measured_soles"] == "none"
    # The first landing is where the plan put it.
    first = traj.steps[0].footprint
    assert (first.side, first.x) == (ask.poses[0][0], pytest.approx(ask.poses[0][1] + 0.1))
    assert not gen.pending
    # The manager accepts it; the next request continues it at its next connection time.
    gen.manager_accepted(traj.trajectory_id)
    t3 = traj.next_connection_time
    (ask2,) = gen.request(t3, traj.trajectory_id, now=t3 - 0.25, wall=11.0,
                          planner_present=True)
    assert ask2.frame == WALKING and ask2.key == round(t3 * 1e9)
    assert len(ask2.poses) == 3      # the two soles and the executing plan's next landing
    out2 = gen.footprints(ask2.key, _landings(ask2, t3), clock=lambda: t3 - 0.25,
                          wall_start=11.1)
    nxt = _only(out2, Publish).traj
    assert nxt.connected_to == traj.trajectory_id and nxt.start_time == pytest.approx(t3)
    assert nxt.trajectory_id != traj.trajectory_id


@pytest.mark.parametrize("case,reason,level", [
    ("unknown", "unknown_trajectory", ERROR),
    ("no_planner_walking", "no_planner", ERROR),
    ("no_planner_standing", "no_planner", WARN),
    ("future", "future_request", ERROR),
])
def test_requests_that_cannot_be_planned_are_answered_at_once(case, reason, level):
    gen, warnings = _online()
    if case == "unknown":
        out = gen.request(T2, "000042", now=0.5, wall=0.0, planner_present=True)
    elif case == "no_planner_walking":
        (ask,) = gen.request(T2, "", now=0.5, wall=0.0, planner_present=True)
        traj = _only(gen.footprints(ask.key, _landings(ask, T2), lambda: 0.5, 0.0),
                     Publish).traj
        t3 = traj.next_connection_time
        out = gen.request(t3, traj.trajectory_id, now=t3 - 0.25, wall=0.0,
                          planner_present=False)
    elif case == "no_planner_standing":
        out = gen.request(T2, "", now=0.5, wall=0.0, planner_present=False)
    else:
        out = gen.request(T2 + 100.0, "", now=0.5, wall=0.0, planner_present=True)
    answer = _only(out, Answer)
    assert answer.values["reason"] == reason and answer.level == level
    assert not gen.pending
    assert (level == ERROR) == any(key == reason for key, _ in warnings)


def test_a_plan_the_planner_cannot_have_made_is_refused_and_the_request_forgotten():
    gen, _ = _online()
    (ask,) = gen.request(T2, "", now=0.5, wall=0.0, planner_present=True)
    bad = _landings(ask, T2)
    bad[0] = ("base_link",) + bad[0][1:]
    answer = _only(gen.footprints(ask.key, bad, lambda: 0.5, 0.0), Answer)
    assert answer.level == ERROR and answer.values["reason"] == "generation_failed"
    assert "base_link" in answer.values["detail"]
    # The same key again is an answer to a request that is gone: nothing.
    assert gen.footprints(ask.key, _landings(ask, T2), lambda: 0.5, 0.0) == []
    # A plan with step cycles outside the settings' range.
    (ask,) = gen.request(T2, "", now=0.5, wall=0.0, planner_present=True)
    slow = [(f, x, y, yaw, T2 + 5.0 * (k + 1)) for k, (f, x, y, yaw, _) in
            enumerate(_landings(ask, T2))]
    answer = _only(gen.footprints(ask.key, slow, lambda: 0.5, 0.0), Answer)
    assert answer.values["reason"] == "generation_failed"
    assert "outside" in answer.values["detail"]


def test_an_empty_plan_from_standing_is_no_motion_not_a_refusal():
    gen, _ = _online()
    (ask,) = gen.request(T2, "", now=0.5, wall=0.0, planner_present=True)
    answer = _only(gen.footprints(ask.key, [], lambda: 0.5, 0.0), Answer)
    assert answer.level == WARN and answer.values["reason"] == "no_motion_commanded"


def test_an_invalid_trajectory_is_refused_with_the_failed_check():
    gen, _ = _online(debug_force_invalid=True)
    (ask,) = gen.request(T2, "", now=0.5, wall=0.0, planner_present=True)
    out = gen.footprints(ask.key, _landings(ask, T2), lambda: 0.5, 0.0)
    assert _only(out, Statuses).statuses[0][0] == ERROR
    answer = _only(out, Answer)
    assert answer.values["reason"] == "validation_failed"
    assert answer.values["check"] == "forced_by_test"
    assert not any(isinstance(o, Publish) for o in out) and not gen.trajectories


def test_unanswered_plan_requests_are_sent_again_then_given_up():
    gen, warnings = _online()
    (ask,) = gen.request(T2, "", now=0.5, wall=100.0, planner_present=True)
    st = gen.settings
    assert gen.tick(now=0.5, wall=100.0 + st.footprint_resend_wall / 2) == []
    again = gen.tick(now=0.5, wall=100.0 + st.footprint_resend_wall)
    assert again == [ask]
    # After footprint_timeout_wall: standing, so the answer is to stay standing (a warning).
    (answer,) = gen.tick(now=0.5, wall=100.0 + st.footprint_timeout_wall + 0.01)
    assert answer.level == WARN and answer.values["reason"] == "no_footprints"
    assert not gen.pending and any(k == "no_footprints_standing" for k, _ in warnings)
    # Simulated time reaching t2 also ends the wait.
    (ask,) = gen.request(T2, "", now=0.5, wall=200.0, planner_present=True)
    (answer,) = gen.tick(now=T2, wall=200.0)
    assert answer.values["reason"] == "no_footprints"


def test_operator_commands_are_checked_and_clamped():
    gen, warnings = _online()
    gen.set_posture((0.0, 10.0, float("nan")))
    assert list(gen.posture) == [0.0, 0.0, 0.0] and warnings
    gen.set_posture((0.0, 10.0, 0.0))
    assert gen.posture[1] == pytest.approx(gen.settings.max_torso_pitch)
    gen.set_arm_posture("no_such_preset")
    assert gen.arm_preset == "arms_down"
    gen.set_payload("r_hand_link", 2.0 * gen.settings.max_payload_mass, (0.0, 0.0, 0.0))
    assert gen.payload == ()
    gen.set_measured_soles(1.0, {"l": (0.0, 0.1, 0.0)})
    gen.set_measured_soles(1.0, {"l": (0.0, 0.1, 0.0), "r": (math.inf, -0.1, 0.0)})
    assert gen.measured_soles is None
    gen.set_executed(["wrong"], [0.0])
    assert gen.executed_q is None


def test_levels_are_the_diagnostic_status_bytes():
    from diagnostic_msgs.msg import DiagnosticStatus

    assert [bytes([x]) for x in (OK, WARN, ERROR)] == [
        DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR]


@pytest.mark.parametrize("n_landings", [1, 2])
def test_a_stop_answered_inside_a_step_waits_for_the_next_step(n_landings):
    """A plan asked inside the executing step (regeneration) that comes back as a stop, the
    stopping step alone or a closing step and the stopping step, is not generated: the step
    under way lands as planned and the stop comes with that step's own request."""
    gen, _ = _online()
    (ask,) = gen.request(T2, "", now=0.5, wall=10.0, planner_present=True)
    traj = _only(gen.footprints(ask.key, _landings(ask, T2), clock=lambda: 0.5,
                                wall_start=10.1), Publish).traj
    gen.manager_accepted(traj.trajectory_id)
    single = next(ph for ph in traj.timeline.phases if ph.kind == "single")
    t_in = round(T2 + (single.start + single.end) / 2.0, 3)   # mid single support
    (ask2,) = gen.request(t_in, traj.trajectory_id, now=t_in - 0.25, wall=11.0,
                          planner_present=True)
    assert gen.pending[ask2.key].landing_time is not None      # asked inside the step
    stop = _landings(ask2, t_in)[:n_landings]
    out = gen.footprints(ask2.key, stop, clock=lambda: t_in - 0.25, wall_start=11.1)
    answer = _only(out, Answer)
    assert answer.level == WARN and answer.values["reason"] == "stop_at_next_step"
    assert not any(isinstance(o, Publish) for o in out)
    # the same request answered with a walking plan (three landings) is generated
    (ask3,) = gen.request(t_in, traj.trajectory_id, now=t_in - 0.25, wall=12.0,
                          planner_present=True)
    out3 = gen.footprints(ask3.key, _landings(ask3, t_in), clock=lambda: t_in - 0.25,
                          wall_start=12.1)
    assert not any(isinstance(o, Answer) and o.values.get("reason") == "stop_at_next_step"
                   for o in out3)


def test_re_plans_inside_a_step_ask_the_planner_from_the_same_p():
    """Figure 3b's P of a plan asked inside a step is the step's P (here, from standing, its
    first landing), so the planner's first_landing_max_shift bounds the move over all of the
    step's re-plans, not each: re-plans every 0.2 s had moved one landing 15 cm, 4 cm at a
    time."""
    gen, _ = _online()
    (ask,) = gen.request(T2, "", now=0.5, wall=10.0, planner_present=True)
    traj = _only(gen.footprints(ask.key, _landings(ask, T2), clock=lambda: 0.5,
                                wall_start=10.1), Publish).traj
    gen.manager_accepted(traj.trajectory_id)
    origin = traj.steps[0].footprint
    single = next(ph for ph in traj.timeline.phases if ph.kind == "single")
    frame = {"l": "l_sole", "r": "r_sole"}
    current = traj
    for k, share in enumerate((0.25, 0.5)):
        t_in = round(T2 + single.start + share * (single.end - single.start), 3)
        (ask2,) = gen.request(t_in, current.trajectory_id, now=t_in - 0.25, wall=11.0 + k,
                              planner_present=True)
        side, px, py, pyaw = ask2.poses[2]
        assert side == origin.side
        assert (px, py, pyaw) == pytest.approx((origin.x, origin.y, origin.yaw), abs=1e-12)
        # The planner moves the landing 2 cm on from what it is told (and the next steps).
        landings = [(frame[side], px + 0.02 * (k + 1), py, 0.0, T2 + 0.9 * CYCLE)]
        other_side = "r" if side == "l" else "l"
        ox = current.steps[1].footprint
        landings += [(frame[other_side], ox.x + 0.1, ox.y, 0.0, T2 + 1.9 * CYCLE),
                     (frame[side], px + 0.2, py, 0.0, T2 + 2.9 * CYCLE)]
        out = gen.footprints(ask2.key, landings, clock=lambda: t_in - 0.25, wall_start=11.1 + k)
        current = _only(out, Publish).traj
        gen.manager_accepted(current.trajectory_id)
        assert current.steps[0].footprint.x == pytest.approx(origin.x + 0.02 * (k + 1))


def test_inside_a_step_p_is_the_one_of_that_steps_t2_request():
    """A walking plan at a step's t2 may move the step's landing by first_landing_max_shift
    from its P; the re-plans inside that step are asked from the same P, so the whole move
    stays within the bound, as per step."""
    gen, _ = _online()
    (ask,) = gen.request(T2, "", now=0.5, wall=10.0, planner_present=True)
    first = _only(gen.footprints(ask.key, _landings(ask, T2), clock=lambda: 0.5,
                                 wall_start=10.1), Publish).traj
    gen.manager_accepted(first.trajectory_id)
    t2 = first.next_connection_time
    (ask2,) = gen.request(t2, first.trajectory_id, now=t2 - 0.25, wall=11.0,
                          planner_present=True)
    p_side, px, py, pyaw = ask2.poses[2]
    frame = {"l": "l_sole", "r": "r_sole"}
    (s1, x1, y1, _), (s2, x2, y2, _) = ask2.poses[:2]
    moved = [(frame[p_side], px + 0.03, py, 0.0, t2 + 0.9 * CYCLE),
             (frame[s2], x2 + 0.2, y2, 0.0, t2 + 1.9 * CYCLE),
             (frame[p_side], px + 0.13, py, 0.0, t2 + 2.9 * CYCLE)]
    second = _only(gen.footprints(ask2.key, moved, clock=lambda: t2 - 0.25, wall_start=11.1),
                   Publish).traj
    gen.manager_accepted(second.trajectory_id)
    assert second.steps[0].footprint.x == pytest.approx(px + 0.03)
    single = next(ph for ph in second.timeline.phases if ph.kind == "single")
    t_in = round(t2 + (single.start + single.end) / 2.0, 3)
    (ask3,) = gen.request(t_in, second.trajectory_id, now=t_in - 0.25, wall=12.0,
                          planner_present=True)
    assert ask3.poses[2] == pytest.approx((p_side, px, py, pyaw))
