"""From a generation request to the manager's decision on its answer (ROS-free).

``AnswerIntake`` sits between the node's subscriptions and the core ``TrajectoryManager``:

- ``requested(t2, wall)`` notes when a generation request went out (wall time), for the hold
  of the reference stream (``hold_at``) and the delivery report;
- ``info(level, values, now, wall)`` and ``trajectory(start, data, now, wall)`` take the two
  halves of an answer (``pairing.AnswerPairing``), ``zmp`` and ``root`` its optional ones; an
  answer whose halves are both in is offered to the manager, its desired ZMP and root path
  attached once it is accepted, and the stream rewound to its start;
- ``purge(now)`` reports the half answers that stayed alone past the pairing grace as late.

``info`` and ``trajectory`` return the delivery report of an answer decided now (a dict of
``/diagnostics`` values, see ``delivery_values``), or None. ``warn(text)`` reports a dropped
input. Times: ``now``/``start`` simulated [s]; ``wall`` monotonic [s].
"""

import math

import numpy as np

from .acceptance import Reason
from .errors import MalformedTrajectory, TrajectoryManagerError
from .info import parse_info
from .pairing import AnswerPairing, answer_key
from .store import make_trajectory

#: Request wall times kept for answers that never came.
ASKED_HISTORY = 64


