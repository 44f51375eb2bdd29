"""Configuration of the simulator, one frozen dataclass per topic, SI units.

The defaults are the values documented in ``config/h7_sim_bridge.yaml`` and README.md; the
node builds these from its parameters.
"""

import math
from dataclasses import dataclass, field

from .errors import InvalidConfig
from online_balancer import BalancerGains

from .fall import FallThresholds
from .model_error import ModelError
from .sole_feedback import SoleFeedbackGains


def _positive(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
        raise InvalidConfig(f"{name} must be a finite number > 0, got {value!r}")


@dataclass(frozen=True)
class ServoGains:
    """Joint position servos (PyBullet POSITION_CONTROL, solved implicitly by the constraint
    solver, so stiff gains stay stable at 1 kHz even on the 0.12 kg finger links).

    PyBullet's motor drives the joint velocity towards
    ``position_gain * (q_ref - q) / dt + velocity_gain * (dq_ref - dq)`` [rad/s] using at most
    the joint's effort limit times ``effort_scale`` [N m] (efforts from h7_description).
    0.1 / 1.0 were measured best (README: leg tracking error < 0.1 deg); higher position gains
    make the arm joints ring against their torque limits.
    """

    position_gain: float = 0.1
    velocity_gain: float = 1.0
    effort_scale: float = 1.0

    def __post_init__(self):
        for n in ("position_gain", "velocity_gain", "effort_scale"):
            _positive(n, getattr(self, n))
        if self.position_gain > 1.0:
            raise InvalidConfig(f"position_gain above 1 overshoots every tick: "
                                f"{self.position_gain}")


@dataclass(frozen=True)
class ContactParams:
    """Ground and sole contact.

    ``lateral_friction``: Coulomb friction coefficient of the soles (foot and toe links) and of
    the ground; PyBullet multiplies the two bodies' coefficients, so both get
    ``sqrt(lateral_friction)`` and the pair has exactly ``lateral_friction`` (1.0: rubber sole on
    a floor). ``spinning_friction`` [m] and ``restitution`` likewise per pair.
    ``min_normal_force`` [N]: below this a foot counts as not in contact and the ZMP as invalid.
    ``ground_height`` [m]: z of the ground plane in odom.
    """

    lateral_friction: float = 1.0
    spinning_friction: float = 0.0
    restitution: float = 0.0
    min_normal_force: float = 10.0
    ground_height: float = 0.0

    def __post_init__(self):
        _positive("lateral_friction", self.lateral_friction)
        for n in ("spinning_friction", "restitution", "min_normal_force"):
            v = getattr(self, n)
            if not (math.isfinite(v) and v >= 0.0):
                raise InvalidConfig(f"{n} must be >= 0, got {v!r}")
        if not math.isfinite(self.ground_height):
            raise InvalidConfig(f"ground_height must be finite, got {self.ground_height!r}")


@dataclass(frozen=True)
class PayloadLimits:
    """Accepted payloads: mass up to ``max_mass`` [kg], attach point within ``max_offset`` [m]
    of the link origin."""

    max_mass: float = 20.0
    max_offset: float = 1.0

    def __post_init__(self):
        _positive("max_mass", self.max_mass)
        _positive("max_offset", self.max_offset)


@dataclass(frozen=True)
class SimConfig:
    """Everything the PyBullet backend needs.

    ``timestep`` [s] (1 kHz), ``gravity`` [m/s^2] (downwards), ``gui`` opens the PyBullet
    window, ``self_collision`` makes the links collide with each other (links at most
    ``collision_tree_distance`` joints apart in the kinematic tree, which overlap by
    construction, are exempt), ``solver_iterations`` of PyBullet's contact solver,
    ``sole_feedback`` the gains of the robot-side sole feedback (sole_feedback.py; not run
    while the balancer is enabled, which includes its job), ``balancer`` the gains of the
    Online Balancer that the simulated robot runs in its servo loop (online_balancer),
    ``model_error`` how the simulated robot differs from the model (model_error.py; all off
    by default), ``push_duration`` [s] of a push given as a wrench.
    """

    timestep: float = 1e-3
    gravity: float = 9.81
    gui: bool = False
    self_collision: bool = True
    collision_tree_distance: int = 2
    solver_iterations: int = 50
    servo: ServoGains = field(default_factory=ServoGains)
    contact: ContactParams = field(default_factory=ContactParams)
    fall: FallThresholds = field(default_factory=FallThresholds)
    payload: PayloadLimits = field(default_factory=PayloadLimits)
    sole_feedback: SoleFeedbackGains = field(default_factory=SoleFeedbackGains)
    # Off by default on the simulated robot: with it on, the 30-minute soak's 2.14 kg load
    # window (test_rel_soak_and_cleanup) tilts past 20 deg, which the sole feedback survives.
    balancer: BalancerGains = field(default_factory=lambda: BalancerGains(enabled=False))
    model_error: ModelError = field(default_factory=ModelError)
    push_duration: float = 0.1

    def __post_init__(self):
        _positive("timestep", self.timestep)
        if self.timestep > 0.01:
            raise InvalidConfig(f"timestep above 10 ms is too coarse for the servos: "
                                f"{self.timestep}")
        _positive("gravity", self.gravity)
        _positive("push_duration", self.push_duration)
        if int(self.solver_iterations) < 1:
            raise InvalidConfig(f"solver_iterations must be >= 1, got {self.solver_iterations}")
