"""The servo reference buffer: chunks of joint references on the simulator's tick grid.

Contract (docs/interfaces.md, ``/joint_commands``):

- A chunk has a start time [s] (the time of its first point), per point a time from start [s],
  positions [rad] and optionally velocities [rad/s] of the named joints. Points are meant to be
  one per tick (1 ms); any strictly increasing times are accepted and resampled onto the tick
  grid: cubic Hermite interpolation from the positions and velocities where the chunk has
  velocities (what a joint_trajectory_controller's spline does with both), linear
  interpolation of the positions where it has none. If every time from start is 0 the points
  are taken as one per tick.
- The reference of tick k is the target for simulated time ``k * timestep``.
- A chunk replaces every buffered reference from its first tick on (also beyond its end).
- Joint names may be a subset or reordered (mapped by name); joints not named keep the
  reference already buffered for that tick (or the last one, held). Unknown names are ignored
  and reported; a chunk with no known name is rejected.
- Points at or before the current tick (already executed) are dropped; a chunk entirely in
  the past, starting more than ``max_lead`` [s] ahead, or with NaN/inf, ragged or mismatched
  arrays, duplicate names, decreasing times, absurd values (|q| > ``max_abs_position``,
  |dq| > ``max_abs_velocity``) is rejected whole (InvalidReference) and the buffer is unchanged.
- Without velocities the feed-forward velocity is the finite difference of the positions.
- A gap between the buffered references and a later chunk is filled by holding the last
  reference (reported as ``gap_ticks``); after the first chunk, ``covers`` is False for those
  ticks, so a lockstep simulator waits for their real references instead of stepping through
  a frozen pose.
"""

import math
from dataclasses import dataclass

import numpy as np

import h7_description as hd

from .errors import InvalidReference

#: Tolerance [ticks] for a point time to count as lying on the tick grid.
_GRID_TOLERANCE = 1e-3


@dataclass(frozen=True)
class ChunkResult:
    """What insert() did: ticks ``first_tick``..``last_tick`` written, ``dropped_past`` points
    already executed, ``gap_ticks`` filled by holding, ``unknown_joints`` ignored."""

    first_tick: int
    last_tick: int
    dropped_past: int
    gap_ticks: int
    unknown_joints: tuple


