"""Joystick teleop core: sensor_msgs/Joy axes and buttons -> the walking commands (no ROS).

The default mapping follows the paper (section 4.5) on a flight stick: the forward, sideward
and twisting axes give the torso translation and rotation; the thrust lever together with a
held button sets one torso posture angle (roll, pitch or yaw offset); other buttons select arm
presets; two buttons shorten / lengthen the step cycle. Outputs: /cmd_vel (vx, vy, yaw rate),
/walking/torso_posture (roll, pitch, yaw), /walking/arm_posture (preset name),
/walking/step_cycle [s].

Input contract: non-finite axis values count as 0 (warning), values beyond [-1, 1] are clamped,
an axis or button index the message does not have reads as 0 / released (warning), and when no
Joy message came for ``joy_timeout`` [s] the velocity is zero (dead-man; posture, arm preset and
step cycle keep their last values).
"""

import math
from dataclasses import dataclass

from .errors import InvalidParameter

ARM_PRESETS = ("arms_down", "arms_forward", "right_hand_raised", "carrying")


@dataclass(frozen=True)
class JoyMapping:
    """Which axis / button does what (indices into Joy.axes / Joy.buttons; -1 = unused).

    Axis values are in [-1, 1]; ``*_sign`` flips an axis whose positive direction is the
    opposite of ours (forward, left, counter-clockwise twist, lever up = positive).
    """

    axis_forward: int = 1
    axis_sideward: int = 0
    axis_twist: int = 2
    axis_thrust: int = 3
    forward_sign: float = 1.0
    sideward_sign: float = 1.0
    twist_sign: float = 1.0
    thrust_sign: float = 1.0
    button_enable: int = -1
    button_torso_roll: int = 2
    button_torso_pitch: int = 3
    button_torso_yaw: int = 4
    button_torso_reset: int = 5
    button_arms_down: int = 6
    button_arms_forward: int = 7
    button_right_hand_raised: int = 8
    button_carrying: int = 9
    button_step_cycle_shorter: int = 10
    button_step_cycle_longer: int = 11

    def __post_init__(self):
        for name, value in self.__dict__.items():
            if name.endswith("_sign"):
                if value not in (1.0, -1.0):
                    raise InvalidParameter(name, value, "must be 1.0 or -1.0")
            elif not (isinstance(value, int) and value >= -1):
                raise InvalidParameter(name, value, "must be an index >= 0 or -1 (unused)")


@dataclass(frozen=True)
class JoyLimits:
    """Full-deflection values and limits [m/s, rad/s, rad, s].

    ``max_forward_speed`` etc. are reached at full deflection (and never exceeded);
    ``deadzone`` [-] of every axis; ``max_torso_roll/pitch/yaw`` the posture at full lever;
    ``step_cycle`` the initial cycle, changed by ``step_cycle_increment`` per press within
    [``min_step_cycle``, ``max_step_cycle``]; ``joy_timeout`` the dead-man; ``publish_rate`` of
    /cmd_vel [Hz]; the other topics are sent on change and every ``refresh_period`` [s].
    """

    max_forward_speed: float = 0.25
    max_backward_speed: float = 0.10
    max_sideward_speed: float = 0.10
    max_yaw_rate: float = 0.30
    deadzone: float = 0.05
    max_torso_roll: float = 0.1
    max_torso_pitch: float = 0.3
    max_torso_yaw: float = 0.3
    step_cycle: float = 1.0
    step_cycle_increment: float = 0.1
    min_step_cycle: float = 0.7
    max_step_cycle: float = 2.0
    joy_timeout: float = 0.5
    publish_rate: float = 10.0
    refresh_period: float = 1.0

    def __post_init__(self):
        for name, value in self.__dict__.items():
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
                raise InvalidParameter(name, value, "must be a finite number >= 0")
        if not self.deadzone < 1.0:
            raise InvalidParameter("deadzone", self.deadzone, "must be < 1")
        if not 0.0 < self.min_step_cycle <= self.step_cycle <= self.max_step_cycle:
            raise InvalidParameter("step_cycle", self.step_cycle,
                                   "must lie in [min_step_cycle, max_step_cycle]")
        for name in ("joy_timeout", "publish_rate", "refresh_period"):
            if getattr(self, name) <= 0.0:
                raise InvalidParameter(name, getattr(self, name), "must be > 0")


