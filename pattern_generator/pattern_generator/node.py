"""pattern_generator_node: generation requests -> validated 3-step trajectories (Figure 6).

On /walking/generation_request (stamp = connection time t2, frame_id = the trajectory executing
at t2) the node takes the state of that trajectory at t2 (or the standing state), asks the
footprint planner for the footprints (/walking/plan_request -> /walking/footprints), generates
and validates the trajectory and publishes it with its info, or publishes why it refused.
Topics and message encodings: docs/interfaces.md. Parameters: config/pattern_generator.yaml.
"""

import math
import time
from collections import OrderedDict
from dataclasses import dataclass, fields, replace

import numpy as np
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import InertiaStamped, PoseStamped, Vector3
from nav_msgs.msg import Path
from rcl_interfaces.msg import SetParametersResult
from sensor_msgs.msg import JointState
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from std_msgs.msg import Header, String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from walking_common.messages import (quaternion_from_rpy, seconds_to_stamp, stamp_to_seconds,
                                     yaw_from_quaternion)
from walking_common.node_util import run_node

import h7_description as h7

from .config import GeneratorConfig
from .connection import anchored_to, connection_state
from .degrade import Attempt, DegradeSettings, relaxed_plan, search
from .errors import PatternGeneratorError
from .footprints import Footprint, other
from .generator import (PatternGenerator, generate_from_standing, standing_at_end,
                        standing_state)
from .online import (NodeSettings, inside_step, publish_indices, retimed, standing_from_joints,
                     standing_pose_agrees, step_cycles, steps_from_plan)
from .upper_body import (InvalidPayload, UnknownPreset, payload_point_mass, preset_motion,
                         preset_target)
from .validation import ValidationMargins, validate

NODE_NAME = "pattern_generator"
SOLE_SIDES = {"l_sole": "l", "r_sole": "r"}
SIDE_SOLES = {v: k for k, v in SOLE_SIDES.items()}
QUEUE = 10
#: Period [s] of the desired ZMP and torso path samples published with each trajectory (the
#: manager resamples them at its own rates).
PATH_SAMPLE_PERIOD = 0.02


@dataclass
class PlanRequest:
    """A plan request waiting for its footprints: the state it continues, whether the robot
    stands at t2, the request message, and when it was first and last sent (wall) [s]."""

    conn: object
    standing: bool
    msg: Path
    asked: float
    sent: float
    #: how the plan was anchored (trajectory_info values: measured_soles, sole_correction_*)
    anchoring: dict = None
    #: inside a step: the planner's time of that step (the plan request's stamp) [s], when
    #: its foot lands [s] (the plan's landing times move there) and when that step began as
    #: the timing of the plan counts it (mid double support before it) [s]; None at a t2
    plan_time: float = None
    landing_time: float = None
    step_start: float = None


def _scalar_fields(cls):
    """Dataclass fields that are ROS parameters (bool, int, float, str defaults)."""
    return [f for f in fields(cls) if isinstance(getattr(cls(), f.name), (bool, int, float, str))]