class ReferenceBuffer:
    """References (positions [rad], velocities [rad/s]) of every joint per tick.

    ``timestep`` [s]; ``initial_positions`` (n,) [rad] are held until the first chunk (default
    the reset pose); ``max_lead`` [s] bounds how far ahead of the current tick a chunk may
    start; ``max_ticks`` bounds the buffered length.
    """

    def __init__(self, timestep, joint_names=hd.JOINT_NAMES, initial_positions=None,
                 max_lead=10.0, max_ticks=60000, max_abs_position=2 * math.pi,
                 max_abs_velocity=100.0):
        if not (math.isfinite(timestep) and timestep > 0):
            raise InvalidReference(f"timestep must be > 0 s, got {timestep!r}")
        self.timestep = float(timestep)
        self.joint_names = tuple(joint_names)
        self._index = {n: i for i, n in enumerate(self.joint_names)}
        n = len(self.joint_names)
        q0 = hd.reset_pose_array(self.joint_names) if initial_positions is None else \
            np.asarray(initial_positions, dtype=float)
        if q0.shape != (n,) or not np.all(np.isfinite(q0)):
            raise InvalidReference(f"initial_positions must be ({n},) finite, got {q0!r}")
        self.max_lead = float(max_lead)
        self.max_ticks = int(max_ticks)
        self.max_abs_position = float(max_abs_position)
        self.max_abs_velocity = float(max_abs_velocity)
        self._held = (q0.copy(), np.zeros(n))
        self._start = 0  # tick of row 0
        self._q = np.zeros((0, n))
        self._dq = np.zeros((0, n))
        # False for rows that fill a gap by holding: lockstep does not step into them, it
        # waits for their real references (the manager re-sends after a stall).
        self._real = np.zeros(0, dtype=bool)
        self.chunks_received = 0

    # ------------------------------------------------------------------ queries
    @property
    def ever_received(self):
        """True once a chunk was accepted."""
        return self.chunks_received > 0

    @property
    def end_tick(self):
        """Last tick with a buffered reference, or None when empty."""
        return self._start + len(self._q) - 1 if len(self._q) else None

    def covers(self, tick):
        """True when tick ``tick`` has a buffered reference (not one that fills a gap)."""
        return (len(self._q) > 0 and self._start <= tick <= self._start + len(self._q) - 1
                and bool(self._real[tick - self._start]))

    def reference(self, tick):
        """(positions, velocities), (n,) each, for tick ``tick``; the last reference (with zero
        velocity) is held outside the buffered range."""
        i = tick - self._start
        if len(self._q) and 0 <= i < len(self._q):
            return self._q[i], self._dq[i]
        if len(self._q) and i >= len(self._q):
            return self._q[-1], np.zeros_like(self._q[-1])
        return self._held

    def discard_before(self, tick):
        """Forget references of ticks before ``tick`` (executed); the last one stays held."""
        drop = min(max(0, tick - self._start), len(self._q))
        if drop:
            self._held = (self._q[drop - 1].copy(), np.zeros(len(self.joint_names)))
            self._q = self._q[drop:]
            self._dq = self._dq[drop:]
            self._real = self._real[drop:]
        self._start = max(self._start, tick)

    # ------------------------------------------------------------------ insert
    def _validate(self, start_time, joint_names, times, positions, velocities):
        names = list(joint_names)
        if not names:
            raise InvalidReference("chunk has no joint names")
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise InvalidReference(f"chunk has duplicate joint names {dup}")
        if not math.isfinite(start_time):
            raise InvalidReference(f"chunk start time is not finite: {start_time!r}")
        try:
            q = np.asarray(positions, dtype=float)
            t = np.asarray(times, dtype=float)
            dq = None if velocities is None else np.asarray(velocities, dtype=float)
        except (TypeError, ValueError) as e:
            raise InvalidReference(f"chunk arrays are ragged or not numbers: {e}") from None
        m = len(t)
        if m == 0 or q.shape != (m, len(names)):
            raise InvalidReference(f"chunk positions shape {q.shape} != ({m}, {len(names)}) "
                                   f"(points, joint names)")
        if dq is not None and dq.size == 0:
            dq = None
        if dq is not None and dq.shape != q.shape:
            raise InvalidReference(f"chunk velocities shape {dq.shape} != positions {q.shape}")
        for label, a in (("times", t), ("positions", q), ("velocities", dq)):
            if a is not None and not np.all(np.isfinite(a)):
                bad = np.argwhere(~np.isfinite(a))[0]
                raise InvalidReference(f"chunk {label} not finite at index {bad.tolist()}: "
                                       f"{a[tuple(bad)]!r}")
        if np.abs(q).max() > self.max_abs_position:
            raise InvalidReference(f"chunk position {np.abs(q).max():.3g} rad exceeds "
                                   f"{self.max_abs_position:.3g}")
        if dq is not None and np.abs(dq).max() > self.max_abs_velocity:
            raise InvalidReference(f"chunk velocity {np.abs(dq).max():.3g} rad/s exceeds "
                                   f"{self.max_abs_velocity:.3g}")
        if m > 1 and np.all(t == 0.0):
            t = self.timestep * np.arange(m)  # times not filled in: one point per tick
        if np.any(t < 0) or np.any(np.diff(t) <= 0):
            raise InvalidReference(f"chunk times from start must be >= 0 and strictly "
                                   f"increasing, got {t[:5].tolist()}...")
        return names, t, q, dq

    def _resample(self, t_abs, q, dq):
        """Values on the ticks covered by the points' times (vectorised over joints)."""
        k = t_abs / self.timestep
        k_first, k_last = math.ceil(k[0] - _GRID_TOLERANCE), math.floor(k[-1] + _GRID_TOLERANCE)
        if k_last < k_first:  # a single point (or all between two ticks): nearest tick
            k_first = k_last = int(round(k[0]))
            return np.array([k_first]), q[:1], None if dq is None else dq[:1]
        grid = np.arange(k_first, k_last + 1)
        if len(k) == len(grid) and np.all(np.abs(k - grid) < _GRID_TOLERANCE):
            return grid, q, dq  # already one point per tick
        j = np.clip(np.searchsorted(k, grid, side="right") - 1, 0, len(k) - 2)
        w = np.clip((grid - k[j]) / (k[j + 1] - k[j]), 0.0, 1.0)[:, None]
        if dq is None:
            return grid, q[j] * (1 - w) + q[j + 1] * w, None
        # Cubic Hermite on each interval [t_j, t_j+1] of length h [s]: the positions and
        # velocities at both ends are met, and the velocity is the curve's derivative.
        h = ((k[j + 1] - k[j]) * self.timestep)[:, None]
        w2, w3 = w * w, w * w * w
        q0, q1, v0, v1 = q[j], q[j + 1], dq[j] * h, dq[j + 1] * h
        qg = ((2 * w3 - 3 * w2 + 1) * q0 + (w3 - 2 * w2 + w) * v0
              + (-2 * w3 + 3 * w2) * q1 + (w3 - w2) * v1)
        dqg = ((6 * w2 - 6 * w) * q0 + (3 * w2 - 4 * w + 1) * v0
               + (-6 * w2 + 6 * w) * q1 + (3 * w2 - 2 * w) * v1) / h
        return grid, qg, dqg

    def insert(self, start_time, joint_names, times_from_start, positions, velocities=None,
               now_tick=0):
        """Add a chunk (see the module docstring); ``now_tick``: the last executed tick.

        ``positions`` / ``velocities``: (M, K) for K ``joint_names`` and M points at
        ``start_time + times_from_start`` [s]. Returns a ChunkResult; raises InvalidReference
        (buffer unchanged) when the chunk is rejected.
        """
        names, t, q, dq = self._validate(float(start_time), joint_names, times_from_start,
                                         positions, velocities)
        known = [i for i, n in enumerate(names) if n in self._index]
        unknown = tuple(n for n in names if n not in self._index)
        if not known:
            raise InvalidReference(f"chunk names no known joint: {names[:6]}")
        grid, qg, dqg = self._resample(float(start_time) + t, q, dq)
        if grid[0] > now_tick + self.max_lead / self.timestep:
            raise InvalidReference(f"chunk starts at {grid[0] * self.timestep:.3f} s, more than "
                                   f"{self.max_lead} s after now "
                                   f"({now_tick * self.timestep:.3f} s)")
        if dqg is None:
            # Feed-forward velocity from the positions (one-sided at the ends).
            dqg = np.gradient(qg, self.timestep, axis=0) if len(qg) > 1 else np.zeros_like(qg)
        future = grid > now_tick
        dropped = int(len(grid) - future.sum())
        if not future.any():
            raise InvalidReference(f"chunk ends at {grid[-1] * self.timestep:.3f} s, before now "
                                   f"({now_tick * self.timestep:.3f} s)")
        grid, qg, dqg = grid[future], qg[future], dqg[future]
        if len(grid) > self.max_ticks:
            raise InvalidReference(f"chunk of {len(grid)} ticks exceeds {self.max_ticks}")
        # Rows for the chunk's ticks: what is buffered there, the held reference elsewhere.
        n = len(self.joint_names)
        rows_q = np.empty((len(grid), n))
        rows_dq = np.zeros((len(grid), n))
        i = grid - self._start
        inside = (i >= 0) & (i < len(self._q))
        last_q = self.reference(grid[0] - 1)[0]
        rows_q[:] = last_q
        rows_q[inside] = self._q[i[inside]]
        rows_dq[inside] = self._dq[i[inside]]
        cols = [self._index[names[j]] for j in known]
        rows_q[:, cols] = qg[:, known]
        rows_dq[:, cols] = dqg[:, known]
        # Keep what comes before the chunk, fill any gap by holding, then the chunk.
        if len(self._q) == 0:
            # Empty: the buffer restarts at the next tick to execute, so it stays contiguous.
            self._start = min(int(now_tick) + 1, int(grid[0]))
        if grid[0] < self._start:
            self._start, keep, gap = int(grid[0]), 0, 0
        else:
            keep = int(min(grid[0] - self._start, len(self._q)))
            gap = int(grid[0] - (self._start + keep))
        keep_q, keep_dq = self._q[:keep], self._dq[:keep]
        gap_q = np.tile(last_q, (max(gap, 0), 1))
        self._q = np.concatenate([keep_q, gap_q, rows_q])
        self._dq = np.concatenate([keep_dq, np.zeros_like(gap_q), rows_dq])
        # Before the first chunk ever, holding the pose is what the simulator was doing anyway;
        # later, a gap means lost or late references: lockstep waits for them.
        gap_real = np.full(max(gap, 0), not self.ever_received, dtype=bool)
        self._real = np.concatenate([self._real[:keep], gap_real,
                                     np.ones(len(rows_q), dtype=bool)])
        self.chunks_received += 1
        return ChunkResult(first_tick=int(grid[0]), last_tick=int(grid[-1]),
                           dropped_past=dropped, gap_ticks=max(gap, 0), unknown_joints=unknown)
