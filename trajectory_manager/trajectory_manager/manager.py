"""The trajectory manager (paper section 4.4, Figure 6): stores the trajectories, splices the
next one in exactly at its start time t2, tells the generator when to generate, and gives the
servo references at any time.

Conductor order per update: watchdog -> expire unanswered requests -> drop trajectories that
no longer matter -> issue the request that is due -> phase. The node calls ``update`` from its
/clock and timer callbacks, ``offer``/``offer_answer`` when an answer arrives, and
``reference_chunk`` to fill /joint_commands.
"""

import bisect
import logging
from dataclasses import dataclass, field, replace

import numpy as np
from h7_description import JOINT_NAMES, reset_pose_array

from .acceptance import Decision, Jump, Reason, judge, measure_jump
from .errors import InvalidParameter, MalformedTrajectory
from .params import ManagerParams
from .sampling import interp_zmp, sample_trajectory, zmp_in_base
from .schedule import Phase, RequestScheduler, RequestState, walking_phase
from .store import resample_root, resample_zmp
from .watchdog import FeedbackWatchdog

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Event:
    """Something worth a /diagnostics entry: kind ("accepted", "rejected", "refused",
    "no_motion", "missing", "cancelled", "phase", "watchdog"), level ("OK"/"WARN"/"ERROR"),
    message, values (str -> str)."""

    kind: str
    level: str
    message: str
    values: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Chunk:
    """References for consecutive servo ticks: times (M,) [s, sim time], positions (M, 36)
    [rad], velocities (M, 36) [rad/s], JOINT_NAMES order."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray


def _decision_values(d):
    return {
        "reason": d.reason.value, "trajectory_id": d.trajectory_id,
        "start_time": f"{d.start_time:.6f}", "arrival_time": f"{d.arrival_time:.6f}",
        "margin_s": f"{d.start_time - d.arrival_time:.6f}",
        "position_jump_rad": f"{d.jump.position:.6g}",
        "position_jump_joint": d.jump.position_joint,
        "velocity_jump_rad_s": f"{d.jump.velocity:.6g}",
        "velocity_jump_joint": d.jump.velocity_joint, "detail": d.detail,
    }


class TrajectoryManager:
    """ROS-free trajectory manager. All times are simulated time [s] except ``now_wall``."""

    def __init__(self, params=None, hold_pose=None):
        """hold_pose: (36,) [rad] references before any trajectory (default: the H7 reset pose)."""
        self.params = (params or ManagerParams()).validate()
        self.hold_pose = np.array(reset_pose_array() if hold_pose is None else hold_pose, float)
        if self.hold_pose.shape != (len(JOINT_NAMES),):
            raise MalformedTrajectory("hold_pose", self.hold_pose.shape)
        self.scheduler = RequestScheduler(self.params.schedule,
                                          self.params.acceptance.time_tolerance)
        self.watchdog = FeedbackWatchdog(self.params.watchdog)
        self._fall = None         # (sim time, reason) once a fall is latched
        self._chain = []          # accepted trajectories, sorted by start_time
        self._starts = []
        self._events = []
        self._phase = Phase.STANDING
        self._feedback_ok = not self.params.watchdog.require_feedback
        self._now = 0.0
        self.decisions = []       # every Decision, oldest first (bounded)

    # ---------------------------------------------------------------- state
    @property
    def phase(self):
        """Phase at the last update."""
        return self._phase

    @property
    def fallen(self):
        """(sim time [s], reason) of the latched fall, or None."""
        return self._fall

    def fall(self, now, reason):
        """The robot fell (or is beyond recovery) at sim time ``now`` [s]: go to safe_stop for
        good, ask for nothing more, hold the reference of that instant (fall_reaction.py)."""
        if self._fall is not None:
            return
        self.hold_pose = self.reference_at(np.array([now])).positions[0].copy()
        self._fall = (float(now), str(reason))
        self._chain.clear()
        self._starts.clear()
        for req in self.scheduler.open_requests():
            req.state = RequestState.EXPIRED
        self._emit("fall", "ERROR", f"fall at {now:.3f} s: {reason}; safe_stop, no more "
                   "walking commands", {"time": f"{now:.6f}", "reason": str(reason)})

    @property
    def feedback_ok(self):
        """Watchdog state at the last update."""
        return self._feedback_ok

    @property
    def trajectories(self):
        """Accepted trajectories still relevant (executing and waiting), by start time."""
        return list(self._chain)

    def executing_at(self, t):
        """The trajectory in force at sim time ``t`` [s] (None = hold pose)."""
        i = bisect.bisect_right(self._starts, t) - 1
        return self._chain[i] if i >= 0 else None

    def executing_id_at(self, t):
        """Id of the trajectory executing at ``t`` ("" when standing: none or ended)."""
        traj = self.executing_at(t)
        if traj is None or t >= traj.end_time:
            return ""
        return traj.trajectory_id

    def drain_events(self):
        """Events since the last call, oldest first."""
        events, self._events = self._events, []
        return events

    def _emit(self, kind, level, message, values=None):
        self._events.append(Event(kind, level, message, dict(values or {})))
        if level != "OK" or kind in ("accepted", "phase", "watchdog"):
            _log.info("%s: %s", kind, message)

    def set_params(self, params):
        """Swap in new ManagerParams at run time (the servo tick cannot change)."""
        params = params.validate()
        for old, new in ((self.params.schedule.tick, params.schedule.tick),
                         (self.params.stream.tick, params.stream.tick)):
            if abs(old - new) > 1e-12:
                raise InvalidParameter("tick", new, f"unchanged at run time ({old} s)")
        self.params = params
        self.scheduler.params = params.schedule
        self.scheduler.time_tolerance = params.acceptance.time_tolerance
        self.watchdog.params = params.watchdog

    # ---------------------------------------------------------------- inputs
    def feedback(self, now, now_wall, sample_time=None):
        """A /joint_states arrived at sim time ``now`` / wall time ``now_wall`` [s], sampled at
        sim time ``sample_time`` [s] (its stamp; default ``now``)."""
        self.watchdog.feed(now, now_wall, sample_time)

    def update(self, now, now_wall, generator_present=True):
        """Advance to sim time ``now`` [s]; returns the GenerationRequests to publish now.

        generator_present: False while no generator can hear a request (none is discovered):
        no request is issued then, so none expires unanswered as ``missing``."""
        self._now = float(now)
        state = self.watchdog.check(now, now_wall)
        if state.ok != self._feedback_ok:
            self._feedback_ok = state.ok
            self._emit("watchdog", "OK" if state.ok else "ERROR",
                       "feedback ok" if state.ok else f"feedback lost: {state.reason}",
                       {"sim_age_s": f"{state.sim_age:.4f}",
                        "wall_age_s": f"{state.wall_age:.4f}"})
        for req in self.scheduler.open_requests():
            if req.t2 <= now:
                req.state = RequestState.EXPIRED
                self._emit("missing", "WARN", f"no usable answer for t2 = {req.t2:.6f} s",
                           {"start_time": f"{req.t2:.6f}", "reason": "missing"})
        i = bisect.bisect_right(self._starts, now) - 1
        if i > 0:  # trajectories before the executing one can no longer be referenced
            del self._chain[:i]
            del self._starts[:i]
        requests = []
        req = self.scheduler.due(now, self._chain[-1] if self._chain else None,
                                 self._feedback_ok and self._fall is None
                                 and generator_present)
        if req is not None:
            requests.append(req)
        executing = self.executing_at(now)
        phase = walking_phase(now, executing, bool(self._starts) and self._starts[-1] > now,
                              self._feedback_ok and self._fall is None)
        if phase is not self._phase:
            self._emit("phase", "OK", f"{self._phase.value} -> {phase.value}",
                       {"phase": phase.value, "time": f"{now:.6f}"})
            self._phase = phase
        return requests

    def offer_answer(self, info, arrival_time):
        """A generator answer without a trajectory (WARN no_motion_commanded or ERROR).

        Marks the matching request answered and reports it; returns a Decision for ERROR,
        None for WARN.
        """
        req = self.scheduler.find(info.start_time)
        if info.level == "WARN":
            if req is not None and req.state is RequestState.OPEN:
                req.state = RequestState.NO_MOTION
            self._emit("no_motion", "OK", f"generator: nothing to do at {info.start_time:.6f} s",
                       {"start_time": f"{info.start_time:.6f}", "reason": info.reason})
            return None
        if req is not None and req.state is RequestState.OPEN:
            req.state = RequestState.REFUSED
        detail = ", ".join(f"{k}={info.values[k]}" for k in ("reason", "check", "time", "amount")
                           if k in info.values)
        return self._record(Decision(Reason.REFUSED_BY_GENERATOR, info.trajectory_id,
                                     info.start_time, float(arrival_time), Jump(), detail))

    def offer_malformed(self, error, start_time, arrival_time, trajectory_id=""):
        """Report an answer that could not be parsed (``error``: MalformedTrajectory)."""
        return self.reject(Reason.MALFORMED, start_time, arrival_time, trajectory_id, str(error))

    def reject(self, reason, start_time, arrival_time, trajectory_id="", detail=""):
        """Drop an answer for ``reason`` (a Reason) without looking at it further; an open
        request with that start time counts as answered."""
        start_time = float(start_time)
        req = self.scheduler.find(start_time) if np.isfinite(start_time) else None
        if req is not None and req.state is RequestState.OPEN:
            req.state = RequestState.REJECTED
        return self._record(Decision(Reason(reason), trajectory_id, start_time,
                                     float(arrival_time), Jump(), detail))

    def command(self, kind, values):
        """The operator's command (``RequestScheduler.command``): True when it changed."""
        return self.scheduler.command(kind, values)

    def is_requested(self, start_time):
        """True if a generation request was issued for ``start_time`` [s] (any state)."""
        return self.scheduler.find(float(start_time)) is not None

    def request_state(self, start_time):
        """RequestState of the request for ``start_time`` [s], or None if never requested."""
        req = self.scheduler.find(float(start_time))
        return None if req is None else req.state

    def offer(self, trajectory, arrival_time):
        """A complete, well-formed trajectory (its info OK) arrived at sim ``arrival_time``.

        Returns the Decision; on acceptance the trajectory is spliced in at its start time
        (references for t >= t2 come from it) and every other open request is cancelled.
        """
        t2 = trajectory.start_time
        old = self.reference_at(np.array([t2]))
        new = sample_trajectory(trajectory, np.array([t2]))
        jump = measure_jump(old.positions[0], old.velocities[0], new.positions[0],
                            new.velocities[0])
        req = self.scheduler.find(t2)
        decision = judge(trajectory, arrival_time, req, self.executing_id_at(t2), jump,
                         self.params.acceptance, self._feedback_ok and self._fall is None)
        if req is not None and req.state is RequestState.OPEN:
            req.state = RequestState.ACCEPTED if decision.accepted else RequestState.REJECTED
        if decision.accepted:
            self._splice(trajectory)
            for other in self.scheduler.open_requests():
                other.state = RequestState.CANCELLED
                self._emit("cancelled", "OK", f"request for t2 = {other.t2:.6f} s obsolete",
                           {"start_time": f"{other.t2:.6f}"})
        return self._record(decision)

    def attach_zmp(self, start_time, times, zmp_xy):
        """Attach desired ZMP samples (M,) [s] / (M, 2) [m, odom] to the accepted trajectory
        starting at ``start_time``; returns True if one was found."""
        return self._attach(start_time, "zmp_desired", resample_zmp, times, zmp_xy)

    def attach_root(self, start_time, times, poses):
        """Attach base_link poses (M,) [s] / (M, 7) [m, quaternion xyzw, odom] to the accepted
        trajectory starting at ``start_time``; returns True if one was found."""
        return self._attach(start_time, "root_pose", resample_root, times, poses)

    def _attach(self, start_time, name, resample, times, values):
        tol = self.params.acceptance.time_tolerance
        for k, traj in enumerate(self._chain):
            if abs(traj.start_time - start_time) <= tol:
                self._chain[k] = replace(traj, **{name: resample(traj, times, values)})
                return True
        return False

    def _splice(self, trajectory):
        i = bisect.bisect_left(self._starts, trajectory.start_time)
        if i < len(self._chain):  # later trajectories continued the old chain: obsolete now
            for dropped in self._chain[i:]:
                self._emit("cancelled", "WARN", f"{dropped.trajectory_id} superseded",
                           {"trajectory_id": dropped.trajectory_id})
            del self._chain[i:]
            del self._starts[i:]
        self._chain.append(trajectory)
        self._starts.append(trajectory.start_time)

    def _record(self, decision):
        self.decisions = self.decisions[-99:] + [decision]
        kind = "accepted" if decision.accepted else (
            "refused" if decision.reason is Reason.REFUSED_BY_GENERATOR else "rejected")
        level = "OK" if decision.accepted else "WARN"
        self._emit(kind, level, f"{decision.trajectory_id or '?'} at "
                   f"{decision.start_time:.6f} s: {decision.reason.value}"
                   + (f" ({decision.detail})" if decision.detail else ""),
                   _decision_values(decision))
        return decision

    # ---------------------------------------------------------------- outputs
    def reference_at(self, times):
        """Samples of the spliced references at sim ``times`` (M,) [s].

        Each time takes the trajectory with the latest start <= t (old before t2, new from t2);
        before any trajectory the hold pose with zero velocity.
        """
        times = np.asarray(times, dtype=float).reshape(-1)
        m = times.shape[0]
        pos = np.tile(self.hold_pose, (m, 1))
        vel = np.zeros((m, len(JOINT_NAMES)))
        seg = np.searchsorted(np.asarray(self._starts), times, side="right") - 1
        for k in np.unique(seg[seg >= 0]):
            rows = seg == k
            s = sample_trajectory(self._chain[k], times[rows])
            pos[rows], vel[rows] = s.positions, s.velocities
        return _Ref(times, pos, vel)

    def reference_chunk(self, t_from, n_ticks):
        """The references for ``n_ticks`` servo ticks from ``t_from`` [s]: a Chunk."""
        tick = self.params.stream.tick
        times = t_from + tick * np.arange(int(n_ticks))
        ref = self.reference_at(times)
        return Chunk(times, ref.positions, ref.velocities)

    def zmp_in_base_at(self, times):
        """Desired ZMP (M, 3) [m] in the planned base_link frame of the trajectory in force at
        each time (the balancer's reference); NaN where none or not yet attached."""
        times = np.asarray(times, dtype=float).reshape(-1)
        out = np.full((times.shape[0], 3), np.nan)
        seg = np.searchsorted(np.asarray(self._starts), times, side="right") - 1
        for k in np.unique(seg[seg >= 0]):
            rows = seg == k
            out[rows] = zmp_in_base(self._chain[k], times[rows])
        return out

    def zmp_at(self, times):
        """Desired ZMP (M, 2) [m, odom] of the trajectory in force at each time; NaN if none."""
        times = np.asarray(times, dtype=float).reshape(-1)
        out = np.full((times.shape[0], 2), np.nan)
        seg = np.searchsorted(np.asarray(self._starts), times, side="right") - 1
        for k in np.unique(seg[seg >= 0]):
            rows = seg == k
            out[rows] = interp_zmp(self._chain[k], times[rows])
        return out


@dataclass(frozen=True)
class _Ref:
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
