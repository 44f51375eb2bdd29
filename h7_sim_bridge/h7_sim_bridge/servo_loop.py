"""The simulator's 1 kHz servo loop without ROS: when to simulate the next tick, and what then.

``ServoLoop`` owns the backend, the buffered joint references (reference_buffer) and the
balancer's desired ZMP (balancer_reference). Given the wall time [s, any monotonic origin] it
decides whether the next tick is simulated now or the loop waits for callbacks:

- ``lockstep``: a tick is advanced only when the reference buffer holds the reference of the
  next tick. Until the first chunk ever arrives, the reset pose is held and time advances at
  most at ``real_time_factor`` (so the robot stands without a manager); after that the
  simulator strictly waits for references.
- ``realtime``: ticks are paced to wall time x ``real_time_factor``; when the buffer runs dry
  the last reference is held.

A tick says which outputs are due (by tick counts: /clock, the state observation, the
balancer's correction) and what changed in the fall state and the contacts; ``status`` gives
the numbers of the periodic status. The node (node.py) turns these into messages. Simulated
time [s] is ticks x timestep; wall times are the ones passed in.
"""

from dataclasses import dataclass

import numpy as np

from .balancer_reference import BalancerReferenceBuffer
from .disturbance import InvalidDisturbance
from .errors import InvalidPayload, InvalidReference, UnknownLink
from .model_error import ModelError
from .reference_buffer import ReferenceBuffer

#: The modes of BridgeSettings.mode.
LOCKSTEP, REALTIME = "lockstep", "realtime"
#: When the real-time loop lags wall time by more than this [s], it stops trying to catch up.
MAX_PACING_LAG_S = 0.1
#: Shortest wall interval [s] a status's real-time factor is divided by.
MIN_STATUS_INTERVAL_S = 1e-9
#: Nanoseconds per second: stamps are integer nanoseconds of the tick count.
NS_PER_S = 1_000_000_000


@dataclass(frozen=True)
class Rates:
    """The loop's periods: ticks between two /clock (``clock_every``), state observations
    (``state_every``), balancer corrections (``balancer_every``) and executor spins
    (``spin_every``); ``status_period`` [s, wall]; the pacing target ``real_time_factor``;
    ``wait_timeout`` [s, wall] of one wait for callbacks."""

    clock_every: int
    state_every: int
    balancer_every: int
    spin_every: int
    status_period: float
    real_time_factor: float
    wait_timeout: float

    @classmethod
    def of(cls, settings, timestep):
        """The rates of BridgeSettings ``settings`` (validated) at ``timestep`` [s]."""
        s = settings
        return cls(clock_every=s.every(s.clock_rate, timestep),
                   state_every=s.every(s.state_rate, timestep),
                   balancer_every=s.every(s.balancer_rate, timestep),
                   spin_every=s.spin_every_ticks, status_period=1.0 / s.diagnostics_rate,
                   real_time_factor=s.real_time_factor, wait_timeout=s.wait_timeout)


@dataclass(frozen=True)
class Wait:
    """Serve callbacks for at most ``timeout`` [s, wall] instead of simulating the next tick,
    after publishing /clock at tick ``clock_tick`` (None: not needed). ``for_reference``: in
    lockstep, for the next tick's reference (the wait is counted and pacing restarts after
    it); otherwise until the next tick's due wall time."""

    timeout: float
    for_reference: bool
    clock_tick: int = None


@dataclass(frozen=True)
class TickOutputs:
    """What tick ``tick`` made due: /clock (``clock``); the state topics of ``observation``
    (None: not due); the balancer output whose correction is published (None: not due or the
    balancer is off); the new fall state (``fall``, a FallStatus) and contacts (``contacts``:
    ground links other than the feet, leg self-collision pairs) when they changed since the
    last observation (None: unchanged or not observed)."""

    tick: int
    clock: bool
    observation: object = None
    balancer: object = None
    fall: object = None
    contacts: tuple = None


@dataclass(frozen=True)
class Status:
    """The periodic status at tick ``tick``: ``mode``, ``sim_time`` [s], ``real_time_factor``
    since the previous status, mean ``tick_cost`` [s, wall], ``references_until`` [s] (None:
    nothing buffered), the chunk counts, ``payload`` (mass [kg], link, position [m]) or None,
    ``sole_feedback_offsets`` (2, 2) [rad], the ``balancer`` output (None: off),
    ``model_error`` (the robot differs from its model), ``pushes``, ``fallen`` and
    ``waiting`` (lockstep waiting for references)."""

    tick: int
    mode: str
    sim_time: float
    real_time_factor: float
    tick_cost: float
    references_until: float
    chunks_accepted: int
    chunks_rejected: int
    payload: tuple
    sole_feedback_offsets: np.ndarray
    balancer: object
    model_error: bool
    pushes: int
    fallen: bool
    waiting: bool


