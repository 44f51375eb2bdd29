"""Attitude estimate of base_link: the IMU's attitude fused with its gyro (complementary filter
on SO(3), Mahony et al., IEEE TAC 2008, without the bias term).

The DCM feedback differentiates the CoM position relative to each sole, and that position
turns with the measured attitude: 2e-3 rad of attitude noise at 1 kHz, differentiated, is a
CoM velocity noise of metres per second. The gyro measures the same rotation's rate with far
less noise, so the estimate follows the integrated gyro and is pulled towards the IMU's
attitude with the time constant ``time_constant`` [s]: attitude noise is averaged over that
time, gyro noise integrates into a drift the pull removes.
"""

import numpy as np
import pinocchio as pin


class AttitudeFilter:
    """Orientation of base_link in a gravity-aligned frame, updated once per tick."""

    def __init__(self, time_constant):
        """time_constant [s] > 0: how fast the estimate returns to the measured attitude."""
        self.time_constant = float(time_constant)
        self.rotation = None

    def reset(self):
        self.rotation = None

    def update(self, measured, angular_velocity, dt):
        """The estimate (3, 3) after ``dt`` [s]: ``measured`` (3, 3) is the IMU's attitude of
        base_link, ``angular_velocity`` (3,) [rad/s] its gyro in base_link axes."""
        if self.rotation is None:
            self.rotation = np.array(measured, float)
            return self.rotation
        predicted = self.rotation @ pin.exp3(np.asarray(angular_velocity, float) * dt)
        pull = min(1.0, dt / self.time_constant)
        self.rotation = predicted @ pin.exp3(pull * pin.log3(predicted.T @ measured))
        return self.rotation
