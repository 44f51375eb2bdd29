"""ROS 2 bridge node: runs the PyBullet H7 and IS the clock (publishes /clock).

Thin layer: parameters -> SimConfig, /joint_commands -> ReferenceBuffer, Observation ->
messages. The loop runs on wall time (this node never uses sim time):

- ``lockstep``: a tick is advanced only when the reference buffer holds the reference of the
  next tick. Until the first chunk ever arrives, the reset pose is held and time advances at
  most at ``real_time_factor`` (so the robot stands without a manager); after that the
  simulator strictly waits for references.
- ``realtime``: ticks are paced to wall time x ``real_time_factor``; when the buffer runs dry
  the last reference is held.
"""

import signal
import sys
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import InertiaStamped, PointStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from trajectory_msgs.msg import JointTrajectory
from walking_common.node_util import ParameterGroups, run_node

import h7_description as hd

from .balancer_reference import BalancerReferenceBuffer
from .config import parameter_groups, sim_config, start_only_parameters
from .disturbance import InvalidDisturbance
from .errors import InvalidPayload, InvalidReference, SimBridgeError, UnknownLink
from .messages import (balancer_values, chunk_arrays, contacts_status, correction_message,
                       fall_status, kv, seconds, stamp, state_messages)
from .model_error import ModelError
from .observation import SIDES
from .pybullet_backend import PyBulletBackend
from .reference_buffer import ReferenceBuffer

NODE_NAME = "h7_sim_bridge"
#: Seconds between two identical error/warning logs.
LOG_THROTTLE_S = 1.0
#: When the real-time loop lags wall time by more than this [s], it stops trying to catch up.
MAX_PACING_LAG_S = 0.1


