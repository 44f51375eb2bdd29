"""Message field conversions every node needs, written once: stamps, planar orientations and
the Python class of a message type.

Times are seconds [s] as floats (ROS time rounded to the nanosecond on the way back);
orientations follow REP-103 (yaw about z, the ZYX convention R = Rz(yaw) Ry(pitch) Rx(roll)).
The functions take any object with the message's fields (rclpy messages, or the ones a bag
reader deserialises).
"""

import importlib
import math

from builtin_interfaces.msg import Time


def stamp_to_seconds(stamp):
    """builtin_interfaces Time or Duration -> float seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def seconds_to_stamp(seconds):
    """builtin_interfaces/Time of ``seconds`` (rounded to the nanosecond)."""
    ns = int(round(seconds * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def yaw_from_quaternion(q):
    """Yaw [rad] of a geometry_msgs/Quaternion (its rotation about z, ZYX)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def quaternion_from_rpy(q, yaw, roll=0.0, pitch=0.0):
    """Fill geometry_msgs/Quaternion ``q`` with Rz(yaw) Ry(pitch) Rx(roll) [rad]; returns q."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    q.w = cr * cp * cy + sr * sp * sy
    q.x = sr * cp * cy - cr * sp * sy
    q.y = cr * sp * cy + sr * cp * sy
    q.z = cr * cp * sy - sr * sp * cy
    return q


def quaternion_from_yaw(q, yaw):
    """Fill geometry_msgs/Quaternion ``q`` with the rotation ``yaw`` [rad] about z; returns q."""
    return quaternion_from_rpy(q, yaw)


def message_class(type_name):
    """``'pkg/msg/Name'`` -> the generated Python class (ImportError/AttributeError if none)."""
    pkg, interface, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{interface}"), name)
