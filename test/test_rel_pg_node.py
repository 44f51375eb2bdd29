"""pattern_generator_node as a real process under bad input: every subscribed topic and key
parameter gets NaN/inf, absurd magnitudes, empty or oversized arrays, unknown names and frames,
stale and far-future stamps; each must give a safe result (ignored, clamped or refused with a
reason) and a log line, and the node must stay alive and keep generating.

The test plays the trajectory manager (generation requests, /clock) and the footprint planner
(it answers /walking/plan_request with the planner core's footprints, tampered per case).
"""

import math
import os
import signal
import subprocess
import sys
import time

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from footprint_planner.command import Command
from footprint_planner.footprint import FootPose, Stance
from footprint_planner.planner import FootprintPlanner
from geometry_msgs.msg import InertiaStamped, PoseStamped, Vector3
from nav_msgs.msg import Path
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header, String
from trajectory_msgs.msg import JointTrajectory

from h7_bringup.launch import _config, ros_environment

DOMAIN = 1 + (os.getpid() + 37) % 100
T0 = 100.0          # sim time the test starts at [s]
WAIT = 20.0         # wall time any single answer may take on a loaded 2-core machine [s]


def _stamp(t):
    ns = int(round(t * 1e9))
    return ns // 1_000_000_000, ns % 1_000_000_000


