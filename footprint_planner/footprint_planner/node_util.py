"""Helpers shared by the package's rclpy nodes: parameter groups and throttled logs (message
field conversions are walking_common.messages)."""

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


class ParameterGroups:
    """Declares one ROS parameter per field of each dataclass group (``prefix.field``, the
    dataclass default) and validates changes by rebuilding the groups.

    ``apply(groups)`` is called with the dict prefix -> dataclass after a valid change; it may
    raise InvalidParameter / ValueError to refuse it.
    """

    def __init__(self, node, groups, apply):
        from rcl_interfaces.msg import SetParametersResult

        from .config import build_group, group_defaults

        self._result = SetParametersResult
        self._build_group = build_group
        self.node = node
        self.groups = groups
        self.apply = apply
        self.names = list(group_defaults(groups))
        for name, default in group_defaults(groups).items():
            node.declare_parameter(name, default)
        node.add_on_set_parameters_callback(self._on_set)

    def build(self, values=None):
        values = values or {n: self.node.get_parameter(n).value for n in self.names}
        return {p: self._build_group(cls, p, values) for p, cls in self.groups.items()}

    def _on_set(self, params):
        values = {n: self.node.get_parameter(n).value for n in self.names}
        values.update({p.name: p.value for p in params if p.name in values})
        try:
            self.apply(self.build(values))
        except (ValueError, TypeError) as exc:
            return self._result(successful=False, reason=str(exc))
        return self._result(successful=True)
