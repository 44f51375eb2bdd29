"""The leg odometry's inputs paired by stamp (ROS-free).

The simulator (and a robot's driver) stamps one tick's joints, IMU and sole wrenches alike, but
their callbacks arrive in any order, and a few ticks of difference turn the whole estimate while
the robot turns. ``OdometryFeed`` keeps the recent IMU orientations and sole normal forces,
takes a joint sample every ``publish_period``, and runs ``LegOdometry.update`` on it once the
IMU and both forces of the same stamp are in (or later ones: then the nearest in time). Each
entry point returns the estimates made (``[(SoleEstimate, sample stamp)]``), which the node
publishes on /walking/measured_soles. Times: the samples' stamps [s, sim time].
"""

import collections
import math

import numpy as np

from h7_description import JOINT_NAMES

from .leg_odometry import SIDES, InvalidMeasurement, LegOdometry

#: /imu and sole wrench samples kept to pair with /joint_states of the same stamp.
HISTORY = 50


def nearest(samples, t):
    """The value of (stamp, value) ``samples`` nearest to ``t`` (an exact stamp first), or
    None if there are none."""
    best, gap = None, math.inf
    for ts, value in reversed(samples):
        d = abs(ts - t)
        if d < gap:
            best, gap = value, d
        if ts < t - 1e-6:
            break
    return best


class OdometryFeed:
    """See the module docstring. ``kinematics``: leg_odometry.SoleKinematics; ``params``:
    OdometryParams; ``warn(text)`` reports a sample that cannot be used."""

    def __init__(self, kinematics, params, warn):
        self.warn = warn
        self.params = params
        self.odometry = LegOdometry(kinematics, params)
        self.imu_orientation = None       # last /imu orientation (x, y, z, w)
        self.reset()

    def reset(self):
        """Forget every sample and the estimate (the simulation restarted)."""
        self.odometry.reset()
        self._imu = collections.deque(maxlen=HISTORY)
        self._forces = [collections.deque(maxlen=HISTORY) for _ in SIDES]
        self._pending = None              # (stamp, q (36,), tag) waiting for its IMU
        self._order = (None, None)        # (names tuple, index array into JOINT_NAMES order)
        self._last = -math.inf            # stamp of the last sample taken

    def reconfigure(self, params):
        """New OdometryParams: the estimate restarts with them if they differ."""
        if params != self.params:
            self.params = params
            self.odometry = LegOdometry(self.odometry.kin, params)

    @property
    def kin(self):
        return self.odometry.kin

    def joints(self, stamp, names, positions, tag=None):
        """A /joint_states sample: its names and positions [rad]; ``tag`` comes back with its
        estimate (the node's header stamp)."""
        if not self.params.enabled or self.imu_orientation is None:
            return []
        if stamp - self._last < self.params.publish_period - 1e-9 and stamp >= self._last:
            return []
        names = tuple(names)
        if names != self._order[0]:
            where = {n: k for k, n in enumerate(names)}
            missing = [n for n in JOINT_NAMES if n not in where]
            if missing:
                self.warn(f"/joint_states lacks {missing[:3]}...: no leg odometry")
                return []
            self._order = (names, np.array([where[n] for n in JOINT_NAMES], int))
        q = np.asarray(positions, float)
        if q.shape != (len(names),):
            self.warn(f"/joint_states with {len(names)} names, {q.shape[0]} positions: "
                      "no leg odometry")
            return []
        out = self._run(final=True) if self._pending is not None else []  # its IMU never came
        self._pending = (stamp, q[self._order[1]], tag)
        self._last = stamp
        return out + self._run()

    def imu(self, stamp, quaternion):
        """An /imu orientation (x, y, z, w) at ``stamp`` (non-finite ones are ignored)."""
        if not all(math.isfinite(v) for v in quaternion):
            return []
        self.imu_orientation = tuple(float(v) for v in quaternion)
        self._imu.append((stamp, self.imu_orientation))
        return self._run() if self._pending is not None else []

    def force(self, k, stamp, fz):
        """The normal force [N] of sole ``SIDES[k]`` at ``stamp``."""
        if not math.isfinite(fz):
            return []
        self._forces[k].append((stamp, float(fz)))
        return self._run() if self._pending is not None else []

    def _run(self, final=False):
        """The pending sample with the IMU and forces of its stamp; waits for them unless
        ``final`` or a later one already came."""
        stamp, q, tag = self._pending
        imu = nearest(self._imu, stamp)
        forces = [nearest(f, stamp) for f in self._forces]
        later = all(d and d[-1][0] >= stamp - 1e-6 for d in (self._imu, *self._forces))
        if not (final or later):
            return []
        self._pending = None
        if imu is None or None in forces:
            return []    # no IMU or sole force at all yet
        try:
            return [(self.odometry.update(stamp, q, imu, forces), tag)]
        except InvalidMeasurement as exc:
            self.warn(f"leg odometry: {exc}")
            return []