def _sec(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


class Harness:
    """Manager + planner stand-in on its own context; answers plan requests in-process."""

    def __init__(self, domain):
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node("rel_pg_harness", context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        n = self.node
        rel = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.clock = n.create_publisher(Clock, "/clock", 10)
        self.req = n.create_publisher(Header, "/walking/generation_request", rel)
        self.fp = n.create_publisher(Path, "/walking/footprints", 10)
        self.posture = n.create_publisher(Vector3, "/walking/torso_posture", 10)
        self.arms = n.create_publisher(String, "/walking/arm_posture", 10)
        self.payload = n.create_publisher(InertiaStamped, "/walking/payload", 10)
        self.infos, self.trajs, self.roots, self.plan_requests = {}, {}, {}, []
        n.create_subscription(DiagnosticStatus, "/walking/trajectory_info", self._on_info, rel)
        n.create_subscription(JointTrajectory, "/walking/joint_trajectory", self._on_traj, rel)
        n.create_subscription(Path, "/walking/root_trajectory", self._on_root, 10)
        n.create_subscription(Path, "/walking/plan_request", self._on_plan_request, 10)
        self.diags = []
        n.create_subscription(DiagnosticArray, "/diagnostics",
                              lambda m: self.diags.extend(m.status), 50)
        self.planner = FootprintPlanner()
        self.command = (0.15, 0.0, 0.0)
        self.mutate = None
        self.now = T0

    def close(self):
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)

    # -- plumbing ---------------------------------------------------------------------------
    def _on_info(self, msg):
        values = {kv.key: kv.value for kv in msg.values}
        try:
            key = round(float(values["start_time"]) * 1e6)
        except (KeyError, ValueError):
            return
        self.infos[key] = (msg.level[0] if isinstance(msg.level, bytes) else msg.level, values)

    def _on_traj(self, msg):
        self.trajs[round(_sec(msg.header.stamp) * 1e6)] = msg

    def _on_root(self, msg):
        self.roots[round(_sec(msg.header.stamp) * 1e6)] = msg

    def _on_plan_request(self, msg):
        self.plan_requests.append(msg)
        feet = {p.header.frame_id[0]: FootPose(p.pose.position.x, p.pose.position.y,
                                               2.0 * math.atan2(p.pose.orientation.z,
                                                                p.pose.orientation.w))
                for p in msg.poses[:2]}
        stance = Stance(_sec(msg.header.stamp), msg.poses[0].header.frame_id[0], feet["l"],
                        feet["r"])
        plan = self.planner.plan(stance, Command(*self.command, step_cycle=1.0), None,
                                 msg.header.frame_id == "standing")
        out = Path()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = "odom"
        for f in plan.footprints:
            ps = PoseStamped()
            ps.header.frame_id = f.side + "_sole"
            ps.header.stamp.sec, ps.header.stamp.nanosec = _stamp(f.landing_time)
            ps.pose.position.x, ps.pose.position.y = f.x, f.y
            ps.pose.orientation.z, ps.pose.orientation.w = math.sin(f.yaw / 2), math.cos(
                f.yaw / 2)
            out.poses.append(ps)
        if self.mutate is not None:
            self.mutate(out)
        self.fp.publish(out)

    def tick(self, timeout=0.02):
        c = Clock()
        c.clock.sec, c.clock.nanosec = _stamp(self.now)
        self.clock.publish(c)
        self.ex.spin_once(timeout_sec=timeout)

    def spin_until(self, cond, timeout=WAIT):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.tick()
            if cond():
                return True
        return False

    def spin_for(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.tick()

    # -- the manager's side -----------------------------------------------------------------
    def ask(self, t2, frame_id="", mutate=None, command=None, expect_answer=True):
        """Send a generation request for ``t2``; return (level, values, trajectory or None)."""
        self.mutate = mutate
        if command is not None:
            self.command = command
        key = round(t2 * 1e6)
        self.infos.pop(key, None)
        self.spin_for(0.1)  # the node's sim time catches up with ours first
        sec, nsec = _stamp(t2)
        h = Header(frame_id=frame_id)
        h.stamp.sec, h.stamp.nanosec = sec, nsec
        self.req.publish(h)
        if not expect_answer:
            self.spin_for(1.0)
            return self.infos.get(key)
        assert self.spin_until(lambda: key in self.infos), f"no answer for t2={t2}"
        level, values = self.infos[key]
        traj = None
        if level == 0:
            assert self.spin_until(lambda: key in self.trajs), "info OK but no trajectory"
            traj = self.trajs[key]
        self.mutate = None
        return level, values, traj

    def stand_request(self, **kw):
        """A standing request 0.25 s ahead of the current sim time (advanced first)."""
        self.now += 0.5
        return self.ask(self.now + 0.25, **kw)


def _set_param(h, name, value):
    client = h.node.create_client(SetParameters, "/pattern_generator/set_parameters")
    assert client.wait_for_service(timeout_sec=WAIT)
    pv = ParameterValue()
    if isinstance(value, bool):
        pv.type, pv.bool_value = ParameterType.PARAMETER_BOOL, value
    elif isinstance(value, int):
        pv.type, pv.integer_value = ParameterType.PARAMETER_INTEGER, value
    else:
        pv.type, pv.double_value = ParameterType.PARAMETER_DOUBLE, value
    fut = client.call_async(SetParameters.Request(parameters=[Parameter(name=name, value=pv)]))
    assert h.spin_until(fut.done)
    h.node.destroy_client(client)
    return fut.result().results[0]


@pytest.fixture(scope="module")
def pg(tmp_path_factory):
    log_path = tmp_path_factory.mktemp("rel_pg") / "pattern_generator.log"
    cmd = [sys.executable, "-m", "pattern_generator.node", "--ros-args", "--params-file",
           _config("pattern_generator", "pattern_generator.yaml"), "-p", "log_throttle:=0.0",
           # degradation must not depend on the machine's load here (a wall-time budget)
           "-p", "degrade.budget:=30.0"]
    log = open(log_path, "wb")
    proc = subprocess.Popen(cmd, env=ros_environment(DOMAIN), stdout=log,
                            stderr=subprocess.STDOUT, start_new_session=True)
    h = Harness(DOMAIN)
    h.proc = proc
    h.log_text = lambda: log_path.read_text(errors="replace")
    try:
        assert h.spin_until(lambda: h.req.get_subscription_count() > 0
                            and h.fp.get_subscription_count() > 0
                            and "pattern generator ready" in h.log_text(), 60.0), h.log_text()
        h.spin_for(0.5)
        yield h
    finally:
        h.close()
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
        try:
            code = proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            code = proc.wait()
        log.close()
    assert code == 0, log_path.read_text(errors="replace")[-3000:]


def _logged(h, text, timeout=5.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if text in h.log_text():
            return True
        h.tick()
    return False


def _lengthen(extra):
    """Every landing ``extra`` [m] further forward per step than planned (too long to walk)."""
    def mutate(path):
        for k, ps in enumerate(path.poses):
            ps.pose.position.x += extra * min(k + 1, len(path.poses) - 1)
    return mutate


def test_rel_pg_a_plan_too_long_to_walk_is_degraded_not_refused(pg):
    mutate = _lengthen(0.2)
    pg.diags.clear()
    level, v, traj = pg.stand_request(mutate=mutate, command=(0.15, 0.0, 0.0))
    assert level == 0 and v["validation"] == "ok", v
    assert v["degraded"] in ("command_scaled", "longer_cycle", "posture_deferred"), v
    assert int(v["attempts"]) >= 2 and v["nominal_failure"] and v["given_up"], v
    scale = float(v["command_scale"])
    assert 0.0 < scale < 1.0
    assert pg.spin_until(lambda: any(st.name == "pattern_generator: degraded"
                                     for st in pg.diags))
    (st,) = [st for st in pg.diags if st.name == "pattern_generator: degraded"]
    assert st.level == DiagnosticStatus.WARN
    assert "command scaled" in st.message
    # Visibly milder: the torso ends short of where the lengthened plan would have put it
    # (0.15 + 0.2 m, then 0.15 + 0.4 m: about 0.5 m forward).
    key = round(float(v["start_time"]) * 1e6)
    assert pg.spin_until(lambda: key in pg.roots)
    end_x = pg.roots[key].poses[-1].pose.position.x
    assert 0.02 < end_x < 0.5 * scale + 0.2, (end_x, scale)
    # Fewer points than samples: every 20 ms plus the connection and the end.
    assert 0.24 < len(traj.points) / (float(v["end_time"]) - float(v["start_time"])) / 200 < 0.27


def test_rel_pg_baseline_standing_then_walking(pg):
    level, v, traj = pg.stand_request(command=(0.15, 0.0, 0.0))
    assert level == 0 and v["validation"] == "ok", v
    assert len(traj.joint_names) == 36 and len(traj.points) > 100
    # Monotonic stamps for the manager's delivery hops, and the compute time between them
    # (the footprint round trip and the messages' building included).
    received, published = float(v["request_received_wall"]), float(v["published_wall"])
    assert 0.0 < float(v["compute_wall_s"]) <= published - received < 30.0
    nct = float(v["next_connection_time"])
    pg.now = nct - 0.25
    level, w, _ = pg.ask(nct, frame_id=v["trajectory_id"])
    assert level == 0 and w["connected_to"] == v["trajectory_id"], w
    pg.last = w


def test_rel_pg_requests_unknown_past_future_and_garbage_ids(pg):
    # A trajectory id the node never made (and garbage ones): refused, never generated.
    for bad_id in ("999999", "not an id/../", "x" * 10000):
        pg.now += 0.5
        level, v, _ = pg.ask(pg.now + 0.25, frame_id=bad_id)
        assert level == 2 and v["reason"] == "unknown_trajectory", v
    assert _logged(pg, "unknown_trajectory")
    # A request for a t2 long gone: ignored (no answer), logged.
    assert pg.ask(pg.now - 30.0, expect_answer=False) is None
    assert _logged(pg, "is in the past: ignored")
    # Far in the future (the manager asks 0.25 s ahead): refused, nothing generated.
    for lead in (6.0, 1e6, 2.0e9 - pg.now):
        level, v, _ = pg.ask(pg.now + lead)
        assert level == 2 and v["reason"] == "future_request", v
    assert _logged(pg, "future_request")
    # Connecting to a known trajectory at a t2 after its end: refused (no connection state).
    # (Inside its steps a connection is legal: the manager's regeneration_period asks there.)
    pg.now = max(pg.now, float(pg.last["end_time"]) + 0.75)
    level, v, _ = pg.ask(pg.now + 0.25, frame_id=pg.last["trajectory_id"])
    assert level == 2 and v["reason"] in ("no_connection", "unknown_trajectory"), v
    assert pg.proc.poll() is None


def _set_first(field, value):
    def mutate(path):
        if field == "x":
            path.poses[0].pose.position.x = value
        elif field == "y":
            path.poses[1].pose.position.y = value
        elif field == "qw":
            path.poses[0].pose.orientation.w = value
        elif field == "frame":
            path.poses[1].header.frame_id = value
        elif field == "stamp":
            path.poses[0].header.stamp.sec = value
    return mutate


def _times(spacing):
    def mutate(path):
        t2 = _sec(path.header.stamp)
        for k, ps in enumerate(path.poses):
            ps.header.stamp.sec, ps.header.stamp.nanosec = _stamp(t2 + spacing * (k + 1))
    return mutate


def _repeat(n):
    def mutate(path):
        path.poses = list(path.poses) * n
    return mutate


def _empty(path):
    path.poses = []


@pytest.mark.parametrize("mutate, reason, detail", [
    (_set_first("x", math.nan), "generation_failed", "not finite"),
    (_set_first("y", math.inf), "generation_failed", "not finite"),
    (_set_first("qw", math.nan), "generation_failed", "not finite"),
    (_set_first("x", 1e6), "validation_failed", ""),        # unreachable: the legs cannot
    (_set_first("frame", "base_link"), "generation_failed", "footprint frame"),
    (_set_first("frame", ""), "generation_failed", "footprint frame"),
    (_set_first("stamp", 0), "generation_failed", "step cycle"),          # landing in the past
    (_set_first("stamp", 2 ** 31 - 1), "generation_failed", "step cycle"),  # far future
    (_times(60.0), "generation_failed", "outside"),          # 60 s steps: would block for 10 s
    (_times(0.01), "generation_failed", "outside"),          # 10 ms steps
    (_repeat(30), "generation_failed", "max_footprints"),    # 90 landings
])
def test_rel_pg_bad_footprints_are_refused(pg, mutate, reason, detail):
    level, v, traj = pg.stand_request(mutate=mutate, command=(0.15, 0.0, 0.0))
    assert level == 2 and v["reason"] == reason, v
    assert detail in v.get("detail", "") + v.get("check", ""), v
    assert traj is None
    assert pg.proc.poll() is None


def test_rel_pg_empty_plan_while_walking_is_refused_and_while_standing_is_nothing_to_do(pg):
    level, v, _ = pg.stand_request(mutate=_empty)
    assert level == 1 and v["reason"] == "no_motion_commanded", v
    level, v, _ = pg.stand_request(command=(0.1, 0.0, 0.0))
    assert level == 0
    nct = float(v["next_connection_time"])
    pg.now = nct - 0.25
    level, w, _ = pg.ask(nct, frame_id=v["trajectory_id"], mutate=_empty)
    assert level == 2 and w["reason"] == "empty_plan", w
    pg.now = float(v["end_time"])


def test_rel_pg_a_request_at_a_stops_end_continues_nothing(pg):
    # The manager asks for the next trajectory at a stop's end naming the stop; it executes
    # nothing there (the stop has ended), so the answer must continue "" to be accepted.
    level, v, _ = pg.stand_request(command=(0.1, 0.0, 0.0))
    nct = float(v["next_connection_time"])
    pg.now = nct - 0.25
    level, stop, _ = pg.ask(nct, frame_id=v["trajectory_id"], command=(0.0, 0.0, 0.0))
    assert level == 0 and stop["connected_to"] == v["trajectory_id"], stop
    assert stop["next_connection_time"] == stop["end_time"]          # only the stop
    end = float(stop["end_time"])
    pg.now = end - 0.25
    level, w, _ = pg.ask(end, frame_id=stop["trajectory_id"], command=(0.1, 0.0, 0.0))
    assert level == 0 and w["connected_to"] == "", w
    pg.now = float(w["end_time"])


def _root_rpy_end(path):
    q = path.poses[-1].pose.orientation
    roll = math.atan2(2 * (q.w * q.x + q.y * q.z), 1 - 2 * (q.x * q.x + q.y * q.y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (q.w * q.y - q.z * q.x))))
    return roll, pitch


def test_rel_pg_torso_posture_nan_ignored_huge_clamped(pg):
    pg.posture.publish(Vector3(x=math.nan, y=0.1, z=0.0))
    assert _logged(pg, "is not finite: ignored")
    pg.posture.publish(Vector3(x=math.inf, y=-math.inf, z=0.0))
    pg.posture.publish(Vector3(x=5.0, y=-1e9, z=1e300))
    assert _logged(pg, "clamped to [0.2, -0.25, 0.3]")
    level, v, _ = pg.stand_request(command=(0.1, 0.0, 0.0))
    assert level == 0 and v["validation"] == "ok", v
    key = round(float(v["start_time"]) * 1e6)
    assert pg.spin_until(lambda: key in pg.roots)
    roll, pitch = _root_rpy_end(pg.roots[key])
    # The clamped posture, not NaN and not 5 rad: roll 0.2, pitch -0.25 at the end.
    assert roll == pytest.approx(0.2, abs=0.02) and pitch == pytest.approx(-0.25, abs=0.02)
    pg.posture.publish(Vector3())
    pg.now = float(v["end_time"])


def test_rel_pg_arm_presets_unknown_ignored(pg):
    pg.arms.publish(String(data="carrying"))
    pg.spin_for(0.3)
    for bad in ("", "fly", "arms_down; rm -rf /", "\u00e9" * 5000, "x" * 1_000_000):
        pg.arms.publish(String(data=bad))
    assert _logged(pg, "fly")
    level, v, _ = pg.stand_request(command=(0.1, 0.0, 0.0))
    assert level == 0 and v["arm_posture"] == "carrying", v
    pg.arms.publish(String(data="arms_down"))
    pg.now = float(v["end_time"])


def _payload(m, link="r_hand_link", com=(0.0, 0.0, -0.18)):
    msg = InertiaStamped()
    msg.header.frame_id = link
    msg.inertia.m = m
    msg.inertia.com.x, msg.inertia.com.y, msg.inertia.com.z = com
    return msg


def test_rel_pg_payload_bad_ones_leave_it_unchanged(pg):
    pg.payload.publish(_payload(1.0))
    assert _logged(pg, "payload 1.000 kg at r_hand_link")
    for bad in (_payload(math.nan), _payload(math.inf), _payload(1e9), _payload(-1.0),
                _payload(3.5), _payload(1.0, link="tail_link"), _payload(1.0, link=""),
                _payload(1.0, com=(math.nan, 0.0, 0.0)), _payload(1.0, com=(5.0, 0.0, 0.0))):
        pg.payload.publish(bad)
    assert _logged(pg, "'tail_link' is not a link")
    assert _logged(pg, "payload mass must be in [0, 3.0] kg, got nan")
    assert _logged(pg, "payload position must be 3 finite values")
    level, v, _ = pg.stand_request(command=(0.1, 0.0, 0.0))
    assert level == 0 and v["payload_kg"] == "1.000" and v["validation"] == "ok", v
    pg.payload.publish(_payload(0.0))
    assert _logged(pg, "payload cleared")
    pg.now = float(v["end_time"])
    level, v, _ = pg.stand_request()
    assert level == 0 and v["payload_kg"] == "0.000", v
    pg.now = float(v["end_time"])


def test_rel_pg_flood_of_requests_and_postures(pg):
    # 300 standing requests at once with a zero command (each: plan request -> empty plan ->
    # WARN) and 3000 posture messages: queues of depth 10 drop most of them (only the newest
    # matter); every request that gets through is answered, the node stays alive.
    pg.command = (0.0, 0.0, 0.0)
    pg.now += 0.5
    pg.spin_for(0.2)
    t2s = [pg.now + 0.25 + 1e-3 * k for k in range(300)]
    for t2 in t2s:
        h = Header()
        h.stamp.sec, h.stamp.nanosec = _stamp(t2)
        pg.req.publish(h)
        pg.posture.publish(Vector3(x=math.nan))
    for _ in range(2700):
        pg.posture.publish(Vector3(x=1e9))
    keys = [round(t * 1e6) for t in t2s]
    pg.spin_for(3.0)
    assert sum(k in pg.infos for k in keys) >= 10
    answers = [pg.infos[k] for k in keys if k in pg.infos]
    assert all(a[0] == 1 for a in answers), {a[1].get("reason") for a in answers}
    assert pg.proc.poll() is None
    pg.posture.publish(Vector3())
    level, v, _ = pg.stand_request(command=(0.1, 0.0, 0.0))
    assert level == 0
    pg.now = float(v["end_time"])


@pytest.mark.parametrize("name, value", [
    ("debug_publish_delay", math.nan), ("max_payload_mass", math.inf),
    ("generator.dt", 1.0), ("generator.max_iterations", 0), ("max_footprints", 0),
    ("min_step_cycle", -1.0), ("double_support_share", 0.9), ("history", 1),
])
def test_rel_pg_bad_parameters_refused(pg, name, value):
    result = _set_param(pg, name, value)
    assert not result.successful and result.reason, (name, value)


def _measured(h, t, feet, shift=(0.0, 0.0), nan=False):
    """Publish /walking/measured_soles at sim time ``t``: ``feet`` {side: PoseStamped}
    shifted by ``shift`` [m] (as the trajectory manager's leg odometry would)."""
    out = Path()
    out.header.stamp.sec, out.header.stamp.nanosec = _stamp(t)
    out.header.frame_id = "odom"
    for side in ("l", "r"):
        ps = PoseStamped()
        ps.header.stamp.sec, ps.header.stamp.nanosec = _stamp(t)
        ps.header.frame_id = f"{side}_sole"
        ps.pose.position.x = math.nan if nan else feet[side].pose.position.x + shift[0]
        ps.pose.position.y = feet[side].pose.position.y + shift[1]
        ps.pose.orientation = feet[side].pose.orientation
        out.poses.append(ps)
    h.soles.publish(out)
    h.spin_for(0.3)


def test_rel_pg_a_stance_sole_measured_2cm_away_is_planned_from_there(pg):
    """The same connection asked three times: without a measured sole (the planned ones), with
    the next swing foot measured 2 cm forward and 1 cm left (the plan request carries both
    soles moved with it; the trajectory starts there, its joints exactly those of the plan
    from the planned soles), with a stale or non-finite estimate (ignored, planned soles)."""
    if not hasattr(pg, "soles"):
        pg.soles = pg.node.create_publisher(Path, "/walking/measured_soles", 10)
        assert pg.spin_until(lambda: pg.soles.get_subscription_count() > 0)
        pg.spin_for(0.5)
    level, v, _ = pg.stand_request(command=(0.15, 0.0, 0.0))
    assert level == 0, v
    nct = float(v["next_connection_time"])
    pg.now = nct - 0.25

    def ask_walking():
        pg.plan_requests.clear()
        key = round(nct * 1e6)
        pg.roots.pop(key, None)
        pg.trajs.pop(key, None)
        level, w, traj = pg.ask(nct, frame_id=v["trajectory_id"])
        assert level == 0 and w["connected_to"] == v["trajectory_id"], w
        assert pg.plan_requests, "no plan request"
        req = pg.plan_requests[-1]
        assert pg.spin_until(lambda: key in pg.roots)
        return w, traj, req, pg.roots[key]

    w0, traj0, req0, root0 = ask_walking()
    planned = {p.header.frame_id[0]: p for p in req0.poses[:2]}
    _measured(pg, pg.now, planned, shift=(0.02, 0.01))
    w1, traj1, req1, root1 = ask_walking()
    assert w1["measured_soles"] == "used", w1
    assert w1["measured_soles_anchor"] == req0.poses[0].header.frame_id
    assert float(w1["sole_correction_x_m"]) == pytest.approx(0.02, abs=1e-9)
    assert float(w1["sole_correction_y_m"]) == pytest.approx(0.01, abs=1e-9)
    for a, b in zip(req0.poses[:2], req1.poses[:2]):
        assert a.header.frame_id == b.header.frame_id
        assert b.pose.position.x - a.pose.position.x == pytest.approx(0.02, abs=1e-9)
        assert b.pose.position.y - a.pose.position.y == pytest.approx(0.01, abs=1e-9)
    # The trajectory starts from there: its root 2 cm forward, 1 cm left; its joints at the
    # connection are the other's (what the robot executes is continuous either way).
    assert root1.poses[0].pose.position.x - root0.poses[0].pose.position.x == \
        pytest.approx(0.02, abs=1e-6)
    assert root1.poses[0].pose.position.y - root0.poses[0].pose.position.y == \
        pytest.approx(0.01, abs=1e-6)
    assert max(abs(x - y) for x, y in zip(traj0.points[0].positions,
                                          traj1.points[0].positions)) < 1e-9
    # A stale estimate (1 s before the request) and a non-finite one are not used.
    _measured(pg, pg.now - 1.0, planned, shift=(0.02, 0.01))
    w2, _, req2, _ = ask_walking()
    assert w2["measured_soles"] == "stale", w2
    assert req2.poses[0].pose.position.x == pytest.approx(req0.poses[0].pose.position.x,
                                                          abs=1e-9)
    assert _logged(pg, "old at the request")
    _measured(pg, pg.now, planned, shift=(0.05, 0.0), nan=True)
    assert _logged(pg, "measured_soles is not finite")


def test_rel_pg_still_generates_after_everything(pg):
    level, v, _ = pg.stand_request(command=(0.2, 0.05, 0.2))
    assert level == 0 and v["validation"] == "ok", v
    assert float(v["zmp_error_mean_mm"]) < 2.0
    assert pg.proc.poll() is None
