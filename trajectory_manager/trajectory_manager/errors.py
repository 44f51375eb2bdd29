"""Exceptions of the trajectory manager; every message carries the offending value."""


class TrajectoryManagerError(Exception):
    """Base class of every error the trajectory manager raises."""


class MalformedTrajectory(TrajectoryManagerError):
    """A trajectory or its info cannot be used as given (NaN, wrong shape, unknown joint...).

    ``check`` names the failed check (e.g. ``"non_finite"``, ``"joint_count"``), ``value`` the
    offending value (a count, a name, a time), so the node can report it on /diagnostics.
    """

    def __init__(self, check, value, detail=""):
        self.check = str(check)
        self.value = value
        self.detail = str(detail)
        text = f"malformed trajectory: {self.check} (value {value!r})"
        super().__init__(text + (f": {detail}" if detail else ""))


class InvalidParameter(TrajectoryManagerError):
    """A parameter value outside its allowed range."""

    def __init__(self, name, value, requirement):
        self.name = str(name)
        self.value = value
        self.requirement = str(requirement)
        super().__init__(f"parameter {name} = {value!r} is invalid: must be {requirement}")


class InvalidQuery(TrajectoryManagerError):
    """A sampling or chunk request that makes no sense (NaN time, empty or reversed window)."""

    def __init__(self, what, value):
        self.what = str(what)
        self.value = value
        super().__init__(f"invalid query: {what} (value {value!r})")
