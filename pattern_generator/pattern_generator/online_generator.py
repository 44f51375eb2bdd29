"""The pattern generator's side of the online cycle (Figure 6), without ROS.

``OnlineGenerator`` keeps what the node used to: the trajectories it may be asked to continue,
the one the manager accepted last, the operator's posture, arm and payload commands, the
measured soles and executed joints, and the open plan requests. Its three entry points follow
a generation request through:

1. ``request(t2, executing_id, ...)``: the state at the connection time t2 (or standing),
   moved onto the measured soles, and the plan request to send the footprint planner
   (``PlanAsk``), or the answer at once (``Answer``: stopping, no planner, refused);
2. ``footprints(key, plan, ...)``: the planner's answer: generation, validation and the milder
   attempts of ``degrade.search``; the accepted trajectory to publish (``Publish``) with the
   ``/diagnostics`` statuses of the generation (``Statuses``), or a refusal (``Answer``);
3. ``tick(now, wall)``: plan requests asked again or timed out, held results released (the
   delay test hook).

Each returns a list of these outputs in the order they are to be published; the node
(``node.py``) turns them into messages. Times: ``now``/``t2`` simulated [s]; ``wall``
monotonic wall time [s] of this host. Levels are diagnostic_msgs' (OK 0, WARN 1, ERROR 2).
"""

import math
import time
from collections import OrderedDict
from dataclasses import dataclass, replace

import numpy as np

import h7_description as h7

from .connection import anchored_to, connection_state
from .degrade import Attempt, relaxed_plan, search
from .errors import PatternGeneratorError
from .footprints import Footprint, other
from .generator import (PatternGenerator, generate_from_standing, standing_at_end,
                        standing_state)
from .online import (check_parameters, inside_step, limited_landing_move, retimed,
                     standing_from_joints, standing_pose_agrees, step_cycles, steps_from_plan)
from .upper_body import (InvalidPayload, UnknownPreset, payload_point_mass, preset_motion,
                         preset_target)
from .validation import validate

OK, WARN, ERROR = 0, 1, 2
#: Status names on /diagnostics.
TRAJECTORY_STATUS = "pattern_generator: trajectory"
GENERATION_STATUS = "pattern_generator: generation"
DEGRADED_STATUS = "pattern_generator: degraded"
STANDING, WALKING = "standing", "walking"
SOLE_SIDES = {"l_sole": "l", "r_sole": "r"}
#: Landings of a walking plan (the commanded step, one more, the stopping step); a plan with
#: fewer is a stop.
WALKING_PLAN_LANDINGS = 3


@dataclass
class Answer:
    """A trajectory_info answer without a trajectory (``values`` has start_time and reason)."""

    level: int
    values: dict


@dataclass
class PlanAsk:
    """A plan request to the footprint planner: its stamp [ns] (the answer's key),
    ``STANDING`` or ``WALKING``, and the soles [(side, x, y, yaw)] in odom [m, rad]."""

    key: int
    frame: str
    poses: list


@dataclass
class Statuses:
    """/diagnostics statuses [(level, name, message, values)] of one generation."""

    statuses: list


@dataclass
class Publish:
    """An accepted trajectory and its info values; ``wall_start`` [s, monotonic] when its
    footprints came (None for a held one: its compute time excludes the hold)."""

    traj: object
    values: dict
    wall_start: float = None


@dataclass
class PlanRequest:
    """A plan request waiting for its footprints: the state it continues, whether the robot
    stands at t2, the request, and when it was first and last sent (wall) [s]."""

    conn: object
    standing: bool
    ask: PlanAsk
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


def _ns(t):
    """Seconds -> integer nanoseconds, as a builtin_interfaces stamp holds them."""
    return int(round(t * 1e9))


