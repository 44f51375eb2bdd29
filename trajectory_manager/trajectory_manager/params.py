"""Parameter groups of the trajectory manager, one frozen dataclass per topic, SI defaults.

The node declares every field as a ROS parameter with these defaults (``parameter_groups``,
``config/trajectory_manager.yaml`` documents them); ``validate()`` raises
:class:`~trajectory_manager.errors.InvalidParameter` with the offending value.
"""

import math
from dataclasses import dataclass, field, fields

from .errors import InvalidParameter


def _require_positive(obj, *names):
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
            raise InvalidParameter(name, value, "a finite number > 0")


def _require_non_negative(obj, *names):
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
            raise InvalidParameter(name, value, "a finite number >= 0")


@dataclass(frozen=True)
class ScheduleParams:
    """When generation requests are issued (paper section 4.3: 250 ms before the start).

    generation_budget [s]: t2 - t1, the time the generator gets to answer a request.
    standing_request_period [s]: request period while standing still (t2 = now + budget).
    tick [s]: servo period; standing t2 are rounded up to a whole tick so splices fall on ticks.
    regeneration_period [s]: while walking, also request a trajectory connecting inside the
        executing step this often (0, the default: once per step, at its t2, as in the paper;
        issue 17 asks for 0.2 s, which is not the default yet: README "Regeneration inside a
        step").
    regeneration_budget [s]: how far ahead a request inside a step connects (its t2 - t1),
        at most generation_budget. Shorter than the paper's 250 ms so that re-plans can go on
        later into the step (schedule.py); a late answer changes nothing (the executing
        trajectory runs on).
    regenerate_on_command: a changed operator command (/cmd_vel or /walking/step_cycle) makes
        the next request due at once instead of at the next period: inside the executing step
        (whatever ``regeneration_period``) and while standing (true, the default: with once per
        step, a command change then reaches the footprints in a plan's round trip).
    command_change_min [m/s, rad/s, s]: a command is changed when one of its components (vx,
        vy, yaw rate, step cycle) moved at least this far from the one that last triggered a
        request (a teleop re-sending the same stick position is not a change).
    command_request_interval [s]: the shortest time between two requests inside a step when
        the command keeps changing (a moving stick would otherwise re-plan on every answer).
    """

    generation_budget: float = 0.25
    standing_request_period: float = 0.25
    tick: float = 0.001
    regeneration_period: float = 0.0
    regeneration_budget: float = 0.15
    regenerate_on_command: bool = True
    command_change_min: float = 0.01
    command_request_interval: float = 0.05

    def validate(self):
        _require_positive(self, "generation_budget", "standing_request_period", "tick",
                          "regeneration_budget")
        _require_non_negative(self, "regeneration_period", "command_change_min",
                              "command_request_interval")
        if not isinstance(self.regenerate_on_command, bool):
            raise InvalidParameter("regenerate_on_command", self.regenerate_on_command,
                                   "true or false")
        if self.regeneration_budget > self.generation_budget:
            raise InvalidParameter("regeneration_budget", self.regeneration_budget,
                                   f"at most generation_budget ({self.generation_budget})")
        return self


@dataclass(frozen=True)
class AcceptanceParams:
    """Rules for accepting a generated trajectory (docs/interfaces.md, behaviour contract).

    time_tolerance [s]: how far a start time may be from the requested t2 and still match.
    max_position_jump [rad]: largest |old(t2) - new(t2)| over all joints allowed at a splice.
    max_velocity_jump [rad/s]: the same for joint velocities.
    position_limit_margin [rad]: positions may exceed the h7_description joint range by this
        much before the trajectory is called malformed (the generator validates with margins).
    velocity_limit_factor [-]: |velocity| may reach this multiple of the velocity limit.
    """

    time_tolerance: float = 1e-6
    max_position_jump: float = 1e-3
    max_velocity_jump: float = 0.05
    position_limit_margin: float = 0.02
    velocity_limit_factor: float = 1.5

    def validate(self):
        _require_positive(self, "time_tolerance", "max_position_jump", "max_velocity_jump",
                          "velocity_limit_factor")
        _require_non_negative(self, "position_limit_margin")
        return self


