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

import math
import sys
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PointStamped, WrenchStamped
from h7_description import JOINT_NAMES, referenced_base_attitude, urdf_path
from nav_msgs.msg import Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Header, String
from trajectory_msgs.msg import JointTrajectory
from walking_common.messages import seconds_to_stamp as to_stamp
from walking_common.messages import stamp_to_seconds as to_sec
from walking_common.node_util import ParameterGroups, run_node

from .answer_intake import AnswerIntake
from .errors import InvalidParameter, MalformedTrajectory
from .fall_reaction import is_fall
from .leg_odometry import SIDES, SOLE_FRAMES, SoleKinematics
from .manager import TrajectoryManager
from .messages import (balancer_reference_message, chunk_message, darray,
                       measured_soles_message, status, trajectory_arrays)
from .odometry_feed import OdometryFeed
from .params import node_params, parameter_groups
from .streaming import ChunkStreamer, TickStats

NODE_NAME = "trajectory_manager"
#: Parameters fixed at start (the command publisher is made once).
START_ONLY = ("command_topic",)
#: A jump of simulated time backwards by more than this means the simulation restarted [s].
TIME_RESET_THRESHOLD = 1.0


def _urdf_text():
    with open(urdf_path()) as f:
        return f.read()


class TrajectoryManagerNode(Node):
    """The trajectory manager node: it converts messages and parameters; the state lives in
    the cores (TrajectoryManager, AnswerPairing, ChunkStreamer, OdometryFeed); its messages are
    built in ``messages``."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.params = ParameterGroups(self, parameter_groups(), self._apply_parameters,
                                      read_only=START_ONLY, errors=(InvalidParameter,))
        self.manager_params, self.pub_params, odometry_params = node_params(self.params.build())
        self.manager = TrajectoryManager(self.manager_params)
        self.streamer = ChunkStreamer(self.manager_params.stream)
        self.stats = TickStats()
        self._sim_now = None
        self._last_executed = -math.inf
        self._last_zmp = -math.inf
        self._last_phase_pub = -math.inf
        self._last_stats = time.monotonic()
        self.intake = self._new_intake()
        self._dropped_inputs = 0
        self._stall_time, self._stall_wall = None, time.monotonic()
        self.resends = 0          # buffered references sent again because sim time stood still
        self.odometry = OdometryFeed(SoleKinematics(_urdf_text(), JOINT_NAMES),
                                     odometry_params, self._warn)
        self._referenced_attitude = None  # (3, 3) base attitude the references give, or None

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
    def _apply_parameters(self, groups):
        """Use validated parameter groups (raises InvalidParameter to refuse them)."""
        manager_params, pub_params, odometry_params = node_params(groups)
        self.manager.set_params(manager_params)
        self.odometry.reconfigure(odometry_params)
        self.manager_params, self.pub_params = manager_params, pub_params
        self.streamer.params = manager_params.stream
        self.intake.pairing.grace = pub_params.pairing_grace

    def _new_intake(self):
        return AnswerIntake(self.manager, self.streamer, self.pub_params.pairing_grace,
                            TIME_RESET_THRESHOLD, self._warn)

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
            self.intake = self._new_intake()
            self._last_executed = self._last_zmp = -math.inf
            self.odometry.reset()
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
        self._publish_soles(self.odometry.joints(stamp, msg.name, msg.position,
                                                 msg.header.stamp))

    def _sole_wrench_callback(self, k):
        def on_wrench(msg):
            self._publish_soles(self.odometry.force(k, to_sec(msg.header.stamp),
                                                    msg.wrench.force.z))
        on_wrench.__name__ = f"_on_{SIDES[k]}_sole_wrench"
        return on_wrench

    def _on_imu(self, msg):
        o = msg.orientation
        self._publish_soles(self.odometry.imu(to_sec(msg.header.stamp), (o.x, o.y, o.z, o.w)))
        if self.manager.fallen is not None:
            return
        fallen, reason = is_fall((o.x, o.y, o.z, o.w), self.manager_params.fall,
                                 self._referenced_attitude)
        if fallen:
            self.get_logger().error(f"fall detected at {self._now():.3f} s: {reason}: "
                                    "safe_stop, no more walking commands")
            self.manager.fall(self._now(), reason)

    def _on_info(self, msg):
        values = {str(kv.key): str(kv.value) for kv in msg.values}
        self._publish_delivery(self.intake.info(msg.level, values, self._now(),
                                                time.monotonic()))

    def _on_trajectory(self, msg):
        try:
            data = trajectory_arrays(msg, self.pub_params.max_trajectory_points)
        except (MalformedTrajectory, ValueError, TypeError) as exc:
            data = exc if isinstance(exc, MalformedTrajectory) else MalformedTrajectory(
                "shape", type(exc).__name__, str(exc))
        self._publish_delivery(self.intake.trajectory(to_sec(msg.header.stamp), data,
                                                      self._now(), time.monotonic()))

    def _on_zmp(self, msg):
        try:
            times = np.array([to_sec(p.header.stamp) for p in msg.poses], dtype=float)
            xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses],
                          dtype=float).reshape(-1, 2)
        except (ValueError, TypeError) as exc:
            self._warn(f"dropping desired ZMP: {exc}")
            return
        self.intake.zmp(to_sec(msg.header.stamp), times, xy)

    def _on_root(self, msg):
        try:
            times = np.array([to_sec(p.header.stamp) for p in msg.poses], dtype=float)
            poses = np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z,
                               p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z,
                               p.pose.orientation.w] for p in msg.poses],
                             dtype=float).reshape(-1, 7)
        except (ValueError, TypeError) as exc:
            self._warn(f"dropping root trajectory: {exc}")
            return
        self.intake.root(to_sec(msg.header.stamp), times, poses)

    def _publish_delivery(self, values):
        """/diagnostics ``trajectory_manager: delivery`` of a decided answer (answer_intake)."""
        if values is not None:
            self.pub_diag.publish(DiagnosticArray(
                header=Header(stamp=to_stamp(self._now())),
                status=[status(f"{NODE_NAME}: delivery", "OK", "request to answer", values)]))

    # ------------------------------------------------------------ the update
    def _update(self):
        now = self._now()
        wall = time.monotonic()
        stream = self.manager_params.stream
        hold = self.intake.hold_at(wall, stream)
        if hold is not None and now >= hold - stream.lookahead:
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
            self.intake.requested(req.t2, wall)
            self.pub_request.publish(Header(stamp=to_stamp(req.t2), frame_id=req.connected_to))
            self.get_logger().info(f"generation request for t2 = {req.t2:.3f} s "
                                   f"(continues {req.connected_to or 'standing'!r})")
        self.intake.purge(now)
        for window in self.streamer.due(now, self.intake.hold_at(wall, stream)):
            t0 = time.perf_counter()
            chunk = self.manager.reference_chunk(window.t_from, window.n_ticks)
            self.pub_commands.publish(chunk_message(chunk, self.manager_params.stream))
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
                status=[status(f"{NODE_NAME}: {e.kind}", e.level, e.message, e.values)
                        for e in events]))

    # ------------------------------------------------------------ outputs
    def _publish_soles(self, estimates):
        for est, header_stamp in estimates:
            self.pub_soles.publish(measured_soles_message(est, header_stamp))

    def _publish_balancer_reference(self, t_from, n_ticks):
        """The desired ZMP in the planned base_link frame over a chunk's span (its samples
        every balancer_reference_period; none where no ZMP or root poses are known)."""
        p = self.manager_params.stream
        n = max(1, int(round(n_ticks * p.tick / p.balancer_reference_period)))
        times = t_from + p.balancer_reference_period * np.arange(n + 1)
        msg = balancer_reference_message(times, self.manager.zmp_in_base_at(times))
        if msg is not None:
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
            position=darray(ref.positions[0]), velocity=darray(ref.velocities[0])))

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
            status=[status(f"{NODE_NAME}: ticks", "OK", "chunk send statistics", values)]))


def main(args=None):
    """Init, spin until Ctrl-C / SIGTERM, shut down cleanly (exit code 0)."""
    return run_node(TrajectoryManagerNode, args, name="trajectory_manager")

if __name__ == "__main__":
    sys.exit(main())
