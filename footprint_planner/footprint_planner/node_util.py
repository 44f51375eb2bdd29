"""Helpers shared by the package's rclpy nodes (message conversion, throttled logs)."""

import math
import time

from builtin_interfaces.msg import Time

from .throttle import LogThrottle, message_kind


def yaw_from_quaternion(q):
    """Yaw [rad] of a geometry_msgs/Quaternion (rotation about z of a level pose)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def quaternion_from_yaw(q, yaw):
    """Fill geometry_msgs/Quaternion ``q`` with the rotation ``yaw`` [rad] about z."""
    q.x, q.y = 0.0, 0.0
    q.z, q.w = math.sin(yaw / 2.0), math.cos(yaw / 2.0)
    return q


def stamp_to_seconds(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


def seconds_to_stamp(seconds):
    """builtin_interfaces/Time of ``seconds`` (rounded to the nanosecond)."""
    ns = int(round(seconds * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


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
