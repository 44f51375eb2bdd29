"""Exceptions of the online balancer; every one carries the offending value."""


class BalancerError(Exception):
    """Base class of the balancer's errors."""


class InvalidGains(BalancerError):
    """A gain or limit is not a finite number in its allowed range."""


class InvalidMeasurement(BalancerError):
    """A reference or measurement has the wrong shape (a non-finite value is not an error:
    the balancer then holds its corrections and reports it)."""
