"""Faults while the H7 walks in the simulator (lockstep, every node a real process): killed
generator and planner (and their restart), late and invalid generations, a stalled simulator,
a killed recorder, and garbage /joint_commands and /cmd_vel from a foreign publisher. In every
case: no fall, no unexpected crash, the robot ends standing or walks on, the bag stays
readable. Harness: bench/soak.py (System)."""

import math
import os
import signal
import sys
import time

import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from h7_description import JOINT_NAMES
from h7_bringup.walking_demo import Segment

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")
sys.path.insert(0, BENCH)

import soak  # noqa: E402

QUIET = (lambda *a: None)
#: How long the simulator is stopped [s wall]: longer than the manager's worst detection time
#: (generation_wait_timeout 2 s, if it happens to hold the references for an open request,
#: plus feedback_timeout_wall 4 s).
STALL_S = 7.0


def forward(walk_s, stop_s=3.0, vx=0.15):
    return (Segment(1.0, label="stand"), Segment(walk_s, vx, label="forward"),
            Segment(stop_s, label="stop"))


class Script:
    """Actions at script times [s] (sim time since the teleop started), each run once; the
    sim time and wall time at which each ran are kept in ``at``."""

    def __init__(self, *actions):
        self.actions = sorted(actions, key=lambda a: a[0])
        self.at = {}

    def __call__(self, system):
        while self.actions and system.mon.t0 is not None and \
                system.script_time >= self.actions[0][0]:
            t, name, fn = self.actions.pop(0)
            self.at[name] = (system.mon.now, time.monotonic())
            fn(system)


def _phases_between(system, t_from, t_to):
    return [p for (t, _, p) in system.mon.phases if t_from <= t <= t_to]


def _standing_still(system, t_from, t_to, tol=0.01):
    return system.mon.moved_between(t_from, t_to) < tol


def _assert_safe(summary):
    assert not summary["fell"], summary.get("fall_reasons")
    assert summary["max_tilt_deg"] < 20 and summary["max_root_drop_m"] < 0.15
    assert summary["node_crashes"] == 0, summary["crashes"]
    assert summary["trajectories_executed_invalid"] == 0, summary["invalid_ids"]


def _rejected(system, reason):
    return [(t, v) for (t, kind, _, v) in system.mon.diag_events
            if kind in ("rejected", "refused") and v.get("reason") == reason]


@pytest.mark.parametrize("victim", ["pattern_generator", "footprint_planner"])
def test_rel_killed_node_robot_stops_standing_and_walks_after_restart(tmp_path, victim):
    script = Script((3.0, "kill", lambda s: s.kill(victim)),
                    (7.5, "restart", lambda s: s.restart(victim)))
    with soak.System(forward(14.0, 2.0), str(tmp_path), log=QUIET) as system:
        assert system.spin(hook=script)
        summary = system.summary()
        t_kill, _ = script.at["kill"]
        t_restart, _ = script.at["restart"]
        # The executing trajectory (3 steps, the last a stop) runs to its end: standing,
        # still, before the restart.
        after = _phases_between(system, t_kill, t_restart)
        assert "standing" in after and "safe_stop" not in after, (
            system.mon.phases, system.mon.watchdog_events)
        t_stand = next(t for (t, _, p) in system.mon.phases if t >= t_kill and p == "standing")
        assert t_stand - t_kill < 4.5            # 3 steps of 1 s + the stop, at most
        assert _standing_still(system, t_stand + 0.5, t_restart)
        # Restarted: the next command walks again.
        assert system.mon.moved_between(t_restart, system.mon.now) > 0.15
        accepted_after = [t for (t, kind, _, v) in system.mon.diag_events
                          if kind == "accepted" and t > t_restart]
        assert accepted_after
    _assert_safe(summary)


def _set_pg_param(system, name, value):
    """Fire-and-forget parameter change of pattern_generator (the spin loop completes it)."""
    mon = system.mon
    if not hasattr(mon, "pg_params"):
        mon.pg_params = mon.create_client(SetParameters, "/pattern_generator/set_parameters")
        mon.pg_futures = []
    pv = ParameterValue()
    if isinstance(value, bool):
        pv.type, pv.bool_value = ParameterType.PARAMETER_BOOL, value
    else:
        pv.type, pv.double_value = ParameterType.PARAMETER_DOUBLE, float(value)
    mon.pg_futures.append(mon.pg_params.call_async(
        SetParameters.Request(parameters=[Parameter(name=name, value=pv)])))


