"""Step timing: what a step duration spans and when each foot lands.

A step of cycle ``T`` runs from one mid double support to the next (the paper's "one step
cycle"; the connection time t2 is at mid double support):

    | half double support | single support (swing)        | half double support |
    |<-- d*T/2 ---------->|<-- (1-d)*T ------------------->|<-- d*T/2 ---------->|
    t_k                                                  landing               t_k + T

with ``d`` = ``double_support_ratio``. So a step's duration = its single support + one full
double support (half before lift-off, half after touch-down), and with t_1 = t2, t_(k+1) =
t_k + T_k:

    landing_k = t2 + sum_(j<k) T_j + (1 - d/2) T_k
    next connection time (mid double support after step 1) = t2 + T_1
    end of the plan (feet side by side, still)               = t2 + sum_k T_k

The longest plan is 2.0 + 2.0 + 1.2 = 5.2 s, as in the paper (section 4.3). The stopping step
(the last one) always has cycle ``stop_step_duration`` (1.2 s).
"""

from dataclasses import dataclass

import numpy as np

from .errors import InvalidParameter


@dataclass(frozen=True)
class GaitTiming:
    """Timing parameters [s, or a share of the cycle].

    ``default_step_cycle`` is used until a step cycle is commanded; commanded cycles are
    clamped to [``min_step_cycle``, ``max_step_cycle``] (0.7-2.0 s in the paper);
    ``double_support_ratio`` is the share of every cycle spent on both feet;
    ``stop_step_duration`` the cycle of the stopping step (1.2 s in the paper).
    """

    default_step_cycle: float = 1.0
    min_step_cycle: float = 0.7
    max_step_cycle: float = 2.0
    double_support_ratio: float = 0.2
    stop_step_duration: float = 1.2

    def __post_init__(self):
        if not (0.0 < self.min_step_cycle <= self.max_step_cycle):
            raise InvalidParameter(
                "min_step_cycle/max_step_cycle", (self.min_step_cycle, self.max_step_cycle),
                "need 0 < min <= max")
        if not (self.min_step_cycle <= self.default_step_cycle <= self.max_step_cycle):
            raise InvalidParameter("default_step_cycle", self.default_step_cycle,
                                   "must lie within [min_step_cycle, max_step_cycle]")
        if not (0.0 < self.double_support_ratio < 1.0):
            raise InvalidParameter("double_support_ratio", self.double_support_ratio,
                                   "must be in (0, 1)")
        if not (self.stop_step_duration > 0.0):
            raise InvalidParameter("stop_step_duration", self.stop_step_duration,
                                   "must be > 0")


def landing_times(t2, durations, double_support_ratio):
    """Landing times [s] of consecutive steps of cycles ``durations`` (n,) [s] starting at t2.

    ``landing_k = t2 + sum_(j<k) T_j + (1 - d/2) T_k`` (module docstring). Returns (n,) array.
    """
    durations = np.asarray(durations, dtype=float)
    starts = t2 + np.concatenate([[0.0], np.cumsum(durations)[:-1]])
    return starts + (1.0 - double_support_ratio / 2.0) * durations