class ServoLoop:
    """The simulated robot's tick loop (module docstring).

    ``backend``: a PyBulletBackend (or one with its ticks, config, balancer_output,
    set_zmp_reference, apply_push, payload, servo gains and fall thresholds), reset here;
    ``settings``: the node's BridgeSettings; ``now`` [s, wall]: the start.
    """

    def __init__(self, backend, settings, now):
        self.backend = backend
        self.mode = settings.mode
        obs = backend.reset()
        self.dt = backend.timestep
        self.dt_ns = int(round(self.dt * NS_PER_S))
        self.buffer = ReferenceBuffer(self.dt, initial_positions=obs.joint_positions,
                                      max_lead=settings.max_reference_lead)
        self.zmp_reference = BalancerReferenceBuffer(settings.balancer_reference_max_gap)
        self.rates = Rates.of(settings, self.dt)
        self.stats = {"chunks_accepted": 0, "chunks_rejected": 0, "payload_rejected": 0,
                      "pushes": 0, "pushes_rejected": 0,
                      "ticks": 0, "step_time_s": 0.0, "wait_time_s": 0.0}
        self.fallen = False
        self._contacts = ((), ())
        self._allowed_ground = frozenset(backend.config.fall.allowed_ground_links)
        self._model_error = backend.config.model_error != ModelError()
        self._last_refs = None
        self._clock_tick = None       # the tick of the last /clock made due
        self._wall0 = now
        self._pace_origin = (now, 0)  # (wall [s], tick) the pacing counts from
        self._last_status = (now, 0)  # (wall [s], tick) of the last status
        self.paused = bool(settings.start_paused)

    def apply_settings(self, groups, now):
        """A validated change of the run-time parameter groups (rates, servo gains, fall
        thresholds, the balancer's on/off) at ``now`` [s, wall]; pacing restarts from there."""
        self.rates = Rates.of(groups[""], self.dt)
        self.backend.set_servo_gains(groups["servo"])
        self.backend.set_fall_thresholds(groups["fall"])
        self.backend.set_balancer_enabled(groups["balancer"].enabled)
        self._pace_origin = (now, self.backend.ticks)

    # ------------------------------------------------------------------ inputs
    def insert_chunk(self, read):
        """Buffer the reference chunk ``read()`` gives: (start [s], joint names, times from
        start (M,) [s], positions (M, K) [rad], velocities (M, K) [rad/s] or None). A start of
        0 starts at the next tick, as for a joint_trajectory_controller. Returns the
        ChunkResult; an InvalidReference from ``read`` or the buffer is counted and raised."""
        try:
            start, names, times, q, dq = read()
            if start == 0.0:
                start = (self.backend.ticks + 1) * self.dt
            result = self.buffer.insert(start, names, times, q, dq, now_tick=self.backend.ticks)
        except InvalidReference:
            self.stats["chunks_rejected"] += 1
            raise
        self.stats["chunks_accepted"] += 1
        return result

    def attach_payload(self, mass, link, com):
        """Carry ``mass`` [kg] at ``com`` (3,) [m] in ``link`` (0 clears); InvalidPayload or
        UnknownLink is counted and raised, the payload unchanged."""
        try:
            self.backend.attach_payload(mass, link, com)
        except (InvalidPayload, UnknownLink):
            self.stats["payload_rejected"] += 1
            raise

    def apply_push(self, link, force, torque, start):
        """Push ``link`` with ``force`` [N] and ``torque`` [N m] in odom from sim time ``start``
        [s], or from now when that is not ahead; returns the disturbance.Push.
        InvalidDisturbance or UnknownLink is counted and raised."""
        try:
            push = self.backend.apply_push(link, force, torque,
                                           start=start if start > 0.0 else None)
        except (InvalidDisturbance, UnknownLink):
            self.stats["pushes_rejected"] += 1
            raise
        self.stats["pushes"] += 1
        return push

    def insert_balancer_reference(self, times, zmp):
        """Desired-ZMP samples at ``times`` (M,) [s], ``zmp`` (M, 3) [m] in the planned
        base_link frame; raises InvalidReference."""
        self.zmp_reference.insert(times, zmp)

    def unpause(self, now):
        """Start simulating from the held tick at ``now`` [s, wall]; False if not paused.
        Pacing and the run's real-time factor count from here, not from the paused start."""
        was, self.paused = self.paused, False
        if was:
            self._pace_origin = (now, self.backend.ticks)
            self._wall0 = now
        return was

    # ------------------------------------------------------------------ decisions
    def can_step(self):
        """True when the next tick may be simulated (lockstep: its reference is buffered;
        never while paused)."""
        if self.paused:
            return False
        if self.mode == LOCKSTEP and self.buffer.ever_received:
            return self.buffer.covers(self.backend.ticks + 1)
        return True

    def paced(self):
        """True when the next tick is paced to wall time (real time, or lockstep before refs)."""
        return self.mode == REALTIME or not self.buffer.ever_received

    def spin_due(self):
        """True when callbacks are served before the next decision: every ``spin_every``
        ticks, since a spin costs about 0.3 ms and chunks arrive tens of ticks ahead."""
        return self.backend.ticks % self.rates.spin_every == 0

    def next_wait(self, now):
        """The Wait at ``now`` [s, wall] before the next tick, or None: simulate it now."""
        ticks = self.backend.ticks
        if not self.can_step():
            clock = None
            if self._clock_tick != ticks:
                # Waiting between /clock messages: say where time stands, so that the nodes
                # send the references from there.
                clock = self._clock_tick = ticks
            return Wait(self.rates.wait_timeout, True, clock)
        if self.paced():
            wall0, tick0 = self._pace_origin
            due = wall0 + (ticks + 1 - tick0) * self.dt / self.rates.real_time_factor
            ahead = due - now
            if ahead > 0:
                return Wait(min(ahead, self.rates.wait_timeout), False)
            if -ahead > MAX_PACING_LAG_S:  # too slow for real time: run as fast as it can
                self._pace_origin = (now, ticks)
        return None

    def waited(self, wait, started, ended):
        """The Wait ``wait`` lasted from ``started`` to ``ended`` [s, wall]."""
        if wait.for_reference:
            self.stats["wait_time_s"] += ended - started
            self._pace_origin = (ended, self.backend.ticks)

    # ------------------------------------------------------------------ tick
    def tick(self):
        """Simulate the next tick with its references; returns its TickOutputs."""
        k = self.backend.ticks + 1
        q, dq = self.buffer.reference(k)
        last = self._last_refs
        if last is None or not (np.array_equal(q, last[0]) and np.array_equal(dq, last[1])):
            # A held reference is already in force: no validation and motor call every tick.
            self.backend.set_joint_references(q, dq)
            self._last_refs = (np.array(q), np.array(dq))
        t = k * self.dt
        self.backend.set_zmp_reference(self.zmp_reference.at(t))
        self.backend.step()
        self.zmp_reference.discard_before(t)
        self.buffer.discard_before(k + 1)
        r = self.rates
        clock = k % r.clock_every == 0
        if clock:
            self._clock_tick = k
        balancer = self.backend.balancer_output if k % r.balancer_every == 0 else None
        if k % r.state_every:
            return TickOutputs(k, clock, balancer=balancer)
        obs = self.backend.observe()
        return TickOutputs(k, clock, obs, balancer, *self._changes(obs))

    def tick_done(self, cost):
        """Count a tick that took ``cost`` [s, wall] with its outputs."""
        self.stats["ticks"] += 1
        self.stats["step_time_s"] += cost

    def _changes(self, obs):
        """(FallStatus or None, contacts or None) of ``obs`` where they changed."""
        fall = None
        if obs.fall.fallen != self.fallen:
            self.fallen = obs.fall.fallen
            fall = obs.fall
        contacts = (tuple(n for n in obs.ground_links if n not in self._allowed_ground),
                    obs.leg_self_collisions)
        if contacts == self._contacts:
            return fall, None
        self._contacts = contacts
        return fall, contacts

    # ------------------------------------------------------------------ reports
    def status(self, now):
        """The Status when one is due at ``now`` [s, wall], else None."""
        wall0, tick0 = self._last_status
        if now - wall0 < self.rates.status_period:
            return None
        b, ticks = self.backend, self.backend.ticks
        self._last_status = (now, ticks)
        end = self.buffer.end_tick
        return Status(
            tick=ticks, mode=self.mode, sim_time=b.time,
            real_time_factor=(ticks - tick0) * self.dt / max(now - wall0, MIN_STATUS_INTERVAL_S),
            tick_cost=self.stats["step_time_s"] / max(self.stats["ticks"], 1),
            references_until=None if end is None else end * self.dt,
            chunks_accepted=self.stats["chunks_accepted"],
            chunks_rejected=self.stats["chunks_rejected"], payload=b.payload,
            sole_feedback_offsets=b.sole_feedback_offsets, balancer=b.balancer_output,
            model_error=self._model_error, pushes=self.stats["pushes"], fallen=self.fallen,
            waiting=self.mode == LOCKSTEP and not self.can_step())

    def real_time_factor(self, now):
        """Simulated seconds per wall second from the start to ``now`` [s, wall]."""
        wall = now - self._wall0
        return self.backend.time / wall if wall > 0 else 0.0
