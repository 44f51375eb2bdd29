"""When to ask the generator for the next trajectory, and the walking phase.

Walking: the request for t2 = the chain tail's ``next_connection_time`` is issued at
t1 = t2 - generation_budget (paper section 4.3: 250 ms). Standing (no trajectory, or the last
one has ended): a request every ``standing_request_period`` with t2 = now + budget rounded up to
a servo tick. Exactly one request per t2. No request while the feedback watchdog is tripped.

Regeneration inside a step (``regeneration_period`` > 0): while the chain tail executes, a
request every period for t2 = its first sample at least ``regeneration_budget`` ahead, with
no other request open, and only while that t2 comes before the tail's own request is due
(t2 <= next_connection_time - generation_budget): so an answer inside the step has come or
expired before the per-step request goes out, and accepting one never cancels the other.
The shorter budget keeps re-plans going later into the step: with 1 s steps and 0.25 s for
both, the last one went out 0.5 s before the step's t2, and the 0.35 s until the step's own
request was where a command change waited longest. A stop (a trajectory whose next
connection is its end) is not re-planned.

A changed operator command (``regenerate_on_command``, ``command``): the next request is due
at once rather than at the next period, with the same t2 rules (inside the executing step,
whatever ``regeneration_period``, at most every ``command_request_interval``; while standing,
without waiting for ``standing_request_period`` once no standing request is open). It stays
due until a request goes out after the change, so a change too late in a step is taken by
the step's own request. The footprint planner plans from the command in force when the plan
request reaches it, so the request after a change is what brings the change to the
footprints; waiting for the next period cost a median 0.1 s of the 0.2 s period.
"""

import enum
from dataclasses import dataclass

import numpy as np

from .params import ScheduleParams
from .sampling import ceil_to_tick


class Phase(str, enum.Enum):
    """Walking phase published on /walking/phase."""

    STANDING = "standing"
    WALKING = "walking"
    STOPPING = "stopping"
    SAFE_STOP = "safe_stop"


class RequestState(str, enum.Enum):
    """Life of one generation request."""

    OPEN = "open"            # waiting for the generator's answer
    ACCEPTED = "accepted"    # a trajectory was accepted for it
    REJECTED = "rejected"    # an answer came and was dropped
    REFUSED = "refused"      # the generator answered ERROR
    NO_MOTION = "no_motion"  # the generator answered WARN (zero command while standing)
    CANCELLED = "cancelled"  # another trajectory was accepted first; this t2 is obsolete
    EXPIRED = "expired"      # t2 passed without an answer


@dataclass
class GenerationRequest:
    """A request: the trajectory taking over at ``t2`` [s, sim time], continuing
    ``connected_to`` ("" = from standing), issued at ``issued_at`` [s, sim time]."""

    t2: float
    connected_to: str
    issued_at: float
    state: RequestState = RequestState.OPEN


class RequestScheduler:
    """Issues generation requests and remembers them (to match answers)."""

    def __init__(self, params=None, time_tolerance=1e-6, history=20.0):
        """history [s]: how long after its t2 a request is remembered (to classify answers)."""
        self.params = (params or ScheduleParams()).validate()
        self.time_tolerance = float(time_tolerance)
        self.history = float(history)
        self._requests = []
        self._last_standing = None
        self._last_regeneration = None
        self._command_reference = {"twist": np.zeros(3), "step_cycle": None}
        self._command_pending = False

    @property
    def requests(self):
        """All remembered requests, oldest first."""
        return list(self._requests)

    def find(self, t2):
        """The request whose t2 is within tolerance of ``t2`` [s], or None."""
        for req in self._requests:
            if abs(req.t2 - t2) <= self.time_tolerance:
                return req
        return None

    def open_requests(self):
        """Requests still waiting for an answer."""
        return [r for r in self._requests if r.state is RequestState.OPEN]

    def command(self, kind, values):
        """The operator's command changed or was re-sent: ``kind`` "twist" with ``values``
        (vx [m/s], vy [m/s], yaw rate [rad/s]) from /cmd_vel, or "step_cycle" with the cycle
        [s]. Returns True when it counts as a change (module docstring): the next request is
        then due at once (with ``regenerate_on_command``)."""
        values = np.atleast_1d(np.asarray(values, dtype=float))
        if not np.all(np.isfinite(values)):
            return False     # the planner refuses it too: nothing to re-plan for
        if kind not in self._command_reference:
            raise ValueError(f"unknown command kind {kind!r}")
        ref = self._command_reference[kind]
        if ref is not None and np.max(np.abs(values - ref)) < self.params.command_change_min:
            return False
        self._command_reference[kind] = values
        self._command_pending = True
        return True

    def _command_due(self):
        return self.params.regenerate_on_command and self._command_pending

    def _issue(self, t2, connected_to, now):
        if self.find(t2) is not None:
            return None  # exactly one request per t2
        req = GenerationRequest(t2=float(t2), connected_to=connected_to, issued_at=float(now))
        self._requests.append(req)
        self._command_pending = False    # this request plans from the command in force
        return req

    def due(self, now, tail, enabled=True):
        """The request to issue at sim time ``now`` [s], or None.

        tail: the last accepted trajectory (executing or waiting for its start), or None.
        enabled: False while the watchdog is tripped (no new requests).
        """
        cutoff = now - self.history
        self._requests = [r for r in self._requests if r.t2 >= cutoff]
        if not enabled:
            return None
        p = self.params
        if tail is None or now >= tail.end_time:
            # A change asks at once unless a standing request is still open: two from
            # standing would race, and the one not accepted first is dropped as stale.
            at_once = self._command_due() and not self.open_requests()
            if (self._last_standing is not None and not at_once
                    and now - self._last_standing < p.standing_request_period - 1e-9):
                return None
            req = self._issue(ceil_to_tick(now + p.generation_budget, p.tick), "", now)
            if req is not None:
                self._last_standing = now
            return req
        self._last_standing = None
        t2 = tail.next_connection_time
        if now >= t2 - p.generation_budget and now < t2:
            return self._issue(t2, tail.trajectory_id, now)
        return self._regeneration(now, tail)

    def _regeneration(self, now, tail):
        """The request inside the executing step that is due at ``now`` (module docstring)."""
        p = self.params
        on_command = self._command_due()
        if p.regeneration_period <= 0.0 and not on_command:
            return None
        if tail.start_time > now or self.open_requests():
            return None
        if tail.next_connection_time >= tail.end_time - 1e-9:
            return None      # a stop (its "next connection" is its end): nothing to re-plan
        wait = p.command_request_interval if on_command else p.regeneration_period
        if self._last_regeneration is not None and now - self._last_regeneration < wait - 1e-9:
            return None
        times = tail.times
        ahead = times[times >= now + p.regeneration_budget - 1e-9]
        if ahead.size == 0 or ahead[0] > tail.next_connection_time - p.generation_budget + 1e-9:
            return None
        req = self._issue(float(ahead[0]), tail.trajectory_id, now)
        if req is not None:
            self._last_regeneration = now
        return req


def walking_phase(now, executing, has_successor, feedback_ok):
    """The phase at sim time ``now`` [s].

    executing: the trajectory whose references are in force at ``now`` (or None);
    has_successor: an accepted trajectory starts after ``now``.
    """
    if not feedback_ok:
        return Phase.SAFE_STOP
    if executing is None or now >= executing.end_time:
        return Phase.STANDING
    if has_successor or now < executing.next_connection_time:
        return Phase.WALKING
    return Phase.STOPPING