class PatternGeneratorNode(Node):
    """Generates, validates and publishes the trajectory for every generation request."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self._groups = {"generator": GeneratorConfig, "validation": ValidationMargins,
                        "degrade": DegradeSettings, "": NodeSettings}
        for prefix, cls in self._groups.items():
            for f in _scalar_fields(cls):
                name = f"{prefix}.{f.name}" if prefix else f.name
                self.declare_parameter(name, getattr(cls(), f.name))
        self.cfg, self.margins, self.degrade, self.settings = self._build()
        self.add_on_set_parameters_callback(self._on_parameters)
        self.gen = PatternGenerator(self.cfg)
        self.trajectories = OrderedDict()     # id -> Trajectory
        self.accepted = None                  # id of the last trajectory the manager accepted
        self.initial_standing = standing_state()
        self.posture = np.zeros(3)
        self.upper_target = None              # keep the current upper body
        self.arm_preset = "arms_down"
        self.payload = ()
        self.pending = {}                     # t2 ns -> PlanRequest
        self.plan_times = OrderedDict()       # trajectory id -> planner time of its first step
        self.held = []                        # (release sim time, callable) for the delay hook
        self.counter = 0
        self._log_times = {}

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
        self.executed_q = None                # last /walking/executed positions (36,) [rad]
        self.measured_soles = None            # (sample time [s], {side: (x, y, yaw)})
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
        self.get_logger().info(f"pattern generator ready (dt {self.cfg.dt} s, "
                               f"{self.cfg.max_iterations} iterations max)")

    # -- parameters -------------------------------------------------------------------------
    def _build(self, overrides=None):
        overrides = overrides or {}
        out = []
        for prefix, cls in self._groups.items():
            values = {}
            for f in _scalar_fields(cls):
                name = f"{prefix}.{f.name}" if prefix else f.name
                v = overrides.get(name, self.get_parameter(name).value)
                default = getattr(cls(), f.name)
                if isinstance(default, bool):
                    v = bool(v)
                elif isinstance(default, int):
                    v = int(v)
                elif isinstance(default, float):
                    v = float(v)
                    if not math.isfinite(v):
                        raise ValueError(f"{name} must be finite, got {v}")
                values[f.name] = v
            out.append(cls(**values))
        cfg, margins, degrade, settings = out
        degrade.validate()
        if not (0.001 <= cfg.dt <= 0.05 and 1 <= cfg.max_iterations <= 50
                and cfg.dt <= settings.publish_period <= 1.0
                and 0.0 < settings.double_support_share < 0.6 and settings.history >= 2
                and settings.max_footprints >= 1
                and 0.0 < settings.min_step_cycle <= settings.max_step_cycle):
            raise ValueError("out of range: generator.dt in [0.001, 0.05], "
                             "max_iterations in [1, 50], double_support_share in (0, 0.6), "
                             "history >= 2, max_footprints >= 1, "
                             "0 < min_step_cycle <= max_step_cycle, "
                             "generator.dt <= publish_period <= 1")
        return cfg, margins, degrade, settings

    def _on_parameters(self, params):
        try:
            cfg, margins, degrade, settings = self._build({p.name: p.value for p in params})
        except (ValueError, TypeError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.cfg, self.margins, self.degrade, self.settings = cfg, margins, degrade, settings
        self.gen = PatternGenerator(cfg)
        return SetParametersResult(successful=True)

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
        if now - self._log_times.get(key, -math.inf) >= self.settings.log_throttle:
            self._log_times[key] = now
            self.get_logger().warning(message)

    def _status(self, level, values, name="pattern_generator: trajectory"):
        st = DiagnosticStatus(level=level, name=name, hardware_id="h7")
        st.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        return st

    def _answer(self, level, t2, values):
        """Publish a trajectory_info answer (and mirror it on /diagnostics)."""
        values = {"start_time": f"{t2:.9f}", **values}
        st = self._status(level, values)
        st.message = values.get("reason", "ok")
        self.pub_info.publish(st)
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.pub_diag.publish(arr)

    def _refuse(self, t2, reason, **extra):
        self._warn(f"refused the trajectory for t2={t2:.3f}: {reason} {extra or ''}",
                   key=reason)
        self._answer(DiagnosticStatus.ERROR, t2, {"reason": reason, **extra})

    # -- inputs -----------------------------------------------------------------------------
    def _on_posture(self, msg):
        v = np.array([msg.x, msg.y, msg.z], float)
        if not np.all(np.isfinite(v)):
            self._warn(f"torso posture {v.tolist()} is not finite: ignored")
            return
        lim = np.array([self.settings.max_torso_roll, self.settings.max_torso_pitch,
                        self.settings.max_torso_yaw])
        clipped = np.clip(v, -lim, lim)
        if np.any(clipped != v):
            self._warn(f"torso posture {v.round(3).tolist()} clamped to "
                       f"{clipped.round(3).tolist()} rad")
        self.posture = clipped

    def _on_arm_posture(self, msg):
        try:
            self.upper_target = preset_target(msg.data)
            self.arm_preset = msg.data
        except UnknownPreset as exc:
            self._warn(f"{exc}: ignored")

    def _on_payload(self, msg):
        c = msg.inertia.com
        try:
            pm = payload_point_mass(self.gen.model, msg.header.frame_id, msg.inertia.m,
                                    (c.x, c.y, c.z), self.settings.max_payload_mass)
        except InvalidPayload as exc:
            self._warn(f"{exc}: payload unchanged")
            return
        self.payload = () if pm is None else (pm,)
        self.get_logger().info(f"payload {msg.inertia.m:.3f} kg at {msg.header.frame_id}"
                               if pm else "payload cleared")

    def _on_diagnostics(self, msg):
        for st in msg.status:
            if st.name == "trajectory_manager: accepted":
                for kv in st.values:
                    if kv.key == "trajectory_id" and kv.value in self.trajectories:
                        self.accepted = kv.value

    def _on_executed(self, msg):
        q = np.asarray(msg.position, float)
        if list(msg.name) != list(h7.JOINT_NAMES) or q.shape != (len(h7.JOINT_NAMES),) \
                or not np.all(np.isfinite(q)):
            self._warn(f"/walking/executed with {len(msg.name)} names, {q.size} positions "
                       "(not JOINT_NAMES, or not finite): ignored", key="executed")
            return
        self.executed_q = q

    def _on_measured_soles(self, msg):
        soles = {}
        for ps in msg.poses:
            side = SOLE_SIDES.get(ps.header.frame_id)
            if side is None:
                continue  # the base_link pose
            v = (ps.pose.position.x, ps.pose.position.y, yaw_from_quaternion(ps.pose.orientation))
            if not all(math.isfinite(x) for x in v):
                self._warn("/walking/measured_soles is not finite: ignored", key="measured")
                return
            soles[side] = v
        if set(soles) != {"l", "r"}:
            self._warn(f"/walking/measured_soles with soles {sorted(soles)}: ignored",
                       key="measured")
            return
        self.measured_soles = (stamp_to_seconds(msg.header.stamp), soles)

    def _anchored(self, conn, now):
        """(conn moved onto the measured sole of its next swing foot, values for the info)."""
        st = self.settings
        if not st.plan_from_measured_soles:
            return conn, {"measured_soles": "off"}
        if self.measured_soles is None:
            return conn, {"measured_soles": "none"}
        stamp, soles = self.measured_soles
        age = now - stamp
        if not abs(age) <= st.measured_soles_max_age:
            self._warn(f"measured soles {age:.3f} s old at the request: planned soles used",
                       key="measured_stale")
            return conn, {"measured_soles": "stale", "measured_soles_age_s": f"{age:.4f}"}
        # The sole on the floor until the connection: the next swing foot at a double
        # support, the support foot inside a step.
        side = conn.next_swing if conn.swing is None else other(conn.next_swing)
        moved, (dx, dy, dyaw) = anchored_to(conn, side, *soles[side])
        if math.hypot(dx, dy) > st.max_sole_correction or abs(dyaw) > st.max_sole_correction_yaw:
            self._warn(f"measured {side} sole {math.hypot(dx, dy):.3f} m, {dyaw:.3f} rad from "
                       "the plan (more than max_sole_correction): planned soles used",
                       key="measured_far")
            return conn, {"measured_soles": "too_far", "sole_correction_x_m": f"{dx:.6f}",
                          "sole_correction_y_m": f"{dy:.6f}",
                          "sole_correction_yaw_rad": f"{dyaw:.6f}"}
        return moved, {"measured_soles": "used", "measured_soles_anchor": SIDE_SOLES[side],
                       "measured_soles_age_s": f"{age:.4f}",
                       "sole_correction_x_m": f"{dx:.6f}", "sole_correction_y_m": f"{dy:.6f}",
                       "sole_correction_yaw_rad": f"{dyaw:.6f}"}

    def _standing_at(self, t2, traj=None):
        """Standing state at t2: the end of ``traj`` (default: the last accepted trajectory),
        else the pose the manager executes (/walking/executed: after a restart of this node),
        else the start pose."""
        named = traj is not None
        traj = traj if named else self.trajectories.get(self.accepted)
        if traj is None and self.executed_q is not None:
            return standing_from_joints(t2, self.executed_q)
        if traj is None:
            return replace(self.initial_standing, time=t2)
        if not named and not standing_pose_agrees(traj, self.executed_q):
            # The accepted event of the trajectory the manager really ended in was lost (a
            # cut link): every answer from this end would be dropped as discontinuous.
            self._warn(f"the end of {traj.trajectory_id} is not the pose the manager executes "
                       "(/walking/executed): standing planned from the executed pose",
                       key="standing_pose")
            return standing_from_joints(t2, self.executed_q)
        return standing_at_end(traj, t2)

    def _on_request(self, msg):
        t2 = stamp_to_seconds(msg.stamp)
        exec_id = msg.frame_id
        now = self._now()
        if not math.isfinite(t2) or t2 < now - 1.0:
            self._warn(f"generation request for t2={t2} is in the past: ignored")
            return
        if now > 0.0 and t2 > now + self.settings.max_request_lead:
            # (now = 0: no /clock yet, nothing to compare with.)
            self._refuse(t2, "future_request", detail=f"t2 {t2:.3f} s is more than "
                         f"max_request_lead={self.settings.max_request_lead} s after {now:.3f} s")
            return
        standing = exec_id == ""
        inside = None
        try:
            if standing:
                # The manager executes nothing at t2: the answer continues nothing ("").
                conn = replace(self._standing_at(t2), trajectory_id="")
            else:
                traj = self.trajectories.get(exec_id)
                if traj is None:
                    self._refuse(t2, "unknown_trajectory", detail=exec_id)
                    return
                if traj.next_connection_time is None and t2 >= traj.end_time - 1e-6:
                    # A stop's next connection is its end, where the robot stands still:
                    # the manager executes nothing there (its trajectories end at end_time),
                    # so the answer continues nothing ("", else wrong_connection).
                    standing = True
                    conn = replace(self._standing_at(t2, traj), trajectory_id="")
                elif traj.next_connection_time is None:
                    # Inside a stop: it is not re-planned (a new stop would follow it).
                    self._answer(DiagnosticStatus.WARN, t2, {"reason": "stopping"})
                    return
                else:
                    conn = connection_state(traj, t2)
                    inside = inside_step(traj, t2)
        except (ValueError, PatternGeneratorError) as exc:
            self._refuse(t2, "no_connection", detail=str(exc))
            return
        if self.pub_plan.get_subscription_count() == 0:
            # No footprint planner (yet, or any more): standing still is the safe answer.
            if standing:
                self._answer(DiagnosticStatus.WARN, t2, {"reason": "no_planner"})
            else:
                self._refuse(t2, "no_planner")
            return
        conn, anchoring = self._anchored(conn, now)
        plan_time, landing_time, step_start = None, None, None
        stamp = msg.stamp
        if inside is not None:
            # Inside the executing step the planner re-plans that step: the same stance and
            # planner time as when the step was planned (its velocity ramp starts from the
            # same state), the step's landing as P, and its landing time kept.
            plan_time = self.plan_times.get(exec_id, traj.start_time)
            landing_time = inside
            ds = self.settings.double_support_share
            cycle = traj.steps[0].single_support / (1.0 - ds)
            step_start = landing_time - (1.0 - ds / 2.0) * cycle
            stamp = seconds_to_stamp(plan_time)
        req = Path()
        req.header.stamp = stamp
        req.header.frame_id = "standing" if standing else "walking"
        order = [conn.next_swing, other(conn.next_swing)]
        for side in order:
            f = conn.feet[side]
            ps = PoseStamped()
            ps.header.frame_id = SIDE_SOLES[side]
            ps.header.stamp = stamp
            ps.pose.position.x, ps.pose.position.y = f.x, f.y
            quaternion_from_rpy(ps.pose.orientation, f.yaw)
            req.poses.append(ps)
        p = conn.previous_next_landing
        if p is not None and not standing:
            ps = PoseStamped()
            ps.header.frame_id = SIDE_SOLES[p.side]
            ps.header.stamp = stamp
            ps.pose.position.x, ps.pose.position.y = p.x, p.y
            quaternion_from_rpy(ps.pose.orientation, p.yaw)
            req.poses.append(ps)
        asked = time.monotonic()
        self.pending[stamp.sec * 1_000_000_000 + stamp.nanosec] = PlanRequest(
            conn, standing, req, asked, asked, anchoring, plan_time, landing_time, step_start)
        self.pub_plan.publish(req)

    def _on_footprints(self, msg):
        key = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        pending = self.pending.pop(key, None)
        if pending is None:
            return  # an answer to a request that is gone (or to another generator)
        conn, standing = pending.conn, pending.standing
        t2 = conn.time
        plan_t = t2 if pending.step_start is None else pending.step_start
        if pending.landing_time is not None and len(msg.poses) < 2:
            # A stop commanded while a foot swings: that step lands as planned and the stop
            # is planned at the next connection time, as without regeneration.
            self._answer(DiagnosticStatus.WARN, t2, {"reason": "stop_at_next_step"})
            return
        if not msg.poses:
            if standing:
                self._answer(DiagnosticStatus.WARN, t2, {"reason": "no_motion_commanded"})
            else:
                self._refuse(t2, "empty_plan")
            return
        wall_start = time.monotonic()
        try:
            plan = []
            for ps in msg.poses:
                side = SOLE_SIDES.get(ps.header.frame_id)
                if side is None:
                    raise PatternGeneratorError(f"footprint frame {ps.header.frame_id!r}")
                plan.append((Footprint(side, ps.pose.position.x, ps.pose.position.y,
                                       yaw_from_quaternion(ps.pose.orientation)),
                             stamp_to_seconds(ps.header.stamp)))
            if pending.landing_time is not None:
                plan = retimed(plan, pending.landing_time)
            self._check_plan(plan, plan_t)
        except (PatternGeneratorError, ValueError) as exc:
            self._refuse(t2, "generation_failed", detail=str(exc))
            return
        # No milder attempt once simulated time reached t2: the answer would be late (in
        # lockstep the manager holds simulated time before t2 while it waits).
        outcome = search(lambda relaxation: self._attempt(conn, standing, plan, plan_t,
                                                          relaxation),
                         self.degrade, too_late=lambda: self._now() >= t2)
        best = outcome.best
        first = outcome.attempts[0]
        shown = best if best is not None else first
        self.counter += 1
        if shown.trajectory is None:
            self._refuse(t2, "generation_failed", detail=first.detail,
                         attempts=len(outcome.attempts))
            return
        traj = replace(shown.trajectory, trajectory_id=f"{self.counter:06d}")
        values = self._values(traj, shown.result, shown.validation_time)
        values["compute_wall_s"] = f"{time.monotonic() - wall_start:.6f}"
        # Monotonic wall clock of this host (shared by all processes on Linux): the manager
        # splits the request-to-answer time into its hops with it.
        values["request_received_wall"] = f"{pending.asked:.6f}"
        values["attempts"] = len(outcome.attempts)
        values.update(pending.anchoring or {})
        if outcome.degraded:
            values.update(degraded=best.relaxation.reason, given_up=best.relaxation.given_up(),
                          command_scale=f"{best.relaxation.scale:.4g}",
                          cycle_factor=f"{best.relaxation.cycle_factor:.4g}",
                          nominal_failure=f"{first.failure} {first.detail}".strip())
        diag = self._status(DiagnosticStatus.OK if best is not None else DiagnosticStatus.ERROR,
                            values, name="pattern_generator: generation")
        statuses = [diag]
        if outcome.degraded:
            st = self._status(DiagnosticStatus.WARN, values, name="pattern_generator: degraded")
            st.message = f"degraded ({best.relaxation.given_up()}): {values['nominal_failure']}"
            statuses.append(st)
            self._warn(f"t2={t2:.3f}: {st.message}", key="degraded")
        arr = DiagnosticArray(status=statuses)
        arr.header.stamp = self.get_clock().now().to_msg()
        self.pub_diag.publish(arr)
        if best is None:
            failure = first.result.failures[0] if first.failure != "forced_by_test" else None
            self._refuse(t2, "validation_failed", check=first.failure,
                         time=f"{failure.time:.3f}" if failure else f"{t2:.3f}",
                         amount=f"{failure.amount:.6g}" if failure else "0",
                         detail=first.detail, trajectory_id=traj.trajectory_id,
                         attempts=len(outcome.attempts))
            return
        self.trajectories[traj.trajectory_id] = traj
        self.plan_times[traj.trajectory_id] = (t2 if pending.plan_time is None
                                               else pending.plan_time)
        while len(self.plan_times) > 2 * self.settings.history:
            self.plan_times.pop(next(iter(self.plan_times)))
        while len(self.trajectories) > self.settings.history:
            oldest = next(iter(self.trajectories))
            if oldest == self.accepted:
                self.trajectories.move_to_end(oldest)
                if len(self.trajectories) <= self.settings.history + 1:
                    break
                continue
            self.trajectories.pop(oldest)
        if self.settings.debug_publish_delay > 0.0:
            # (compute_wall_s then excludes the hold: the manager sees it as delivery delay)
            self.held.append((t2 + self.settings.debug_publish_delay,
                              lambda: self._publish(traj, values)))
        else:
            self._publish(traj, values, wall_start)

    def _attempt(self, conn, standing, plan, t2, relaxation):
        """Generate and validate ``plan`` [(Footprint, landing time)] made milder by
        ``relaxation`` (degrade.Relaxation): an Attempt, never raising on a bad plan. ``t2``:
        the planner's time of the plan (the connection time, or inside a step that step's)."""
        ds = self.settings.double_support_share
        try:
            p = relaxed_plan(plan, conn.feet, step_cycles(plan, t2, ds), t2, ds, relaxation,
                             self.degrade.max_step_cycle)
            steps = steps_from_plan(p, t2, self.cfg, ds)
            if relaxation.posture_deferred:
                # The executing trajectory's posture and arm goal (and its periodic motion).
                prev = self.trajectories.get(conn.trajectory_id) or \
                    self.trajectories.get(self.accepted)
                kwargs = dict(torso_posture=(prev.torso_posture if prev is not None
                                             else np.zeros(3)),
                              upper_body_target=conn.upper_body_goal,
                              upper_body_motion=(None if conn.upper_body_wave is None
                                                 else preset_motion(self.arm_preset)),
                              payload=self.payload)
            else:
                kwargs = dict(torso_posture=self.posture, upper_body_target=self.upper_target,
                              upper_body_motion=preset_motion(self.arm_preset),
                              payload=self.payload)
            if standing:
                traj = generate_from_standing(self.gen, conn, steps, **kwargs)
            else:
                traj = self.gen.generate(conn, steps, **kwargs)
        except (PatternGeneratorError, ValueError) as exc:
            return Attempt(relaxation, failure="generation_failed", detail=str(exc))
        wall = time.perf_counter()
        result = validate(traj, self.margins)
        out = Attempt(relaxation, traj, result)
        out.validation_time = time.perf_counter() - wall
        if self.settings.debug_force_invalid:
            out.failure, out.detail = "forced_by_test", "debug_force_invalid"
        elif not result.ok:
            out.failure, out.detail = result.failures[0].check, result.failures[0].detail
        return out

    def _check_plan(self, plan, t2):
        """Raise PatternGeneratorError for a plan the planner cannot have made (too many
        landings, walking step cycles outside [min_step_cycle, max_step_cycle])."""
        st = self.settings
        if len(plan) > st.max_footprints:
            raise PatternGeneratorError(f"plan has {len(plan)} landings, more than "
                                        f"max_footprints={st.max_footprints}")
        cycles = step_cycles(plan, t2, st.double_support_share)[:-1]  # the last: the stop
        bad = [c for c in cycles if not st.min_step_cycle <= c <= st.max_step_cycle]
        if bad:
            raise PatternGeneratorError(f"plan step cycle {bad[0]:.4g} s outside "
                                        f"[{st.min_step_cycle}, {st.max_step_cycle}] s")

    def _on_timer(self):
        now = self._now()
        due = [h for h in self.held if h[0] <= now]
        self.held = [h for h in self.held if h[0] > now]
        for _, publish in due:
            publish()
        # Requests whose footprints never came: the answer would be late now, or the planner
        # is gone (in lockstep the manager holds simulated time at t2 for our answer, so
        # waiting for t2 alone would stall the simulation). Until then, ask again.
        wall = time.monotonic()
        st = self.settings
        for key, pending in list(self.pending.items()):
            conn = pending.conn
            if now >= conn.time or wall - pending.asked > st.footprint_timeout_wall:
                self.pending.pop(key)
                if pending.standing:
                    # Nothing executes that the answer could replace: standing still is the
                    # answer (as with no planner at all), not a dropped update.
                    self._warn(f"no footprints for t2={conn.time:.3f} (standing): stays "
                               "standing", key="no_footprints_standing")
                    self._answer(DiagnosticStatus.WARN, conn.time, {"reason": "no_footprints"})
                else:
                    self._refuse(conn.time, "no_footprints")
            elif wall - pending.sent >= st.footprint_resend_wall:
                pending.sent = wall
                self.pub_plan.publish(pending.msg)

    # -- outputs ----------------------------------------------------------------------------
    def _values(self, traj, result, validation_time):
        e = traj.zmp_error
        return {
            "trajectory_id": traj.trajectory_id,
            "connected_to": traj.connected_to,
            "start_time": f"{traj.start_time:.9f}",
            # A trajectory that is only a stop connects to its successor at its end, from
            # standing.
            "next_connection_time": f"{(traj.next_connection_time or traj.end_time):.9f}",
            "end_time": f"{traj.end_time:.9f}",
            "iterations": traj.iterations,
            "zmp_error_mean_mm": f"{e.mean() * 1e3:.4f}",
            "zmp_error_max_mm": f"{e.max() * 1e3:.4f}",
            "generation_time_s": f"{traj.generation_time_s:.6f}",
            "validation_time_s": f"{validation_time:.6f}",
            "validation": "ok" if result.ok else result.failures[0].check,
            "steps": len(traj.steps),
            "arm_posture": self.arm_preset,
            "payload_kg": f"{sum(p.mass for p in traj.payload):.3f}",
        }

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
        for k in publish_indices(traj, self.settings.publish_period):
            ns = int(round(rel[k] * 1e9))
            jt.points.append(JointTrajectoryPoint(
                positions=traj.q[k].tolist(), velocities=traj.qd[k].tolist(),
                time_from_start=Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)))
        now = time.monotonic()
        if wall_start is not None:
            values["compute_wall_s"] = f"{now - wall_start:.6f}"
        values["published_wall"] = f"{now:.6f}"
        info = self._status(DiagnosticStatus.OK, values)
        info.message = "ok"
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
