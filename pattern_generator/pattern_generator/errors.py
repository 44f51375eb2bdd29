"""Exceptions of the pattern generator; messages carry the offending values."""


class PatternGeneratorError(Exception):
    """Base class of every error the pattern generator raises."""


class InvalidFootprint(PatternGeneratorError):
    """A footprint or step timing that the generator cannot use (non-finite, out of order...)."""


class InvalidConnection(PatternGeneratorError):
    """A connection state that is malformed (wrong shapes, non-finite values)."""


class NoIKSolution(PatternGeneratorError):
    """Leg inverse kinematics has no solution at some samples.

    ``times`` are the sample times [s] without a solution, ``side`` the leg ('l' or 'r').
    """

    def __init__(self, side, times):
        self.side = side
        self.times = tuple(float(t) for t in times)
        first = self.times[0] if self.times else float("nan")
        super().__init__(f"no IK solution for leg '{side}' at {len(self.times)} samples, "
                         f"first at t={first:.3f} s")


class ValidationFailed(PatternGeneratorError):
    """A generated trajectory failed a realizability check (paper section 4.2).

    ``check`` names the check ('joint_range', 'joint_velocity', 'self_collision', 'ik'),
    ``time`` is the first failing sample time [s], ``amount`` by how much it failed
    (rad, rad/s or m), ``detail`` which joint or link pair.
    """

    def __init__(self, check, time, amount, detail=""):
        self.check = check
        self.time = float(time)
        self.amount = float(amount)
        self.detail = detail
        super().__init__(f"validation failed: {check} at t={self.time:.3f} s by "
                         f"{self.amount:.4g} ({detail})")