class OnlineGenerator:
    """See the module docstring. ``groups``: the node's built parameter groups
    (``online.parameter_groups``); ``warn(message, key)`` and ``info(message)`` log."""

    def __init__(self, groups, warn, info=lambda message: None):
        self.warn, self.info = warn, info
        self.configure(groups)
        self.trajectories = OrderedDict()     # id -> Trajectory
        self.accepted = None                  # id of the last trajectory the manager accepted
        self.initial_standing = standing_state()
        self.posture = np.zeros(3)
        self.upper_target = None              # keep the current upper body
        self.arm_preset = "arms_down"
        self.payload = ()
        self.pending = {}                     # plan request stamp [ns] -> PlanRequest
        # trajectory id -> (planner time [s] of its first step, that step's P at its t2
        # (Footprint, odom))
        self.step_plans = OrderedDict()
        self.held = []                        # (release sim time, Publish) for the delay hook
        self.counter = 0
        self.executed_q = None                # last /walking/executed positions (36,) [rad]
        self.measured_soles = None            # (sample time [s], {side: (x, y, yaw)})

    def configure(self, groups):
        """Use validated parameter groups (raises ValueError for ones out of range)."""
        check_parameters(groups)
        self.cfg, self.margins = groups["generator"], groups["validation"]
        self.degrade, self.settings = groups["degrade"], groups[""]
        self.gen = PatternGenerator(self.cfg)

    # -- operator commands and measurements -------------------------------------------------
    def set_posture(self, rpy):
        """Torso posture offset (roll, pitch, yaw) [rad], clamped to the settings' limits."""
        v = np.asarray(rpy, float)
        if not np.all(np.isfinite(v)):
            self.warn(f"torso posture {v.tolist()} is not finite: ignored", None)
            return
        st = self.settings
        lim = np.array([st.max_torso_roll, st.max_torso_pitch, st.max_torso_yaw])
        clipped = np.clip(v, -lim, lim)
        if np.any(clipped != v):
            self.warn(f"torso posture {v.round(3).tolist()} clamped to "
                      f"{clipped.round(3).tolist()} rad", None)
        self.posture = clipped

    def set_arm_posture(self, name):
        try:
            self.upper_target = preset_target(name)
            self.arm_preset = name
        except UnknownPreset as exc:
            self.warn(f"{exc}: ignored", None)

    def set_payload(self, frame, mass, com):
        """A payload of ``mass`` [kg] at ``com`` [m] in link ``frame`` (0 kg clears it)."""
        try:
            pm = payload_point_mass(self.gen.model, frame, mass, com,
                                    self.settings.max_payload_mass)
        except InvalidPayload as exc:
            self.warn(f"{exc}: payload unchanged", None)
            return
        self.payload = () if pm is None else (pm,)
        self.info(f"payload {mass:.3f} kg at {frame}" if pm else "payload cleared")

    def manager_accepted(self, trajectory_id):
        if trajectory_id in self.trajectories:
            self.accepted = trajectory_id

    def set_executed(self, names, q):
        """The joint positions [rad] the manager executes (``names`` must be JOINT_NAMES)."""
        q = np.asarray(q, float)
        if list(names) != list(h7.JOINT_NAMES) or q.shape != (len(h7.JOINT_NAMES),) \
                or not np.all(np.isfinite(q)):
            self.warn(f"/walking/executed with {len(names)} names, {q.size} positions "
                      "(not JOINT_NAMES, or not finite): ignored", "executed")
            return
        self.executed_q = q

    def set_measured_soles(self, stamp, soles):
        """Measured sole poses {side: (x, y, yaw)} [m, rad] in odom at sim time ``stamp``."""
        if any(not all(math.isfinite(x) for x in v) for v in soles.values()):
            self.warn("/walking/measured_soles is not finite: ignored", "measured")
            return
        if set(soles) != {"l", "r"}:
            self.warn(f"/walking/measured_soles with soles {sorted(soles)}: ignored", "measured")
            return
        self.measured_soles = (stamp, dict(soles))

    # -- 1. a generation request ------------------------------------------------------------
    def request(self, t2, executing_id, now, wall, planner_present):
        """Outputs for a generation request for connection time ``t2`` continuing
        ``executing_id`` ("" standing); ``planner_present``: a footprint planner listens."""
        st = self.settings
        if not math.isfinite(t2) or t2 < now - 1.0:
            self.warn(f"generation request for t2={t2} is in the past: ignored", None)
            return []
        if now > 0.0 and t2 > now + st.max_request_lead:
            # (now = 0: no /clock yet, nothing to compare with.)
            return self._refuse(t2, "future_request", detail=f"t2 {t2:.3f} s is more than "
                                f"max_request_lead={st.max_request_lead} s after {now:.3f} s")
        standing = executing_id == ""
        inside = traj = None
        try:
            if standing:
                # The manager executes nothing at t2: the answer continues nothing ("").
                conn = replace(self._standing_at(t2), trajectory_id="")
            else:
                traj = self.trajectories.get(executing_id)
                if traj is None:
                    return self._refuse(t2, "unknown_trajectory", detail=executing_id)
                if traj.next_connection_time is None and t2 >= traj.end_time - 1e-6:
                    # A stop's next connection is its end, where the robot stands still:
                    # the manager executes nothing there (its trajectories end at end_time),
                    # so the answer continues nothing ("", else wrong_connection).
                    standing = True
                    conn = replace(self._standing_at(t2, traj), trajectory_id="")
                elif traj.next_connection_time is None:
                    # Inside a stop: it is not re-planned (a new stop would follow it).
                    return [self._answer(WARN, t2, {"reason": "stopping"})]
                else:
                    conn = connection_state(traj, t2)
                    inside = inside_step(traj, t2)
        except (ValueError, PatternGeneratorError) as exc:
            return self._refuse(t2, "no_connection", detail=str(exc))
        if not planner_present:
            # No footprint planner (yet, or any more): standing still is the safe answer.
            if standing:
                return [self._answer(WARN, t2, {"reason": "no_planner"})]
            return self._refuse(t2, "no_planner")
        if inside is None:
            conn, anchoring = self._anchored(conn, now)
        else:
            # Inside a step the plan keeps the executing one's soles: the support sole turns
            # under the swing's reaction while it carries the robot (0.06-0.12 rad between
            # re-plans 0.2 s apart in the exact-model soak), and re-anchoring on it turned
            # the whole plan each time; the generator's correction then missed the desired
            # ZMP by 50 mm mean. The step's t2 request anchors on the measured soles.
            anchoring = {"measured_soles": "inside_step"}
        plan_time, landing_time, step_start = None, None, None
        key = _ns(t2)
        if inside is not None:
            # Inside the executing step the planner re-plans that step: the same stance and
            # planner time as when the step was planned (its velocity ramp starts from the
            # same state), the step's landing as P, and its landing time kept.
            plan_time = self.step_plans.get(executing_id, (traj.start_time,))[0]
            landing_time = inside
            ds = st.double_support_share
            cycle = traj.steps[0].single_support / (1.0 - ds)
            step_start = landing_time - (1.0 - ds / 2.0) * cycle
            key = _ns(plan_time)
        poses = [(side, conn.feet[side].x, conn.feet[side].y, conn.feet[side].yaw)
                 for side in (conn.next_swing, other(conn.next_swing))]
        p = conn.previous_next_landing
        if inside is not None and executing_id in self.step_plans:
            # Figure 3b's P inside a step is the step's P at its t2, not where the last
            # re-plan moved the landing: the planner's first_landing_max_shift then bounds
            # the move over the step's t2 and all of its re-plans, as per step (re-plans every
            # 0.2 s had moved a landing 15 cm in one step, 4 cm at a time, and the robot
            # fell). Re-plans inside a step are not re-anchored, so it is in their frame.
            p = self.step_plans[executing_id][1]
        if p is not None and not standing:
            poses.append((p.side, p.x, p.y, p.yaw))
        ask = PlanAsk(key, STANDING if standing else WALKING, poses)
        self.pending[key] = PlanRequest(conn, standing, ask, wall, wall, anchoring, plan_time,
                                        landing_time, step_start)
        return [ask]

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
            self.warn(f"measured soles {age:.3f} s old at the request: planned soles used",
                      "measured_stale")
            return conn, {"measured_soles": "stale", "measured_soles_age_s": f"{age:.4f}"}
        # The sole on the floor until the connection: the next swing foot at a double
        # support, the support foot inside a step.
        side = conn.next_swing if conn.swing is None else other(conn.next_swing)
        moved, (dx, dy, dyaw) = anchored_to(conn, side, *soles[side])
        correction = {"sole_correction_x_m": f"{dx:.6f}", "sole_correction_y_m": f"{dy:.6f}",
                      "sole_correction_yaw_rad": f"{dyaw:.6f}"}
        if math.hypot(dx, dy) > st.max_sole_correction or abs(dyaw) > st.max_sole_correction_yaw:
            self.warn(f"measured {side} sole {math.hypot(dx, dy):.3f} m, {dyaw:.3f} rad from "
                      "the plan (more than max_sole_correction): planned soles used",
                      "measured_far")
            return conn, {"measured_soles": "too_far", **correction}
        return moved, {"measured_soles": "used", "measured_soles_anchor": f"{side}_sole",
                       "measured_soles_age_s": f"{age:.4f}", **correction}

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
            self.warn(f"the end of {traj.trajectory_id} is not the pose the manager executes "
                      "(/walking/executed): standing planned from the executed pose",
                      "standing_pose")
            return standing_from_joints(t2, self.executed_q)
        return standing_at_end(traj, t2)

    # -- 2. the footprints ------------------------------------------------------------------
    def footprints(self, key, landings, clock, wall_start):
        """Outputs for the planner's answer to the plan request stamped ``key`` [ns]:
        ``landings`` [(sole frame, x, y, yaw, landing time [s])] in odom [m, rad],
        ``clock()`` sim time [s] now, ``wall_start`` [s] its arrival."""
        pending = self.pending.pop(key, None)
        if pending is None:
            return []  # an answer to a request that is gone (or to another generator)
        conn, standing = pending.conn, pending.standing
        t2 = conn.time
        plan_t = t2 if pending.step_start is None else pending.step_start
        if pending.landing_time is not None and len(landings) < WALKING_PLAN_LANDINGS:
            # A stop commanded while a foot swings (its stopping step, with or without a
            # closing step before it): that step lands as planned and the stop is planned at
            # the next connection time, as without regeneration.
            return [self._answer(WARN, t2, {"reason": "stop_at_next_step"})]
        if not landings:
            if standing:
                return [self._answer(WARN, t2, {"reason": "no_motion_commanded"})]
            return self._refuse(t2, "empty_plan")
        try:
            plan = []
            for frame, x, y, yaw, t in landings:
                if frame not in SOLE_SIDES:
                    raise PatternGeneratorError(f"footprint frame {frame!r}")
                plan.append((Footprint(SOLE_SIDES[frame], x, y, yaw), t))
            cut = 0.0
            if pending.landing_time is not None:
                plan = retimed(plan, pending.landing_time)
                if conn.swing is not None:      # (before the first lift-off: all of it ahead)
                    plan, cut = limited_landing_move(
                        plan, conn.swing, self.cfg.swing_vertical_share,
                        self.settings.inside_step_swing_accel_max)
            self._check_plan(plan, plan_t)
        except (PatternGeneratorError, ValueError) as exc:
            return self._refuse(t2, "generation_failed", detail=str(exc))
        # No milder attempt once simulated time reached t2: the answer would be late (in
        # lockstep the manager holds simulated time before t2 while it waits).
        outcome = search(lambda relaxation: self._attempt(conn, standing, plan, plan_t,
                                                          relaxation),
                         self.degrade, too_late=lambda: clock() >= t2)
        best, first = outcome.best, outcome.attempts[0]
        shown = best if best is not None else first
        self.counter += 1
        if shown.trajectory is None:
            return self._refuse(t2, "generation_failed", detail=first.detail,
                                attempts=len(outcome.attempts))
        traj = replace(shown.trajectory, trajectory_id=f"{self.counter:06d}")
        values = self._values(traj, shown.result, shown.validation_time)
        values["compute_wall_s"] = f"{time.monotonic() - wall_start:.6f}"
        # Monotonic wall clock of this host (shared by all processes on Linux): the manager
        # splits the request-to-answer time into its hops with it.
        values["request_received_wall"] = f"{pending.asked:.6f}"
        values["attempts"] = len(outcome.attempts)
        values.update(pending.anchoring or {})
        if pending.landing_time is not None:
            values["landing_move_cut_m"] = f"{cut:.6f}"
        if outcome.degraded:
            values.update(degraded=best.relaxation.reason, given_up=best.relaxation.given_up(),
                          command_scale=f"{best.relaxation.scale:.4g}",
                          cycle_factor=f"{best.relaxation.cycle_factor:.4g}",
                          nominal_failure=f"{first.failure} {first.detail}".strip())
        statuses = [(OK if best is not None else ERROR, GENERATION_STATUS, "", values)]
        if outcome.degraded:
            message = f"degraded ({best.relaxation.given_up()}): {values['nominal_failure']}"
            statuses.append((WARN, DEGRADED_STATUS, message, values))
            self.warn(f"t2={t2:.3f}: {message}", "degraded")
        out = [Statuses(statuses)]
        if best is None:
            failure = first.result.failures[0] if first.failure != "forced_by_test" else None
            return out + self._refuse(
                t2, "validation_failed", check=first.failure,
                time=f"{failure.time:.3f}" if failure else f"{t2:.3f}",
                amount=f"{failure.amount:.6g}" if failure else "0", detail=first.detail,
                trajectory_id=traj.trajectory_id, attempts=len(outcome.attempts))
        # The first step's P at its t2 (Figure 3b: its landing moved at most
        # first_landing_max_shift from there), kept through the re-plans inside it.
        if pending.plan_time is not None:
            origin = self.step_plans.get(conn.trajectory_id,
                                         (None, traj.steps[0].footprint))[1]
        elif conn.previous_next_landing is not None and not standing:
            origin = conn.previous_next_landing
        else:
            origin = traj.steps[0].footprint
        self._keep(traj, t2 if pending.plan_time is None else pending.plan_time, origin)
        if self.settings.debug_publish_delay > 0.0:
            # (compute_wall_s then excludes the hold: the manager sees it as delivery delay)
            self.held.append((t2 + self.settings.debug_publish_delay, Publish(traj, values)))
            return out
        return out + [Publish(traj, values, wall_start)]

    def _keep(self, traj, plan_time, origin):
        """Keep ``traj`` to connect to (and its first step's planner time and its P at that
        step's t2), evicting the oldest beyond ``history`` but never the one
        the manager accepted."""
        history = self.settings.history
        self.trajectories[traj.trajectory_id] = traj
        self.step_plans[traj.trajectory_id] = (plan_time, origin)
        while len(self.step_plans) > 2 * history:
            self.step_plans.pop(next(iter(self.step_plans)))
        while len(self.trajectories) > history:
            oldest = next(iter(self.trajectories))
            if oldest == self.accepted:
                self.trajectories.move_to_end(oldest)
                if len(self.trajectories) <= history + 1:
                    break
                continue
            self.trajectories.pop(oldest)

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

    # -- 3. time passing --------------------------------------------------------------------
    def tick(self, now, wall):
        """Held results due at sim time ``now``, and the plan requests to send again or to
        give up at wall time ``wall``."""
        out = [p for t, p in self.held if t <= now]
        self.held = [h for h in self.held if h[0] > now]
        # Requests whose footprints never came: the answer would be late now, or the planner
        # is gone (in lockstep the manager holds simulated time at t2 for our answer, so
        # waiting for t2 alone would stall the simulation). Until then, ask again.
        st = self.settings
        for key, pending in list(self.pending.items()):
            t2 = pending.conn.time
            if now >= t2 or wall - pending.asked > st.footprint_timeout_wall:
                self.pending.pop(key)
                if pending.standing:
                    # Nothing executes that the answer could replace: standing still is the
                    # answer (as with no planner at all), not a dropped update.
                    self.warn(f"no footprints for t2={t2:.3f} (standing): stays standing",
                              "no_footprints_standing")
                    out.append(self._answer(WARN, t2, {"reason": "no_footprints"}))
                else:
                    out += self._refuse(t2, "no_footprints")
            elif wall - pending.sent >= st.footprint_resend_wall:
                pending.sent = wall
                out.append(pending.ask)
        return out

    # -- answers ----------------------------------------------------------------------------
    @staticmethod
    def _answer(level, t2, values):
        return Answer(level, {"start_time": f"{t2:.9f}", **values})

    def _refuse(self, t2, reason, **extra):
        self.warn(f"refused the trajectory for t2={t2:.3f}: {reason} {extra or ''}", reason)
        return [self._answer(ERROR, t2, {"reason": reason, **extra})]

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
