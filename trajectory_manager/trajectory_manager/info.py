"""The generator's trajectory info (DiagnosticStatus key/values), parsed ROS-free."""

import math
from dataclasses import dataclass, field

from .errors import MalformedTrajectory

#: DiagnosticStatus levels by name (OK = a trajectory follows, WARN = nothing to do,
#: ERROR = refused).
LEVELS = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}
#: The ``validation`` value of a trajectory that passed the generator's validation.
VALIDATED = "ok"


@dataclass(frozen=True)
class TrajectoryInfo:
    """Metadata of one generator answer.

    level: "OK", "WARN", "ERROR" or "STALE". Times [s, sim time]; start_time is always set,
    the others are NaN when the generator did not send them (non-OK answers).
    values: every key/value as received (strings).
    """

    level: str
    start_time: float
    trajectory_id: str = ""
    connected_to: str = ""
    next_connection_time: float = math.nan
    end_time: float = math.nan
    reason: str = ""
    values: dict = field(default_factory=dict)

    @property
    def ok(self):
        """True when a trajectory follows on /walking/joint_trajectory."""
        return self.level == "OK"


def _float(values, key, required):
    raw = values.get(key)
    if raw is None or raw == "":
        if required:
            raise MalformedTrajectory("info_missing", key)
        return math.nan
    try:
        value = float(raw)
    except ValueError:
        raise MalformedTrajectory("info_value", raw, f"{key} is not a number") from None
    if not math.isfinite(value):
        raise MalformedTrajectory("info_value", raw, f"{key} is not finite")
    return value


def parse_info(level, values, start_time=None):
    """Parse a DiagnosticStatus: ``level`` (int 0-3 or bytes) and ``values`` (dict str->str).

    start_time: fallback [s] when the values carry no ``start_time``. An OK info must carry
    trajectory_id, start_time, next_connection_time, end_time and ``validation`` = "ok".
    Raises MalformedTrajectory.
    """
    if isinstance(level, (bytes, bytearray)):
        level = level[0] if len(level) else -1
    name = LEVELS.get(int(level)) if isinstance(level, int) else None
    if name is None:
        raise MalformedTrajectory("info_level", level)
    values = {str(k): str(v) for k, v in dict(values).items()}
    ok = name == "OK"
    if "start_time" in values or start_time is None:
        t2 = _float(values, "start_time", True)
    else:
        t2 = float(start_time)
    tid = values.get("trajectory_id", "")
    if ok and not tid:
        raise MalformedTrajectory("info_missing", "trajectory_id")
    # The paper's rule, enforced where the trajectory is executed: only a validated
    # trajectory runs, whatever the generator's level says.
    if ok and values.get("validation") != VALIDATED:
        raise MalformedTrajectory("info_not_validated", values.get("validation"),
                                  f"an OK answer needs validation={VALIDATED!r}")
    return TrajectoryInfo(
        level=name, start_time=t2, trajectory_id=tid,
        connected_to=values.get("connected_to", ""),
        next_connection_time=_float(values, "next_connection_time", ok),
        end_time=_float(values, "end_time", ok),
        reason=values.get("reason", ""), values=values)
