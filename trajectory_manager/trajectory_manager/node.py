"""rclpy node ``trajectory_manager``: messages and parameters in, the core manager does the rest.

Subscribes /clock (drives the update), /walking/joint_trajectory + /walking/trajectory_info
(paired by start time), /walking/desired_zmp, /walking/root_trajectory, /joint_states
(watchdog). Publishes /walking/generation_request, /joint_commands (1 kHz references in chunks
ahead of sim time), /balancer/reference (the desired ZMP over each chunk for the robot's
balancer),
/walking/executed, /walking/phase, /zmp/desired, /diagnostics. See docs/interfaces.md and
README.md of this package. Run: ``ros2 run trajectory_manager trajectory_manager_node`` or
``python -m trajectory_manager.node --ros-args --params-file config/trajectory_manager.yaml``.
"""

import array
import collections
import dataclasses
import math
import sys
import time

import numpy as np
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, PoseStamped, WrenchStamped
from h7_description import JOINT_NAMES, referenced_base_attitude, urdf_path
from nav_msgs.msg import Path
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Header, String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from walking_common.messages import seconds_to_stamp as to_stamp
from walking_common.messages import stamp_to_seconds as to_sec
from walking_common.node_util import run_node

from .acceptance import Reason
from .errors import InvalidParameter, MalformedTrajectory, TrajectoryManagerError
from .fall_reaction import is_fall
from .info import parse_info
from .leg_odometry import (SIDES, SOLE_FRAMES, InvalidMeasurement, LegOdometry,
                           OdometryParams, SoleKinematics, matrix_to_quat)
from .manager import TrajectoryManager
from .pairing import AnswerPairing, answer_key
from .params import flat_defaults, from_flat
from .store import make_trajectory
from .streaming import ChunkStreamer, TickStats

NODE_NAME = "trajectory_manager"
#: Parameters fixed at start (the command publisher is made once).
START_ONLY = ("command_topic",)
LEVEL_BYTES = {"OK": DiagnosticStatus.OK, "WARN": DiagnosticStatus.WARN,
               "ERROR": DiagnosticStatus.ERROR, "STALE": DiagnosticStatus.STALE}
#: A jump of simulated time backwards by more than this means the simulation restarted [s].
TIME_RESET_THRESHOLD = 1.0
#: /imu and sole wrench samples kept to pair with /joint_states of the same stamp (odometry).
IMU_HISTORY = 50


def _darray(row):
    """float64 numpy row -> array('d') (the fast path of rclpy's sequence<double> setter)."""
    out = array.array("d")
    out.frombytes(np.ascontiguousarray(row, dtype=np.float64).tobytes())
    return out


def trajectory_arrays(msg, max_points):
    """JointTrajectory -> (start [s], names, time_from_start (N,), positions, velocities).

    Raises MalformedTrajectory on ragged or oversized point lists.
    """
    points = msg.points
    n = len(points)
    if n > max_points:
        raise MalformedTrajectory("samples", n, f"more than max_trajectory_points={max_points}")
    width = len(msg.joint_names)
    for label in ("positions", "velocities"):
        lengths = {len(getattr(p, label)) for p in points}
        if lengths and lengths != {width}:
            raise MalformedTrajectory("shape", sorted(lengths)[0],
                                      f"{label} per point, expected {width}")
    tfs = np.array([to_sec(p.time_from_start) for p in points], dtype=float)
    pos = np.array([p.positions for p in points], dtype=float).reshape(n, width)
    vel = np.array([p.velocities for p in points], dtype=float).reshape(n, width)
    return to_sec(msg.header.stamp), list(msg.joint_names), tfs, pos, vel


def _nearest(samples, t):
    """The value of (stamp, value) ``samples`` nearest to ``t`` (an exact stamp first), or
    None if there are none."""
    best, gap = None, math.inf
    for ts, value in reversed(samples):
        d = abs(ts - t)
        if d < gap:
            best, gap = value, d
        if ts < t - 1e-6:
            break
    return best


def _odometry_defaults():
    """odometry.* parameter name -> default (leg_odometry.OdometryParams)."""
    return {f.name: f.default for f in dataclasses.fields(OdometryParams)}


def _urdf_text():
    with open(urdf_path()) as f:
        return f.read()