class SimBridgeNode(Node):
    """The simulator bridge (see module docstring and README.md)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        groups = parameter_groups()
        self.params = ParameterGroups(self, groups, self._apply_parameters,
                                      read_only=start_only_parameters(groups),
                                      errors=(SimBridgeError,))
        g = self.params.build()
        st = self._settings = g[""]
        self._mode = st.mode
        self._config = sim_config(g)
        self._rates_from(st)
        self._backend = PyBulletBackend(self._config)
        obs = self._backend.reset()
        self._dt = self._backend.timestep
        self._dt_ns = int(round(self._dt * 1e9))
        self._buffer = ReferenceBuffer(self._dt, initial_positions=obs.joint_positions,
                                       max_lead=st.max_reference_lead)
        self._zmp_ref = BalancerReferenceBuffer(st.balancer_reference_max_gap)

        self._pub_clock = self.create_publisher(Clock, "/clock", 10)
        self._clock_tick = None       # the tick of the last /clock published
        self._pub_js = self.create_publisher(JointState, "/joint_states", 10)
        self._pub_imu = self.create_publisher(Imu, "/imu", 10)
        self._pub_wrench = [self.create_publisher(WrenchStamped, f"/{hd.SOLE_FRAMES[s]}/wrench",
                                                  10) for s in SIDES]
        self._pub_zmp = self.create_publisher(PointStamped, "/zmp/measured", 10)
        self._pub_odom = self.create_publisher(Odometry, "/odom", 10)
        self._pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        # Deep enough for a burst of re-sent chunks (the manager keeps about 3 in flight).
        self._command_topic = st.command_topic
        self.create_subscription(JointTrajectory, self._command_topic, self._on_commands, 50)
        self.create_subscription(InertiaStamped, "/walking/payload", self._on_payload, 10)
        self.create_subscription(Path, "/balancer/reference", self._on_balancer_reference, 50)
        self.create_subscription(WrenchStamped, "/sim/external_wrench", self._on_wrench, 10)
        self._pub_correction = self.create_publisher(JointState, "/balancer/correction", 10)
        self._leg_columns = [hd.JOINT_NAMES.index(n) for n in hd.LEFT_LEG + hd.RIGHT_LEG]

        self._last_refs = None
        self._stop = False
        self._fallen = False
        self._contact_state = ((), ())
        self.stats = {"chunks_accepted": 0, "chunks_rejected": 0, "payload_rejected": 0,
                      "pushes": 0, "pushes_rejected": 0,
                      "ticks": 0, "step_time_s": 0.0, "wait_time_s": 0.0}
        self._wall0 = time.perf_counter()
        self._pace_origin = (self._wall0, 0)
        self._last_diag_wall = self._wall0
        self._last_diag_ticks = 0
        self.get_logger().info(
            f"H7 simulation ready: mode {self._mode}, dt {self._dt} s, clock every "
            f"{self._clock_every} ticks, state every {self._state_every} ticks, standing height "
            f"{self._backend.standing_height:.4f} m")

    # ------------------------------------------------------------------ parameters
    def _rates_from(self, s):
        """Tick periods of the rates of BridgeSettings ``s`` (validated), at the backend's
        timestep once it runs."""
        dt = getattr(self, "_dt", s.timestep)
        self._clock_every = s.every(s.clock_rate, dt)
        self._state_every = s.every(s.state_rate, dt)
        self._balancer_every = s.every(s.balancer_rate, dt)
        self._diag_period = 1.0 / s.diagnostics_rate
        self._rtf_target = s.real_time_factor
        self._wait_timeout = s.wait_timeout
        self._spin_every = s.spin_every_ticks

    def _apply_parameters(self, groups):
        """A validated change of the run-time parameters (servo gains, fall thresholds, rates);
        the others are refused before (fixed at start)."""
        self._rates_from(groups[""])
        self._backend.set_servo_gains(groups["servo"])
        self._backend.set_fall_thresholds(groups["fall"])
        self._settings = groups[""]
        self._pace_origin = (time.perf_counter(), self._backend.ticks)
        self.get_logger().info(f"parameters changed: servo {groups['servo']}, "
                               f"fall {groups['fall']}, rates {groups['']}")

    # ------------------------------------------------------------------ inputs
    def _on_commands(self, msg):
        try:
            t0, names, tfs, q, dq = chunk_arrays(msg)
            if t0 == 0.0:     # as a joint_trajectory_controller: a zero stamp starts now
                t0 = (self._backend.ticks + 1) * self._dt
            r = self._buffer.insert(t0, names, tfs, q, dq, now_tick=self._backend.ticks)
        except InvalidReference as e:
            self.stats["chunks_rejected"] += 1
            self.get_logger().error(f"{self._command_topic} chunk rejected: {e}",
                                    throttle_duration_sec=LOG_THROTTLE_S)
            return
        self.stats["chunks_accepted"] += 1
        if self.stats["chunks_accepted"] == 1:
            self.get_logger().info(f"first reference chunk at {r.first_tick * self._dt:.3f} s: "
                                   f"{self._mode} follows the references from now on")
        if r.unknown_joints:
            self.get_logger().warning(f"{self._command_topic}: unknown joints ignored: "
                                      f"{list(r.unknown_joints)}",
                                      throttle_duration_sec=LOG_THROTTLE_S)
        if r.gap_ticks and self.stats["chunks_accepted"] > 1:
            self.get_logger().warning(f"{self._command_topic}: gap of {r.gap_ticks} ticks before "
                                      f"{r.first_tick * self._dt:.3f} s filled by holding",
                                      throttle_duration_sec=LOG_THROTTLE_S)

    def _on_payload(self, msg):
        link = msg.header.frame_id
        com = (msg.inertia.com.x, msg.inertia.com.y, msg.inertia.com.z)
        try:
            self._backend.attach_payload(msg.inertia.m, link, com)
        except (InvalidPayload, UnknownLink) as e:
            self.stats["payload_rejected"] += 1
            self.get_logger().error(f"/walking/payload rejected: {e}",
                                    throttle_duration_sec=LOG_THROTTLE_S)
            return
        self.get_logger().info(f"payload {msg.inertia.m} kg at {com} m in {link!r}"
                               if msg.inertia.m > 0 else "payload cleared")

    def _on_balancer_reference(self, msg):
        try:
            times = np.array([seconds(p.header.stamp) for p in msg.poses], dtype=float)
            z = np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z]
                          for p in msg.poses], dtype=float).reshape(-1, 3)
            self._zmp_ref.insert(times, z)
        except InvalidReference as e:
            self.get_logger().error(f"/balancer/reference rejected: {e}",
                                    throttle_duration_sec=LOG_THROTTLE_S)

    def _on_wrench(self, msg):
        """A push from receipt, or from ``header.stamp`` [s, sim] when that lies ahead: a
        client that wants a push at a phase of the gait schedules it in sim time, so the
        delivery delay does not move it."""
        f, t = msg.wrench.force, msg.wrench.torque
        link = msg.header.frame_id or hd.BASE_LINK
        stamp = seconds(msg.header.stamp)
        try:
            push = self._backend.apply_push(link, (f.x, f.y, f.z), (t.x, t.y, t.z),
                                            start=stamp if stamp > 0.0 else None)
        except (InvalidDisturbance, UnknownLink) as e:
            self.stats["pushes_rejected"] += 1
            self.get_logger().error(f"/sim/external_wrench rejected: {e}",
                                    throttle_duration_sec=LOG_THROTTLE_S)
            return
        self.stats["pushes"] += 1
        self.get_logger().info(f"push on {link}: {push.impulse:.2f} N s over "
                               f"{push.duration:.3f} s from {push.start:.3f} s (received at "
                               f"{self._backend.time:.3f} s)")

    # ------------------------------------------------------------------ loop
    def can_step(self):
        """True when the next tick may be simulated (lockstep: its reference is buffered)."""
        if self._mode == "lockstep" and self._buffer.ever_received:
            return self._buffer.covers(self._backend.ticks + 1)
        return True

    def paced(self):
        """True when the next tick is paced to wall time (real time, or lockstep before refs)."""
        return self._mode == "realtime" or not self._buffer.ever_received

    def tick(self):
        """Simulate one tick with its reference and publish what is due."""
        t0 = time.perf_counter()
        k = self._backend.ticks + 1
        q, dq = self._buffer.reference(k)
        last = self._last_refs
        if last is None or not (np.array_equal(q, last[0]) and np.array_equal(dq, last[1])):
            self._backend.set_joint_references(q, dq)
            self._last_refs = (np.array(q), np.array(dq))
        self._backend.set_zmp_reference(self._zmp_ref.at(k * self._dt))
        self._backend.step()
        self._zmp_ref.discard_before(k * self._dt)
        self._buffer.discard_before(k + 1)
        if k % self._clock_every == 0:
            self._publish_clock(k)
        if k % self._state_every == 0:
            self._publish_state(self._backend.observe())
        if k % self._balancer_every == 0 and self._backend.balancer_output is not None:
            self._publish_correction(self._backend.balancer_output, k * self._dt_ns)
        self.stats["ticks"] += 1
        self.stats["step_time_s"] += time.perf_counter() - t0

    def _publish_clock(self, k):
        msg = Clock()
        stamp(msg.clock, k * self._dt_ns)
        self._pub_clock.publish(msg)
        self._clock_tick = k

    def spin_loop(self, executor, until=None):
        """Run the wall-time loop until shutdown (or until ``until()`` is true)."""
        while self.context.ok() and not self._stop and (until is None or not until()):
            # Callbacks between ticks: every spin_every_ticks (a spin costs ~0.3 ms; chunks
            # arrive tens of ticks ahead), and whenever the loop waits below.
            if self._backend.ticks % self._spin_every == 0:
                executor.spin_once(timeout_sec=0.0)
            now = time.perf_counter()
            if now - self._last_diag_wall >= self._diag_period:
                self._publish_status(now)
            if not self.can_step():
                if self._clock_tick != self._backend.ticks:
                    # Waiting between /clock messages: say where time stands, so that the
                    # nodes send the references from there.
                    self._publish_clock(self._backend.ticks)
                w0 = time.perf_counter()
                executor.spin_once(timeout_sec=self._wait_timeout)
                self.stats["wait_time_s"] += time.perf_counter() - w0
                self._pace_origin = (time.perf_counter(), self._backend.ticks)
                continue
            if self.paced():
                wall0, tick0 = self._pace_origin
                due = wall0 + (self._backend.ticks + 1 - tick0) * self._dt / self._rtf_target
                ahead = due - time.perf_counter()
                if ahead > 0:
                    executor.spin_once(timeout_sec=min(ahead, self._wait_timeout))
                    continue
                if -ahead > MAX_PACING_LAG_S:  # too slow for real time: run as fast as we can
                    self._pace_origin = (time.perf_counter(), self._backend.ticks)
            self.tick()

    # ------------------------------------------------------------------ outputs
    def _publish_state(self, obs):
        ns = self._backend.ticks * self._dt_ns
        js, imu, wrenches, zmp, odom = state_messages(obs, ns)
        self._pub_js.publish(js)
        self._pub_imu.publish(imu)
        for pub, w in zip(self._pub_wrench, wrenches):
            pub.publish(w)
        if zmp is not None:  # no ZMP without load on the feet: nothing is published
            self._pub_zmp.publish(zmp)
        self._pub_odom.publish(odom)
        self._events(obs, ns)

    def _publish_correction(self, out, ns):
        """What the balancer added to the leg references [rad] (the other joints: nothing)."""
        self._pub_correction.publish(correction_message(out.correction, self._leg_columns, ns))

    def _events(self, obs, ns):
        statuses = []
        if obs.fall.fallen != self._fallen:
            self._fallen = obs.fall.fallen
            st = fall_status(f"{NODE_NAME}: fall", obs.fall, obs.time)
            if obs.fall.fallen:
                self.get_logger().error(f"robot fell at {obs.time:.3f} s: {st.message}")
            statuses.append(st)
        allowed = set(self._config.fall.allowed_ground_links)
        contacts = (tuple(n for n in obs.ground_links if n not in allowed),
                    obs.leg_self_collisions)
        if contacts != self._contact_state:
            self._contact_state = contacts
            statuses.append(contacts_status(f"{NODE_NAME}: contacts", contacts, obs.time))
        if statuses:
            self._publish_diag(statuses, ns)

    def _publish_diag(self, statuses, ns):
        msg = DiagnosticArray()
        stamp(msg.header.stamp, ns)
        msg.status = statuses
        self._pub_diag.publish(msg)

    def real_time_factor(self):
        """Simulated seconds per wall second since the start."""
        wall = time.perf_counter() - self._wall0
        return self._backend.time / wall if wall > 0 else 0.0

    def _publish_status(self, now):
        ticks = self._backend.ticks
        rtf = (ticks - self._last_diag_ticks) * self._dt / max(now - self._last_diag_wall, 1e-9)
        self._last_diag_wall, self._last_diag_ticks = now, ticks
        waiting = self._mode == "lockstep" and not self.can_step()
        st = DiagnosticStatus(name=f"{NODE_NAME}: status", hardware_id="h7",
                              level=DiagnosticStatus.OK,
                              message="waiting for references" if waiting else "running")
        n = max(self.stats["ticks"], 1)
        end = self._buffer.end_tick
        st.values = [kv("mode", self._mode), kv("sim_time", f"{self._backend.time:.3f}"),
                     kv("real_time_factor", f"{rtf:.3f}"),
                     kv("tick_cost_ms", f"{1e3 * self.stats['step_time_s'] / n:.3f}"),
                     kv("references_until", "" if end is None else f"{end * self._dt:.3f}"),
                     kv("chunks_accepted", self.stats["chunks_accepted"]),
                     kv("chunks_rejected", self.stats["chunks_rejected"]),
                     kv("payload", self._backend.payload),
                     kv("sole_feedback_offset_deg", np.round(np.degrees(
                         self._backend.sole_feedback_offsets), 2).tolist()),
                     *balancer_values(self._backend.balancer_output,
                                       self._config.model_error != ModelError(),
                                       self.stats["pushes"]),
                     kv("fallen", self._fallen)]
        self._publish_diag([st], ticks * self._dt_ns)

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
