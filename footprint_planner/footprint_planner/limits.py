"""Limitation of the landing position (paper section 4.2, items 1-4, Figures 3 and 4).

Every function works on landings expressed relative to the support foot: ``rel`` is an (N, 3)
array (x, y [m], yaw [rad]) in the support sole's frame, and ``sign`` (N,) is +1 when the
swing foot is the left one (it lands on the +y side) and -1 for the right one. Working in the
support frame makes every limit independent of where the robot is in ``odom``.

The limits, in the order the planner applies them:

* yaw: the landing's yaw relative to the support foot lies in
  [-max_yaw_inward, +max_yaw_outward] (toe-out positive for either foot);
* 1. reach (Figure 3a): the landing lies in a circle of ``reach_radius`` around the neutral
  landing (side by side at the H7 hip spacing), cut by the sideward width
  [``min_lateral_distance``, neutral + ``max_width_extra``]: the narrowest is the neutral one;
* 3. leg collision: the sideward distance from the support foot is at least
  ``min_lateral_distance(yaw)`` = max(neutral, W/2 + (L/2)|sin yaw| + (W/2)|cos yaw| + gap),
  so the two sole rectangles (L x W) are separated along the support foot's y axis by at
  least ``min_sole_gap``, whatever the relative yaw: turning feet never cross or overlap;
* 4. hip height (Figure 4): with the root midway between the ankles at mid double support
  (yaw = mean of the feet yaws), each hip's horizontal distance ``a`` to its ankle is at most
  sqrt(l0^2 - h_min^2), l0 = ``leg_length_ratio`` * stretched leg, so the generator's hip
  height limit sqrt(l0^2 - a^2) never falls below ``min_hip_height``.

(Item 2, the first landing's distance from the previous plan's P, is in the planner since it
needs P.)
"""

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidParameter
from .geometry import rotate, wrap_angle

#: Slack of the feasibility checks [m, rad]: clamped values sit on the boundary up to rounding.
CHECK_TOLERANCE = 1e-9
#: Candidates per grid in the two-level search for the largest feasible step
#: (resolution = segment / 32^2, 0.2 mm on a 0.2 m step).
SEARCH_GRID = 33


