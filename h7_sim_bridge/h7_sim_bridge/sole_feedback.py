"""Sole attitude feedback: the robot-side sensor feedback that keeps each sole flat.

The paper (section 4.6) sets validation margins "because the trajectories are modified by
sensor feedback when executed". This is that modification for the simulated H7, run at the
servo rate on the robot side of /joint_commands (as H7's onboard controller would):

Every planned sole is flat (trajectories carry only sole x, y, z, yaw). When a sole is measured
tilted, by a foot rocking on an edge or a swing foot that follows a leaning body, the ankle
pitch and roll references of that leg get an offset that turns the sole back towards flat:

    d/dt offset = -gain * dead(tilt) - offset / leak_time,   |offset| <= limit,

where tilt = (pitch, roll) [rad] of the sole about its own y and x axes, from its measured
orientation (IMU plus leg kinematics on a real robot; the link pose in PyBullet) and
dead() removes a ``deadband`` (contact jitter of a flat foot is about 0.03 deg). On a
standing foot this is the ankle torque that presses the lifted edge back onto the ground and
moves the centre of pressure inwards; on a swing foot it lands the sole flat. With flat soles
(standing, nominal walking) the tilt stays inside the deadband and the offset leaks to zero,
so nominal playback is unchanged. Pure numpy; no PyBullet, no ROS.
"""

from dataclasses import dataclass

import numpy as np

from .errors import InvalidConfig


@dataclass(frozen=True)
class SoleFeedbackGains:
    """``gain`` [1/s]: rate at which a sole tilt is turned into ankle offset (0 disables the
    feedback); ``leak_time`` [s]: time constant with which the offset returns to zero;
    ``limit`` [rad]: largest offset per ankle joint; ``deadband`` [rad]: tilt ignored."""

    gain: float = 20.0
    leak_time: float = 0.5
    limit: float = 0.15
    deadband: float = 0.001

    def __post_init__(self):
        for n in ("gain", "leak_time", "limit", "deadband"):
            v = getattr(self, n)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v >= 0.0):
                raise InvalidConfig(f"sole feedback {n} must be a finite number >= 0, got {v!r}")
        if self.leak_time <= 0.0:
            raise InvalidConfig(f"sole feedback leak_time must be > 0, got {self.leak_time!r}")

    @property
    def enabled(self):
        return self.gain > 0.0 and self.limit > 0.0


def sole_tilt(sole_rot):
    """(pitch, roll) [rad] (..., 2) of soles with world rotations ``sole_rot`` (..., 3, 3):
    the rotations about the sole's y and x axes that take world up to the sole's z axis."""
    up = np.swapaxes(sole_rot, -1, -2)[..., :, 2]          # world z in the sole frame
    roll = np.arctan2(up[..., 1], up[..., 2])
    pitch = np.arctan2(-up[..., 0], up[..., 2])
    return np.stack([pitch, roll], axis=-1)


class SoleFeedback:
    """Ankle (pitch, roll) offsets [rad] per foot (2, 2), integrated tick by tick."""

    def __init__(self, gains=None):
        self.gains = gains if gains is not None else SoleFeedbackGains()
        self.offset = np.zeros((2, 2))

    def reset(self):
        self.offset[:] = 0.0

    def update(self, sole_rot, dt):
        """Advance by ``dt`` [s] with the measured sole rotations (2, 3, 3); the new offsets."""
        g = self.gains
        if not g.enabled:
            self.offset[:] = 0.0
            return self.offset
        tilt = sole_tilt(np.asarray(sole_rot, float))
        if not np.all(np.isfinite(tilt)):
            return self.offset        # a broken measurement changes nothing
        dead = np.sign(tilt) * np.maximum(np.abs(tilt) - g.deadband, 0.0)
        self.offset += dt * (-g.gain * dead - self.offset / g.leak_time)
        np.clip(self.offset, -g.limit, g.limit, out=self.offset)
        return self.offset


__all__ = ["SoleFeedback", "SoleFeedbackGains", "sole_tilt"]
