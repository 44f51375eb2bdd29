"""The real trajectory_manager_node process over DDS, driven by this test acting as simulator
(it publishes /clock and /joint_states, advancing sim time only while it holds references, as
the lockstep simulator does) and as generator (it answers generation requests by hand)."""

import math
import os
import subprocess
import sys
import time

import numpy as np
import pytest
import rclpy
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from h7_description import JOINT_NAMES, reset_pose_array
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from geometry_msgs.msg import PointStamped, PoseStamped
from nav_msgs.msg import Path
from std_msgs.msg import Header, String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from trajectory_manager.node import to_sec, to_stamp
from trajectory_manager.synthetic import arm_bump, arm_bump_arrays

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config", "trajectory_manager.yaml")
BUDGET = 0.25
LOOKAHEAD = 0.05
TICK = 0.001
J = JOINT_NAMES.index("r_shoulder_pitch")
WALL_LIMIT = 60.0  # [s] a hard stop for every wait (not a timing assertion)


def _domain_id():
    base = int(os.environ.get("ROS_DOMAIN_ID", "1"))
    return 1 + (base + 41) % 100  # distinct from the session's domain and its neighbours


class Harness:
    """Simulator + generator stand-in around one node process."""

    def __init__(self, domain):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("tm_test_harness", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        rel = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
        self.pub_clock = self.node.create_publisher(Clock, "/clock", 10)
        self.pub_js = self.node.create_publisher(JointState, "/joint_states", 10)
        self.pub_traj = self.node.create_publisher(JointTrajectory, "/walking/joint_trajectory",
                                                   rel)
        self.pub_info = self.node.create_publisher(DiagnosticStatus, "/walking/trajectory_info",
                                                   rel)
        self.requests = []      # (sim time received, t2, frame_id)
        self.refs = {}          # tick index -> (positions, velocities), later chunks replace
        self.chunk_stamps = []
        self.diag = []          # DiagnosticStatus
        self.buffered_until = -1  # first tick index without a reference
        self.now = 0.0
        self.node.create_subscription(Header, "/walking/generation_request", self._on_req, rel)
        self.node.create_subscription(JointTrajectory, "/joint_commands", self._on_cmd, rel)
        self.node.create_subscription(DiagnosticArray, "/diagnostics",
                                      lambda m: self.diag.extend(m.status), rel)
        self.pub_zmp = self.node.create_publisher(Path, "/walking/desired_zmp", rel)
        self.phases, self.executed, self.zmp = [], [], []
        self.feedback = True
        self.node.create_subscription(String, "/walking/phase",
                                      lambda m: self.phases.append(m.data), rel)
        self.node.create_subscription(
            JointState, "/walking/executed",
            lambda m: self.executed.append((to_sec(m.header.stamp), np.array(m.position))), 10)
        self.node.create_subscription(
            PointStamped, "/zmp/desired",
            lambda m: self.zmp.append((to_sec(m.header.stamp), m.point.x, m.point.y)), 10)

    def _on_req(self, msg):
        self.requests.append((self.now, to_sec(msg.stamp), msg.frame_id))

    def _on_cmd(self, msg):
        assert list(msg.joint_names) == list(JOINT_NAMES)
        k0 = int(round(to_sec(msg.header.stamp) / TICK))
        self.chunk_stamps.append(to_sec(msg.header.stamp))
        for i, p in enumerate(msg.points):
            assert to_sec(p.time_from_start) == pytest.approx(i * TICK, abs=1e-9)
            self.refs[k0 + i] = (np.array(p.positions), np.array(p.velocities))
        self.buffered_until = max(self.buffered_until, k0 + len(msg.points))

    def spin(self, wall=0.0):
        self.executor.spin_once(timeout_sec=wall)

    def step(self):
        """Publish clock and feedback; advance one tick if the references cover it."""
        self.pub_clock.publish(Clock(clock=to_stamp(self.now)))
        k = int(round(self.now / TICK))
        if k % 5 == 0 and self.feedback:
            self.pub_js.publish(JointState(header=Header(stamp=to_stamp(self.now)),
                                           name=list(JOINT_NAMES),
                                           position=reset_pose_array().tolist()))
        for _ in range(3):
            self.spin()
        if self.buffered_until > k + 1:
            self.now = round(self.now + TICK, 9)
        else:
            self.spin(0.002)  # lockstep: wait for references

    def run_until(self, t_end):
        deadline = time.monotonic() + WALL_LIMIT
        while self.now < t_end - 1e-9:
            assert time.monotonic() < deadline, f"stuck at sim time {self.now}"
            self.step()

    def wait_for(self, predicate, what):
        deadline = time.monotonic() + WALL_LIMIT
        while not predicate():
            assert time.monotonic() < deadline, f"timed out waiting for {what}"
            self.step()

    def send(self, trajectory_id, t2, tfs, pos, vel, nct, end, connected_to="", level=0,
             names=JOINT_NAMES, extra=None):
        values = {"trajectory_id": trajectory_id, "connected_to": connected_to,
                  "start_time": f"{t2:.9f}", "next_connection_time": f"{nct:.9f}",
                  "end_time": f"{end:.9f}", "iterations": "3", "validation": "ok"}
        values.update(extra or {})
        self.pub_info.publish(DiagnosticStatus(
            level=bytes([level]), name="pattern_generator", message="test",
            values=[KeyValue(key=k, value=v) for k, v in values.items()]))
        msg = JointTrajectory(header=Header(stamp=to_stamp(t2)), joint_names=list(names))
        for t, p, v in zip(tfs, pos, vel):
            ns = int(round(t * 1e9))
            msg.points.append(JointTrajectoryPoint(
                positions=p.tolist(), velocities=v.tolist(),
                time_from_start=Duration(sec=ns // 10**9, nanosec=ns % 10**9)))
        self.pub_traj.publish(msg)

    def decisions(self, reason=None):
        out = []
        for s in self.diag:
            values = {kv.key: kv.value for kv in s.values}
            if "reason" in values and s.name.endswith(("accepted", "rejected", "refused")):
                if reason is None or values["reason"] == reason:
                    out.append(values)
        return out

    def close(self):
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture
def harness():
    domain = _domain_id()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    proc = subprocess.Popen(
        [sys.executable, "-m", "trajectory_manager.node", "--ros-args",
         "--params-file", CONFIG, "-p", "use_sim_time:=true",
         # the test's simulated time runs slower than real time: judge feedback by sim time
         "-p", "feedback_timeout_wall:=10.0",
         # the hand-made answers below are the per-step protocol's (paper section 4.3)
         "-p", "regeneration_period:=0.0"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    h = None
    try:
        h = Harness(domain)
        yield h, proc
    finally:
        if h is not None:
            h.close()
        proc.terminate()
        try:
            out, _ = proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
        print(out[-4000:])


def test_node_requests_splices_streams_and_survives_bad_input(harness):
    h, proc = harness
    # Before any /clock the node already streams the reset pose (lockstep needs references).
    h.wait_for(lambda: h.buffered_until > 0, "first /joint_commands")
    h.wait_for(lambda: h.requests, "first standing request")
    recv, t2, frame = h.requests[0]
    assert frame == ""
    assert t2 == pytest.approx(round(t2 / TICK) * TICK, abs=1e-9)   # on a servo tick
    assert BUDGET - LOOKAHEAD - 0.005 <= t2 - recv <= BUDGET + TICK

    # --- a valid hand-made trajectory from standing: arm bump, legs standing -------------
    nct, end = t2 + 0.5, t2 + 1.0
    tfs, pos, vel = arm_bump_arrays(t2, 1.0, t2, 0.6, amplitude=0.3)
    h.send("g1", t2, tfs, pos, vel, nct, end, extra={"compute_wall_s": "0.010000"})
    zmp = Path(header=Header(stamp=to_stamp(t2), frame_id="odom"))
    for t, y in ((t2, 0.05), (end, -0.05)):  # a desired ZMP moving linearly from y 5 to -5 cm
        ps = PoseStamped(header=Header(stamp=to_stamp(t), frame_id="odom"))
        ps.pose.position.x, ps.pose.position.y = 0.01, y
        zmp.poses.append(ps)
    h.pub_zmp.publish(zmp)
    h.wait_for(lambda: h.decisions(), "a decision on g1")
    d = h.decisions()[0]
    assert d["reason"] == "accepted" and d["trajectory_id"] == "g1"
    assert float(d["position_jump_rad"]) < 1e-9 and float(d["velocity_jump_rad_s"]) < 1e-9
    # Its delivery: request to answer (wall) and that minus the generator's compute time.
    h.wait_for(lambda: [x for x in h.diag if x.name == "trajectory_manager: delivery"],
               "delivery status of g1")
    (dv,) = [{kv.key: kv.value for kv in x.values} for x in h.diag
             if x.name == "trajectory_manager: delivery"]
    assert dv["trajectory_id"] == "g1" and dv["reason"] == "accepted"
    total = float(dv["request_to_answer_wall_s"])
    assert 0.0 < total < WALL_LIMIT and float(dv["compute_wall_s"]) == 0.01
    assert float(dv["delivery_delay_wall_s"]) == pytest.approx(total - 0.01, abs=2e-6)

    # --- the walking request: exactly at t1 = nct - budget, naming g1 ------------------
    h.wait_for(lambda: any(f == "g1" for _, _, f in h.requests), "request continuing g1")
    walking = [(r, t, f) for r, t, f in h.requests if f == "g1"]
    recv, t2b, _ = walking[0]
    assert t2b == pytest.approx(nct, abs=1e-9)
    assert nct - BUDGET - 1e-9 <= recv <= nct - BUDGET + LOOKAHEAD + 0.005

    # --- answer it late: after the node's sim time has passed t2b ------------------------
    h.wait_for(lambda: h.chunk_stamps[-1] > nct + LOOKAHEAD, "node past t2b")
    tfs2, pos2, vel2 = arm_bump_arrays(nct, 1.0, t2, 0.6, amplitude=0.3)
    h.send("g2", nct, tfs2, pos2, vel2, nct + 0.5, nct + 1.0, connected_to="g1")
    h.wait_for(lambda: h.decisions("late"), "late rejection of g2")
    assert h.decisions("late")[0]["trajectory_id"] == "g2"
    assert not [d for d in h.decisions("accepted") if d["trajectory_id"] == "g2"]

    # --- malformed input of every kind; the node must keep going -------------------------
    h.wait_for(lambda: h.requests[-1][1] > end, "a standing request after g1's end")
    _, t2c, frame = h.requests[-1]
    assert frame == ""
    bad = pos.copy()
    bad[10, 3] = math.nan
    h.send("g3", t2c, tfs, bad, vel, t2c + 0.5, t2c + 1.0)             # NaN
    h.wait_for(lambda: h.decisions("malformed"), "malformed report on g3")
    assert h.decisions("malformed")[0]["trajectory_id"] == "g3"
    assert "non_finite" in h.decisions("malformed")[0]["detail"]
    h.send("g4", t2c, tfs, pos[:, :30], vel[:, :30], t2c + 0.5, t2c + 1.0,
           names=JOINT_NAMES[:30])                                       # wrong joint count
    h.wait_for(lambda: len(h.decisions("malformed")) == 2, "malformed report on g4")
    assert "joint_count" in h.decisions("malformed")[1]["detail"]
    h.send("g5", t2c, tfs, pos, vel, t2c + 0.5, t2c + 1.0,
           names=JOINT_NAMES[:35] + ("l_tail",))                         # unknown name
    h.wait_for(lambda: len(h.decisions("malformed")) == 3, "malformed report on g5")
    assert "unknown_joint" in h.decisions("malformed")[2]["detail"]
    h.send("g6", t2c + 5.0, tfs, pos, vel, t2c + 5.5, t2c + 6.0)       # never requested
    h.pub_traj.publish(JointTrajectory(header=Header(stamp=to_stamp(1e6)),
                                       joint_names=["x", "y"]))          # far future, empty
    h.pub_info.publish(DiagnosticStatus(level=bytes([9]), values=[
        KeyValue(key="start_time", value="banana")]))                    # garbage info
    h.wait_for(lambda: len(h.decisions("not_requested")) >= 2, "not_requested reports")
    # g6's trajectory and info race on two topics: the half that comes first is dropped (its
    # id is known only if the info came first), and the other half is then ignored.
    g6 = [d for d in h.decisions("not_requested")
          if abs(float(d["start_time"]) - (t2c + 5.0)) < 1e-6]
    assert g6 and g6[0]["trajectory_id"] in ("g6", ""), h.decisions("not_requested")
    assert proc.poll() is None

    # The executed references follow g1 exactly, with the reset pose before its start.
    h.run_until(end + 0.2)
    assert proc.poll() is None
    ks = np.array(sorted(k for k in h.refs if 0 <= k * TICK <= end + 0.1))
    got = np.array([h.refs[k][0] for k in ks])
    got_v = np.array([h.refs[k][1] for k in ks])
    p_exp, v_exp = arm_bump(ks * TICK, t2, 0.6, 0.3)
    np.testing.assert_allclose(got, p_exp, atol=1e-6)
    np.testing.assert_allclose(got_v, v_exp, atol=1e-3)
    assert got[:, J].max() > reset_pose_array()[J] + 0.29  # the arm really went up
    assert len(ks) == ks[-1] - ks[0] + 1                     # no tick without a reference
    # /walking/executed at <= 100 Hz follows the commands; /zmp/desired interpolates the Path.
    stamps = np.array([t for t, _ in h.executed])
    assert len(stamps) > 50 and np.diff(stamps).min() >= 0.01 - 1e-9
    t_e, q_e = h.executed[len(h.executed) // 2]
    np.testing.assert_allclose(q_e, arm_bump(np.array([t_e]), t2, 0.6, 0.3)[0][0], atol=1e-6)
    z = np.array([(t, x, y) for t, x, y in h.zmp if t2 <= t <= end])
    assert len(z) > 20
    np.testing.assert_allclose(z[:, 1], 0.01, atol=1e-9)
    np.testing.assert_allclose(z[:, 2], 0.05 - 0.1 * (z[:, 0] - t2) / (end - t2), atol=1e-6)
    for phase in ("standing", "walking", "stopping"):
        assert phase in h.phases

    # --- feedback stops: safe_stop; it comes back: standing -----------------------------
    h.feedback = False
    h.wait_for(lambda: h.phases[-1] == "safe_stop", "safe_stop after feedback loss")
    h.feedback = True
    h.wait_for(lambda: h.phases[-1] == "standing", "standing after feedback returns")

    ticks = [s for s in h.diag if s.name.endswith(": ticks")]
    if ticks:  # for the benchmark log only; wall-clock numbers are not asserted
        print({kv.key: kv.value for kv in ticks[-1].values})
