"""Throttled logs for the package's rclpy nodes (parameter groups are
walking_common.node_util.ParameterGroups, message field conversions walking_common.messages)."""

import time

from .throttle import LogThrottle, message_kind


class ThrottledLogger:
    """Warnings of a node, at most one per kind per period (wall steady clock)."""

    def __init__(self, logger, period):
        self.logger = logger
        self.throttle = LogThrottle(period)

    def warn(self, message, key=None):
        emit, dropped = self.throttle.check(key or message_kind(message), time.monotonic())
        if emit:
            extra = f" ({dropped} similar suppressed)" if dropped else ""
            self.logger.warning(message + extra)
