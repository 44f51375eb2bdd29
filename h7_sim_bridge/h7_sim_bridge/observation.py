"""What the simulator measures each tick, as a frozen dataclass of read-only arrays."""

from dataclasses import dataclass

import numpy as np

from .fall import FallStatus

#: Order of the per-foot arrays.
SIDES = ("l", "r")


@dataclass(frozen=True)
class Observation:
    """One sample of the simulated robot.

    Frames: ``odom`` is the world (z up, ground plane at ``ContactParams.ground_height``).

    - ``time`` [s]: simulated time.
    - ``joint_positions`` [rad], ``joint_velocities`` [rad/s], ``joint_efforts`` [N m]: (36,)
      in ``h7_description.JOINT_NAMES`` order (efforts = the servo torques applied).
    - ``base_position`` (3,) [m], ``base_orientation`` (4,) xyzw: ``base_link`` in odom
      (ground truth); ``base_linear_velocity`` (3,) [m/s] of the base_link origin and
      ``base_angular_velocity`` (3,) [rad/s], both in odom.
    - ``imu_orientation`` (4,) xyzw of ``imu_link`` in odom; ``imu_angular_velocity`` (3,)
      [rad/s] and ``imu_linear_acceleration`` (3,) [m/s^2] (specific force: reads +g upwards at
      rest) in the imu frame; the acceleration is the finite difference of the imu origin's
      velocity over the last tick.
    - ``sole_positions`` (2, 3) [m], ``sole_orientations`` (2, 4): the sole frames in odom,
      rows in ``SIDES`` order (left, right).
    - ``sole_forces`` (2, 3) [N], ``sole_torques`` (2, 3) [N m]: ground reaction on each foot
      (foot + toe links) about the sole frame origin, expressed in the sole frame.
    - ``foot_contact`` (2,) bool: vertical force above ``ContactParams.min_normal_force``.
    - ``zmp`` (3,) [m] in odom, ``zmp_valid``: False when the feet carry too little load (then
      ``zmp`` is the sole midpoint, never NaN).
    - ``ground_links``: names of the robot's links touching the ground.
    - ``leg_self_collisions``: (link, link) pairs of the left and right legs touching.
    - ``self_collisions``: every other self-contact pair.
    - ``fall``: the fall check (see fall.py).
    """

    time: float
    joint_positions: np.ndarray
    joint_velocities: np.ndarray
    joint_efforts: np.ndarray
    base_position: np.ndarray
    base_orientation: np.ndarray
    base_linear_velocity: np.ndarray
    base_angular_velocity: np.ndarray
    imu_orientation: np.ndarray
    imu_angular_velocity: np.ndarray
    imu_linear_acceleration: np.ndarray
    sole_positions: np.ndarray
    sole_orientations: np.ndarray
    sole_forces: np.ndarray
    sole_torques: np.ndarray
    foot_contact: np.ndarray
    zmp: np.ndarray
    zmp_valid: bool
    ground_links: tuple
    leg_self_collisions: tuple
    self_collisions: tuple
    fall: FallStatus

    def __post_init__(self):
        # Freeze the arrays too, so an observation can be shared between callbacks safely.
        for name, value in self.__dict__.items():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
