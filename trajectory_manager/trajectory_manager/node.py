"""rclpy node ``trajectory_manager``: messages and parameters in, the cores do the rest.

Subscribes /clock (drives the update), /walking/joint_trajectory + /walking/trajectory_info
(paired by start time), /walking/desired_zmp, /walking/root_trajectory, /joint_states
(watchdog), /imu and the sole wrenches (leg odometry, fall check). Publishes
/walking/generation_request, /joint_commands (1 kHz references in chunks ahead of sim time),
/balancer/reference (the desired ZMP over each chunk for the robot's balancer),
/walking/executed, /walking/phase, /zmp/desired, /walking/measured_soles, /diagnostics. The
cycle is ``online_manager.OnlineManager``; see docs/interfaces.md and README.md of this
package. Run: ``ros2 run trajectory_manager trajectory_manager_node`` or
``python -m trajectory_manager.node --ros-args --params-file config/trajectory_manager.yaml``.
"""

import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PointStamped, Twist, WrenchStamped
from h7_description import JOINT_NAMES, urdf_path
from nav_msgs.msg import Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64, Header, String
from trajectory_msgs.msg import JointTrajectory
from walking_common.messages import seconds_to_stamp as to_stamp
from walking_common.messages import stamp_to_seconds as to_sec
from walking_common.node_util import ParameterGroups, run_node

from .errors import InvalidParameter, MalformedTrajectory
from .leg_odometry import SIDES, SOLE_FRAMES, SoleKinematics
from .messages import (ROOT_COLUMNS, ZMP_COLUMNS, balancer_reference_message, chunk_message,
                       diagnostics, executed_message, measured_soles_message, path_arrays,
                       status, trajectory_arrays, zmp_message)
from .online_manager import OnlineManager
from .params import parameter_groups

NODE_NAME = "trajectory_manager"
#: Parameters fixed at start (the command publisher is made once).
START_ONLY = ("command_topic",)


def _urdf_text():
    with open(urdf_path()) as f:
        return f.read()


