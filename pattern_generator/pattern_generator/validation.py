"""Realizability checks of a generated trajectory before it runs (paper sections 2.4, 4.2).

``validate(traj)`` checks, on every sample of the trajectory's grid and vectorised over the
samples: the existence of the leg IK solution (``traj.ik_ok``), finite values, joint ranges
with a margin, joint velocities against a share of their limits, and self-collision between
the two legs (collision.LegCollisionChecker) with a distance margin. The margins are there
because sensor feedback modifies the trajectory when it runs (paper 4.2). Limits come from
``h7_description.joint_limit_arrays()``. A failed trajectory is abandoned by the caller: the
robot finishes the one it executes, which ends standing still.

Every failure record carries (check, time, amount, detail): ``time`` [s] is the first sample
that fails, ``amount`` the worst excess over the trajectory (units per check below), ``detail``
the joint or 'left_link/right_link' pair. Checks: 'malformed' (shapes, amount = 0), 'ik'
(amount = number of samples without a solution), 'finite' (amount = number of samples with a
non-finite value, detail = the field), 'joint_range' [rad past limit -/+ margin],
'joint_velocity' [rad/s past fraction * limit] (margins on the leg joints, see
ValidationMargins), 'self_collision' [m, margin - distance].
"""

import functools
import logging
import time as _time
from dataclasses import dataclass, field, fields, replace

import numpy as np

import h7_description as h7

from .collision import ALL_PAIRS, PAIRS, REDUCED_PAIRS_MAX_MARGIN, LegCollisionChecker
from .errors import ValidationFailed

_log = logging.getLogger(__name__)

#: The capsule distances are computed on every this many samples, and wherever the bound
#: between them (collision.LegCollisionChecker.sparse_bound_distances) comes within the
#: margin + slack: the same failures, worst amounts and fcl calls as on every sample.
COLLISION_SAMPLE_EVERY = 4

CHECKS = ("malformed", "ik", "finite", "zmp_error", "joint_range", "joint_velocity",
          "self_collision")


