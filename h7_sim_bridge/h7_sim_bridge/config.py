"""Configuration of the simulator, one frozen dataclass per topic, SI units.

The defaults are the values documented in ``config/h7_sim_bridge.yaml`` and README.md; the
node builds these from its parameters.
"""

import math
from dataclasses import dataclass, field, fields, replace

from online_balancer import BalancerGains
from walking_common.parameters import declarations

from .errors import InvalidConfig
from .fall import FallThresholds
from .model_error import ModelError, preset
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


@dataclass(frozen=True)
class BridgeSettings:
    """The bridge node's own parameters (config/h7_sim_bridge.yaml documents each).

    ``mode`` lockstep | realtime; ``gui``, ``timestep`` [s], ``solver_iterations`` as in
    SimConfig; rates [Hz] of /clock, the state topics, /diagnostics and the balancer's
    correction topic; ``real_time_factor`` (realtime mode); ``wait_timeout`` [s, wall] of one
    wait for a reference in lockstep; ``spin_every_ticks`` [ticks] between executor spins;
    ``max_reference_lead`` [s] of buffered references; ``command_topic``;
    ``external_wrench_duration`` [s] of a push; ``balancer_reference_max_gap`` [s];
    ``start_paused``: hold tick 0 until /sim/unpause (a launcher starts the clock once every
    node is up).
    """

    mode: str = "lockstep"
    gui: bool = False
    timestep: float = SimConfig.timestep
    solver_iterations: int = SimConfig.solver_iterations
    real_time_factor: float = 1.0
    clock_rate: float = 200.0
    state_rate: float = 200.0
    diagnostics_rate: float = 1.0
    wait_timeout: float = 0.001
    spin_every_ticks: int = 5
    max_reference_lead: float = 10.0
    command_topic: str = "/joint_commands"
    external_wrench_duration: float = SimConfig.push_duration
    balancer_rate: float = 100.0
    balancer_reference_max_gap: float = 0.05
    start_paused: bool = False

    def validate(self):
        if self.mode not in ("lockstep", "realtime"):
            raise InvalidConfig(f"mode must be lockstep or realtime, got {self.mode!r}")
        for name in ("clock_rate", "state_rate", "diagnostics_rate", "real_time_factor",
                     "wait_timeout", "balancer_rate"):
            _positive(name, getattr(self, name))
        if self.spin_every_ticks < 1:
            raise InvalidConfig(f"spin_every_ticks must be >= 1, got {self.spin_every_ticks}")
        if not self.command_topic.startswith("/"):
            raise InvalidConfig(f"command_topic must be an absolute name ('/...'), got "
                                f"{self.command_topic!r}")
        return self

    def every(self, rate, dt=None):
        """Ticks between two events at ``rate`` [Hz] (at least 1)."""
        return max(1, int(round(1.0 / (rate * (self.timestep if dt is None else dt)))))


@dataclass(frozen=True)
class ModelErrorChoice:
    """``model_error.preset``: none | realistic (model_error.PRESETS); the model_error.<field>
    parameters set away from their (off) defaults take precedence over it."""

    preset: str = "none"


def parameter_groups():
    """The node's parameters as dataclass groups (walking_common.parameters): the bridge's own
    unprefixed, then ``servo.*``, ``contact.*``, ``fall.*``, ``payload.*``,
    ``sole_feedback.*``, ``balancer.*`` (SimConfig's defaults: off) and ``model_error.*``."""
    return {
        "": BridgeSettings,
        "servo": ServoGains,
        "contact": ("contact", ContactParams, ("lateral_friction", "spinning_friction",
                                               "restitution", "min_normal_force")),
        "fall": ("fall", FallThresholds, ("max_root_drop", "max_tilt",
                                          "leg_self_collision_is_fall")),
        "payload": PayloadLimits,
        "sole_feedback": SoleFeedbackGains,
        "balancer": ("balancer", SimConfig().balancer),
        "model_error_preset": ("model_error", ModelErrorChoice),
        "model_error": ModelError,
    }


#: Groups whose parameters are fixed at start (the backend is built from them).
START_ONLY_GROUPS = ("contact", "payload", "sole_feedback", "balancer", "model_error_preset",
                     "model_error")
#: The bridge's own parameters fixed at start.
START_ONLY = ("mode", "gui", "timestep", "solver_iterations", "max_reference_lead",
              "command_topic", "start_paused")


#: Parameters of the START_ONLY_GROUPS that change at run time: the balancer's on/off.
RUN_TIME = ("balancer.enabled",)


def start_only_parameters(groups):
    """Names of the parameters of ``groups`` (parameter_groups()) fixed at start."""
    return (set(START_ONLY) | set(declarations({k: groups[k] for k in START_ONLY_GROUPS}))) \
        - set(RUN_TIME)


def model_error_of(groups):
    """The ModelError of built parameter groups: the preset's, with every field set away from
    its default taking precedence."""
    given = groups["model_error"]
    err = preset(groups["model_error_preset"].preset, given.seed)
    default = ModelError()
    return replace(err, **{f.name: getattr(given, f.name) for f in fields(ModelError)
                           if f.name != "seed" and getattr(given, f.name)
                           != getattr(default, f.name)})


def sim_config(groups):
    """The SimConfig of built parameter groups."""
    s = groups[""]
    return SimConfig(timestep=s.timestep, gui=s.gui, solver_iterations=s.solver_iterations,
                     servo=groups["servo"], contact=groups["contact"], fall=groups["fall"],
                     payload=groups["payload"], sole_feedback=groups["sole_feedback"],
                     balancer=groups["balancer"], model_error=model_error_of(groups),
                     push_duration=s.external_wrench_duration)