@dataclass(frozen=True)
class StepLimits:
    """Landing limits (section 4.2) [m, rad]; see the module docstring for what each means."""

    reach_radius: float = 0.22
    max_width_extra: float = 0.15
    min_sole_gap: float = 0.02
    max_yaw_outward: float = 0.5
    max_yaw_inward: float = 0.1
    max_turn_per_step: float = 0.4
    first_landing_max_shift: float = 0.04
    first_landing_max_yaw_shift: float = 0.1
    leg_length_ratio: float = 0.97
    nominal_hip_height: float = 0.54
    min_hip_height: float = 0.50

    def __post_init__(self):
        for name in ("reach_radius", "max_width_extra", "min_sole_gap", "max_yaw_outward",
                     "max_yaw_inward", "max_turn_per_step", "first_landing_max_shift",
                     "first_landing_max_yaw_shift", "leg_length_ratio", "nominal_hip_height",
                     "min_hip_height"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
                raise InvalidParameter(name, value, "must be a finite number >= 0")
        if not 0.0 < self.leg_length_ratio <= 1.0:
            raise InvalidParameter("leg_length_ratio", self.leg_length_ratio, "must be in (0, 1]")
        if not 0.0 < self.min_hip_height <= self.nominal_hip_height:
            raise InvalidParameter("min_hip_height", self.min_hip_height,
                                   "must be in (0, nominal_hip_height]")

    def leg_length(self, geometry):
        """l0 [m] of Figure 4: the leg length the generator allows."""
        return self.leg_length_ratio * geometry.max_hip_to_ankle

    def max_hip_ankle_distance(self, geometry):
        """Largest horizontal hip-ankle distance a [m] with sqrt(l0^2 - a^2) >= min_hip_height."""
        l0 = self.leg_length(geometry)
        return math.sqrt(max(l0 * l0 - self.min_hip_height ** 2, 0.0))


def min_lateral_distance(rel_yaw, limits, geometry):
    """Smallest sideward distance [m] of the landing from the support sole centre (item 3).

    ``rel_yaw`` (N,) [rad]. Never below the neutral width (Figure 3a: the narrowest is the
    neutral landing)."""
    a = np.abs(np.asarray(rel_yaw, dtype=float))
    half_w, half_l = geometry.sole_width / 2.0, geometry.sole_length / 2.0
    sep = half_w + half_l * np.abs(np.sin(a)) + half_w * np.abs(np.cos(a))
    return np.maximum(geometry.neutral_width, sep + limits.min_sole_gap)


def hip_ankle_distances(rel, sign, geometry):
    """Largest horizontal hip-to-ankle distance a [m] of the two legs at mid double support.

    Model: the root is midway between the two ankles, its yaw the mean of the two feet yaws,
    the hips at (hip_x, +-hip_y) from it. ``rel`` (N, 3) in the support frame, ``sign`` (N,).
    Returns (N,)."""
    rel = np.atleast_2d(np.asarray(rel, dtype=float))
    sign = np.broadcast_to(np.asarray(sign, dtype=float), rel.shape[:1])
    ankle_land = geometry.ankle_xy(rel)
    ankle_sup = np.broadcast_to(geometry.ankle_xy(np.zeros(3)), ankle_land.shape)
    root = 0.5 * (ankle_land + ankle_sup)
    root_yaw = 0.5 * rel[:, 2]
    hx, hy = rotate(geometry.hip_x, sign * geometry.hip_y, root_yaw)
    hip_land = root + np.stack([hx, hy], axis=-1)
    hx, hy = rotate(geometry.hip_x, -sign * geometry.hip_y, root_yaw)
    hip_sup = root + np.stack([hx, hy], axis=-1)
    return np.maximum(np.linalg.norm(hip_land - ankle_land, axis=-1),
                      np.linalg.norm(hip_sup - ankle_sup, axis=-1))


def violations(rel, sign, limits, geometry, tol=CHECK_TOLERANCE):
    """Which limit each landing breaks: dict name -> (N,) bool (True = violated).

    Names: ``yaw``, ``reach`` (item 1 circle), ``width`` (item 1 outer width), ``collision``
    (item 3), ``hip_height`` (item 4), ``finite``."""
    rel = np.atleast_2d(np.asarray(rel, dtype=float))
    sign = np.broadcast_to(np.asarray(sign, dtype=float), rel.shape[:1])
    finite = np.all(np.isfinite(rel), axis=-1)
    safe = np.where(finite[:, None], rel, 0.0)
    yaw_out = sign * wrap_angle(safe[:, 2])
    lateral = sign * safe[:, 1]
    w0 = geometry.neutral_width
    with np.errstate(invalid="ignore"):
        out = {
            "yaw": (yaw_out > limits.max_yaw_outward + tol)
            | (yaw_out < -limits.max_yaw_inward - tol),
            "reach": np.hypot(safe[:, 0], lateral - w0) > limits.reach_radius + tol,
            "width": lateral > w0 + limits.max_width_extra + tol,
            "collision": lateral < min_lateral_distance(safe[:, 2], limits, geometry) - tol,
            "hip_height": hip_ankle_distances(safe, sign, geometry)
            > limits.max_hip_ankle_distance(geometry) + tol,
        }
    out = {k: v | ~finite for k, v in out.items()}
    out["finite"] = ~finite
    return out


def is_feasible(rel, sign, limits, geometry, tol=CHECK_TOLERANCE):
    """(N,) bool: the landing satisfies every limit."""
    v = violations(rel, sign, limits, geometry, tol)
    return ~np.any(np.stack(list(v.values())), axis=0)


def clamp_yaw(rel_yaw, sign, limits):
    """Relative yaw(s) [rad] clamped to [-max_yaw_inward, max_yaw_outward] (toe-out +)."""
    outward = np.clip(sign * wrap_angle(rel_yaw), -limits.max_yaw_inward, limits.max_yaw_outward)
    return sign * outward


def clamp_region(rel, sign, limits, geometry):
    """Move landings (yaw already clamped) into the region of items 1 and 3.

    First a radial projection onto the reach circle (keeps the direction of the step), then the
    sideward distance into [min_lateral_distance(yaw), neutral + max_width_extra], then x into
    the circle at that sideward distance. The result is always inside the region."""
    rel = np.atleast_2d(np.asarray(rel, dtype=float))
    sign = np.broadcast_to(np.asarray(sign, dtype=float), rel.shape[:1])
    w0, radius = geometry.neutral_width, limits.reach_radius
    x = rel[:, 0]
    lateral = sign * rel[:, 1]
    ex, ey = x, lateral - w0
    dist = np.hypot(ex, ey)
    scale = np.where(dist > radius, radius / np.maximum(dist, 1e-300), 1.0)
    x, lateral = ex * scale, w0 + ey * scale
    lo = min_lateral_distance(rel[:, 2], limits, geometry)
    hi = w0 + limits.max_width_extra
    lateral = np.clip(lateral, lo, np.maximum(hi, lo))
    x_max = np.sqrt(np.maximum(radius ** 2 - (lateral - w0) ** 2, 0.0))
    x = np.clip(x, -x_max, x_max)
    return np.stack([x, sign * lateral, rel[:, 2]], axis=-1)


def safe_anchor(rel_yaw, sign, limits, geometry):
    """The landing closest to neutral for a given relative yaw: beside the support foot at the
    smallest allowed sideward distance. Always feasible (checked by ``validate_limits``)."""
    rel_yaw = np.asarray(rel_yaw, dtype=float)
    lateral = min_lateral_distance(rel_yaw, limits, geometry)
    return np.stack([np.zeros_like(rel_yaw), sign * lateral, rel_yaw], axis=-1)


def largest_feasible_on_segment(start, end, sign, limits, geometry):
    """For each row, the feasible point of the segment start -> end (N, 3) farthest from
    ``start``, which must itself be feasible.

    The yaw is interpolated along the shortest arc. A coarse grid of SEARCH_GRID fractions picks
    the largest feasible one, a second grid of SEARCH_GRID between it and the next (infeasible)
    one refines it (resolution: segment / (SEARCH_GRID - 1)^2). Returns (N, 3)."""
    start = np.atleast_2d(np.asarray(start, dtype=float))
    end = np.atleast_2d(np.asarray(end, dtype=float))
    n = start.shape[0]
    sign = np.broadcast_to(np.asarray(sign, dtype=float), (n,))
    delta = end - start
    delta[:, 2] = wrap_angle(delta[:, 2])
    unit = np.linspace(0.0, 1.0, SEARCH_GRID)
    lo = np.zeros(n)
    width = np.ones(n)
    for _ in range(2):
        frac = np.minimum(lo[:, None] + width[:, None] * unit[None, :], 1.0)
        cand = start[:, None, :] + frac[..., None] * delta[:, None, :]
        ok = is_feasible(cand.reshape(-1, 3), np.repeat(sign, SEARCH_GRID), limits, geometry)
        ok = ok.reshape(n, SEARCH_GRID)
        ok[:, 0] = True
        best = np.max(np.where(ok, np.arange(SEARCH_GRID), 0), axis=1)
        lo = frac[np.arange(n), best]
        width = width / (SEARCH_GRID - 1)
    out = start + lo[:, None] * delta
    out[:, 2] = wrap_angle(out[:, 2])
    return out


def clamp_landing(rel, sign, limits, geometry):
    """Landing(s) (N, 3) relative to the support foot made feasible (every limit above).

    Yaw first (the collision distance depends on it), then the region of items 1 and 3, then
    item 4 by shrinking the step towards ``safe_anchor`` until the hips can stay above
    ``min_hip_height``. Non-finite rows become the safe anchor at zero yaw. Returns (N, 3)."""
    rel = np.atleast_2d(np.asarray(rel, dtype=float)).copy()
    sign = np.broadcast_to(np.asarray(sign, dtype=float), rel.shape[:1])
    finite = np.all(np.isfinite(rel), axis=-1)
    rel[~finite] = 0.0
    rel[:, 2] = clamp_yaw(rel[:, 2], sign, limits)
    rel = clamp_region(rel, sign, limits, geometry)
    anchor = safe_anchor(rel[:, 2], sign, limits, geometry)
    anchor[~finite] = safe_anchor(np.zeros(int(np.sum(~finite))), sign[~finite], limits,
                                  geometry)
    rel[~finite] = anchor[~finite]
    bad = ~is_feasible(rel, sign, limits, geometry)
    if np.any(bad):
        rel[bad] = largest_feasible_on_segment(anchor[bad], rel[bad], sign[bad], limits,
                                               geometry)
    return rel


def validate_limits(limits, geometry):
    """Raise InvalidParameter unless the limits leave every clamp a feasible answer."""
    w0 = geometry.neutral_width
    if limits.max_width_extra > limits.reach_radius:
        raise InvalidParameter("max_width_extra", limits.max_width_extra,
                               f"must not exceed reach_radius={limits.reach_radius}")
    if limits.max_turn_per_step > limits.max_yaw_outward:
        raise InvalidParameter("max_turn_per_step", limits.max_turn_per_step,
                               f"must not exceed max_yaw_outward={limits.max_yaw_outward}")
    if limits.nominal_hip_height > limits.leg_length(geometry):
        raise InvalidParameter("nominal_hip_height", limits.nominal_hip_height,
                               f"above l0={limits.leg_length(geometry):.4f} m")
    yaws = np.concatenate([np.linspace(-limits.max_yaw_inward, 0.0, 11),
                           np.linspace(0.0, limits.max_yaw_outward, 51)])
    lo = min_lateral_distance(yaws, limits, geometry)
    if np.max(lo) > w0 + limits.max_width_extra:
        raise InvalidParameter(
            "max_width_extra", limits.max_width_extra,
            f"the collision distance at the largest yaw needs {np.max(lo) - w0:.4f} m")
    for sign in (1.0, -1.0):
        anchor = safe_anchor(sign * yaws, sign, limits, geometry)
        if not np.all(is_feasible(anchor, sign, limits, geometry)):
            raise InvalidParameter("step_limits", limits,
                                   "the feet side by side are infeasible at some allowed yaw")