@dataclass(frozen=True)
class WatchdogParams:
    """Joint-state feedback watchdog.

    feedback_timeout [s, sim time]: largest feedback age in simulated time.
    feedback_timeout_wall [s, wall time]: largest feedback age in wall time; catches a stopped
        simulator in lockstep mode, where the simulated clock stops together with the feedback.
    require_feedback: if true, no generation is requested before the first /joint_states.
    """

    feedback_timeout: float = 0.1
    feedback_timeout_wall: float = 4.0
    require_feedback: bool = True

    def validate(self):
        _require_positive(self, "feedback_timeout", "feedback_timeout_wall")
        return self


@dataclass(frozen=True)
class StreamParams:
    """How the 1 kHz servo references are sent to the simulator.

    tick [s]: servo period (one /joint_commands point per tick).
    lookahead [s]: references are sent this far ahead of simulated time; a stall of the
        manager shorter than this cannot starve the simulator.
    chunk_duration [s]: length of one /joint_commands message.
    wait_for_generation: with a lockstep simulator, stream no reference at or after an open
        request's t2 until it is answered (or ``generation_wait_timeout`` [s, wall time] has
        passed since it was issued), so that simulated time waits for the generator: the
        generation budget then holds in simulated time whatever the machine's load, and runs
        are deterministic. Must be false with a real-time simulator (which would freeze the
        last reference).
    balancer_reference_period [s]: spacing of the desired-ZMP samples sent with every chunk on
        /balancer/reference (the robot's balancer interpolates between them; 5 ms is the
        generator's grid).
    command_topic: where the chunks go: ``/joint_commands`` (the sim bridge's default), or a
        ros2_control ``joint_trajectory_controller``'s ``<controller>/joint_trajectory``. The
        message shape is the same: ``header.stamp`` = start time, ``time_from_start`` per
        point, positions and velocities of the 36 joints; a message replaces the receiver's
        trajectory from its start on.
    point_spacing [s]: time between the points of a chunk, a whole number of ticks (1 ms:
        every tick; a joint_trajectory_controller interpolates coarser points, e.g. 10 ms,
        with cubic splines from the positions and velocities). A chunk's last tick is always
        a point, so consecutive chunks leave no tick uncovered.
    """

    tick: float = 0.001
    lookahead: float = 0.05
    chunk_duration: float = 0.02
    wait_for_generation: bool = True
    generation_wait_timeout: float = 2.0
    balancer_reference_period: float = 0.005
    command_topic: str = "/joint_commands"
    point_spacing: float = 0.001

    def validate(self):
        _require_positive(self, "tick", "lookahead", "chunk_duration",
                          "generation_wait_timeout", "balancer_reference_period",
                          "point_spacing")
        if not (isinstance(self.command_topic, str) and self.command_topic.startswith("/")
                and " " not in self.command_topic):
            raise InvalidParameter("command_topic", self.command_topic,
                                   "an absolute topic name ('/...')")
        ratio = self.point_spacing / self.tick
        if abs(ratio - round(ratio)) > 1e-6 or self.point_spacing > self.chunk_duration:
            raise InvalidParameter("point_spacing", self.point_spacing,
                                   f"a whole number of ticks ({self.tick} s), at most "
                                   f"chunk_duration ({self.chunk_duration} s)")
        if self.chunk_duration < self.tick:
            raise InvalidParameter("chunk_duration", self.chunk_duration,
                                   f">= tick ({self.tick} s)")
        if self.lookahead < self.chunk_duration:
            raise InvalidParameter("lookahead", self.lookahead,
                                   f">= chunk_duration ({self.chunk_duration} s)")
        return self

    @property
    def ticks_per_chunk(self):
        """Number of servo ticks in one chunk."""
        return max(1, int(round(self.chunk_duration / self.tick)))

    def point_ticks(self, n_ticks):
        """Indices (ints) of the ticks of an ``n_ticks`` chunk sent as points: every
        ``point_spacing`` from the first, and the last."""
        step = max(1, int(round(self.point_spacing / self.tick)))
        out = list(range(0, int(n_ticks), step))
        if out[-1] != n_ticks - 1:
            out.append(int(n_ticks) - 1)
        return out


