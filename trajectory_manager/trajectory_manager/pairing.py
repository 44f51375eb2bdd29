"""Pairing the halves of a generator's answer before the manager is offered it.

One generation answer arrives as separate messages on separate topics (docs/interfaces.md):
``/walking/trajectory_info`` (the metadata, or a WARN / ERROR without a trajectory),
``/walking/joint_trajectory`` (the joints), and the optional ``/walking/desired_zmp`` and
``/walking/root_trajectory``. They share the trajectory's start time, the key. Either of the
two required halves may come first; the manager is offered the trajectory once both are in.
The optional halves are kept until the trajectory is accepted (then attached) or their grace
has passed.

A half answer whose other half does not come within ``grace`` [s] of sim time after its start
(or its own arrival, when later) is late. Once an answer has been reported (offered, refused,
late or malformed) its key is *dropped*: anything else arriving for it is ignored for
``grace``. A clock that goes back by more than ``time_reset`` [s] forgets the dropped keys
(a restarted simulation reuses start times).

All times are sim time [s] except ``wall`` (time.monotonic [s], for the delivery report).
"""

from dataclasses import dataclass

#: Start times closer than this [s] are the same key (stamps round-trip through floats).
KEY_RESOLUTION = 1e-6


def answer_key(start):
    """The pairing key of a start time [s]."""
    return int(round(start / KEY_RESOLUTION))


@dataclass(frozen=True)
class PairedAnswer:
    """Both halves of an answer: ``start`` [s], ``data`` (the joint trajectory's arrays, or
    the MalformedTrajectory its conversion raised), ``info`` (TrajectoryInfo), ``arrival`` [s]
    the sim time the later half came."""

    start: float
    data: object
    info: object
    arrival: float


@dataclass(frozen=True)
class LateHalf:
    """A half whose other half never came: ``start`` [s], ``arrival`` [s], ``trajectory_id``
    (known from an info, else empty) and ``detail`` (what was missing)."""

    start: float
    arrival: float
    trajectory_id: str
    detail: str


class AnswerPairing:
    """The halves waiting for each other, the optional halves, and the dropped keys."""

    def __init__(self, grace, time_reset):
        self.grace = float(grace)
        self.time_reset = float(time_reset)
        self.clear()

    def clear(self):
        """Forget everything (a restarted simulation)."""
        self._traj = {}      # key -> (start, data, arrival)
        self._info = {}      # key -> (info, arrival)
        self._optional = {"zmp": {}, "root": {}}   # name -> key -> (start, payload)
        self._dropped = {}   # key -> sim time it was dropped
        self._wall = {}      # key -> wall time the latest half arrived

    def is_dropped(self, start):
        return answer_key(start) in self._dropped

    def drop(self, start, now):
        """Report nothing more for ``start``: its answer has been dealt with at ``now``."""
        key = answer_key(start)
        self._traj.pop(key, None)
        self._info.pop(key, None)
        self._dropped[key] = now

    def info(self, info, now, wall):
        """An OK trajectory info arrived: the PairedAnswer when its trajectory is in, else
        None (it waits)."""
        key = answer_key(info.start_time)
        self._info[key] = (info, now)
        self._wall[key] = wall
        return self._pair(key)

    def trajectory(self, start, data, now, wall):
        """A joint trajectory arrived: the PairedAnswer when its info is in, else None."""
        key = answer_key(start)
        self._traj[key] = (start, data, now)
        self._wall[key] = wall
        return self._pair(key)

    def _pair(self, key):
        if key not in self._traj or key not in self._info:
            return None
        start, data, t_arrival = self._traj.pop(key)
        info, i_arrival = self._info.pop(key)
        return PairedAnswer(start, data, info, max(t_arrival, i_arrival))

    def arrival_wall(self, start):
        """Wall time [s] the latest half of ``start``'s answer arrived (once; None if
        unknown)."""
        return self._wall.pop(answer_key(start), None)

    def hold(self, name, start, payload):
        """Keep an optional half (``name`` 'zmp' or 'root') the manager could not attach yet."""
        self._optional[name][answer_key(start)] = (start, payload)

    def take(self, name, start):
        """The optional half ``name`` kept for ``start`` (its payload), or None."""
        kept = self._optional[name].pop(answer_key(start), None)
        return None if kept is None else kept[1]

    def purge(self, now):
        """The halves now late (a list of LateHalf, each dropped from the waiting ones); old
        optional halves, wall times and dropped keys are forgotten."""
        late = []
        for key, (start, _, arrival) in list(self._traj.items()):
            if now > max(start, arrival) + self.grace:
                del self._traj[key]
                late.append(LateHalf(start, arrival, "",
                                     "no trajectory_info arrived for this trajectory"))
        for key, (info, arrival) in list(self._info.items()):
            if now > max(info.start_time, arrival) + self.grace:
                del self._info[key]
                late.append(LateHalf(info.start_time, arrival, info.trajectory_id,
                                     "no trajectory arrived for this info"))
        for kept in self._optional.values():
            for key, (start, _) in list(kept.items()):
                if now > start + self.grace:
                    del kept[key]
        for key in [k for k in self._wall if k not in self._traj and k not in self._info]:
            del self._wall[key]
        for key, when in list(self._dropped.items()):
            if now > when + self.grace or now < when - self.time_reset:
                del self._dropped[key]
        return late
