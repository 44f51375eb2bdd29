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
import os
import time
import traceback

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import InertiaStamped, Vector3
from nav_msgs.msg import Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Header, String
from trajectory_msgs.msg import JointTrajectory
from walking_common.messages import stamp_to_seconds, yaw_from_quaternion
from walking_common.node_util import ParameterGroups, run_node

from .errors import PatternGeneratorError
from .messages import (footprints_message, path_message, plan_request_message, stamp_ns,
                       status, trajectory_message)
from .online import parameter_groups
from .online_generator import SOLE_SIDES, Answer, OnlineGenerator, PlanAsk, Publish, Statuses

NODE_NAME = "pattern_generator"
QUEUE = 10
#: Period [s, wall] of the timer that resends or times out the plan requests.
TIMER_PERIOD = 0.01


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
        self.create_timer(TIMER_PERIOD, g(self._on_timer),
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
                # Where it was raised: an input that should have been handled is a bug, and
                # the log is often all that is left of the run.
                where = traceback.extract_tb(exc.__traceback__)[-1]
                self._warn(f"{callback.__name__} failed: {exc!r} at "
                           f"{os.path.basename(where.filename)}:{where.lineno} ({where.name})",
                           key=callback.__name__)
        return guarded

    def _warn(self, message, key=None):
        key = key or message.split(":")[0]
        now = time.monotonic()
        if now - self._log_times.get(key, -math.inf) >= self.online.settings.log_throttle:
            self._log_times[key] = now
            self.get_logger().warning(message)

    def _diagnostics(self, statuses):
        arr = DiagnosticArray(status=statuses)
        arr.header.stamp = self.get_clock().now().to_msg()
        self.pub_diag.publish(arr)

    def _emit(self, outputs):
        """Publish the core's outputs, in order."""
        for out in outputs:
            if isinstance(out, Answer):
                # trajectory_info, mirrored on /diagnostics
                st = status(out.level, out.values, message=out.values.get("reason", "ok"))
                self.pub_info.publish(st)
                self._diagnostics([st])
            elif isinstance(out, PlanAsk):
                self.pub_plan.publish(plan_request_message(out))
            elif isinstance(out, Statuses):
                self._diagnostics([status(level, values, name, message)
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
        self._emit(self.online.footprints(stamp_ns(msg.header.stamp), landings, self._now,
                                          wall))

    def _on_timer(self):
        self._emit(self.online.tick(self._now(), time.monotonic()))

    def _publish(self, traj, values, wall_start=None):
        """Publish an accepted trajectory: info, points, desired ZMP, root path, footprints.
        ``wall_start``: monotonic time [s] its footprints came in (compute_wall_s then counts
        up to the info's publication, message building included)."""
        jt = trajectory_message(traj, self.online.settings.publish_period)
        now = time.monotonic()
        if wall_start is not None:
            values["compute_wall_s"] = f"{now - wall_start:.6f}"
        values["published_wall"] = f"{now:.6f}"
        # Info first: the manager pairs the two by start time either way.
        self.pub_info.publish(status(DiagnosticStatus.OK, values, message="ok"))
        self.pub_traj.publish(jt)
        self.pub_zmp.publish(path_message(traj, traj.zmp_desired))
        self.pub_root.publish(path_message(traj, traj.root_pos, traj.root_rpy))
        self.pub_fp.publish(footprints_message(traj))


def main(args=None):
    """Init with config/pattern_generator.yaml as the defaults, spin, shut down cleanly."""
    return run_node(PatternGeneratorNode, args, name="pattern_generator",
                    params=("pattern_generator", "pattern_generator.yaml"))

if __name__ == "__main__":
    raise SystemExit(main())
