"""Exceptions of the footprint planner; every message carries the offending value."""


class FootprintPlannerError(Exception):
    """Base class of this package's errors."""


class InvalidStance(FootprintPlannerError, ValueError):
    """The stance at the connection time cannot be planned from (non-finite pose, bad side)."""


class InvalidParameter(FootprintPlannerError, ValueError):
    """A parameter (limit, timing, mapping) is out of its valid range or inconsistent."""

    def __init__(self, name, value, reason):
        self.name = name
        self.value = value
        self.reason = reason
        super().__init__(f"parameter {name}={value!r}: {reason}")