@dataclass(frozen=True)
class FallParams:
    """Fall reaction (fall_reaction.py).

    fall_tilt [rad]: IMU tilt from the base attitude the references give (base z axis against
        the referenced one, h7_description.attitude) that counts as a fall, 20 deg like the
        simulator's own fall criterion.
    fall_reaction: false only reports nothing and keeps walking (monitoring elsewhere).
    """

    fall_tilt: float = 0.3490658504
    fall_reaction: bool = True

    def validate(self):
        _require_positive(self, "fall_tilt")
        if self.fall_tilt >= 3.1415926536:
            raise InvalidParameter("fall_tilt", self.fall_tilt, "below pi rad")
        return self


@dataclass(frozen=True)
class ManagerParams:
    """All parameter groups of the core manager."""

    schedule: ScheduleParams = field(default_factory=ScheduleParams)
    acceptance: AcceptanceParams = field(default_factory=AcceptanceParams)
    watchdog: WatchdogParams = field(default_factory=WatchdogParams)
    stream: StreamParams = field(default_factory=StreamParams)
    fall: FallParams = field(default_factory=FallParams)

    def validate(self):
        for f in fields(self):
            getattr(self, f.name).validate()
        return self


@dataclass(frozen=True)
class PublishParams:
    """What the node publishes how often, and its input limits (ROS-free, used by node.py).

    executed_period [s, sim time]: /walking/executed period (<= 100 Hz).
    zmp_period [s, sim time]: /zmp/desired period.
    phase_period [s, wall time]: /walking/phase republish period (also sent on every change).
    stats_period [s, wall time]: tick statistics on /diagnostics.
    wall_timer_period [s, wall time]: backup timer driving the update when /clock is silent.
    pairing_grace [s, sim time]: how long after its start time half an answer (trajectory
        without info or info without trajectory) waits for the other half.
    max_trajectory_points [-]: larger JointTrajectory messages are malformed.
    log_throttle_period [s, wall time]: bad-input warnings at most this often.
    stall_resend_period [s, wall time]: while simulated time stands still this long, the
        buffered references are sent again from now (a simulator that joined late or lost a
        chunk would otherwise wait forever in lockstep mode).
    """

    executed_period: float = 0.01
    zmp_period: float = 0.01
    phase_period: float = 1.0
    stats_period: float = 1.0
    wall_timer_period: float = 0.005
    pairing_grace: float = 0.5
    max_trajectory_points: int = 4000
    log_throttle_period: float = 1.0
    stall_resend_period: float = 0.2

    def validate(self):
        _require_positive(self, "executed_period", "zmp_period", "phase_period", "stats_period",
                          "wall_timer_period", "pairing_grace", "max_trajectory_points",
                          "log_throttle_period", "stall_resend_period")
        return self


_GROUPS = (("schedule", ScheduleParams), ("acceptance", AcceptanceParams),
           ("watchdog", WatchdogParams), ("stream", StreamParams), ("fall", FallParams))


def parameter_groups():
    """The node's parameters as dataclass groups (``walking_common.parameters``): the manager's
    and the node's own unprefixed (``tick`` is shared by the schedule and the stream), the leg
    odometry's as ``odometry.*``."""
    from .leg_odometry import OdometryParams

    groups = {name: ("", cls) for name, cls in _GROUPS}
    groups["publish"] = ("", PublishParams)
    groups["odometry"] = OdometryParams
    return groups


def node_params(groups):
    """(ManagerParams, PublishParams, OdometryParams) of the built ``parameter_groups()``;
    raises InvalidParameter."""
    manager = ManagerParams(**{name: groups[name] for name, _ in _GROUPS}).validate()
    return manager, groups["publish"], groups["odometry"]
