"""The balancer's gains and bounds, one frozen dataclass, SI units.

Defaults are the values of ``config/online_balancer.yaml`` (a test compares the two); the host
(the simulated robot's servo loop here, a robot's RT controller elsewhere) builds this from
its parameters. ``enabled = False`` is pure playback: the references pass unchanged.
"""

import math
from dataclasses import dataclass, fields

import numpy as np

from .errors import InvalidGains


@dataclass(frozen=True)
class BalancerGains:
    """Gains of the five loops (balancer.py names them) and the bounds of their outputs.

    DCM feedback (Englsberger/Caron): the commanded ZMP is the reference ZMP moved by
    ``dcm_gain`` times the measured DCM error [m/m]; ``dcm_filter_hz`` [Hz] low-passes the CoM
    velocity error; ``com_height`` [m] sets the LIPM's omega = sqrt(g / com_height);
    ``dcm_deadband`` [m] of DCM error per axis is ignored (estimation noise, and a simulator or
    robot close to its model walks best on its plan).
    ``attitude_filter_time`` [s]: time constant of the attitude estimate's pull from the
    gyro-integrated attitude towards the IMU's (attitude_filter.py); 0 uses the IMU's attitude
    unfiltered.
    ``zmp_margin`` [m]: commanded CoPs stay this far inside each sole's rectangle.

    Foot damping (ankle torque control, Kajita 2010 section III-C): ankle rotation rate
    ``damping_gain`` [rad/(N m s)] per N m of torque error about the sole's x and y axes,
    leaking back to the reference with ``damping_leak_time`` [s], at most ``damping_limit``
    [rad]; a foot out of contact leaks with ``swing_leak_time`` [s]. A CoP error within
    ``cop_deadband`` [m] is ignored: integrated, the few millimetres by which a position-
    controlled foot's CoP differs from plan turn the stance foot enough to land the swing foot
    late. The loop is an integrator through a stiff contact, so its latency bounds its gain:
    ``servo_latency`` [s] is the robot's delay from a servo reference to the motor (its bus and
    driver; 0 for the simulated servo), and the gain applied is ``damping_gain`` / (1 +
    ``servo_latency`` / ``damping_latency``), which keeps gain x latency, so the phase margin,
    of the loop tuned at ``damping_latency`` [s] (the simulated position servo's own lag).
    During a push the scaling is lifted (``damping_gain_at``): from a DCM error of
    ``push_dcm_error`` [m] on either axis it goes linearly to none over ``push_ramp`` [m] more,
    so the ankles answer a push with the whole gain while a robot near its plan keeps the
    scaled one (its ankles would ring at the whole gain: about 20 Hz with a 10 ms delay).

    Foot force difference control (Kajita 2010 III-D): the legs' length difference changes at
    ``force_gain`` [m/(N s)] per N of (left - right) force error, leaks with
    ``force_leak_time`` [s], at most ``force_limit`` [m]. Landing control: a foot whose
    referenced sole has been within ``landing_clearance`` [m] of the other's height for
    ``landing_wait`` [s] but not more than ``landing_window`` [s] (the reference has just put
    it down), whose share of the commanded ZMP is more than ``contact_force``, but that
    carries less, is late, and its leg lengthens at ``landing_speed`` [m/s] (within
    ``force_limit``). The window covers the double support after a landing (0.14-0.4 s for
    0.7-2.0 s steps). Early touchdown: a foot the reference has in the air (above
    ``landing_clearance``) and coming down, but that carries more than ``contact_force``, is
    raised by ``touchdown_gain`` [m/m] of the reference's further descent (1: the sole stops
    where it touched; 0: off), at most to its measured height above the other sole and within
    ``force_limit``; the raise leaks with ``force_leak_time`` once the foot is down in the
    reference, ``swing_leak_time`` in the air.

    Torso attitude control (Kajita 2010 III-E): the base turns relative to the legs at
    ``posture_gain`` [1/s] times the roll/pitch error beyond ``posture_deadband`` [rad], leaks
    with ``posture_leak_time`` [s], at most ``posture_limit`` [rad].

    On/off at run time (``OnlineBalancer.switch``): the corrections' weight ramps linearly
    between 0 and 1 over ``switch_time`` [s] (0: at once), so switching a walking robot's
    balancer neither jumps its joints nor drops what the integrators hold; ``enabled`` is the
    state at start.

    ``contact_force`` [N]: a sole carrying less is out of contact.
    ``ik_damping`` [m]: damping of the leg Jacobian inverse (keeps a stretched knee bounded).
    """

    enabled: bool = True
    dcm_gain: float = 2.0
    dcm_filter_hz: float = 20.0
    com_height: float = 0.75
    dcm_deadband: float = 0.005
    attitude_filter_time: float = 0.2
    zmp_margin: float = 0.015
    damping_gain: float = 0.02
    cop_deadband: float = 0.005
    damping_leak_time: float = 0.3
    damping_limit: float = 0.2
    servo_latency: float = 0.0
    damping_latency: float = 0.0025
    push_dcm_error: float = 0.02
    push_ramp: float = 0.01
    swing_leak_time: float = 0.1
    force_gain: float = 2.0e-5
    force_leak_time: float = 1.0
    force_limit: float = 0.03
    landing_clearance: float = 2.0e-4
    landing_wait: float = 0.02
    landing_speed: float = 0.3
    touchdown_gain: float = 0.0
    landing_window: float = 0.5
    posture_gain: float = 4.0
    posture_deadband: float = 0.002
    posture_leak_time: float = 1.0
    posture_limit: float = 0.15
    switch_time: float = 0.5
    contact_force: float = 25.0
    ik_damping: float = 1.0e-3

    @property
    def damping_gain_applied(self):
        """The foot damping gain [rad/(N m s)] after the latency scaling, no push (see the
        class)."""
        return self.damping_gain_at((0.0, 0.0))

    def damping_gain_at(self, dcm_error):
        """The foot damping gain [rad/(N m s)] at a DCM error (2,) [m]: damping_gain_applied
        up to push_dcm_error on both axes, rising linearly to damping_gain over push_ramp more
        (a push; see the class)."""
        excess = float(np.max(np.abs(np.asarray(dcm_error, float)))) - self.push_dcm_error
        lifted = min(max(excess / self.push_ramp, 0.0), 1.0)
        return self.damping_gain / (1.0 + (1.0 - lifted) * self.servo_latency
                                    / self.damping_latency)

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "enabled":
                if not isinstance(v, bool):
                    raise InvalidGains(f"balancer enabled must be true or false, got {v!r}")
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or v < 0.0:
                raise InvalidGains(f"balancer {f.name} must be a finite number >= 0, got {v!r}")
        for n in ("dcm_filter_hz", "com_height", "damping_leak_time", "damping_latency",
                  "push_ramp", "swing_leak_time",
                  "force_leak_time", "posture_leak_time"):
            if getattr(self, n) <= 0.0:
                raise InvalidGains(f"balancer {n} must be > 0, got {getattr(self, n)!r}")
