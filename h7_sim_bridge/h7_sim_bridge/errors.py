"""Exceptions of h7_sim_bridge; every message carries the offending value."""


class SimBridgeError(Exception):
    """Base class of every error raised by this package."""


class InvalidReference(SimBridgeError, ValueError):
    """A joint reference (or a chunk of them) is malformed: NaN/inf, wrong shape, bad stamps."""


class InvalidPayload(SimBridgeError, ValueError):
    """A payload request has a bad mass, position or link name."""


class UnknownLink(SimBridgeError, KeyError):
    """A link name that the H7 model does not have."""

    def __str__(self):  # KeyError would quote the whole message
        return str(self.args[0]) if self.args else "unknown link"


class BackendClosed(SimBridgeError, RuntimeError):
    """The simulator was used after close()."""


class InvalidConfig(SimBridgeError, ValueError):
    """A configuration value is out of its valid range."""
