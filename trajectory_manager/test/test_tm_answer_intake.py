"""AnswerIntake, the manager node's answer handling without ROS: the two halves of an answer in
either order reach the manager once, the stream rewinds to an accepted one, and every other
answer is reported with its reason; the delivery report splits the request-to-answer time."""

import numpy as np
from h7_description import JOINT_NAMES
import pytest

from trajectory_manager import ChunkStreamer, Reason, StreamParams, TrajectoryManager
from trajectory_manager.answer_intake import AnswerIntake, delivery_values
from trajectory_manager.synthetic import arm_bump_arrays

TICK = 0.001


def _setup():
    mgr = TrajectoryManager()
    streamer = ChunkStreamer(StreamParams())
    warnings = []
    intake = AnswerIntake(mgr, streamer, grace=0.5, time_reset=1.0, warn=warnings.append)
    now = 0.0
    reqs = []
    while not reqs:
        mgr.feedback(now, now)
        reqs = mgr.update(now, now)
        now = round(now + TICK, 9)
    (req,) = reqs
    intake.requested(req.t2, wall=100.0)
    return mgr, streamer, intake, req, now, warnings


def _answer(t2, trajectory_id="000001", compute=0.05):
    tfs, pos, vel = arm_bump_arrays(t2, 1.0, t2, 0.6)
    data = (t2, list(JOINT_NAMES), tfs, pos, vel)
    values = {"trajectory_id": trajectory_id, "start_time": f"{t2:.9f}",
              "next_connection_time": f"{t2 + 0.5:.9f}", "end_time": f"{t2 + 1.0:.9f}",
              "validation": "ok", "connected_to": "", "compute_wall_s": f"{compute}",
              "request_received_wall": "100.01", "published_wall": "100.07"}
    return data, values


def _events(mgr, kind):
    return [e for e in mgr.drain_events() if e.kind == kind]


@pytest.mark.parametrize("info_first", [True, False])
def test_an_answer_in_either_order_is_accepted_once_with_its_delivery_report(info_first):
    mgr, streamer, intake, req, now, _ = _setup()
    data, values = _answer(req.t2)
    if info_first:
        assert intake.info(b"\x00", values, now, 100.08) is None       # waiting
        report = intake.trajectory(req.t2, data, now, 100.1)
    else:
        assert intake.trajectory(req.t2, data, now, 100.08) is None
        report = intake.info(b"\x00", values, now, 100.1)
    assert report["reason"] == "accepted" and report["trajectory_id"] == "000001"
    assert float(report["request_to_answer_wall_s"]) == pytest.approx(0.1)
    assert float(report["delivery_delay_wall_s"]) == pytest.approx(0.05)
    assert float(report["request_hop_wall_s"]) == pytest.approx(0.01)
    assert float(report["answer_hop_wall_s"]) == pytest.approx(0.03)
    assert [e.values["trajectory_id"] for e in _events(mgr, "accepted")] == ["000001"]
    assert mgr.reference_at(np.array([req.t2 + 0.3])).positions.shape == (1, 36)
    # The same answer again is ignored (its key is dropped), not offered twice.
    assert intake.info(b"\x00", values, now, 100.2) is None
    assert intake.trajectory(req.t2, data, now, 100.2) is None
    assert not _events(mgr, "accepted")


def test_an_answer_nobody_asked_for_is_rejected_as_not_requested():
    mgr, _, intake, req, now, warnings = _setup()
    data, values = _answer(req.t2 + 3.0)
    assert intake.trajectory(req.t2 + 3.0, data, now, 100.1) is None
    (ev,) = _events(mgr, "rejected")
    assert ev.values["reason"] == Reason.NOT_REQUESTED.value
    assert any("no request" in w for w in warnings)


def test_a_refusal_closes_the_request_and_a_bad_info_is_malformed():
    mgr, _, intake, req, now, warnings = _setup()
    refusal = {"start_time": f"{req.t2:.9f}", "reason": "validation_failed"}
    assert intake.info(b"\x02", refusal, now, 100.1) is None
    assert [d.reason for d in mgr.decisions] == [Reason.REFUSED_BY_GENERATOR]
    # its trajectory, should one follow, is ignored: the answer's key is dropped
    data, _ = _answer(req.t2)
    assert intake.trajectory(req.t2, data, now, 100.2) is None
    assert len(mgr.decisions) == 1
    mgr2, _, intake2, req2, now2, warnings2 = _setup()
    _, values = _answer(req2.t2)
    assert intake2.info(b"\x08", values, now2, 100.1) is None
    assert [d.reason for d in mgr2.decisions] == [Reason.MALFORMED]
    assert any("info_level" in w for w in warnings2)


def test_a_half_answer_alone_past_the_grace_is_late():
    mgr, _, intake, req, now, _ = _setup()
    data, _ = _answer(req.t2)
    intake.trajectory(req.t2, data, now, 100.1)
    intake.purge(req.t2 + 0.4)
    assert not [e for e in mgr.drain_events() if e.values.get("reason") == "late"]
    intake.purge(req.t2 + 0.6)
    assert [e for e in mgr.drain_events() if e.values.get("reason") == "late"]


def test_the_stream_holds_at_an_open_request_until_its_wait_runs_out():
    mgr, _, intake, req, now, _ = _setup()
    stream = StreamParams(wait_for_generation=True)
    assert intake.hold_at(100.0, stream) == pytest.approx(req.t2)
    assert intake.hold_at(100.0 + stream.generation_wait_timeout + 0.1, stream) is None
    assert intake.hold_at(100.0, StreamParams(wait_for_generation=False)) is None


def test_a_desired_zmp_before_its_trajectory_is_attached_once_accepted():
    mgr, _, intake, req, now, warnings = _setup()
    times = req.t2 + np.linspace(0.0, 1.0, 11)
    xy = np.column_stack([np.linspace(0.0, 0.1, 11), np.zeros(11)])
    intake.zmp(req.t2, times, xy)
    intake.zmp(req.t2, times, xy * np.nan)
    assert any("non-finite" in w for w in warnings)
    data, values = _answer(req.t2)
    intake.info(b"\x00", values, now, 100.05)
    intake.trajectory(req.t2, data, now, 100.1)
    z = mgr.zmp_at(np.array([req.t2 + 0.5]))[0]
    assert z == pytest.approx([0.05, 0.0], abs=1e-9)


def test_delivery_values_without_a_compute_time_is_all_delivery():
    class Info:
        start_time, trajectory_id, values = 1.0, "x", {}

    class Decision:
        reason = Reason.ACCEPTED

    v = delivery_values(Info(), Decision(), 10.0, 10.2)
    assert float(v["delivery_delay_wall_s"]) == pytest.approx(0.2)
