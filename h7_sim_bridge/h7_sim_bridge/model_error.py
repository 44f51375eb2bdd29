"""The simulated H7 made different from the generator's model: mass and centre-of-mass
errors, servo delay and softness, sensor noise and bias, friction, an uneven floor.

Every error is off by default (``ModelError()``): the simulator is then exactly the model and
runs repeat bit for bit. ``preset("realistic")`` switches them all on with the magnitudes
below; ``seed`` makes a run reproducible. Magnitudes (each justified by the sensor or the
robot it stands for):

- links' masses scaled by up to +/-10 % and centres of mass moved by up to 10 mm (the H7's
  model mass was 48.8 kg against about 55 kg measured on the robot);
- servo delay 10 ms (motor driver, bus and current loop) and position servos at half the
  nominal stiffness (harmonic-drive compliance);
- joint encoders: 2e-4 rad noise, up to 1e-3 rad bias (a 17-bit encoder after the gear and
  its calibration offset);
- IMU: roll/pitch 2e-3 rad noise and up to 5e-3 rad bias (a MEMS attitude sensor's 0.1-0.3
  deg), gyro 0.01 rad/s noise, accelerometer 0.05 m/s^2 noise;
- sole force/torque sensors: 2 N and 0.2 N m noise, up to 5 N and 0.5 N m bias (a small
  six-axis load cell at 1 kHz unfiltered);
- sole/ground friction 0.6 (rubber on a smooth floor);
- floor tiles of ``floor_tile`` [m] at random heights within +/-``floor_step`` [m], the start
  tile at 0.

Pure numpy and xml; the backend applies it (pybullet_backend.py).
"""

import dataclasses
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from .errors import InvalidConfig


@dataclass(frozen=True)
class ModelError:
    """Magnitudes of each error (0 = off), SI units; see the module docstring."""

    seed: int = 0
    mass_scale: float = 0.0
    com_offset: float = 0.0
    servo_delay: float = 0.0
    stiffness_scale: float = 1.0
    encoder_noise: float = 0.0
    encoder_bias: float = 0.0
    imu_noise: float = 0.0
    imu_bias: float = 0.0
    gyro_noise: float = 0.0
    accel_noise: float = 0.0
    force_noise: float = 0.0
    force_bias: float = 0.0
    torque_noise: float = 0.0
    torque_bias: float = 0.0
    friction: float = 0.0
    floor_step: float = 0.0
    floor_tile: float = 0.5
    floor_extent: float = 10.0

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name == "seed":
                if isinstance(v, bool) or not isinstance(v, int):
                    raise InvalidConfig(f"model_error seed must be an integer, got {v!r}")
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or v < 0.0:
                raise InvalidConfig(f"model_error {f.name} must be a finite number >= 0, "
                                    f"got {v!r}")
        if self.mass_scale >= 0.5:
            raise InvalidConfig(f"model_error mass_scale must be < 0.5, got {self.mass_scale}")
        if not 0.05 <= self.stiffness_scale <= 1.0:
            raise InvalidConfig(f"model_error stiffness_scale must be in [0.05, 1], got "
                                f"{self.stiffness_scale}")
        if self.floor_step > 0.05 or self.floor_tile < 0.1:
            raise InvalidConfig(f"model_error floor_step must be <= 0.05 m and floor_tile >= "
                                f"0.1 m, got {self.floor_step}, {self.floor_tile}")

    @property
    def any(self):
        return self != ModelError(seed=self.seed, floor_tile=self.floor_tile,
                                  floor_extent=self.floor_extent)


#: Named presets; ``none`` is the model itself.
PRESETS = {
    "none": {},
    "realistic": dict(mass_scale=0.10, com_offset=0.010, servo_delay=0.010, stiffness_scale=0.5,
                      encoder_noise=2e-4, encoder_bias=1e-3, imu_noise=2e-3, imu_bias=5e-3,
                      gyro_noise=0.01, accel_noise=0.05, force_noise=2.0, force_bias=5.0,
                      torque_noise=0.2, torque_bias=0.5, friction=0.6, floor_step=0.005),
}


def preset(name, seed=0):
    """The ModelError of a named preset (``PRESETS``)."""
    if name not in PRESETS:
        raise InvalidConfig(f"model_error preset must be one of {sorted(PRESETS)}, got {name!r}")
    return ModelError(seed=int(seed), **PRESETS[name])


