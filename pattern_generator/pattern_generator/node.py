"""pattern_generator_node: generation requests -> validated 3-step trajectories (Figure 6).

On /walking/generation_request (stamp = connection time t2, frame_id = the trajectory executing
at t2) the node takes the state of that trajectory at t2 (or the standing state), asks the
footprint planner for the footprints (/walking/plan_request -> /walking/footprints), generates
and validates the trajectory and publishes it with its info, or publishes why it refused. All
of that is ``online_generator.OnlineGenerator`` (no ROS); this node converts its inputs and
outputs to messages. Topics and message encodings: docs/interfaces.md. Parameters:
config/pattern_generator.yaml.
"""

import math
import time

from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import InertiaStamped, PoseStamped, Vector3
from nav_msgs.msg import Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Header, String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from walking_common.messages import (quaternion_from_rpy, seconds_to_stamp, stamp_to_seconds,
                                     yaw_from_quaternion)
from walking_common.node_util import ParameterGroups, run_node

import h7_description as h7

from .errors import PatternGeneratorError
from .online import parameter_groups, publish_indices
from .online_generator import (SOLE_SIDES, TRAJECTORY_STATUS, Answer, OnlineGenerator, PlanAsk,
                               Publish, Statuses)

NODE_NAME = "pattern_generator"
SIDE_SOLES = {v: k for k, v in SOLE_SIDES.items()}
QUEUE = 10
#: Period [s] of the desired ZMP and torso path samples published with each trajectory (the
#: manager resamples them at its own rates).
PATH_SAMPLE_PERIOD = 0.02