def _axis(axes, index, sign, deadzone, warnings):
    """Axis ``index`` of ``axes`` times ``sign``, clamped to [-1, 1], dead zone rescaled."""
    if index < 0:
        return 0.0
    if index >= len(axes):
        warnings.append(f"joy axis {index} missing (message has {len(axes)} axes): read as 0")
        return 0.0
    value = float(axes[index])
    if not math.isfinite(value):
        warnings.append(f"joy axis {index} is {value!r}: read as 0")
        return 0.0
    value = min(max(sign * value, -1.0), 1.0)
    if abs(value) <= deadzone:
        return 0.0
    return math.copysign((abs(value) - deadzone) / (1.0 - deadzone), value)


def _button(buttons, index, warnings):
    if index < 0:
        return False
    if index >= len(buttons):
        warnings.append(f"joy button {index} missing (message has {len(buttons)} buttons): "
                        "read as released")
        return False
    return bool(buttons[index])


@dataclass(frozen=True)
class JoyOutput:
    """What one Joy message changed: the values to publish now (None = unchanged)."""

    twist: tuple
    torso_posture: tuple = None
    arm_posture: str = None
    step_cycle: float = None
    warnings: tuple = ()


class JoyTeleop:
    """Maps Joy messages to commands; keeps posture, preset, step cycle and button edges."""

    def __init__(self, mapping=None, limits=None):
        self.mapping = mapping or JoyMapping()
        self.limits = limits or JoyLimits()
        self.torso = (0.0, 0.0, 0.0)
        self.arm = ARM_PRESETS[0]
        self.step_cycle = self.limits.step_cycle
        self._twist = (0.0, 0.0, 0.0)
        self._last_time = None
        self._pressed = set()

    def expired(self, now):
        return self._last_time is None or now - self._last_time > self.limits.joy_timeout

    def twist(self, now):
        """(vx, vy [m/s], yaw rate [rad/s]) at ``now`` [s]; zero when the dead-man expired."""
        return (0.0, 0.0, 0.0) if self.expired(now) else self._twist

    def update(self, axes, buttons, now):
        """Apply one Joy message (sequences of floats / ints) received at ``now`` [s]."""
        m, lim = self.mapping, self.limits
        warnings = []
        fwd = _axis(axes, m.axis_forward, m.forward_sign, lim.deadzone, warnings)
        side = _axis(axes, m.axis_sideward, m.sideward_sign, lim.deadzone, warnings)
        twist = _axis(axes, m.axis_twist, m.twist_sign, lim.deadzone, warnings)
        thrust = _axis(axes, m.axis_thrust, m.thrust_sign, 0.0, warnings)
        held = {name for name in ("enable", "torso_roll", "torso_pitch", "torso_yaw",
                                  "torso_reset", "arms_down", "arms_forward",
                                  "right_hand_raised", "carrying", "step_cycle_shorter",
                                  "step_cycle_longer")
                if _button(buttons, getattr(m, f"button_{name}"), warnings)}
        pressed_now = held - self._pressed
        self._pressed = held
        self._last_time = now
        enabled = m.button_enable < 0 or "enable" in held
        vx = fwd * (lim.max_forward_speed if fwd >= 0 else lim.max_backward_speed)
        self._twist = ((vx + 0.0, side * lim.max_sideward_speed + 0.0,
                        twist * lim.max_yaw_rate + 0.0) if enabled else (0.0, 0.0, 0.0))
        torso = list(self.torso)
        for k, (name, limit) in enumerate((("torso_roll", lim.max_torso_roll),
                                           ("torso_pitch", lim.max_torso_pitch),
                                           ("torso_yaw", lim.max_torso_yaw))):
            if name in held:
                torso[k] = thrust * limit + 0.0
        if "torso_reset" in pressed_now:
            torso = [0.0, 0.0, 0.0]
        torso = tuple(torso)
        torso_out = torso if torso != self.torso else None
        self.torso = torso
        arm_out = None
        for preset in ARM_PRESETS:
            if preset in pressed_now and preset != self.arm:
                self.arm = arm_out = preset
        cycle = self.step_cycle
        if "step_cycle_shorter" in pressed_now:
            cycle -= lim.step_cycle_increment
        if "step_cycle_longer" in pressed_now:
            cycle += lim.step_cycle_increment
        cycle = round(min(max(cycle, lim.min_step_cycle), lim.max_step_cycle), 6)
        cycle_out = cycle if cycle != self.step_cycle else None
        self.step_cycle = cycle
        return JoyOutput(self._twist, torso_out, arm_out, cycle_out, tuple(warnings))