def test_rel_invalid_then_late_generations_are_dropped_and_walking_resumes(tmp_path):
    script = Script(
        (3.0, "invalid_on", lambda s: _set_pg_param(s, "debug_force_invalid", True)),
        (7.0, "invalid_off", lambda s: _set_pg_param(s, "debug_force_invalid", False)),
        (9.5, "late_on", lambda s: _set_pg_param(s, "debug_publish_delay", 0.5)),
        (14.0, "late_off", lambda s: _set_pg_param(s, "debug_publish_delay", 0.0)))
    with soak.System(forward(17.0, 1.5), str(tmp_path), log=QUIET) as system:
        assert system.spin(hook=script)
        summary = system.summary()
        assert all(f.done() and f.result().results[0].successful
                   for f in system.mon.pg_futures)
        at = {k: v[0] for k, v in script.at.items()}
        refused = _rejected(system, "refused_by_generator")
        assert refused and all("validation_failed" in v["detail"] for _, v in refused)
        assert all(at["invalid_on"] <= t <= at["invalid_off"] + 0.5 for t, _ in refused)
        late = _rejected(system, "late")
        assert late and all(at["late_on"] <= t <= at["late_off"] + 1.5 for t, _ in late)
        for on, off in (("invalid_on", "invalid_off"), ("late_on", "late_off")):
            # Nothing accepted meanwhile: the robot finished what it executed and stood.
            between = _phases_between(system, at[on], at[off])
            assert "standing" in between and "safe_stop" not in between, (
                system.mon.phases, system.mon.watchdog_events)
            t_stand = next(t for (t, _, p) in system.mon.phases if t >= at[on]
                           and p == "standing")
            assert _standing_still(system, t_stand + 0.5, at[off])
            # ... and walks again once the generator is well.
            assert system.mon.moved_between(at[off], at[off] + 3.0) > 0.1
    _assert_safe(summary)


def test_rel_stalled_simulator_trips_the_watchdog_then_recovers(tmp_path):
    def stop_sim(s):
        s.signal("h7_sim_bridge", signal.SIGSTOP)
        s.expected_down.add("h7_sim_bridge")
        t_end = time.monotonic() + STALL_S
        while time.monotonic() < t_end:          # keep the monitor spinning meanwhile
            import rclpy
            rclpy.spin_once(s.mon, timeout_sec=0.02)
        s.cont_wall = time.monotonic()
        s.signal("h7_sim_bridge", signal.SIGCONT)
        s.expected_down.discard("h7_sim_bridge")

    script = Script((4.0, "sigstop", stop_sim))
    with soak.System(forward(7.0, 3.0), str(tmp_path), log=QUIET) as system:
        assert system.spin(hook=script)
        summary = system.summary()
        t_stop, wall_stop = script.at["sigstop"]
        wd = system.mon.watchdog_events
        lost = [e for e in wd if e[2] == 2 and e[1] > wall_stop]
        assert lost, wd
        # Noticed while the simulator was stopped.
        assert lost[0][1] < system.cont_wall + 0.2, (wall_stop, system.cont_wall, wd)
        assert "feedback lost" in lost[0][3]
        assert any(p == "safe_stop" for (_, w, p) in system.mon.phases
                   if wall_stop < w < system.cont_wall + 0.2), system.mon.phases
        # Feedback back: the watchdog clears and the manager leaves safe_stop.
        assert any(e[2] == 0 and e[1] > lost[0][1] for e in wd), wd
        assert system.mon.phases[-1][2] in ("standing", "walking", "stopping")
    _assert_safe(summary)


def _chunk(t0, names, q, dq=None, tfs=None):
    msg = JointTrajectory()
    ns = int(round(t0 * 1e9))
    msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
    msg.joint_names = list(names)
    for k, row in enumerate(q):
        p = JointTrajectoryPoint(positions=[float(v) for v in row])
        if dq is not None:
            p.velocities = [float(v) for v in dq[k]]
        t = (tfs[k] if tfs is not None else k * 1e-3)
        p.time_from_start.sec, p.time_from_start.nanosec = int(t), int(round((t % 1) * 1e9))
        msg.points.append(p)
    return msg