def measured_soles_message(est, stamp):
    """/walking/measured_soles (nav_msgs/Path, docs/interfaces.md) of a SoleEstimate: poses[0]
    the stance sole, poses[1] the other (frame_id l_sole / r_sole), poses[2] base_link; all in
    odom, stamped with the /joint_states sample ``stamp``."""
    out = Path()
    out.header.stamp = stamp
    out.header.frame_id = "odom"
    k = SIDES.index(est.stance)
    rows = [(SOLE_FRAMES[SIDES[k]], est.sole_positions[k], est.sole_rotations[k]),
            (SOLE_FRAMES[SIDES[1 - k]], est.sole_positions[1 - k], est.sole_rotations[1 - k]),
            ("base_link", est.base_position, est.base_rotation)]
    for frame, pos, rot in rows:
        ps = PoseStamped()
        ps.header.stamp = stamp
        ps.header.frame_id = frame
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = (float(v) for v in pos)
        o = ps.pose.orientation
        o.x, o.y, o.z, o.w = (float(v) for v in matrix_to_quat(rot))
        out.poses.append(ps)
    return out


class TrajectoryManagerNode(Node):
    """The trajectory manager node: it converts messages and parameters; the state lives in
    the cores (TrajectoryManager, AnswerPairing, ChunkStreamer, LegOdometry)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        for name, default in flat_defaults().items():
            self.declare_parameter(name, default)
        self.manager_params, self.pub_params = from_flat(self._param_values())
        self.manager = TrajectoryManager(self.manager_params)
        self.streamer = ChunkStreamer(self.manager_params.stream)
        self._request_wall = {}  # answer_key(t2) -> wall time the request went out
        self._asked_wall = {}    # the same, kept until the answer is in (delivery delay)
        self.stats = TickStats()
        self._sim_now = None
        self._last_executed = -math.inf
        self._last_zmp = -math.inf
        self._last_phase_pub = -math.inf
        self._last_stats = time.monotonic()
        self.pairing = AnswerPairing(self.pub_params.pairing_grace, TIME_RESET_THRESHOLD)
        self._dropped_inputs = 0
        self._stall_time, self._stall_wall = None, time.monotonic()
        self.resends = 0          # buffered references sent again because sim time stood still
        for name, default in _odometry_defaults().items():
            self.declare_parameter(f"odometry.{name}", default)
        self.odometry_params = self._odometry_params()
        self.odometry = LegOdometry(SoleKinematics(_urdf_text(), JOINT_NAMES),
                                    self.odometry_params)
        self._imu_orientation = None      # last /imu orientation (x, y, z, w)
        self._referenced_attitude = None  # (3, 3) base attitude the references give, or None
        # Recent sensor samples (stamp [s], value) to pair with /joint_states by stamp.
        self._imu_recent = collections.deque(maxlen=IMU_HISTORY)
        self._force_recent = [collections.deque(maxlen=IMU_HISTORY) for _ in SIDES]
        self._odometry_pending = None     # (stamp, q (36,), header stamp) waiting for its IMU
        self._joint_order = (None, None)  # (names tuple, index array into JOINT_NAMES order)
        self._last_soles_pub = -math.inf
        self.add_on_set_parameters_callback(self._on_set_parameters)

        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        clock_qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.pub_request = self.create_publisher(Header, "/walking/generation_request", reliable)
        self.pub_commands = self.create_publisher(
            JointTrajectory, self.manager_params.stream.command_topic,
            QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
        self.pub_executed = self.create_publisher(JointState, "/walking/executed", 10)
        self.pub_phase = self.create_publisher(String, "/walking/phase", reliable)
        self.pub_zmp = self.create_publisher(PointStamped, "/zmp/desired", 10)
        self.pub_balancer = self.create_publisher(
            Path, "/balancer/reference",
            QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", reliable)
        g = self._guard
        self.create_subscription(ClockMsg, "/clock", g(self._on_clock), clock_qos)
        self._sub_traj = self.create_subscription(JointTrajectory, "/walking/joint_trajectory",
                                                  g(self._on_trajectory), reliable)
        self.create_subscription(DiagnosticStatus, "/walking/trajectory_info", g(self._on_info),
                                 reliable)
        self.create_subscription(Path, "/walking/desired_zmp", g(self._on_zmp), reliable)
        self.create_subscription(Path, "/walking/root_trajectory", g(self._on_root), reliable)
        self.create_subscription(JointState, "/joint_states", g(self._on_joint_states),
                                 qos_profile_sensor_data)
        self.create_subscription(Imu, "/imu", g(self._on_imu), qos_profile_sensor_data)
        for k, side in enumerate(SIDES):
            self.create_subscription(WrenchStamped, f"/{SOLE_FRAMES[side]}/wrench",
                                     g(self._sole_wrench_callback(k)), qos_profile_sensor_data)
        self.pub_soles = self.create_publisher(Path, "/walking/measured_soles", 10)
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.timer = self.create_timer(self.pub_params.wall_timer_period, g(self._on_timer),
                                       clock=self._steady)
        self.get_logger().info(
            f"trajectory manager up: budget {self.manager_params.schedule.generation_budget} s, "
            f"lookahead {self.manager_params.stream.lookahead} s, "
            f"chunk {self.manager_params.stream.chunk_duration} s")

    # ------------------------------------------------------------ parameters
    def _param_values(self, changes=()):
        values = {name: self.get_parameter(name).value for name in flat_defaults()}
        for p in changes:
            if p.name in values:
                values[p.name] = p.value
        return values

    def _odometry_params(self, changes=()):
        values = {name: self.get_parameter(f"odometry.{name}").value
                  for name in _odometry_defaults()}
        for p in changes:
            if p.name.startswith("odometry.") and p.name[9:] in values:
                values[p.name[9:]] = p.value
        for name, default in _odometry_defaults().items():
            v = values[name]
            if isinstance(default, bool) != isinstance(v, bool) or (
                    isinstance(default, float) and not isinstance(v, (int, float))) or (
                    isinstance(default, str) and not isinstance(v, str)):
                raise InvalidParameter(f"odometry.{name}", v, f"a {type(default).__name__}")
            values[name] = float(v) if isinstance(default, float) else v
        return OdometryParams(**values).validate()

    def _on_set_parameters(self, changes):
        fixed = [c.name for c in changes if c.name in START_ONLY
                 and c.value != self.get_parameter(c.name).value]
        if fixed:
            return SetParametersResult(successful=False,
                                       reason=f"{fixed} only take effect at start")
        try:
            manager_params, pub_params = from_flat(self._param_values(changes))
            odometry_params = self._odometry_params(changes)
            self.manager.set_params(manager_params)
        except InvalidParameter as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if odometry_params != self.odometry_params:
            self.odometry_params = odometry_params
            self.odometry = LegOdometry(self.odometry.kin, odometry_params)
        self.manager_params, self.pub_params = manager_params, pub_params
        self.streamer.params = manager_params.stream
        self.pairing.grace = pub_params.pairing_grace
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------ helpers
    def _guard(self, callback):
        """Wrap a callback so that no input, however bad, can raise out of spin()."""
        def guarded(*args):
            try:
                callback(*args)
            except Exception as exc:  # noqa: BLE001 - logged, input dropped, node keeps going
                self._warn(f"{callback.__name__} failed: {exc!r}")
        return guarded

    def _warn(self, text):
        self._dropped_inputs += 1
        self.get_logger().warning(text, throttle_duration_sec=self.pub_params.log_throttle_period)

    def _now(self):
        """Current simulated time [s] (the last /clock, or the node clock before one)."""
        if self._sim_now is None:
            return self.get_clock().now().nanoseconds * 1e-9
        return self._sim_now

    # ------------------------------------------------------------ inputs
    def _on_clock(self, msg):
        t = to_sec(msg.clock)
        if self._sim_now is not None and t < self._sim_now - TIME_RESET_THRESHOLD:
            self.get_logger().warning(f"sim time went back {self._sim_now:.3f} -> {t:.3f} s:"
                                      " restarting the manager")
            self.manager = TrajectoryManager(self.manager_params)
            self.streamer = ChunkStreamer(self.manager_params.stream)
            self.pairing.clear()
            self._asked_wall.clear()
            self._last_executed = self._last_zmp = -math.inf
            self.odometry.reset()
            self._imu_recent.clear()
            for f in self._force_recent:
                f.clear()
            self._odometry_pending = None
            self._last_soles_pub = -math.inf
        self._sim_now = t
        self._update()

    def _on_timer(self):
        wall = time.monotonic()
        now = self._now()
        if now != self._stall_time:
            self._stall_time, self._stall_wall = now, wall
        elif wall - self._stall_wall >= self.pub_params.stall_resend_period:
            self._stall_wall = wall
            self.streamer.rewind(now, now)
            self.resends += 1
        self._update()
        if wall - self._last_phase_pub >= self.pub_params.phase_period:
            self._publish_phase()
        if wall - self._last_stats >= self.pub_params.stats_period:
            self._publish_stats()

    def _on_joint_states(self, msg):
        stamp = to_sec(msg.header.stamp)
        self.manager.feedback(self._now(), time.monotonic(),
                              stamp if math.isfinite(stamp) and stamp > 0.0 else None)
        if self.odometry_params.enabled and self._imu_orientation is not None:
            self._update_odometry(msg, stamp)

    def _update_odometry(self, msg, stamp):
        """Leg odometry (leg_odometry.py) on a /joint_states sample every
        odometry.publish_period, with the /imu and sole forces of its stamp (_run_odometry),
        published on /walking/measured_soles."""
        if stamp - self._last_soles_pub < self.odometry_params.publish_period - 1e-9 \
                and stamp >= self._last_soles_pub:
            return
        names = tuple(msg.name)
        if names != self._joint_order[0]:
            where = {n: k for k, n in enumerate(names)}
            missing = [n for n in JOINT_NAMES if n not in where]
            if missing:
                self._warn(f"/joint_states lacks {missing[:3]}...: no leg odometry")
                return
            self._joint_order = (names, np.array([where[n] for n in JOINT_NAMES], int))
        q = np.asarray(msg.position, float)
        if q.shape != (len(names),):
            self._warn(f"/joint_states with {len(names)} names, {q.shape[0]} positions: "
                       "no leg odometry")
            return
        if self._odometry_pending is not None:
            self._run_odometry(final=True)   # its IMU never came: the nearest one
        self._odometry_pending = (stamp, q[self._joint_order[1]], msg.header.stamp)
        self._last_soles_pub = stamp
        self._run_odometry()

    def _run_odometry(self, final=False):
        """The pending /joint_states sample with the /imu and sole forces of the same stamp
        (the simulator stamps a tick's sensors alike; callbacks may come in any order, and a
        few ticks of difference turn the whole estimate while the robot turns). Waits for
        them unless ``final`` or a later one already came (then the nearest in time)."""
        stamp, q, header_stamp = self._odometry_pending
        imu = _nearest(self._imu_recent, stamp)
        forces = [_nearest(f, stamp) for f in self._force_recent]
        later = all(d and d[-1][0] >= stamp - 1e-6
                    for d in (self._imu_recent, *self._force_recent))
        ready = imu is not None and None not in forces
        if not (final or later):
            return
        self._odometry_pending = None
        if not ready:
            return    # no IMU or sole force at all yet
        try:
            est = self.odometry.update(stamp, q, imu, forces)
        except InvalidMeasurement as exc:
            self._warn(f"leg odometry: {exc}")
            return
        self.pub_soles.publish(measured_soles_message(est, header_stamp))

    def _sole_wrench_callback(self, k):
        def on_wrench(msg):
            fz = msg.wrench.force.z
            if math.isfinite(fz):
                self._force_recent[k].append((to_sec(msg.header.stamp), float(fz)))
                if self._odometry_pending is not None:
                    self._run_odometry()
        on_wrench.__name__ = f"_on_{SIDES[k]}_sole_wrench"
        return on_wrench

    def _on_imu(self, msg):
        o = msg.orientation
        if all(math.isfinite(v) for v in (o.x, o.y, o.z, o.w)):
            self._imu_orientation = (o.x, o.y, o.z, o.w)
            self._imu_recent.append((to_sec(msg.header.stamp), self._imu_orientation))
            if self._odometry_pending is not None:
                self._run_odometry()
        if self.manager.fallen is not None:
            return
        fallen, reason = is_fall((o.x, o.y, o.z, o.w), self.manager_params.fall,
                                 self._referenced_attitude)
        if fallen:
            self.get_logger().error(f"fall detected at {self._now():.3f} s: {reason}: "
                                    "safe_stop, no more walking commands")
            self.manager.fall(self._now(), reason)

    def _on_info(self, msg):
        now = self._now()
        values = {str(kv.key): str(kv.value) for kv in msg.values}
        try:
            info = parse_info(msg.level, values)
        except (MalformedTrajectory, ValueError, TypeError) as exc:
            self._warn(f"dropping trajectory info: {exc}")
            start = _float_or_nan(values.get("start_time"))
            if math.isfinite(start) and self.manager.is_requested(start):
                self.manager.offer_malformed(exc, start, now, values.get("trajectory_id", ""))
                self.pairing.drop(start, now)
            return
        if self.pairing.is_dropped(info.start_time):
            return
        if not info.ok:  # WARN: nothing to do; ERROR: refused. No trajectory follows.
            self.manager.offer_answer(info, now)
            self.pairing.drop(info.start_time, now)
            return
        if not self.manager.is_requested(info.start_time):
            self._reject_unrequested(info.start_time, now, info.trajectory_id)
            return
        self._offer(self.pairing.info(info, now, time.monotonic()))

    def _on_trajectory(self, msg):
        now = self._now()
        start = to_sec(msg.header.stamp)
        if self.pairing.is_dropped(start):
            self._warn(f"discarding trajectory for {start:.6f} s: its answer was dropped")
            return
        try:
            data = trajectory_arrays(msg, self.pub_params.max_trajectory_points)
        except (MalformedTrajectory, ValueError, TypeError) as exc:
            data = exc if isinstance(exc, MalformedTrajectory) else MalformedTrajectory(
                "shape", type(exc).__name__, str(exc))
        if not self.manager.is_requested(start):
            self._reject_unrequested(start, now)
            return
        self._offer(self.pairing.trajectory(start, data, now, time.monotonic()))

    def _reject_unrequested(self, start, now, trajectory_id=""):
        """Report an answer for a start time never requested (once per answer)."""
        self._warn(f"dropping answer for {start:.6f} s: no request for it")
        self.manager.reject(Reason.NOT_REQUESTED, start, now, trajectory_id,
                            "no generation request for this start time")
        if math.isfinite(start):
            self.pairing.drop(start, now)

    def _on_zmp(self, msg):
        try:
            start = to_sec(msg.header.stamp)
            times = np.array([to_sec(p.header.stamp) for p in msg.poses], dtype=float)
            xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses],
                          dtype=float).reshape(-1, 2)
            if times.size == 0 or not (np.isfinite(times).all() and np.isfinite(xy).all()):
                raise MalformedTrajectory("zmp", times.size, "empty or non-finite")
            if not self.manager.attach_zmp(start, times, xy):
                self.pairing.hold("zmp", start, (start, times, xy))
        except (TrajectoryManagerError, ValueError, TypeError) as exc:
            self._warn(f"dropping desired ZMP: {exc}")

    def _on_root(self, msg):
        try:
            start = to_sec(msg.header.stamp)
            times = np.array([to_sec(p.header.stamp) for p in msg.poses], dtype=float)
            poses = np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z,
                               p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z,
                               p.pose.orientation.w] for p in msg.poses],
                             dtype=float).reshape(-1, 7)
            if times.size == 0 or not (np.isfinite(times).all() and np.isfinite(poses).all()):
                raise MalformedTrajectory("root", times.size, "empty or non-finite")
            if not self.manager.attach_root(start, times, poses):
                self.pairing.hold("root", start, (start, times, poses))
        except (TrajectoryManagerError, ValueError, TypeError) as exc:
            self._warn(f"dropping root trajectory: {exc}")

    def _offer(self, paired):
        """Offer the manager an answer whose halves are both in (pairing.PairedAnswer; None:
        still waiting)."""
        if paired is None:
            return
        start, data, info, arrival = paired.start, paired.data, paired.info, paired.arrival
        p = self.manager_params.acceptance
        try:
            if isinstance(data, MalformedTrajectory):
                raise data
            _, names, tfs, pos, vel = data
            traj = make_trajectory(info.trajectory_id, start, tfs, pos, vel,
                                   info.next_connection_time, info.end_time, info.connected_to,
                                   joint_names=names, acceptance=p,
                                   time_tolerance=p.time_tolerance)
        except MalformedTrajectory as exc:
            self._warn(f"dropping trajectory {info.trajectory_id} at {start:.6f} s: {exc}")
            self.manager.offer_malformed(exc, start, arrival, info.trajectory_id)
            return
        decision = self.manager.offer(traj, arrival)
        if decision.accepted:
            self.streamer.rewind(traj.start_time, self._now())
            zmp = self.pairing.take("zmp", start)
            if zmp is not None:
                self.manager.attach_zmp(*zmp)
            root = self.pairing.take("root", start)
            if root is not None:
                self.manager.attach_root(*root)
        else:
            self._warn(f"dropping trajectory {traj.trajectory_id} at {start:.6f} s: "
                       f"{decision.reason.value} {decision.detail}")
        self._publish_delivery(start, info, decision)   # (a report: after the splice)

    def _publish_delivery(self, start, info, decision):
        """/diagnostics ``trajectory_manager: delivery``: wall time from the generation
        request to the later half of its answer, the generator's own compute time (its
        ``compute_wall_s``) and their difference, the delivery delay (DDS, the footprint
        round trip, queues) [s]."""
        asked = self._asked_wall.pop(answer_key(info.start_time), None)
        arrived = self.pairing.arrival_wall(start)
        if asked is None or arrived is None:
            return
        total = arrived - asked
        compute = _float_or_nan(info.values.get("compute_wall_s"))
        delivery = total - compute if math.isfinite(compute) else total
        # The hops, from the generator's monotonic stamps (one host): request out -> in at the
        # generator, answer out -> in here; the rest is the footprint round trip.
        received = _float_or_nan(info.values.get("request_received_wall"))
        published = _float_or_nan(info.values.get("published_wall"))
        values = {"start_time": f"{info.start_time:.6f}", "trajectory_id": info.trajectory_id,
                  "reason": decision.reason.value,
                  "request_to_answer_wall_s": f"{total:.6f}",
                  "compute_wall_s": f"{compute:.6f}",
                  "delivery_delay_wall_s": f"{delivery:.6f}",
                  "request_hop_wall_s": f"{received - asked:.6f}",
                  "answer_hop_wall_s": f"{arrived - published:.6f}"}
        self.pub_diag.publish(DiagnosticArray(
            header=Header(stamp=to_stamp(self._now())),
            status=[_status(f"{NODE_NAME}: delivery", "OK", "request to answer", values)]))

    def _hold_at(self, wall):
        """With wait_for_generation: the earliest t2 of the requests still open and issued
        less than generation_wait_timeout ago (wall), where streaming pauses; else None."""
        p = self.manager_params.stream
        if not p.wait_for_generation:
            return None
        open_t2 = {answer_key(r.t2): r.t2 for r in self.manager.scheduler.open_requests()}
        for key in [k for k in self._request_wall if k not in open_t2]:
            del self._request_wall[key]
        waiting = [t2 for key, t2 in open_t2.items()
                   if wall - self._request_wall.get(key, wall) < p.generation_wait_timeout]
        return min(waiting) if waiting else None

    def _purge_unpaired(self, now):
        """Half answers whose other half did not come within pairing_grace are late."""
        for late in self.pairing.purge(now):
            self.manager.reject(Reason.LATE, late.start, late.arrival, late.trajectory_id,
                                late.detail)

    # ------------------------------------------------------------ the update
    def _update(self):
        now = self._now()
        wall = time.monotonic()
        hold = self._hold_at(wall)
        if hold is not None and now >= hold - self.manager_params.stream.lookahead:
            # Lockstep: the simulator has run up to the references held back for an open
            # request and waits for us, so its silence is ours, not lost feedback (bounded by
            # generation_wait_timeout). Without this, any hold longer than
            # feedback_timeout_wall (a slow or dead generator) tripped safe_stop, which then
            # dropped the answer the hold was waiting for.
            self.manager.feedback(now, wall)
        # A request is only worth sending once a generator hears it and can answer (at
        # start-up the first ones went out before discovery and expired as ``missing``).
        present = (self.pub_request.get_subscription_count() > 0
                   and self._sub_traj.get_publisher_count() > 0)
        for req in self.manager.update(now, wall, present):
            self._request_wall[answer_key(req.t2)] = wall
            self._asked_wall[answer_key(req.t2)] = wall
            while len(self._asked_wall) > 64:   # answers that never came
                del self._asked_wall[next(iter(self._asked_wall))]
            self.pub_request.publish(Header(stamp=to_stamp(req.t2), frame_id=req.connected_to))
            self.get_logger().info(f"generation request for t2 = {req.t2:.3f} s "
                                   f"(continues {req.connected_to or 'standing'!r})")
        self._purge_unpaired(now)
        for window in self.streamer.due(now, self._hold_at(wall)):
            t0 = time.perf_counter()
            chunk = self.manager.reference_chunk(window.t_from, window.n_ticks)
            self.pub_commands.publish(self._chunk_msg(chunk))
            self._publish_balancer_reference(window.t_from, window.n_ticks)
            self.stats.record(time.monotonic(), time.perf_counter() - t0)
        if now - self._last_executed >= self.pub_params.executed_period - 1e-9:
            self._last_executed = now
            self._publish_executed(now)
        if now - self._last_zmp >= self.pub_params.zmp_period - 1e-9:
            self._last_zmp = now
            self._publish_zmp(now)
        events = self.manager.drain_events()
        if events:
            if any(e.kind == "phase" for e in events):
                self._publish_phase()
            self.pub_diag.publish(DiagnosticArray(
                header=Header(stamp=to_stamp(now)),
                status=[_status(f"{NODE_NAME}: {e.kind}", e.level, e.message, e.values)
                        for e in events]))

    # ------------------------------------------------------------ outputs
    def _chunk_msg(self, chunk):
        stream = self.manager_params.stream
        tick_ns = int(round(stream.tick * 1e9))
        points = []
        for k in stream.point_ticks(chunk.times.shape[0]):
            sec, nsec = divmod(k * tick_ns, 1_000_000_000)
            points.append(JointTrajectoryPoint(
                positions=_darray(chunk.positions[k]), velocities=_darray(chunk.velocities[k]),
                time_from_start=Duration(sec=sec, nanosec=nsec)))
        return JointTrajectory(header=Header(stamp=to_stamp(chunk.times[0])),
                               joint_names=list(JOINT_NAMES), points=points)

    def _publish_balancer_reference(self, t_from, n_ticks):
        """The desired ZMP in the planned base_link frame over a chunk's span (its samples
        every balancer_reference_period; none where no ZMP or root poses are known)."""
        p = self.manager_params.stream
        n = max(1, int(round(n_ticks * p.tick / p.balancer_reference_period)))
        times = t_from + p.balancer_reference_period * np.arange(n + 1)
        z = self.manager.zmp_in_base_at(times)
        ok = np.isfinite(z).all(axis=1)
        if not ok.any():
            return
        msg = Path(header=Header(stamp=to_stamp(times[0]), frame_id="base_link"))
        for t, zk in zip(times[ok], z[ok]):
            ps = PoseStamped(header=Header(stamp=to_stamp(t), frame_id="base_link"))
            ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = (float(v) for v in zk)
            ps.pose.orientation.w = 1.0
            msg.poses.append(ps)
        self.pub_balancer.publish(msg)

    def _publish_executed(self, now):
        ref = self.manager.reference_at(np.array([now]))
        # The fall reaction's referenced base attitude, refreshed at the executed period.
        fk = self.odometry.kin.solve(ref.positions[0])
        soles = [fk[SOLE_FRAMES[s]] for s in SIDES]
        self._referenced_attitude = referenced_base_attitude([p for p, _ in soles],
                                                             [r for _, r in soles])
        self.pub_executed.publish(JointState(
            header=Header(stamp=to_stamp(now)), name=list(JOINT_NAMES),
            position=_darray(ref.positions[0]), velocity=_darray(ref.velocities[0])))

    def _publish_zmp(self, now):
        z = self.manager.zmp_at(np.array([now]))[0]
        if np.isfinite(z).all():
            msg = PointStamped(header=Header(stamp=to_stamp(now), frame_id="odom"))
            msg.point.x, msg.point.y = float(z[0]), float(z[1])
            self.pub_zmp.publish(msg)

    def _publish_phase(self):
        self._last_phase_pub = time.monotonic()
        self.pub_phase.publish(String(data=self.manager.phase.value))

    def _publish_stats(self):
        self._last_stats = time.monotonic()
        values = {k: f"{v:.6g}" for k, v in self.stats.snapshot().items()}
        values["starved"] = str(self.streamer.starved)
        values["dropped_inputs"] = str(self._dropped_inputs)
        values["resends"] = str(self.resends)
        values["phase"] = self.manager.phase.value
        self.stats.reset_window()
        self.pub_diag.publish(DiagnosticArray(
            header=Header(stamp=to_stamp(self._now())),
            status=[_status(f"{NODE_NAME}: ticks", "OK", "chunk send statistics", values)]))


def _float_or_nan(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def _status(name, level, message, values):
    return DiagnosticStatus(level=LEVEL_BYTES[level], name=name, message=message,
                            hardware_id="h7",
                            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])


def main(args=None):
    """Init, spin until Ctrl-C / SIGTERM, shut down cleanly (exit code 0)."""
    return run_node(TrajectoryManagerNode, args, name="trajectory_manager")

if __name__ == "__main__":
    sys.exit(main())
