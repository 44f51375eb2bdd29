"""Shared harness of the system benchmarks: run the walking nodes as processes and watch them.

Not a benchmark itself; ``loop_timing.py`` and ``latency.py`` use it.
"""

import math
import os
import signal
import sys
import time

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry, Path
from std_msgs.msg import Header
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from h7_bringup.launch import WALKING_NODES, NodeGroup, NodeSpec, private_domain_id


class Probe(Node):
    """Publishes a command schedule and records what the benchmarks need.

    ``schedule(t)`` -> (vx, vy, wz, step_cycle) at script time t [s, sim time].
    """

    def __init__(self, schedule):
        super().__init__("bench_probe", parameter_overrides=[
            Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        self.schedule = schedule
        self.t0 = None
        self.now = 0.0
        self.clock_wall = []          # wall time of every /clock
        self.clock_sim = []
        self.diag = []                # (wall, name, values)
        # Records carry the probe's arrival order ``seq`` (one executor thread): a request
        # seen after the probe published a change, in the same 5 ms /clock period, has the
        # change's sim time but a later seq.
        self.seq = 0
        self.footprints = []          # (sim time of arrival, request t2, seq)
        self.accepted = []            # (sim arrival, start_time)
        self.generation = []          # (start_time, trajectory_id, connected_to)
        self.requests_plan = []       # (sim time, stamp, seq) plan requests seen
        self.requests_generation = []  # (sim time, t2, seq) generation requests seen
        self.changes = []             # (sim time, command, seq)
        self.odom = []
        self._last = None
        self.pub_cmd = self.create_publisher(Twist, "/cmd_vel", 10)
        self.pub_cycle = self.create_publisher(Float64, "/walking/step_cycle", 10)
        be = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.create_subscription(Clock, "/clock", self._on_clock, be)
        self.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 100)
        self.create_subscription(Path, "/walking/footprints", self._on_fp, 10)
        self.create_subscription(Path, "/walking/plan_request", self._on_plan_request, 10)
        self.create_subscription(Header, "/walking/generation_request",
                                 self._on_generation_request, 10)
        self.create_subscription(Odometry, "/odom", self._on_odom, 50)
        self.create_timer(0.02, self._on_timer)

    def _next(self):
        self.seq += 1
        return self.seq

    @staticmethod
    def _t(stamp):
        return stamp.sec + stamp.nanosec * 1e-9

    def _on_clock(self, msg):
        self.now = self._t(msg.clock)
        self.clock_wall.append(time.monotonic())
        self.clock_sim.append(self.now)

    def _on_diag(self, msg):
        for st in msg.status:
            values = {kv.key: kv.value for kv in st.values}
            self.diag.append((time.monotonic(), st.name, values))
            if st.name == "trajectory_manager: accepted":
                self.accepted.append((self.now, float(values.get("start_time", "nan"))))

    def _on_fp(self, msg):
        self.footprints.append((self.now, self._t(msg.header.stamp), self._next()))

    def _on_plan_request(self, msg):
        self.requests_plan.append((self.now, self._t(msg.header.stamp), self._next()))

    def _on_generation_request(self, msg):
        self.requests_generation.append((self.now, self._t(msg.stamp), self._next()))

    def _on_odom(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        tilt = math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (q.x * q.x + q.y * q.y))))
        self.odom.append((self.now, p.x, p.y, p.z, tilt))

    def _on_timer(self):
        if self.now <= 0.0:
            return
        if self.t0 is None:
            self.t0 = self.now
        cmd = tuple(self.schedule(self.now - self.t0))
        if cmd != self._last:
            self._last = cmd
            self.changes.append((self.now, cmd, self._next()))
        tw = Twist()
        tw.linear.x, tw.linear.y, tw.angular.z = cmd[0], cmd[1], cmd[2]
        self.pub_cmd.publish(tw)
        self.pub_cycle.publish(Float64(data=float(cmd[3])))

    @property
    def script_time(self):
        return 0.0 if self.t0 is None else self.now - self.t0

    def fell(self):
        od = np.array(self.odom)
        if od.shape[0] == 0:
            return True
        return bool(od[0, 3] - od[:, 3].min() > 0.15 or od[:, 4].max() > math.radians(20))


def run_system(schedule, duration, out_dir, sim_params=None, manager_params=None,
               timeout_factor=8.0, domain_id=None):
    """Run the 4 walking nodes for ``duration`` [s] of simulated script time; returns the
    Probe (already shut down, its records kept) and the wall time [s] of the script."""
    os.makedirs(out_dir, exist_ok=True)
    domain = domain_id if domain_id is not None else private_domain_id()
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    specs = []
    for s in WALKING_NODES:
        params = {}
        if s.name == "h7_sim_bridge":
            params.update(sim_params or {})
        if s.name == "trajectory_manager":
            params.update(manager_params or {})
        specs.append(NodeSpec(s.name, s.module, s.package, s.config, params))
    group = NodeGroup(specs, domain, os.path.join(out_dir, "logs"))
    # SIGTERM must unwind through the finally below, which stops every node process.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    rclpy.init()
    probe = Probe(schedule)
    wall0 = None
    try:
        group.start_all()
        deadline = time.monotonic() + 60.0 + timeout_factor * duration
        while time.monotonic() < deadline:
            rclpy.spin_once(probe, timeout_sec=0.02)
            if wall0 is None and probe.t0 is not None:
                wall0 = time.monotonic()
            if probe.script_time >= duration:
                break
            if not all(group.alive().values()):
                break
        wall = time.monotonic() - (wall0 or time.monotonic())
    finally:
        probe.destroy_node()
        rclpy.try_shutdown()
        group.stop()
    return probe, wall


def period_stats(wall_times, nominal):
    """Statistics [s] of the periods between successive wall times; 'missed' counts periods
    longer than 2 nominal periods (at least one tick missed its slot)."""
    d = np.diff(np.asarray(wall_times))
    if d.size == 0:
        return {}
    return {"median_s": float(np.median(d)), "p99_s": float(np.percentile(d, 99)),
            "max_s": float(d.max()), "missed": int(np.count_nonzero(d > 2 * nominal)),
            "count": int(d.size)}
