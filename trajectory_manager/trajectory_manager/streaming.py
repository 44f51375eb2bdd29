"""Which reference chunks to send when, and how regularly they went out.

The simulator buffers /joint_commands; the manager keeps that buffer filled to at least
``lookahead`` ahead of simulated time after every update, so a stall of the manager shorter than
``lookahead`` cannot starve it (in lockstep mode the simulator would wait; in real-time mode it
would hold the last reference). Chunk windows are whole servo ticks, tracked as integer tick
indices so long runs accumulate no float drift.
"""

import math
from dataclasses import dataclass

from .params import StreamParams


@dataclass(frozen=True)
class ChunkWindow:
    """One chunk to send: ``n_ticks`` ticks from ``t_from`` [s, sim time]."""

    t_from: float
    n_ticks: int


class ChunkStreamer:
    """Plans the chunk windows; ``sent_until`` is the first tick not yet sent."""

    def __init__(self, params=None):
        self.params = (params or StreamParams()).validate()
        self._next_tick = None
        self.starved = 0  # times simulated time overtook the sent references

    @property
    def sent_until(self):
        """Sim time [s] up to which references were sent (None before the first)."""
        return None if self._next_tick is None else self._next_tick * self.params.tick

    def _tick_at_or_after(self, t):
        return int(math.ceil(t / self.params.tick - 1e-6))

    def due(self, now, hold_at=None):
        """Chunk windows to send at sim time ``now`` [s] so the buffer reaches now + lookahead,
        but no reference at or after ``hold_at`` [s] (None: no hold)."""
        p = self.params
        now_tick = self._tick_at_or_after(now)
        if self._next_tick is None:
            self._next_tick = now_tick
        elif self._next_tick < now_tick:
            self.starved += 1
            self._next_tick = now_tick
        target = self._tick_at_or_after(now + p.lookahead)
        hold = None if hold_at is None else self._tick_at_or_after(hold_at)
        n = p.ticks_per_chunk
        windows = []
        while self._next_tick < target:
            # Whole chunks, except the one that ends at a hold.
            k = n if hold is None else min(n, hold - self._next_tick)
            if k <= 0:
                break
            windows.append(ChunkWindow(self._next_tick * p.tick, k))
            self._next_tick += k
        return windows

    def rewind(self, t, now):
        """References from ``t`` [s] on changed (a splice): resend from the first tick >= t
        (never before ``now``). A later chunk replaces the buffered ones from its first point."""
        if self._next_tick is None:
            return
        first = max(self._tick_at_or_after(t), self._tick_at_or_after(now))
        self._next_tick = min(self._next_tick, first)


class TickStats:
    """Wall-time regularity of the chunk sends and their cost (for the benchmark).

    Window values reset with ``reset_window``; ``max_stall_s`` over the whole run does not.
    """

    def __init__(self):
        self.count = 0
        self.max_stall_s = 0.0
        self._last = None
        self.reset_window()

    def reset_window(self):
        """Start a new statistics window."""
        self.window_count = 0
        self.window_periods = 0
        self.window_period_sum = 0.0
        self.window_period_max = 0.0
        self.window_cost_sum = 0.0
        self.window_cost_max = 0.0

    def record(self, wall_time, cost_s):
        """A chunk was sent at ``wall_time`` [s] and took ``cost_s`` [s] to build and publish."""
        if self._last is not None:
            period = wall_time - self._last
            self.window_periods += 1
            self.window_period_sum += period
            self.window_period_max = max(self.window_period_max, period)
            self.max_stall_s = max(self.max_stall_s, period)
        self._last = wall_time
        self.count += 1
        self.window_count += 1
        self.window_cost_sum += cost_s
        self.window_cost_max = max(self.window_cost_max, cost_s)

    def snapshot(self):
        """Statistics as a dict of floats (periods and costs in seconds)."""
        n = self.window_count
        return {
            "chunks_total": float(self.count),
            "chunks_window": float(n),
            "period_mean_s": (self.window_period_sum / self.window_periods
                              if self.window_periods else math.nan),
            "period_max_s": self.window_period_max,
            "cost_mean_s": self.window_cost_sum / n if n else math.nan,
            "cost_max_s": self.window_cost_max,
            "max_stall_s": self.max_stall_s,
        }