def _stamp_ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class PatternGeneratorNode(Node):
    """Generates, validates and publishes the trajectory for every generation request."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self._log_times = {}
        self.params = ParameterGroups(self, parameter_groups(), self._apply_parameters,
                                      errors=(PatternGeneratorError,))
        self.online = OnlineGenerator(self.params.build(), self._warn,
                                      self.get_logger().info)
        g = self._guard
        self.create_subscription(Header, "/walking/generation_request", g(self._on_request),
                                 QUEUE)
        self.create_subscription(Path, "/walking/footprints", g(self._on_footprints), QUEUE)
        self.create_subscription(Vector3, "/walking/torso_posture", g(self._on_posture), QUEUE)
        self.create_subscription(String, "/walking/arm_posture", g(self._on_arm_posture),
                                 QUEUE)
        self.create_subscription(InertiaStamped, "/walking/payload", g(self._on_payload), QUEUE)
        self.create_subscription(DiagnosticArray, "/diagnostics", g(self._on_diagnostics),
                                 QoSProfile(depth=50))
        self.create_subscription(Path, "/walking/measured_soles", g(self._on_measured_soles),
                                 QUEUE)
        self.create_subscription(JointState, "/walking/executed", g(self._on_executed), QUEUE)
        self.pub_plan = self.create_publisher(Path, "/walking/plan_request", QUEUE)
        self.pub_traj = self.create_publisher(JointTrajectory, "/walking/joint_trajectory", QUEUE)
        self.pub_info = self.create_publisher(DiagnosticStatus, "/walking/trajectory_info", QUEUE)
        self.pub_root = self.create_publisher(Path, "/walking/root_trajectory", QUEUE)
        self.pub_zmp = self.create_publisher(Path, "/walking/desired_zmp", QUEUE)
        self.pub_fp = self.create_publisher(Path, "/walking/planned_footprints", QUEUE)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", QUEUE)
        # A steady (wall) timer: in lockstep the manager holds simulated time while it waits
        # for our answer, so a sim-time timer would not fire to time out a lost plan request.
        self.create_timer(0.01, g(self._on_timer),
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        cfg = self.online.cfg
        self.get_logger().info(f"pattern generator ready (dt {cfg.dt} s, "
                               f"{cfg.max_iterations} iterations max)")

    def _apply_parameters(self, groups):
        """A validated parameter change (raises ValueError to refuse it)."""
        self.online.configure(groups)

    # -- helpers ----------------------------------------------------------------------------
    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _guard(self, callback):
        """Wrap a callback so that no input, however bad, can raise out of spin(): an
        unexpected error is logged (throttled) and that input dropped."""
        def guarded(*args):
            try:
                callback(*args)
            except Exception as exc:  # noqa: BLE001 - logged, input dropped, node keeps going
                self._warn(f"{callback.__name__} failed: {exc!r}", key=callback.__name__)
        return guarded

    def _warn(self, message, key=None):
        key = key or message.split(":")[0]
        now = time.monotonic()
        if now - self._log_times.get(key, -math.inf) >= self.online.settings.log_throttle:
            self._log_times[key] = now
            self.get_logger().warning(message)

    def _status(self, level, values, name=TRAJECTORY_STATUS, message=""):
        """DiagnosticStatus of ``level``: the core's int (0 OK, 1 WARN, 2 ERROR) or the byte."""
        if isinstance(level, int):
            level = bytes([level])
        st = DiagnosticStatus(level=level, name=name, hardware_id="h7", message=message)
        st.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        return st

    def _diagnostics(self, statuses):
        arr = DiagnosticArray(status=statuses)
        arr.header.stamp = self.get_clock().now().to_msg()
        self.pub_diag.publish(arr)

    def _emit(self, outputs):
        """Publish the core's outputs, in order."""
        for out in outputs:
            if isinstance(out, Answer):
                # trajectory_info, mirrored on /diagnostics
                st = self._status(out.level, out.values, message=out.values.get("reason", "ok"))
                self.pub_info.publish(st)
                self._diagnostics([st])
            elif isinstance(out, PlanAsk):
                self.pub_plan.publish(self._plan_request(out))
            elif isinstance(out, Statuses):
                self._diagnostics([self._status(level, values, name, message)
                                   for level, name, message, values in out.statuses])
            elif isinstance(out, Publish):
                self._publish(out.traj, out.values, out.wall_start)

    # -- inputs -----------------------------------------------------------------------------
    def _on_posture(self, msg):
        self.online.set_posture((msg.x, msg.y, msg.z))

    def _on_arm_posture(self, msg):
        self.online.set_arm_posture(msg.data)

    def _on_payload(self, msg):
        c = msg.inertia.com
        self.online.set_payload(msg.header.frame_id, msg.inertia.m, (c.x, c.y, c.z))

    def _on_diagnostics(self, msg):
        for st in msg.status:
            if st.name == "trajectory_manager: accepted":
                for kv in st.values:
                    if kv.key == "trajectory_id":
                        self.online.manager_accepted(kv.value)

    def _on_executed(self, msg):
        self.online.set_executed(msg.name, msg.position)

    def _on_measured_soles(self, msg):
        soles = {SOLE_SIDES[ps.header.frame_id]: (ps.pose.position.x, ps.pose.position.y,
                                                  yaw_from_quaternion(ps.pose.orientation))
                 for ps in msg.poses if ps.header.frame_id in SOLE_SIDES}  # not base_link
        self.online.set_measured_soles(stamp_to_seconds(msg.header.stamp), soles)

    def _on_request(self, msg):
        self._emit(self.online.request(
            stamp_to_seconds(msg.stamp), msg.frame_id, self._now(), time.monotonic(),
            planner_present=self.pub_plan.get_subscription_count() > 0))

    def _on_footprints(self, msg):
        wall = time.monotonic()
        landings = [(ps.header.frame_id, ps.pose.position.x, ps.pose.position.y,
                     yaw_from_quaternion(ps.pose.orientation), stamp_to_seconds(ps.header.stamp))
                    for ps in msg.poses]
        self._emit(self.online.footprints(_stamp_ns(msg.header.stamp), landings, self._now,
                                          wall))

    def _on_timer(self):
        self._emit(self.online.tick(self._now(), time.monotonic()))

    # -- outputs ----------------------------------------------------------------------------
    def _plan_request(self, ask):
        stamp = seconds_to_stamp(ask.key * 1e-9)
        req = Path()
        req.header.stamp = stamp
        req.header.frame_id = ask.frame
        for side, x, y, yaw in ask.poses:
            ps = PoseStamped()
            ps.header.frame_id = SIDE_SOLES[side]
            ps.header.stamp = stamp
            ps.pose.position.x, ps.pose.position.y = x, y
            quaternion_from_rpy(ps.pose.orientation, yaw)
            req.poses.append(ps)
        return req

    def _publish(self, traj, values, wall_start=None):
        """Publish an accepted trajectory: info, points, desired ZMP, root path, footprints.
        ``wall_start``: monotonic time [s] its footprints came in (compute_wall_s then counts
        up to the info's publication, message building included)."""
        stamp = seconds_to_stamp(traj.start_time)
        jt = JointTrajectory()
        jt.header.stamp = stamp
        jt.header.frame_id = "odom"
        jt.joint_names = list(h7.JOINT_NAMES)
        rel = traj.t - traj.t[0]
        for k in publish_indices(traj, self.online.settings.publish_period):
            ns = int(round(rel[k] * 1e9))
            jt.points.append(JointTrajectoryPoint(
                positions=traj.q[k].tolist(), velocities=traj.qd[k].tolist(),
                time_from_start=Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)))
        now = time.monotonic()
        if wall_start is not None:
            values["compute_wall_s"] = f"{now - wall_start:.6f}"
        values["published_wall"] = f"{now:.6f}"
        info = self._status(DiagnosticStatus.OK, values, message="ok")
        # Info first: the manager pairs the two by start time either way.
        self.pub_info.publish(info)
        self.pub_traj.publish(jt)
        self.pub_zmp.publish(self._path(traj, traj.zmp_desired, stamp))
        self.pub_root.publish(self._path(traj, traj.root_pos, stamp, traj.root_rpy))
        fp = Path()
        fp.header.stamp = stamp
        fp.header.frame_id = "odom"
        singles = [ph for ph in traj.timeline.phases if ph.kind == "single"]
        for st, ph in zip(traj.steps, singles):
            ps = PoseStamped()
            ps.header.frame_id = SIDE_SOLES[st.footprint.side]
            ps.header.stamp = seconds_to_stamp(traj.start_time + ph.end)
            ps.pose.position.x, ps.pose.position.y = st.footprint.x, st.footprint.y
            quaternion_from_rpy(ps.pose.orientation, st.footprint.yaw)
            fp.poses.append(ps)
        self.pub_fp.publish(fp)

    @staticmethod
    def _path(traj, xyz, stamp, rpy=None):
        """nav_msgs/Path of positions (N, 2 or 3), one sample every PATH_SAMPLE_PERIOD."""
        every = max(1, int(round(PATH_SAMPLE_PERIOD / traj.dt)))
        out = Path()
        out.header.stamp = stamp
        out.header.frame_id = "odom"
        for k in range(0, traj.t.size, every):
            ps = PoseStamped()
            ps.header.frame_id = "odom"
            ps.header.stamp = seconds_to_stamp(traj.t[k])
            ps.pose.position.x = float(xyz[k, 0])
            ps.pose.position.y = float(xyz[k, 1])
            ps.pose.position.z = float(xyz[k, 2]) if xyz.shape[1] > 2 else 0.0
            if rpy is not None:
                quaternion_from_rpy(ps.pose.orientation, rpy[k, 2], rpy[k, 0], rpy[k, 1])
            else:
                ps.pose.orientation.w = 1.0
            out.poses.append(ps)
        return out


def main(args=None):
    """Init with config/pattern_generator.yaml as the defaults, spin, shut down cleanly."""
    return run_node(PatternGeneratorNode, args, name="pattern_generator",
                    params=("pattern_generator", "pattern_generator.yaml"))

if __name__ == "__main__":
    raise SystemExit(main())
