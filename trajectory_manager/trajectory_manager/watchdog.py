"""Joint-state feedback watchdog, measured in simulated AND wall time.

Simulated time alone cannot see a stopped simulator in lockstep mode: there the clock stops
together with the feedback, so the feedback age in sim time stays small forever. Wall time alone
would trip whenever the whole system runs slower than real time. The watchdog therefore trips
when EITHER age exceeds its own timeout (``feedback_timeout`` in sim time, the more lenient
``feedback_timeout_wall`` in wall time), and clears as soon as a fresh /joint_states arrives
(both ages back below their timeouts).

The sim-time age is measured from the sample time of the newest feedback (its stamp, never
later than the newest /clock), and trips only once the feedback has also been silent for
``feedback_timeout`` in wall time. In lockstep, /clock and /joint_states are separate topics:
after a hold, a burst of clock ticks can be processed before the states sampled at the same
ticks, so that the arrival-based sim age briefly exceeded 0.1 s with the simulator healthy
(``feedback age 0.101 s (sim)``, a spurious safe_stop). A feedback that is merely behind its
clock is younger than that in wall time; a simulator that keeps ticking without publishing
states is still caught (after ``feedback_timeout`` of both clocks).
"""

from dataclasses import dataclass

from .params import WatchdogParams


@dataclass(frozen=True)
class WatchdogState:
    """Result of one check: ok, ages [s] (inf before the first feedback), reason if not ok."""

    ok: bool
    sim_age: float
    wall_age: float
    reason: str = ""


class FeedbackWatchdog:
    """Tracks the age of the last /joint_states in sim and wall time."""

    def __init__(self, params=None):
        self.params = (params or WatchdogParams()).validate()
        self._last_sim = None
        self._last_wall = None

    def feed(self, now_sim, now_wall, sample_time=None):
        """Record a feedback message received at ``now_sim`` [s sim] / ``now_wall`` [s wall],
        sampled at ``sample_time`` [s sim] (its stamp; default ``now_sim``). A stamp ahead of
        ``now_sim`` (the state came before its /clock) counts as ``now_sim``; a stamp older
        than the feedback already seen does not make it older."""
        t = float(now_sim) if sample_time is None else min(float(sample_time), float(now_sim))
        if self._last_sim is None or t > self._last_sim or t < self._last_sim - 1.0:
            # (more than 1 s back: the simulation restarted)
            self._last_sim = t
        self._last_wall = float(now_wall)

    def check(self, now_sim, now_wall):
        """The watchdog state at ``now_sim`` / ``now_wall`` (ages clamp at 0 if time goes back)."""
        p = self.params
        if self._last_sim is None:
            inf = float("inf")
            if p.require_feedback:
                return WatchdogState(False, inf, inf, "no feedback received yet")
            return WatchdogState(True, inf, inf)
        sim_age = max(0.0, float(now_sim) - self._last_sim)
        wall_age = max(0.0, float(now_wall) - self._last_wall)
        if sim_age > p.feedback_timeout and wall_age > p.feedback_timeout:
            return WatchdogState(False, sim_age, wall_age,
                                 f"feedback age {sim_age:.3f} s (sim) > {p.feedback_timeout} s")
        if wall_age > p.feedback_timeout_wall:
            return WatchdogState(False, sim_age, wall_age,
                                 f"feedback age {wall_age:.3f} s (wall) > "
                                 f"{p.feedback_timeout_wall} s")
        return WatchdogState(True, sim_age, wall_age)
