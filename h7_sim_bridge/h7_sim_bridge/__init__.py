"""PyBullet simulation of the H7 behind a small backend interface, and the ROS bridge node
publishing clock, joint states, IMU, sole wrenches and the measured ZMP.

The core (everything re-exported here) is ROS-free; ``h7_sim_bridge.node`` is the rclpy node.
PyBullet is imported only by ``pybullet_backend`` and ``render``.
"""

from .backend import SimBackend
from .config import ContactParams, PayloadLimits, ServoGains, SimConfig
from .errors import (
    BackendClosed,
    InvalidConfig,
    InvalidPayload,
    InvalidReference,
    SimBridgeError,
    UnknownLink,
)
from .fall import GROUND_LINKS, FallStatus, FallThresholds, check_fall
from .observation import SIDES, Observation
from .zmp import measured_zmp, sole_cop, wrench_in_world

__all__ = [
    "SimBackend", "ContactParams", "PayloadLimits", "ServoGains", "SimConfig", "BackendClosed",
    "InvalidConfig", "InvalidPayload", "InvalidReference", "SimBridgeError", "UnknownLink",
    "GROUND_LINKS", "FallStatus", "FallThresholds", "check_fall", "SIDES",
    "Observation", "measured_zmp", "sole_cop", "wrench_in_world", "PyBulletBackend",
]


def __getattr__(name):
    # PyBullet loads lazily so that the pure-numpy parts import without it.
    if name == "PyBulletBackend":
        from .pybullet_backend import PyBulletBackend

        return PyBulletBackend
    raise AttributeError(name)