def servo_latency(name):
    """[s] the servo delay of the named preset: what a robot's balancer is configured with
    (online_balancer BalancerGains.servo_latency)."""
    return float(preset(name).servo_delay)


def perturb_urdf(urdf_text, error, rng):
    """The URDF text with every link's mass scaled by U(1 - s, 1 + s) (its inertia with it) and
    its centre of mass moved by a random vector of length U(0, com_offset); and the
    {link: (mass scale, offset (3,))} applied."""
    root = ET.fromstring(urdf_text)
    applied = {}
    for link in root.iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass = inertial.find("mass")
        m = float(mass.get("value"))
        if m < 1e-3:  # massless frames stay massless
            continue
        scale = 1.0 + rng.uniform(-error.mass_scale, error.mass_scale)
        d = rng.normal(size=3)
        d *= rng.uniform(0.0, error.com_offset) / max(np.linalg.norm(d), 1e-12)
        mass.set("value", repr(m * scale))
        inertia = inertial.find("inertia")
        if inertia is not None:
            for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                if inertia.get(k) is not None:
                    inertia.set(k, repr(float(inertia.get(k)) * scale))
        origin = inertial.find("origin")
        if origin is None:
            origin = ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
        xyz = np.array([float(v) for v in origin.get("xyz", "0 0 0").split()]) + d
        origin.set("xyz", " ".join(repr(float(v)) for v in xyz))
        applied[link.get("name")] = (scale, d)
    return ET.tostring(root, encoding="unicode"), applied


def floor_tiles(error, rng):
    """(centres (T, 2) [m], heights (T,) [m]) of the floor tiles: a square grid of
    ``floor_tile`` covering +/-``floor_extent``, heights U(-floor_step, floor_step), the tile
    under the start pose at 0."""
    n = int(math.ceil(error.floor_extent / error.floor_tile))
    idx = np.arange(-n, n + 1)
    gx, gy = np.meshgrid(idx, idx, indexing="ij")
    centres = np.stack([gx.ravel(), gy.ravel()], axis=1) * error.floor_tile
    heights = rng.uniform(-error.floor_step, error.floor_step, size=centres.shape[0])
    heights[np.all(np.abs(centres) < 1e-9, axis=1)] = 0.0
    return centres, heights


class SensorNoise:
    """Noise and seeded biases of the sensors the balancer and the observation read."""

    def __init__(self, error, n_joints, rng):
        self.e = error
        self.rng = rng
        self.encoder_bias = rng.uniform(-error.encoder_bias, error.encoder_bias, n_joints)
        self.imu_bias = rng.uniform(-error.imu_bias, error.imu_bias, 2)
        self.force_bias = rng.uniform(-error.force_bias, error.force_bias, (2, 3))
        self.torque_bias = rng.uniform(-error.torque_bias, error.torque_bias, (2, 3))

    def joints(self, q):
        if self.e.encoder_noise == 0.0 and self.e.encoder_bias == 0.0:
            return q
        return q + self.encoder_bias + self.rng.normal(0.0, self.e.encoder_noise, q.shape)

    def tilt(self):
        """(roll, pitch) error [rad] of the IMU attitude this sample."""
        return self.imu_bias + self.rng.normal(0.0, self.e.imu_noise, 2)

    def imu_rates(self, angular_velocity, linear_acceleration):
        """Gyro [rad/s] and accelerometer [m/s^2] readings (3,) each with their noise."""
        if self.e.gyro_noise == 0.0 and self.e.accel_noise == 0.0:
            return angular_velocity, linear_acceleration
        return (angular_velocity + self.rng.normal(0.0, self.e.gyro_noise, 3),
                linear_acceleration + self.rng.normal(0.0, self.e.accel_noise, 3))

    def gyro(self, angular_velocity):
        """Gyro reading [rad/s] (3,) of a true angular velocity, with its noise."""
        if self.e.gyro_noise == 0.0:
            return angular_velocity
        return angular_velocity + self.rng.normal(0.0, self.e.gyro_noise, 3)

    def wrench(self, forces, torques):
        if self.e.force_noise == 0.0 and self.e.force_bias == 0.0 and \
                self.e.torque_noise == 0.0 and self.e.torque_bias == 0.0:
            return forces, torques
        return (forces + self.force_bias + self.rng.normal(0.0, self.e.force_noise, (2, 3)),
                torques + self.torque_bias + self.rng.normal(0.0, self.e.torque_noise, (2, 3)))
