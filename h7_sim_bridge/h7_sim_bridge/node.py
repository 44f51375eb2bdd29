"""ROS 2 bridge node: runs the PyBullet H7 and IS the clock (publishes /clock).

Thin layer: parameters -> SimConfig, /joint_commands and the other inputs -> ServoLoop (the
1 kHz loop on wall time, lockstep or real time: servo_loop.py), its tick outputs -> messages
(messages.py). The node never uses sim time.
"""

import signal
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import InertiaStamped, PointStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory
from walking_common.node_util import ParameterGroups, run_node

import h7_description as hd

from .config import parameter_groups, sim_config, start_only_parameters
from .disturbance import InvalidDisturbance
from .errors import InvalidPayload, InvalidReference, SimBridgeError, UnknownLink
from .messages import (change_statuses, chunk_arrays, correction_message, path_samples,
                       seconds, stamp, state_messages, status)
from .observation import SIDES
from .pybullet_backend import PyBulletBackend
from .servo_loop import ServoLoop

NODE_NAME = "h7_sim_bridge"
#: Seconds between two identical error/warning logs.
LOG_THROTTLE_S = 1.0
#: (type, name) of the state topics, in the order of messages.state_messages.
STATE_TOPICS = ((JointState, "/joint_states"), (Imu, "/imu"),
                *((WrenchStamped, f"/{hd.SOLE_FRAMES[s]}/wrench") for s in SIDES),
                (PointStamped, "/zmp/measured"), (Odometry, "/odom"))