@dataclass(frozen=True)
class ValidationMargins:
    """Safety margins of the checks (SI). Defaults documented in config/pattern_generator.yaml.

    joint_range_margin [rad]: a joint must stay this far inside [lower, upper].
    joint_velocity_fraction [-]: |qd| must stay below this share of the velocity limit.
    collision_distance [m]: left and right leg links must stay this far apart.
    collision_slack [m]: box pairs whose conservative bound is below collision_distance +
    slack get an exact fcl distance (so distances near the margin are exact).
    joints: names of the joints whose range and velocity are checked (default: all 36).
    margin_joints: the joints that get the range margin and the velocity fraction (default:
    the 14 leg joints, which the sensor feedback modifies at run time); the other checked
    joints are held to their plain limits (the H7's reset pose has the elbows, shoulder yaws
    and third fingers exactly at a limit, so a margin there would refuse every trajectory).
    check_collision: False skips the self-collision check (for studies; keep it on).
    zmp_error_max [m]: the multibody ZMP must stay this close to the desired one on every
    sample; a trajectory whose torso correction did not converge is not dynamically the
    walk it was asked for (0: no check).

    ``joints`` and ``margin_joints`` are not node parameters (metadata ``parameter: False``):
    the node checks every joint, with the margin on the legs.
    """

    joint_range_margin: float = 0.02
    joint_velocity_fraction: float = 0.9
    collision_distance: float = 0.01
    collision_slack: float = 0.01
    joints: tuple = field(default=h7.JOINT_NAMES, metadata={"parameter": False})
    margin_joints: tuple = field(default=h7.LEFT_LEG + h7.RIGHT_LEG,
                                 metadata={"parameter": False})
    check_collision: bool = True
    zmp_error_max: float = 0.05

    def __post_init__(self):
        object.__setattr__(self, "joints", tuple(self.joints))
        object.__setattr__(self, "margin_joints", tuple(self.margin_joints))
        for name in ("joint_range_margin", "collision_distance", "collision_slack"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0:
                raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
        if not 0 < self.joint_velocity_fraction <= 1 or not np.isfinite(
                self.joint_velocity_fraction):
            raise ValueError(f"joint_velocity_fraction must be in (0, 1], got "
                             f"{self.joint_velocity_fraction!r}")
        unknown = [n for n in self.joints + self.margin_joints if n not in h7.JOINT_NAMES]
        if unknown or not self.joints:
            raise ValueError(f"joints must be non-empty h7_description.JOINT_NAMES, "
                             f"unknown: {unknown}")

    @classmethod
    def from_dict(cls, values):
        """Build from a flat mapping (e.g. the node's ``validation.*`` parameters without
        the prefix); unknown keys are rejected."""
        names = {f.name for f in fields(cls)}
        unknown = set(values) - names
        if unknown:
            raise ValueError(f"unknown validation parameters: {sorted(unknown)}")
        return replace(cls(), **values)


@dataclass(frozen=True)
class Failure:
    """One failed check: check name, first failing time [s], worst amount, joint or pair;
    worst_time [s]: the sample of the worst amount."""

    check: str
    time: float
    amount: float
    detail: str = ""
    worst_time: float = float("nan")

    def exception(self):
        return ValidationFailed(self.check, self.time, self.amount, self.detail)


@dataclass(frozen=True)
class ValidationResult:
    """ok: True when nothing failed; failures: Failure records sorted by time.

    timing: seconds spent per check (keys of CHECKS that ran, plus 'total').
    min_distance [m], min_distance_pair ('left/right'), min_distance_time [s]: the closest
    approach of the checked leg pairs (inf / '' / nan when not checked); min_distance_exact:
    False when it is the conservative bound of a box pair (only possible above margin +
    slack, e.g. 0.0377 m for the soles side by side, whose true gap is 0.041 m); fcl_calls:
    exact fcl distance calls made.
    """

    ok: bool
    failures: tuple
    timing: dict = field(default_factory=dict)
    min_distance: float = float("inf")
    min_distance_pair: str = ""
    min_distance_time: float = float("nan")
    fcl_calls: int = 0
    min_distance_exact: bool = True

    @property
    def first(self):
        """The earliest Failure or None."""
        return self.failures[0] if self.failures else None


@functools.lru_cache(maxsize=8)
def default_checker(margin, slack):
    """The cached LegCollisionChecker for a collision margin [m] and slack [m]: the 23 PAIRS,
    or all 49 pairs when the margin is above the one the pair reduction was shown for."""
    pairs = PAIRS if margin <= REDUCED_PAIRS_MAX_MARGIN else ALL_PAIRS
    return LegCollisionChecker(pairs, slack=slack)


@functools.lru_cache(maxsize=8)
def _limits(joints, margin_joints):
    """Columns of ``joints``, their limits and a mask of those that get the margins."""
    cols = np.array([h7.JOINT_NAMES.index(n) for n in joints])
    lower, upper, velocity, _ = h7.joint_limit_arrays(joints)
    with_margin = np.array([n in margin_joints for n in joints])
    return cols, lower, upper, velocity, with_margin


def _per_column(excess, t, names, check):
    """One Failure per column of ``excess`` (N, M) that is > 0 somewhere."""
    out = []
    bad = excess > 0
    cols = np.nonzero(bad.any(axis=0))[0]
    if cols.size:
        first = bad[:, cols].argmax(axis=0)
        worst = excess[:, cols].argmax(axis=0)
        for c, k, w in zip(cols, first, worst):
            out.append(Failure(check, float(t[k]), float(excess[w, c]), names[c], float(t[w])))
    return out


def _malformed(traj):
    """A description of what is malformed in ``traj`` or None."""
    try:
        n = np.asarray(traj.t).shape[0]
        shapes = {"q": (n, len(h7.JOINT_NAMES)), "qd": (n, len(h7.JOINT_NAMES)),
                  "root_pos": (n, 3), "root_rot": (n, 3, 3), "ik_ok": (n,)}
        for name, shape in shapes.items():
            got = np.shape(getattr(traj, name))
            if got != shape:
                return f"{name} has shape {got}, expected {shape}"
        if n == 0:
            return "no samples"
    except (AttributeError, IndexError, TypeError) as e:
        return f"not a trajectory: {e!r}"
    return None


def validate(traj, margins=ValidationMargins(), collision_checker=None):
    """Check a Trajectory (see the module docstring); returns a ValidationResult.

    collision_checker: a collision.LegCollisionChecker to use instead of the cached default.
    Never raises on bad trajectory content: malformed or non-finite data are failures.
    """
    t_all = _time.perf_counter()
    timing = {}
    failures = []
    problem = _malformed(traj)
    if problem is not None:
        t0 = float(np.ravel(getattr(traj, "t", [np.nan]))[0]) if np.size(
            getattr(traj, "t", [])) else float("nan")
        timing["total"] = _time.perf_counter() - t_all
        return ValidationResult(False, (Failure("malformed", t0, 0.0, problem),), timing)
    t = np.asarray(traj.t, float)

    tic = _time.perf_counter()
    ik_bad = ~np.asarray(traj.ik_ok, bool)
    if ik_bad.any():
        failures.append(Failure("ik", float(t[ik_bad.argmax()]), float(ik_bad.sum()), "legs"))
    timing["ik"] = _time.perf_counter() - tic

    tic = _time.perf_counter()
    finite = np.isfinite(t)
    for name in ("q", "qd", "root_pos", "root_rot"):
        a = np.asarray(getattr(traj, name), float).reshape(t.size, -1)
        ok = np.isfinite(a).all(axis=1)
        finite &= ok
        if not ok.all():
            failures.append(Failure("finite", float(t[(~ok).argmax()]), float((~ok).sum()),
                                    name))
    timing["finite"] = _time.perf_counter() - tic

    tic = _time.perf_counter()
    zmp = np.asarray(getattr(traj, "zmp", np.zeros((0, 2))), float)
    desired = np.asarray(getattr(traj, "zmp_desired", np.zeros((0, 2))), float)
    if margins.zmp_error_max > 0.0 and zmp.shape == desired.shape == (t.size, 2):
        error = np.linalg.norm(desired - zmp, axis=1)
        error = np.where(np.isfinite(error), error, np.inf)
        if error.max() > margins.zmp_error_max:
            k = int(error.argmax())
            failures.append(Failure("zmp_error", float(t[k]),
                                    float(error[k] - margins.zmp_error_max),
                                    f"model ZMP {error[k] * 1e3:.1f} mm from the desired one"))
    timing["zmp_error"] = _time.perf_counter() - tic

    cols, lower, upper, vmax, with_margin = _limits(margins.joints, margins.margin_joints)
    tic = _time.perf_counter()
    q = traj.q[:, cols]
    m = np.where(with_margin, margins.joint_range_margin, 0.0)
    excess = np.maximum(q - (upper - m), (lower + m) - q)
    failures += _per_column(np.where(np.isfinite(excess), excess, 0.0), t, margins.joints,
                            "joint_range")
    timing["joint_range"] = _time.perf_counter() - tic

    tic = _time.perf_counter()
    fraction = np.where(with_margin, margins.joint_velocity_fraction, 1.0)
    excess = np.abs(traj.qd[:, cols]) - fraction * vmax
    failures += _per_column(np.where(np.isfinite(excess), excess, 0.0), t, margins.joints,
                            "joint_velocity")
    timing["joint_velocity"] = _time.perf_counter() - tic

    min_d, min_pair, min_t, calls, exact = float("inf"), "", float("nan"), 0, True
    if margins.check_collision:
        tic = _time.perf_counter()
        checker = collision_checker or default_checker(margins.collision_distance,
                                                       margins.collision_slack)
        # Non-finite samples are already failures; fcl must not see NaN poses.
        keep = np.nonzero(finite)[0]
        if keep.size:
            rep = checker.check(traj.root_pos[keep], traj.root_rot[keep], traj.q[keep],
                                margins.collision_distance, every=COLLISION_SAMPLE_EVERY)
            calls = rep.fcl_calls
            k, p = rep.min_entry()
            min_d, min_pair, min_t = rep.min_distance, rep.min_pair, float(t[keep[k]])
            exact = bool(rep.exact[k, p])
            excess = margins.collision_distance - rep.distance
            names = ["/".join(pair) for pair in rep.pairs]
            failures += _per_column(excess, t[keep], names, "self_collision")
        timing["self_collision"] = _time.perf_counter() - tic

    failures.sort(key=lambda f: (f.time, CHECKS.index(f.check), -f.amount))
    timing["total"] = _time.perf_counter() - t_all
    result = ValidationResult(not failures, tuple(failures), timing, min_d, min_pair, min_t,
                              calls, exact)
    if failures:
        f = failures[0]
        _log.debug("trajectory failed %d checks, first %s at t=%.3f s by %.4g (%s)",
                    len(failures), f.check, f.time, f.amount, f.detail)
    return result


def validate_or_raise(traj, margins=ValidationMargins(), collision_checker=None):
    """validate(); raises the earliest failure as errors.ValidationFailed, else returns the
    ValidationResult."""
    result = validate(traj, margins, collision_checker)
    if not result.ok:
        raise result.first.exception()
    return result