def float_or_nan(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def delivery_values(info, decision, asked, arrived):
    """The delivery report of an answer: wall time from the generation request (``asked``) to
    the later half of its answer (``arrived``), the generator's own compute time (its
    ``compute_wall_s``) and their difference, the delivery delay (DDS, the footprint round
    trip, queues) [s]; and the hops from the generator's monotonic stamps (one host)."""
    total = arrived - asked
    compute = float_or_nan(info.values.get("compute_wall_s"))
    delivery = total - compute if math.isfinite(compute) else total
    received = float_or_nan(info.values.get("request_received_wall"))
    published = float_or_nan(info.values.get("published_wall"))
    return {"start_time": f"{info.start_time:.6f}", "trajectory_id": info.trajectory_id,
            "reason": decision.reason.value,
            "request_to_answer_wall_s": f"{total:.6f}",
            "compute_wall_s": f"{compute:.6f}",
            "delivery_delay_wall_s": f"{delivery:.6f}",
            "request_hop_wall_s": f"{received - asked:.6f}",
            "answer_hop_wall_s": f"{arrived - published:.6f}"}


class AnswerIntake:
    """See the module docstring. ``manager``: the TrajectoryManager (its acceptance parameters
    judge an answer's shape); ``streamer``: the ChunkStreamer; ``grace`` [s] and
    ``time_reset`` [s]: AnswerPairing's. A restarted simulation gets a new intake with its new
    manager."""

    def __init__(self, manager, streamer, grace, time_reset, warn):
        self.manager, self.streamer = manager, streamer
        self.pairing = AnswerPairing(grace, time_reset)
        self.warn = warn
        self._request_wall = {}  # answer_key(t2) -> wall time the request went out
        self._asked_wall = {}    # the same, kept until the answer is in (delivery delay)

    def requested(self, t2, wall):
        self._request_wall[answer_key(t2)] = wall
        self._asked_wall[answer_key(t2)] = wall
        while len(self._asked_wall) > ASKED_HISTORY:   # answers that never came
            del self._asked_wall[next(iter(self._asked_wall))]

    def hold_at(self, wall, stream):
        """With ``stream.wait_for_generation``: the earliest t2 of the requests still open and
        issued less than generation_wait_timeout ago (wall), where streaming pauses; else
        None."""
        if not stream.wait_for_generation:
            return None
        open_t2 = {answer_key(r.t2): r.t2 for r in self.manager.scheduler.open_requests()}
        for key in [k for k in self._request_wall if k not in open_t2]:
            del self._request_wall[key]
        waiting = [t2 for key, t2 in open_t2.items()
                   if wall - self._request_wall.get(key, wall) < stream.generation_wait_timeout]
        return min(waiting) if waiting else None

    def purge(self, now):
        """Half answers whose other half did not come within the grace are late."""
        for late in self.pairing.purge(now):
            self.manager.reject(Reason.LATE, late.start, late.arrival, late.trajectory_id,
                                late.detail)

    # -- the halves of an answer ---------------------------------------------------------------
    def info(self, level, values, now, wall):
        """A /walking/trajectory_info (its level byte value and key/value strings)."""
        try:
            info = parse_info(level, values)
        except (MalformedTrajectory, ValueError, TypeError) as exc:
            self.warn(f"dropping trajectory info: {exc}")
            start = float_or_nan(values.get("start_time"))
            if math.isfinite(start) and self.manager.is_requested(start):
                self.manager.offer_malformed(exc, start, now, values.get("trajectory_id", ""))
                self.pairing.drop(start, now)
            return None
        if self.pairing.is_dropped(info.start_time):
            return None
        if not info.ok:  # WARN: nothing to do; ERROR: refused. No trajectory follows.
            self.manager.offer_answer(info, now)
            self.pairing.drop(info.start_time, now)
            return None
        if not self.manager.is_requested(info.start_time):
            return self._reject_unrequested(info.start_time, now, info.trajectory_id)
        return self._offer(self.pairing.info(info, now, wall), now)

    def trajectory(self, start, data, now, wall):
        """A /walking/joint_trajectory starting at ``start``: ``data`` its arrays
        (messages.trajectory_arrays) or the MalformedTrajectory their conversion raised."""
        if self.pairing.is_dropped(start):
            self.warn(f"discarding trajectory for {start:.6f} s: its answer was dropped")
            return None
        if not self.manager.is_requested(start):
            return self._reject_unrequested(start, now)
        return self._offer(self.pairing.trajectory(start, data, now, wall), now)

    def zmp(self, start, times, xy):
        """The desired ZMP (N, 2) [m] at ``times`` (N,) of the answer starting at ``start``."""
        self._optional("zmp", start, times, xy, "dropping desired ZMP")

    def root(self, start, times, poses):
        """The root path (N, 7: xyz, quaternion xyzw) of the answer starting at ``start``."""
        self._optional("root", start, times, poses, "dropping root trajectory")

    def _optional(self, kind, start, times, rows, drop):
        try:
            if times.size == 0 or not (np.isfinite(times).all() and np.isfinite(rows).all()):
                raise MalformedTrajectory(kind, times.size, "empty or non-finite")
            attach = self.manager.attach_zmp if kind == "zmp" else self.manager.attach_root
            if not attach(start, times, rows):
                self.pairing.hold(kind, start, (start, times, rows))
        except (TrajectoryManagerError, ValueError, TypeError) as exc:
            self.warn(f"{drop}: {exc}")

    def _reject_unrequested(self, start, now, trajectory_id=""):
        """Report an answer for a start time never requested (once per answer)."""
        self.warn(f"dropping answer for {start:.6f} s: no request for it")
        self.manager.reject(Reason.NOT_REQUESTED, start, now, trajectory_id,
                            "no generation request for this start time")
        if math.isfinite(start):
            self.pairing.drop(start, now)
        return None

    def _offer(self, paired, now):
        """Offer the manager an answer whose halves are both in (pairing.PairedAnswer; None:
        still waiting); its delivery report, or None."""
        if paired is None:
            return None
        start, data, info, arrival = paired.start, paired.data, paired.info, paired.arrival
        p = self.manager.params.acceptance
        try:
            if isinstance(data, MalformedTrajectory):
                raise data
            _, names, tfs, pos, vel = data
            traj = make_trajectory(info.trajectory_id, start, tfs, pos, vel,
                                   info.next_connection_time, info.end_time, info.connected_to,
                                   joint_names=names, acceptance=p,
                                   time_tolerance=p.time_tolerance)
        except MalformedTrajectory as exc:
            self.warn(f"dropping trajectory {info.trajectory_id} at {start:.6f} s: {exc}")
            self.manager.offer_malformed(exc, start, arrival, info.trajectory_id)
            return None
        decision = self.manager.offer(traj, arrival)
        if decision.accepted:
            self.streamer.rewind(traj.start_time, now)
            zmp = self.pairing.take("zmp", start)
            if zmp is not None:
                self.manager.attach_zmp(*zmp)
            root = self.pairing.take("root", start)
            if root is not None:
                self.manager.attach_root(*root)
        else:
            self.warn(f"dropping trajectory {traj.trajectory_id} at {start:.6f} s: "
                      f"{decision.reason.value} {decision.detail}")
        asked = self._asked_wall.pop(answer_key(info.start_time), None)
        arrived = self.pairing.arrival_wall(start)
        if asked is None or arrived is None:
            return None
        return delivery_values(info, decision, asked, arrived)
