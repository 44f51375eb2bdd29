"""The trajectory manager's online cycle (ROS-free): what the node does between its inputs and
its publishers, section 4.4 of the paper around the core ``TrajectoryManager``.

``OnlineManager`` owns the core manager, the chunk streamer, the answer intake, the leg
odometry feed and the fall check, and keeps the periods of the periodic outputs:

- ``clock(t, wall, present)``: a /clock; a jump back by more than ``TIME_RESET_THRESHOLD``
  restarts the cycle (a restarted simulation);
- ``timer(wall, present)``: the node's wall-time timer; when simulated time has stood still for
  ``stall_resend_period`` the buffered references are sent again (a simulator that lost them
  would otherwise wait for ever), and the phase and the tick statistics are due on wall time;
- both run ``update``: the generation requests, the reference chunks due (with the desired ZMP
  in the planned base frame over each chunk for the robot's balancer), /walking/executed and
  /zmp/desired at their sim-time periods, and the manager's events;
- the sensor inputs (``joint_states``, ``imu``, ``sole_force``) feed the watchdog, the leg
  odometry and the fall check; the answer inputs go to the ``AnswerIntake``.

Every entry point returns plain data (``Outputs``, estimates, delivery reports) that the node
turns into messages. ``present``: a generator hears the requests and can answer. Times:
``t``/``now`` simulated [s]; ``wall`` monotonic [s]; frames as in ``TrajectoryManager``.
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np
from h7_description import referenced_base_attitude

from .answer_intake import AnswerIntake
from .fall_reaction import is_fall
from .leg_odometry import SIDES, SOLE_FRAMES
from .manager import TrajectoryManager
from .odometry_feed import OdometryFeed
from .params import node_params
from .streaming import ChunkStreamer, TickStats

#: A jump of simulated time backwards by more than this means the simulation restarted [s].
TIME_RESET_THRESHOLD = 1.0


@dataclass
class StreamedChunk:
    """A chunk of references due (``manager.Chunk``), the sample times [s, sim] and desired ZMP
    in the planned base_link frame [m] (NaN rows where unknown) over its span for the robot's
    balancer, and the CPU time its computation took [s]."""

    chunk: object
    balancer_times: np.ndarray
    balancer_zmp: np.ndarray
    cost_s: float


@dataclass
class Outputs:
    """What one update has to publish (empty fields: nothing)."""

    requests: list = field(default_factory=list)   # schedule.Request, in order
    chunks: list = field(default_factory=list)     # StreamedChunk, in order
    executed: tuple = None     # (t [s], positions (J,) [rad], velocities (J,) [rad/s])
    zmp: tuple = None          # (t [s], desired ZMP (2,) in odom [m])
    phase: str = None          # the manager's phase, when it is due or changed
    events: list = field(default_factory=list)     # manager.Event
    stats: dict = None         # tick statistics values, when due
    restarted: tuple = None    # (previous, new) simulated time [s] of a restart


class OnlineManager:
    """See the module docstring. ``groups``: the built ``params.parameter_groups()``;
    ``kinematics``: leg_odometry.SoleKinematics; ``warn(text)`` logs a dropped input (counted
    in ``dropped_inputs``); ``clock_fallback()``: the time [s] to use before the first /clock;
    ``wall``: monotonic time at start [s] (the first statistics are due a period later)."""

    def __init__(self, groups, kinematics, warn, clock_fallback, wall):
        self.manager_params, self.pub_params, odometry_params = node_params(groups)
        self._log, self._clock_fallback = warn, clock_fallback
        self.dropped_inputs = 0
        self.resends = 0          # buffered references sent again because sim time stood still
        self.stats = TickStats()
        self.odometry = OdometryFeed(kinematics, odometry_params, self.warn)
        self.sim_now = None       # the last /clock [s], None before one
        self._last_phase, self._last_stats = -math.inf, wall          # wall [s]
        self._stall_time, self._stall_wall = None, -math.inf
        self.referenced_attitude = None   # (3, 3) base attitude the references give, or None
        self._restart()

    def _restart(self):
        self.manager = TrajectoryManager(self.manager_params)
        self.streamer = ChunkStreamer(self.manager_params.stream)
        self.intake = AnswerIntake(self.manager, self.streamer, self.pub_params.pairing_grace,
                                   TIME_RESET_THRESHOLD, self.warn)
        self._last_executed = self._last_zmp = -math.inf               # sim [s]
        self.odometry.reset()

    def set_params(self, groups):
        """Use validated parameter groups (raises InvalidParameter to refuse them)."""
        manager_params, pub_params, odometry_params = node_params(groups)
        self.manager.set_params(manager_params)
        self.odometry.reconfigure(odometry_params)
        self.manager_params, self.pub_params = manager_params, pub_params
        self.streamer.params = manager_params.stream
        self.intake.pairing.grace = pub_params.pairing_grace

    def warn(self, text):
        self.dropped_inputs += 1
        self._log(text)

    def now(self):
        """Current simulated time [s] (the last /clock, or the fallback before one)."""
        return self._clock_fallback() if self.sim_now is None else self.sim_now

    # ------------------------------------------------------------ time
    def clock(self, t, wall, present):
        restarted = None
        if self.sim_now is not None and t < self.sim_now - TIME_RESET_THRESHOLD:
            restarted = (self.sim_now, t)
            self._restart()
        self.sim_now = t
        out = self.update(wall, present)
        out.restarted = restarted
        return out

    def timer(self, wall, present):
        now = self.now()
        if now != self._stall_time:
            self._stall_time, self._stall_wall = now, wall
        elif wall - self._stall_wall >= self.pub_params.stall_resend_period:
            self._stall_wall = wall
            self.streamer.rewind(now, now)
            self.resends += 1
        out = self.update(wall, present)
        if out.phase is None and wall - self._last_phase >= self.pub_params.phase_period:
            out.phase = self._phase(wall)
        if wall - self._last_stats >= self.pub_params.stats_period:
            self._last_stats = wall
            out.stats = self._stats_values()
        return out

    def update(self, wall, present):
        now = self.now()
        out = Outputs()
        stream = self.manager_params.stream
        hold = self.intake.hold_at(wall, stream)
        if hold is not None and now >= hold - stream.lookahead:
            # Lockstep: the simulator has run up to the references held back for an open
            # request and waits for us, so its silence is ours, not lost feedback (bounded by
            # generation_wait_timeout). Without this, any hold longer than
            # feedback_timeout_wall (a slow or dead generator) tripped safe_stop, which then
            # dropped the answer the hold was waiting for.
            self.manager.feedback(now, wall)
        for req in self.manager.update(now, wall, present):
            self.intake.requested(req.t2, wall)
            out.requests.append(req)
        self.intake.purge(now)
        for window in self.streamer.due(now, self.intake.hold_at(wall, stream)):
            out.chunks.append(self._chunk(window.t_from, window.n_ticks))
        if now - self._last_executed >= self.pub_params.executed_period - 1e-9:
            self._last_executed = now
            out.executed = self._executed(now)
        if now - self._last_zmp >= self.pub_params.zmp_period - 1e-9:
            self._last_zmp = now
            z = self.manager.zmp_at(np.array([now]))[0]
            if np.isfinite(z).all():
                out.zmp = (now, z)
        out.events = self.manager.drain_events()
        if any(e.kind == "phase" for e in out.events):
            out.phase = self._phase(wall)
        return out

    def _chunk(self, t_from, n_ticks):
        """The references from ``t_from`` [s] for ``n_ticks``, and the desired ZMP in the
        planned base_link frame over their span every ``balancer_reference_period``."""
        t0 = time.perf_counter()
        p = self.manager_params.stream
        chunk = self.manager.reference_chunk(t_from, n_ticks)
        n = max(1, int(round(n_ticks * p.tick / p.balancer_reference_period)))
        times = t_from + p.balancer_reference_period * np.arange(n + 1)
        zmp = self.manager.zmp_in_base_at(times)
        return StreamedChunk(chunk, times, zmp, time.perf_counter() - t0)

    def _executed(self, now):
        ref = self.manager.reference_at(np.array([now]))
        # The fall check's referenced base attitude, refreshed at the executed period.
        fk = self.odometry.kin.solve(ref.positions[0])
        soles = [fk[SOLE_FRAMES[s]] for s in SIDES]
        self.referenced_attitude = referenced_base_attitude([p for p, _ in soles],
                                                            [r for _, r in soles])
        return now, ref.positions[0], ref.velocities[0]

    def _phase(self, wall):
        self._last_phase = wall
        return self.manager.phase.value

    def _stats_values(self):
        values = {k: f"{v:.6g}" for k, v in self.stats.snapshot().items()}
        values["starved"] = str(self.streamer.starved)
        values["dropped_inputs"] = str(self.dropped_inputs)
        values["resends"] = str(self.resends)
        values["phase"] = self.manager.phase.value
        self.stats.reset_window()
        return values

    # ------------------------------------------------------------ commands
    def command(self, kind, values):
        """The operator's /cmd_vel ("twist": vx, vy [m/s], yaw rate [rad/s]) or
        /walking/step_cycle ("step_cycle" [s]): True when it changed enough to make a request
        due at once (``ScheduleParams.regenerate_on_command``)."""
        return self.manager.command(kind, values)

    # ------------------------------------------------------------ sensors
    def joint_states(self, stamp, names, positions, wall, tag=None):
        """A /joint_states sample (``stamp`` [s, sim]): the watchdog's feedback, then the leg
        odometry's estimates it completes [(estimate, tag)]."""
        self.manager.feedback(self.now(), wall,
                              stamp if math.isfinite(stamp) and stamp > 0.0 else None)
        return self.odometry.joints(stamp, names, positions, tag)

    def sole_force(self, k, stamp, fz):
        """Sole ``k``'s (``SIDES``) vertical force [N] at ``stamp`` [s]: estimates completed."""
        return self.odometry.force(k, stamp, fz)

    def imu(self, stamp, quaternion):
        """An /imu orientation (x, y, z, w) at ``stamp`` [s]: (estimates completed, the fall's
        reason when it makes the robot fall now, else None). A fall latches safe_stop."""
        estimates = self.odometry.imu(stamp, quaternion)
        if self.manager.fallen is not None:
            return estimates, None
        fallen, reason = is_fall(quaternion, self.manager_params.fall, self.referenced_attitude)
        if not fallen:
            return estimates, None
        self.manager.fall(self.now(), reason)
        return estimates, reason