class SimBridgeNode(Node):
    """The simulator bridge (see module docstring and README.md)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        groups = parameter_groups()
        self.params = ParameterGroups(self, groups, self._apply_parameters,
                                      read_only=start_only_parameters(groups),
                                      errors=(SimBridgeError,))
        g = self.params.build()
        st = g[""]
        backend = PyBulletBackend(sim_config(g))
        self._pub_clock = self.create_publisher(Clock, "/clock", 10)
        self._pub_state = [self.create_publisher(t, name, 10) for t, name in STATE_TOPICS]
        self._pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        # Deep enough for a burst of re-sent chunks (the manager keeps about 3 in flight).
        self._command_topic = st.command_topic
        self.create_subscription(JointTrajectory, self._command_topic, self._on_commands, 50)
        self.create_subscription(InertiaStamped, "/walking/payload", self._on_payload, 10)
        self.create_subscription(Path, "/balancer/reference", self._on_balancer_reference, 50)
        self.create_subscription(WrenchStamped, "/sim/external_wrench", self._on_wrench, 10)
        self._pub_correction = self.create_publisher(JointState, "/balancer/correction", 10)
        self.create_service(Trigger, "/sim/unpause", self._on_unpause)
        self._leg_columns = [hd.JOINT_NAMES.index(n) for n in hd.LEFT_LEG + hd.RIGHT_LEG]
        self._stop = False
        self.loop = ServoLoop(backend, st, time.perf_counter())
        r = self.loop.rates
        self.get_logger().info(
            f"H7 simulation ready: mode {st.mode}, dt {self._dt} s, clock every "
            f"{r.clock_every} ticks, state every {r.state_every} ticks, standing height "
            f"{backend.standing_height:.4f} m" + (", paused until /sim/unpause"
                                                   if self.loop.paused else ""))

    # The loop's parts that tests and bench/sim_rtf.py reach through the node.
    _backend = property(lambda self: self.loop.backend)
    _buffer = property(lambda self: self.loop.buffer)
    _dt = property(lambda self: self.loop.dt)
    stats = property(lambda self: self.loop.stats)

    def _apply_parameters(self, groups):
        """A validated change of the run-time parameters (servo gains, fall thresholds, rates,
        balancer.enabled); the others are refused before (fixed at start)."""
        self.loop.apply_settings(groups, time.perf_counter())
        self.get_logger().info(f"parameters changed: servo {groups['servo']}, "
                               f"fall {groups['fall']}, rates {groups['']}, balancer "
                               f"{'on' if groups['balancer'].enabled else 'off'} (over "
                               f"{groups['balancer'].switch_time} s)")

    # ------------------------------------------------------------------ inputs
    def _on_commands(self, msg):
        log, dt = self.get_logger(), self._dt
        try:
            r = self.loop.insert_chunk(lambda: chunk_arrays(msg))
        except InvalidReference as e:
            log.error(f"{self._command_topic} chunk rejected: {e}",
                      throttle_duration_sec=LOG_THROTTLE_S)
            return
        accepted = self.stats["chunks_accepted"]
        if accepted == 1:
            log.info(f"first reference chunk at {r.first_tick * dt:.3f} s: "
                     f"{self.loop.mode} follows the references from now on")
        if r.unknown_joints:
            log.warning(f"{self._command_topic}: unknown joints ignored: "
                        f"{list(r.unknown_joints)}", throttle_duration_sec=LOG_THROTTLE_S)
        if r.gap_ticks and accepted > 1:
            log.warning(f"{self._command_topic}: gap of {r.gap_ticks} ticks before "
                        f"{r.first_tick * dt:.3f} s filled by holding",
                        throttle_duration_sec=LOG_THROTTLE_S)

    def _on_unpause(self, request, response):
        response.success, response.message = True, (
            "started" if self.loop.unpause(time.perf_counter()) else "already running")
        self.get_logger().info(f"/sim/unpause: {response.message} at {self._backend.time} s")
        return response

    def _on_payload(self, msg):
        link = msg.header.frame_id
        com = (msg.inertia.com.x, msg.inertia.com.y, msg.inertia.com.z)
        try:
            self.loop.attach_payload(msg.inertia.m, link, com)
        except (InvalidPayload, UnknownLink) as e:
            self.get_logger().error(f"/walking/payload rejected: {e}",
                                    throttle_duration_sec=LOG_THROTTLE_S)
            return
        self.get_logger().info(f"payload {msg.inertia.m} kg at {com} m in {link!r}"
                               if msg.inertia.m > 0 else "payload cleared")

    def _on_balancer_reference(self, msg):
        try:
            self.loop.insert_balancer_reference(*path_samples(msg))
        except InvalidReference as e:
            self.get_logger().error(f"/balancer/reference rejected: {e}",
                                    throttle_duration_sec=LOG_THROTTLE_S)

    def _on_wrench(self, msg):
        """A push from receipt, or from ``header.stamp`` [s, sim] when that lies ahead: a
        client that wants a push at a phase of the gait schedules it in sim time, so the
        delivery delay does not move it."""
        f, t = msg.wrench.force, msg.wrench.torque
        link = msg.header.frame_id or hd.BASE_LINK
        try:
            push = self.loop.apply_push(link, (f.x, f.y, f.z), (t.x, t.y, t.z),
                                        seconds(msg.header.stamp))
        except (InvalidDisturbance, UnknownLink) as e:
            self.get_logger().error(f"/sim/external_wrench rejected: {e}",
                                    throttle_duration_sec=LOG_THROTTLE_S)
            return
        self.get_logger().info(f"push on {link}: {push.impulse:.2f} N s over "
                               f"{push.duration:.3f} s from {push.start:.3f} s (received at "
                               f"{self._backend.time:.3f} s)")

    # ------------------------------------------------------------------ loop
    def spin_loop(self, executor, until=None):
        """Run the wall-time loop until shutdown (or until ``until()`` is true): callbacks
        every spin_every_ticks ticks and whenever the loop waits (ServoLoop decides)."""
        loop = self.loop
        while self.context.ok() and not self._stop and (until is None or not until()):
            if loop.spin_due():
                executor.spin_once(timeout_sec=0.0)
            st = loop.status(time.perf_counter())
            if st is not None:
                self._publish_diag([status(f"{NODE_NAME}: status", st)], st.tick)
            wait = loop.next_wait(time.perf_counter())
            if wait is None:
                self.tick()
                continue
            if wait.clock_tick is not None:
                self._publish_clock(wait.clock_tick)
            w0 = time.perf_counter()
            executor.spin_once(timeout_sec=wait.timeout)
            loop.waited(wait, w0, time.perf_counter())

    def tick(self):
        """Simulate one tick with its reference and publish what is due."""
        t0 = time.perf_counter()
        self._publish_outputs(self.loop.tick())
        self.loop.tick_done(time.perf_counter() - t0)

    # ------------------------------------------------------------------ outputs
    def _publish_outputs(self, out):
        """What TickOutputs ``out`` made due: /clock, the state topics, the correction."""
        ns = out.tick * self.loop.dt_ns
        if out.clock:
            self._publish_clock(out.tick)
        if out.observation is not None:
            self._publish_state(out, ns)
        if out.balancer is not None:  # what the balancer added to the leg references [rad]
            self._pub_correction.publish(
                correction_message(out.balancer.correction, self._leg_columns, ns))

    def _publish_clock(self, k):
        msg = Clock()
        stamp(msg.clock, k * self.loop.dt_ns)
        self._pub_clock.publish(msg)

    def _publish_state(self, out, ns):
        """The state topics of a tick's observation, then its fall/contact changes."""
        obs = out.observation
        js, imu, wrenches, zmp, odom = state_messages(obs, ns)
        for pub, m in zip(self._pub_state, (js, imu, *wrenches, zmp, odom)):
            if m is not None:  # no ZMP without load on the feet: nothing is published
                pub.publish(m)
        statuses = change_statuses(NODE_NAME, out.fall, out.contacts, obs.time)
        if out.fall is not None and out.fall.fallen:
            self.get_logger().error(f"robot fell at {obs.time:.3f} s: {statuses[0].message}")
        if statuses:
            self._publish_diag(statuses, out.tick)

    def _publish_diag(self, statuses, tick):
        msg = DiagnosticArray()
        stamp(msg.header.stamp, tick * self.loop.dt_ns)
        msg.status = statuses
        self._pub_diag.publish(msg)

    def real_time_factor(self):
        """Simulated seconds per wall second since the start."""
        return self.loop.real_time_factor(time.perf_counter())

    def request_stop(self):
        """Leave spin_loop at the next iteration (SIGTERM)."""
        self._stop = True

    def destroy_node(self):
        self._backend.close()
        return super().destroy_node()


def _spin(node):
    """The bridge's own loop (lockstep or real time); SIGTERM asks it to stop after a tick."""
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    signal.signal(signal.SIGTERM, lambda *_: node.request_stop())
    node.spin_loop(executor)


def _report_stop(node):
    print(f"{NODE_NAME}: stopping at sim time {node._backend.time:.3f} s, real-time "
          f"factor {node.real_time_factor():.3f}", file=sys.stderr)


def main(args=None):
    """A bad start-up parameter (InvalidConfig, bad mode) is one clear line, exit code 1."""
    return run_node(SimBridgeNode, args, name=NODE_NAME, spin=_spin, close=_report_stop,
                    startup_errors=(SimBridgeError,))

if __name__ == "__main__":
    sys.exit(main())