def _garbage_chunks(now):
    """/joint_commands every kind of bad: NaN, inf, huge, empty, ragged, unknown names,
    duplicate names, decreasing times, stamped in the past and far in the future."""
    n = len(JOINT_NAMES)
    ok = [[0.0] * n] * 5
    bad_rows = [[math.nan] * n] * 5
    out = [
        _chunk(now + 0.01, JOINT_NAMES, bad_rows),
        _chunk(now + 0.01, JOINT_NAMES, [[math.inf] * n] * 5),
        _chunk(now + 0.01, JOINT_NAMES, [[1e6] * n] * 5),
        _chunk(now + 0.01, JOINT_NAMES, ok, dq=[[1e9] * n] * 5),
        _chunk(now + 0.01, JOINT_NAMES, []),
        _chunk(now + 0.01, [], [[]] * 3),
        _chunk(now + 0.01, ["tail", "wing"], [[0.1, 0.2]] * 5),
        _chunk(now + 0.01, list(JOINT_NAMES[:2]) * 2, [[0.0] * 4] * 5),
        _chunk(now + 0.01, JOINT_NAMES, ok, tfs=[0.004, 0.003, 0.002, 0.001, 0.0]),
        _chunk(now - 100.0, JOINT_NAMES, ok),
        _chunk(now + 1e6, JOINT_NAMES, ok),
    ]
    ragged = _chunk(now + 0.01, JOINT_NAMES, ok)
    ragged.points[2].positions = [0.0] * (n - 3)
    out.append(ragged)
    return out


def test_rel_garbage_commands_while_walking_and_killed_recorder(tmp_path):
    from geometry_msgs.msg import Twist
    from trajectory_manager import bag_reader

    def garbage(s):
        mon = s.mon
        if not hasattr(mon, "garbage_pub"):
            mon.garbage_pub = mon.create_publisher(JointTrajectory, "/joint_commands", 50)
            mon.flood_pub = mon.create_publisher(Twist, "/cmd_vel", 10)
            mon.garbage_sent = 0
        for msg in _garbage_chunks(mon.now):
            mon.garbage_pub.publish(msg)
            mon.garbage_sent += 1

    def flood(s):
        # 10 kHz /cmd_vel for 0.5 s wall: absurd, non-finite and sane values mixed.
        values = []
        for vx, vy, wz in ((1e6, 0.0, 0.0), (math.inf, -1e9, math.nan), (math.nan, 0.0, 0.0),
                           (0.15, 0.0, 0.0)):
            t = Twist()
            t.linear.x, t.linear.y, t.angular.z = vx, vy, wz
            values.append(t)
        start = time.monotonic()
        s.mon.flood_sent = 0
        for i in range(5000):
            s.mon.flood_sent += 1
            s.mon.flood_pub.publish(values[i % 4])
            if i % 100 == 99:
                import rclpy
                rclpy.spin_once(s.mon, timeout_sec=max(0.0, start + i / 10000
                                                       - time.monotonic()))

    actions = [(2.0 + 0.5 * k, f"garbage{k}", garbage) for k in range(10)]
    actions += [(4.2, "flood", flood), (7.0, "kill_recorder",
                                        lambda s: s.kill("recorder"))]
    script = Script(*actions)
    with soak.System(forward(8.0, 2.0), str(tmp_path), record=True, log=QUIET) as system:
        assert system.spin(hook=script)
        summary = system.summary()
        assert system.mon.garbage_sent == 10 * 12
        assert all(system.group.alive()[n] for n in system.group.alive() if n != "recorder")
        t_kill = script.at["kill_recorder"][0]
    _assert_safe(summary)
    assert summary["steps"] >= 6
    logs = tmp_path / "logs"
    sim_log = (logs / "h7_sim_bridge.log").read_text(errors="replace")
    # Every garbage chunk rejected whole (logged, throttled to 1 line/s) and counted.
    assert sim_log.count("/joint_commands chunk rejected") >= 3
    assert int(system.mon.sim_status["chunks_rejected"]) >= 100, system.mon.sim_status
    # The flood's garbage /cmd_vel is sanitised when a plan uses it (footprint_planner's own
    # test covers that); here the planner lived through 5000 messages in 0.5 s.
    assert system.mon.flood_sent == 5000
    # The bag of the killed recorder is readable up to its last flush (0.5 s wall period).
    bag = system.bag
    info = bag_reader.summarize(bag)
    assert not info.complete
    js = info.topic("/joint_states")
    assert js.count > 1000
    assert js.last_ns * 1e-9 > t_kill - 1.0, (js.last_ns * 1e-9, t_kill)
    n = sum(1 for _ in bag_reader.read_messages(bag, topics=["/walking/phase"]))
    assert n >= 1