class TrajectoryManagerNode(Node):
    """The trajectory manager node: it converts messages and parameters; the state lives in
    ``self.core`` (OnlineManager)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.params = ParameterGroups(self, parameter_groups(), self._apply_parameters,
                                      read_only=START_ONLY, errors=(InvalidParameter,))
        self.core = OnlineManager(self.params.build(), SoleKinematics(_urdf_text(), JOINT_NAMES),
                                  self._log_dropped, self._node_time, time.monotonic())
        stream = self.core.manager_params.stream
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        deep = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
        self.pub_request = self.create_publisher(Header, "/walking/generation_request", reliable)
        self.pub_commands = self.create_publisher(JointTrajectory, stream.command_topic, deep)
        self.pub_executed = self.create_publisher(JointState, "/walking/executed", 10)
        self.pub_phase = self.create_publisher(String, "/walking/phase", reliable)
        self.pub_zmp = self.create_publisher(PointStamped, "/zmp/desired", 10)
        self.pub_balancer = self.create_publisher(Path, "/balancer/reference", deep)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", reliable)
        self.pub_soles = self.create_publisher(Path, "/walking/measured_soles", 10)
        g = self._guard
        self.create_subscription(ClockMsg, "/clock", g(self._on_clock),
                                 QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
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
        # The operator's commands, only to know when they change (the planner plans from them).
        self.create_subscription(Twist, "/cmd_vel", g(self._on_cmd_vel), reliable)
        self.create_subscription(Float64, "/walking/step_cycle", g(self._on_step_cycle),
                                 reliable)
        self.timer = self.create_timer(self.core.pub_params.wall_timer_period, g(self._on_timer),
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f"trajectory manager up: budget {self.core.manager_params.schedule.generation_budget}"
            f" s, lookahead {stream.lookahead} s, chunk {stream.chunk_duration} s")

    def _apply_parameters(self, groups):
        """Use validated parameter groups (raises InvalidParameter to refuse them)."""
        self.core.set_params(groups)

    @property
    def manager(self):
        """The core TrajectoryManager (a restarted simulation gets a new one)."""
        return self.core.manager

    @property
    def streamer(self):
        return self.core.streamer

    # ------------------------------------------------------------ helpers
    def _guard(self, callback):
        """Wrap a callback so that no input, however bad, can raise out of spin()."""
        def guarded(*args):
            try:
                callback(*args)
            except Exception as exc:  # noqa: BLE001 - logged, input dropped, node keeps going
                self.core.warn(f"{callback.__name__} failed: {exc!r}")
        return guarded

    def _log_dropped(self, text):
        self.get_logger().warning(text,
                                  throttle_duration_sec=self.core.pub_params.log_throttle_period)

    def _node_time(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _generator_present(self):
        # A request is only worth sending once a generator hears it and can answer (at
        # start-up the first ones went out before discovery and expired as ``missing``).
        return (self.pub_request.get_subscription_count() > 0
                and self._sub_traj.get_publisher_count() > 0)

    # ------------------------------------------------------------ inputs
    def _on_clock(self, msg):
        out = self.core.clock(to_sec(msg.clock), time.monotonic(), self._generator_present())
        if out.restarted is not None:
            self.get_logger().warning(f"sim time went back {out.restarted[0]:.3f} -> "
                                      f"{out.restarted[1]:.3f} s: restarting the manager")
        self._publish(out)

    def _on_timer(self):
        self._publish(self.core.timer(time.monotonic(), self._generator_present()))

    def _on_cmd_vel(self, msg):
        self.core.command("twist", (msg.linear.x, msg.linear.y, msg.angular.z))

    def _on_step_cycle(self, msg):
        self.core.command("step_cycle", msg.data)

    def _on_joint_states(self, msg):
        self._publish_soles(self.core.joint_states(to_sec(msg.header.stamp), msg.name,
                                                   msg.position, time.monotonic(),
                                                   msg.header.stamp))

    def _sole_wrench_callback(self, k):
        def on_wrench(msg):
            self._publish_soles(self.core.sole_force(k, to_sec(msg.header.stamp),
                                                     msg.wrench.force.z))
        on_wrench.__name__ = f"_on_{SIDES[k]}_sole_wrench"
        return on_wrench

    def _on_imu(self, msg):
        o = msg.orientation
        estimates, fall = self.core.imu(to_sec(msg.header.stamp), (o.x, o.y, o.z, o.w))
        self._publish_soles(estimates)
        if fall is not None:
            self.get_logger().error(f"fall detected at {self.core.now():.3f} s: {fall}: "
                                    "safe_stop, no more walking commands")

    def _on_info(self, msg):
        values = {str(kv.key): str(kv.value) for kv in msg.values}
        self._publish_delivery(self.core.intake.info(msg.level, values, self.core.now(),
                                                     time.monotonic()))

    def _on_trajectory(self, msg):
        try:
            data = trajectory_arrays(msg, self.core.pub_params.max_trajectory_points)
        except (MalformedTrajectory, ValueError, TypeError) as exc:
            data = exc if isinstance(exc, MalformedTrajectory) else MalformedTrajectory(
                "shape", type(exc).__name__, str(exc))
        self._publish_delivery(self.core.intake.trajectory(
            to_sec(msg.header.stamp), data, self.core.now(), time.monotonic()))

    def _on_zmp(self, msg):
        self._path_answer(msg, ZMP_COLUMNS, "desired ZMP", self.core.intake.zmp)

    def _on_root(self, msg):
        self._path_answer(msg, ROOT_COLUMNS, "root trajectory", self.core.intake.root)

    def _path_answer(self, msg, columns, what, take):
        try:
            start, times, rows = path_arrays(msg, columns)
        except (ValueError, TypeError) as exc:
            self.core.warn(f"dropping {what}: {exc}")
            return
        take(start, times, rows)

    # ------------------------------------------------------------ outputs
    def _publish(self, out):
        """Publish an OnlineManager.Outputs."""
        for req in out.requests:
            self.pub_request.publish(Header(stamp=to_stamp(req.t2), frame_id=req.connected_to))
            self.get_logger().info(f"generation request for t2 = {req.t2:.3f} s "
                                   f"(continues {req.connected_to or 'standing'!r})")
        stream = self.core.manager_params.stream
        for c in out.chunks:
            t0 = time.perf_counter()
            self.pub_commands.publish(chunk_message(c.chunk, stream))
            msg = balancer_reference_message(c.balancer_times, c.balancer_zmp)
            if msg is not None:
                self.pub_balancer.publish(msg)
            self.core.stats.record(time.monotonic(), c.cost_s + time.perf_counter() - t0)
        if out.executed is not None:
            self.pub_executed.publish(executed_message(*out.executed))
        if out.zmp is not None:
            self.pub_zmp.publish(zmp_message(*out.zmp))
        if out.phase is not None:
            self.pub_phase.publish(String(data=out.phase))
        now = self.core.now()
        if out.events:
            self.pub_diag.publish(diagnostics(now, [
                status(f"{NODE_NAME}: {e.kind}", e.level, e.message, e.values)
                for e in out.events]))
        if out.stats is not None:
            self.pub_diag.publish(diagnostics(now, [status(
                f"{NODE_NAME}: ticks", "OK", "chunk send statistics", out.stats)]))

    def _publish_delivery(self, values):
        """/diagnostics ``trajectory_manager: delivery`` of a decided answer (answer_intake)."""
        if values is not None:
            self.pub_diag.publish(diagnostics(self.core.now(), [
                status(f"{NODE_NAME}: delivery", "OK", "request to answer", values)]))

    def _publish_soles(self, estimates):
        for est, header_stamp in estimates:
            self.pub_soles.publish(measured_soles_message(est, header_stamp))


def main(args=None):
    """Init, spin until Ctrl-C / SIGTERM, shut down cleanly (exit code 0)."""
    return run_node(TrajectoryManagerNode, args, name="trajectory_manager")

if __name__ == "__main__":
    sys.exit(main())
