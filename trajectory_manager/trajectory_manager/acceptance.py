"""Whether a generated trajectory may take over at its start time t2 (interfaces.md contract).

Accepted only if its start equals a requested t2, it arrived before t2, the request is still
open (not answered, cancelled or expired), it arrived before t2
(sim time), the feedback watchdog is clear, it continues the trajectory executing at t2
(``connected_to``) and its references at t2 match the executing ones within the jump limits.
The measured jumps are reported whatever the verdict.
"""

import enum
import math
from dataclasses import dataclass

import numpy as np
from h7_description import JOINT_NAMES

from .schedule import RequestState


class Reason(str, enum.Enum):
    """Verdicts, as reported on /diagnostics (value ``reason``)."""

    ACCEPTED = "accepted"
    LATE = "late"
    NOT_REQUESTED = "not_requested"
    WRONG_CONNECTION = "wrong_connection"
    REFUSED_BY_GENERATOR = "refused_by_generator"
    MALFORMED = "malformed"
    STALE = "stale"
    DISCONTINUOUS = "discontinuous"
    SAFE_STOP = "safe_stop"


@dataclass(frozen=True)
class Jump:
    """Reference jump at a splice: largest |new - old| over the joints and where it is."""

    position: float = math.nan          # [rad]
    velocity: float = math.nan          # [rad/s]
    position_joint: str = ""
    velocity_joint: str = ""


@dataclass(frozen=True)
class Decision:
    """Verdict on one answer of the generator.

    start_time, arrival_time [s, sim time]; jump measured at start_time (NaN if unknown).
    """

    reason: Reason
    trajectory_id: str
    start_time: float
    arrival_time: float
    jump: Jump = Jump()
    detail: str = ""

    @property
    def accepted(self):
        """True when the trajectory was spliced in."""
        return self.reason is Reason.ACCEPTED


def measure_jump(old_pos, old_vel, new_pos, new_vel):
    """Jump between two (36,) reference pairs [rad, rad/s] -> :class:`Jump`."""
    dp = np.abs(np.asarray(new_pos, float) - np.asarray(old_pos, float))
    dv = np.abs(np.asarray(new_vel, float) - np.asarray(old_vel, float))
    jp, jv = int(np.argmax(dp)), int(np.argmax(dv))
    return Jump(float(dp[jp]), float(dv[jv]), JOINT_NAMES[jp], JOINT_NAMES[jv])


def judge(trajectory, arrival_time, request, executing_id, jump, params, feedback_ok=True):
    """Verdict on a well-formed trajectory whose info says OK.

    request: the GenerationRequest matching its start time (or None); executing_id: id of the
    trajectory in force at its start ("" when standing); jump: measured at its start;
    params: AcceptanceParams. Checks in this order: not_requested, late, stale, safe_stop,
    wrong_connection, discontinuous.
    """
    t2 = trajectory.start_time

    def verdict(reason, detail=""):
        return Decision(reason, trajectory.trajectory_id, t2, float(arrival_time), jump, detail)

    if request is None:
        return verdict(Reason.NOT_REQUESTED, f"no request for t2 = {t2:.6f} s")
    if not arrival_time < t2:
        return verdict(Reason.LATE, f"arrived at {arrival_time:.6f} s, "
                                    f"{arrival_time - t2:.6f} s after t2")
    if request.state is not RequestState.OPEN:
        return verdict(Reason.STALE, f"request for t2 = {t2:.6f} s is {request.state.value}")
    if not feedback_ok:
        return verdict(Reason.SAFE_STOP, "feedback watchdog tripped")
    if trajectory.connected_to != executing_id:
        return verdict(Reason.WRONG_CONNECTION,
                       f"connected_to {trajectory.connected_to!r}, executing at t2: "
                       f"{executing_id!r}")
    if jump.position > params.max_position_jump or jump.velocity > params.max_velocity_jump:
        return verdict(Reason.DISCONTINUOUS,
                       f"jump {jump.position:.3g} rad ({jump.position_joint}), "
                       f"{jump.velocity:.3g} rad/s ({jump.velocity_joint})")
    return verdict(Reason.ACCEPTED)
