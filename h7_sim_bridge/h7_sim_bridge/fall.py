"""Fall detection: the project's definition of "the robot fell", as plain thresholds.

The robot has fallen when any of these holds:

- the root (``base_link``) is more than ``max_root_drop`` [m] below its standing height
  (its height right after reset, soles on the ground);
- the root is tilted more than ``max_tilt`` [rad] from the attitude its reference gives it
  (angle between the root's z axis and the referenced one, h7_description.attitude: a torso
  posture command tilts the root on purpose), or from upright when no reference is given;
- a link other than the allowed ground links (the foot and toe links) touches the ground;
- optionally (``leg_self_collision_is_fall``), the two legs touch each other.
"""

import math
from dataclasses import dataclass, field

import h7_description as hd

from .errors import InvalidConfig

#: Links allowed to touch the ground while standing or walking.
GROUND_LINKS = tuple(hd.FOOT_LINKS[s] for s in "lr") + tuple(hd.TOE_LINKS[s] for s in "lr")


@dataclass(frozen=True)
class FallThresholds:
    """Fall criteria. ``max_root_drop`` [m], ``max_tilt`` [rad]."""

    max_root_drop: float = 0.15
    max_tilt: float = math.radians(20.0)
    allowed_ground_links: tuple = GROUND_LINKS
    leg_self_collision_is_fall: bool = False

    def __post_init__(self):
        if not (math.isfinite(self.max_root_drop) and self.max_root_drop > 0.0):
            raise InvalidConfig(f"max_root_drop must be > 0 m, got {self.max_root_drop!r}")
        if not (math.isfinite(self.max_tilt) and 0.0 < self.max_tilt < math.pi):
            raise InvalidConfig(f"max_tilt must be in (0, pi) rad, got {self.max_tilt!r}")


@dataclass(frozen=True)
class FallStatus:
    """Result of the fall check: ``fallen`` and why (``reasons``, empty when standing).

    ``root_drop`` [m] (positive = below standing height), ``tilt`` [rad] from upright,
    ``tilt_error`` [rad] from the referenced attitude (= ``tilt`` without a reference).
    """

    fallen: bool
    root_drop: float
    tilt: float
    reasons: tuple = field(default_factory=tuple)
    tilt_error: float = None


def check_fall(root_height, standing_height, base_orientation, ground_links=(),
               leg_self_collisions=(), thresholds=FallThresholds(), reference_attitude=None):
    """Evaluate the fall criteria.

    ``root_height`` and ``standing_height`` [m] in ``odom``; ``base_orientation`` (x, y, z, w);
    ``ground_links``: names of the robot links touching the ground; ``leg_self_collisions``:
    pairs of leg links of different legs in contact; ``reference_attitude``: (3, 3) the base
    attitude the joint references give (h7_description.referenced_base_attitude), or None
    (upright).
    """
    drop = float(standing_height - root_height)
    tilt = float(hd.tilt_of(base_orientation))
    error = tilt if reference_attitude is None else \
        hd.tilt_from(hd.quaternion_matrix(base_orientation), reference_attitude)
    reasons = []
    if drop > thresholds.max_root_drop:
        reasons.append(f"root {drop:.3f} m below standing height")
    if error > thresholds.max_tilt:
        reasons.append(f"tilt {math.degrees(error):.1f} deg" + (
            "" if reference_attitude is None else
            f" from its reference ({math.degrees(tilt):.1f} deg from upright)"))
    bad = sorted(set(ground_links) - set(thresholds.allowed_ground_links))
    if bad:
        reasons.append("ground contact of " + ", ".join(bad))
    if thresholds.leg_self_collision_is_fall and leg_self_collisions:
        reasons.append("legs collide: " + ", ".join(f"{a}/{b}" for a, b in leg_self_collisions))
    return FallStatus(fallen=bool(reasons), root_drop=drop, tilt=tilt, reasons=tuple(reasons),
                      tilt_error=error)
