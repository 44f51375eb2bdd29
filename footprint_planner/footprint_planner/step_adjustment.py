"""Step adjustment after a push: the next landing moved toward the capture point, within the
reachability limits of Figure 3 (issue 17, item 4).

A push leaves the robot's divergent component of motion (DCM, the capture point
xi = c + c' / omega of the linear inverted pendulum) off its reference by ``dcm_error``. The
Online Balancer answers with the ZMP, but only inside the support sole: with the ZMP held at
the sole's edge, ``reach`` from the planned ZMP, the error evolves as
xi_e(t) = reach + (xi_e(0) - reach) exp(omega t) (xi' = omega (xi - p)). An error within
the reach is the ankle's (it comes back); the excess grows until the landing,
``time_to_landing`` [s] later, to (xi_e(0) - reach) exp(omega time_to_landing). A landing
moved by that much puts the next support under the robot's real capture point (Englsberger
et al., IROS 2011; hrpsys AutoBalancer's footstep modification moves the landing by the
capture point error with a gain). The reach is per axis of the support sole (half its length
and width, less ``edge_margin``). The move is then limited like every other landing
(``limits.clamp_landing``: reach, width, leg collision, hip height), so a push towards the
support side, which would cross the feet, is left to the step after.

Frames: poses are (x [m], y [m], yaw [rad]) in odom; ``dcm_error`` (2,) [m] is in odom.
"""

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidParameter
from .footprint import side_sign
from .geometry import compose, relative
from .limits import clamp_landing

GRAVITY = 9.81
#: Peak second derivative of smoothstep5 over [0, 1] (10 sqrt(3) / 3 at s = 1/2 -+ sqrt(3)/6).
SMOOTHSTEP5_PEAK_ACCEL = 10.0 * math.sqrt(3.0) / 3.0


@dataclass(frozen=True)
class StepAdjustmentSettings:
    """min_shift [m]: a smaller move of the landing is not made (the balancer's);
    gain: share of the predicted excess the landing moves by; com_height [m]: the pendulum's
    height (omega = sqrt(g / com_height)); edge_margin [m]: the ZMP's reach stops this far
    inside the sole; max_shift [m]: the largest move before the reachability limits;
    min_time_to_landing [s]: a landing nearer than this is not moved (the swing foot is
    already coming down); max_swing_accel [m/s^2]: the move is at most what the swing foot
    can add in the time left at this peak horizontal acceleration (smoothstep5's peak is
    SMOOTHSTEP5_PEAK_ACCEL shift / T^2): a faster move of the swing leg pushes the torso
    more than the ZMP can take back from a connection state that is fixed."""

    min_shift: float = 0.01
    gain: float = 0.5
    com_height: float = 0.75
    edge_margin: float = 0.025
    max_shift: float = 0.25
    min_time_to_landing: float = 0.08
    max_swing_accel: float = 4.0

    def __post_init__(self):
        for name in ("min_shift", "gain", "com_height", "edge_margin", "max_shift",
                     "min_time_to_landing", "max_swing_accel"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise InvalidParameter(name, v, "must be a finite number >= 0")
        if self.com_height <= 0.0:
            raise InvalidParameter("com_height", self.com_height, "must be > 0")

    @property
    def omega(self):
        """The pendulum's natural frequency [1/s]."""
        return math.sqrt(GRAVITY / self.com_height)


def ankle_reach(geometry, settings):
    """How far (2,) [m] the ZMP can go from the sole centre along the sole's x and y."""
    return np.maximum(np.array([geometry.sole_length, geometry.sole_width]) / 2.0
                      - settings.edge_margin, 0.0)


def capture_shift(dcm_error, time_to_landing, support_yaw, settings, geometry):
    """Shift (2,) [m, odom] of the landing for ``dcm_error`` (2,) [m, odom] measured
    ``time_to_landing`` [s] before it, with the support sole at ``support_yaw`` [rad] (module
    docstring); at most ``max_shift`` long; zero when the landing is too near, the error is
    within the ankle's reach or not finite."""
    e = np.asarray(dcm_error, float)
    if not np.all(np.isfinite(e)) or time_to_landing < settings.min_time_to_landing:
        return np.zeros(2)
    c, s = math.cos(support_yaw), math.sin(support_yaw)
    rot = np.array([[c, -s], [s, c]])
    local = rot.T @ e
    excess = np.sign(local) * np.maximum(np.abs(local) - ankle_reach(geometry, settings), 0.0)
    shift = rot @ (settings.gain * excess * math.exp(settings.omega * time_to_landing))
    n = float(np.hypot(*shift))
    longest = min(settings.max_shift,
                  settings.max_swing_accel * time_to_landing ** 2 / SMOOTHSTEP5_PEAK_ACCEL)
    if n > longest:
        shift = shift * (longest / n)
    return shift


def adjusted_landing(support, planned, side, dcm_error, time_to_landing, settings, limits,
                     geometry):
    """The landing (3,) [m, m, rad, odom] of foot ``side`` ('l'/'r') moved from ``planned``
    (3,) towards the capture point and limited for reachability from the ``support`` sole
    (3,); and the shift (2,) [m] actually made (after the limits; zero below ``min_shift``)."""
    planned = np.asarray(planned, float)
    support = np.asarray(support, float)
    shift = capture_shift(dcm_error, time_to_landing, support[2], settings, geometry)
    if np.hypot(*shift) < settings.min_shift:
        return planned.copy(), np.zeros(2)
    target = planned.copy()
    target[:2] += shift
    rel = clamp_landing(relative(support, target)[None], side_sign(side), limits, geometry)[0]
    landing = compose(support, rel)
    return landing, landing[:2] - planned[:2]
