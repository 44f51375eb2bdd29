"""Self-collision between the H7's two legs, on every sample of a trajectory (paper 4.2).

Shapes come from the ``<collision>`` elements of the H7 URDF (``h7_description.urdf_path()``):
the thigh and shank links carry a cylinder named ``*_capsule`` plus two end spheres, which
together are a capsule (``fcl.Capsule(radius, length)`` at the cylinder's origin, axis = its
z; the spheres are ignored); the other leg links carry one box (``fcl.Box``).

Checked pairs (left link, right link): 23 of the 49. The paper kept the 19 of its model that
can collide (section 4.3); the same reduction on the H7 URDF's shapes keeps 23:

    thigh-thigh, thigh-shank (both ways), thigh-ankle (both ways), thigh-hip_yaw (both
    ways), and all 16 pairs among {shank, ankle, foot, toe} x {shank, ankle, foot, toe}.

Removed pairs and why (numbers from the URDF: hip yaw axes at y = +-0.088 m, 0.176 m apart,
fixed in base_link; test_pg_collision.py recomputes every number below):

* hip_roll-hip_roll: each hip roll box (0.062 x 0.074 x 0.062 m) is centred on its hip
  point, so it stays inside a sphere of radius 0.0574 m about it whatever the joints do:
  the two are >= 0.176 - 2 * 0.0574 = 0.0613 m apart, over the whole joint range.
* hip_yaw-hip_roll (both ways): the hip yaw box only turns about its fixed yaw axis, so it
  stays inside a vertical cylinder of radius 0.0869 m about that axis: >= 0.176 - 0.0869 -
  0.0574 = 0.0317 m apart over the whole joint range.
* hip_yaw-hip_yaw: >= 0.176 - 2 * 0.0869 = 0.0022 m over the whole joint range, so the boxes
  never touch. The gap gets below the 0.01 m default margin only when both hips are yawed
  outward (toes out) by more than 0.86 rad each; with |yaw| <= 0.6 rad it is >= 0.0296 m.
* The other 22 pairs (hip_yaw vs the other leg's shank, ankle, foot, toe: 8; hip_roll vs
  the other thigh, shank, ankle, foot, toe: 10; thigh vs the other foot and toe: 4) only
  come close when a checked pair is closer. Study (random walking-like poses, 10^6 drawn,
  ~40 % feasible: torso roll +-0.1 rad, pitch +-0.3 rad, each hip 0.40-0.60 m above its ankle,
  each sole flat, up to 0.1 m off the ground, +-0.3 m fore-aft, from 0.10 m outward to
  0.25 m inward of its hip, yawed +-0.6 rad; IK solvable and every leg joint in range):
  over the poses whose 23 checked pairs are >= d apart, every removed pair is >= 0.025 m
  apart for any d up to 0.03 m, so the reduction is exact for collision margins up to
  REDUCED_PAIRS_MAX_MARGIN = 0.025 m (validation uses ALL_PAIRS above that). The four
  pairs kept beyond the paper's 19 are the ones that failed this: thigh vs the other
  ankle came to 0.011 m and thigh vs the other hip yaw to 0.014 m while the 19 others
  were all >= 0.01 m apart (the other knee bent ~110 deg with its foot raised, or the leg
  adducted 0.37 rad with the torso pitched).

Speed: every (sample, pair) gets a vectorised numpy distance between two capsules (the
segment-segment distance minus the radii). For capsule pairs that is exact; a box is replaced
by its bounding capsule along the box's x axis (forward, so that the two legs, which face each
other along y, see a lateral inflation of only (sqrt(w^2 + h^2) - w) / 2, 1.6 mm for the foot
plates), which gives a lower bound. ``fcl.distance`` is called only on the entries whose
bound is below margin + slack (its signed variant gives the depth of a penetration), so a
640-sample trajectory costs a few numpy passes and, in normal walking, no fcl call at all.
"""

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import fcl
import numpy as np

import h7_description as h7

from .errors import PatternGeneratorError
from .kinematics import forward_kinematics, load_robot_model
from .link_terms import LinkTerms

_LOWER = ("shank_link", "ankle_link", "foot_link", "toe_link")


def _pairs():
    out = [("l_thigh_link", "r_thigh_link"), ("l_thigh_link", "r_shank_link"),
           ("l_shank_link", "r_thigh_link"), ("l_thigh_link", "r_ankle_link"),
           ("l_ankle_link", "r_thigh_link"), ("l_thigh_link", "r_hip_yaw_link"),
           ("l_hip_yaw_link", "r_thigh_link")]
    out += [(f"l_{a}", f"r_{b}") for a in _LOWER for b in _LOWER]
    return tuple(out)


#: The 23 checked (left link, right link) pairs (module docstring: why the others are not).
PAIRS = _pairs()
#: Largest collision margin [m] for which checking only PAIRS decides like ALL_PAIRS (the
#: study in the module docstring).
REDUCED_PAIRS_MAX_MARGIN = 0.025
#: Every left-right pair of leg links (49), for studies and for checking the removed ones.
ALL_PAIRS = tuple((a, b) for a in h7.LEG_LINKS["l"] for b in h7.LEG_LINKS["r"])


class CollisionModelError(PatternGeneratorError):
    """The URDF's collision elements of a leg link are not the expected capsule or box."""


def _rpy_matrix(rpy):
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


@dataclass(frozen=True)
class LinkShape:
    """Collision shape of one leg link, in the link frame [m].

    kind: 'capsule' (radius, length = its cylinder's length along the shape's z) or 'box'
    (size (3,)). origin (3,) and rot (3, 3): the shape frame in the link frame.
    segment (2, 3), segment_radius: the capsule itself, or the capsule bounding the box (axis
    along the box's x) -- the shape lies inside it.
    """

    link: str
    kind: str
    origin: np.ndarray
    rot: np.ndarray
    radius: float
    length: float
    size: np.ndarray
    segment: np.ndarray
    segment_radius: float

    @property
    def exact(self):
        """True when the segment capsule is the shape itself (not a bound)."""
        return self.kind == "capsule"

    def fcl_geometry(self):
        if self.kind == "capsule":
            return fcl.Capsule(self.radius, self.length)
        return fcl.Box(*self.size)


def _origin(elem):
    o = elem.find("origin")
    xyz = np.array([float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0")
                    .split()])
    rpy = np.array([float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0")
                    .split()])
    return xyz, _rpy_matrix(rpy)


def _link_shape(link):
    name = link.get("name")
    cols = link.findall("collision")
    caps = [c for c in cols if c.get("name", "").endswith("_capsule")
            and c.find("geometry/cylinder") is not None]
    boxes = [c for c in cols if c.find("geometry/box") is not None]
    if len(caps) == 1:
        cyl = caps[0].find("geometry/cylinder")
        radius, length = float(cyl.get("radius")), float(cyl.get("length"))
        xyz, rot = _origin(caps[0])
        half = rot @ np.array([0.0, 0.0, 0.5 * length])
        return LinkShape(name, "capsule", xyz, rot, radius, length, np.zeros(3),
                         np.stack([xyz - half, xyz + half]), radius)
    if len(boxes) == 1 and not caps:
        size = np.array([float(v) for v in boxes[0].find("geometry/box").get("size").split()])
        xyz, rot = _origin(boxes[0])
        half = rot @ np.array([0.5 * size[0], 0.0, 0.0])
        return LinkShape(name, "box", xyz, rot, 0.0, 0.0, size,
                         np.stack([xyz - half, xyz + half]), 0.5 * float(np.hypot(*size[1:])))
    raise CollisionModelError(
        f"link {name!r}: expected one '*_capsule' cylinder or one box among its collision "
        f"elements, found {len(caps)} capsule cylinders and {len(boxes)} boxes")


@functools.lru_cache(maxsize=None)
def leg_collision_shapes(urdf=None):
    """Dict link name -> LinkShape for the 14 leg links of the URDF (cached)."""
    root = ET.parse(urdf or h7.urdf_path()).getroot()
    wanted = set(h7.LEG_LINKS["l"]) | set(h7.LEG_LINKS["r"])
    shapes = {}
    for link in root.findall("link"):
        if link.get("name") in wanted:
            shapes[link.get("name")] = _link_shape(link)
    missing = wanted - set(shapes)
    if missing:
        raise CollisionModelError(f"leg links without a link element in the URDF: "
                                  f"{sorted(missing)}")
    return shapes


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _segment_distances(p1, d1, p2, d2):
    """Distances between segments p1 + s d1 and p2 + t d2 (s, t in [0, 1]); every argument is
    (3, ...) (components first, so each product is one contiguous numpy pass)."""
    r = p1 - p2
    a, e, f, c, b = _dot(d1, d1), _dot(d2, d2), _dot(d2, r), _dot(d1, r), _dot(d1, d2)
    denom = a * e - b * b
    a_safe = np.where(a > 0, a, 1.0)
    e_safe = np.where(e > 0, e, 1.0)
    general = denom > 1e-12 * a * e
    s = np.where(general, np.clip((b * f - c * e) / np.where(general, denom, 1.0), 0.0, 1.0),
                 0.0)
    t = np.where(e > 0, (b * s + f) / e_safe, 0.0)
    s = np.where(t < 0, np.clip(-c / a_safe, 0.0, 1.0),
                 np.where(t > 1, np.clip((b - c) / a_safe, 0.0, 1.0), s))
    s = np.where(e > 0, s, np.clip(-c / a_safe, 0.0, 1.0))  # segment 2 is a point
    s = np.where(a > 0, s, 0.0)
    t = np.clip(t, 0.0, 1.0)
    diff = r + d1 * s - d2 * t
    return np.sqrt(_dot(diff, diff))


def segment_distances(p1, q1, p2, q2):
    """Distances (...,) [m] between segments p1-q1 and p2-q2 (arrays (..., 3)), vectorised.

    Closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9), with the
    parallel case handled by fixing s = 0 first; segments of zero length are points.
    """
    p1, q1, p2, q2 = (np.moveaxis(np.asarray(x, float), -1, 0) for x in (p1, q1, p2, q2))
    return _segment_distances(p1, q1 - p1, p2, q2 - p2)


@dataclass(frozen=True)
class CollisionReport:
    """Leg distances of a trajectory.

    distance: (N, P) [m] per sample and pair (negative = penetration depth); exact (N, P):
    True where ``distance`` is the true one (capsule pairs, and box entries refined with fcl),
    False where it is a lower bound (bounding capsules, only where that bound already clears
    margin + slack). pairs: the P (left, right) link names. fcl_calls: fcl.distance calls made.
    computed (N, P) or None (all): entries whose capsule distance was computed; the others
    (``check(..., every > 1)``) hold the displacement bound between computed samples, which
    clears margin + slack. The minimum is over the computed entries.
    """

    distance: np.ndarray
    exact: np.ndarray
    pairs: tuple
    fcl_calls: int
    computed: np.ndarray = None

    def _candidates(self):
        if self.computed is None:
            return self.distance
        return np.where(self.computed, self.distance, np.inf)

    def min_entry(self):
        """(sample index, pair index) of the smallest distance (of the computed entries)."""
        k, p = np.unravel_index(int(np.argmin(self._candidates())), self.distance.shape)
        return int(k), int(p)

    @property
    def min_distance(self):
        return float(self._candidates().min()) if self.distance.size else float("inf")

    @property
    def min_pair(self):
        if not self.distance.size:
            return ""
        a, b = self.pairs[self.min_entry()[1]]
        return f"{a}/{b}"


class _SampleView:
    """pos[k] / rot[k] of components-first link poses (sample axis last), for fcl."""

    def __init__(self, a):
        self.a = a

    def __getitem__(self, k):
        return self.a[..., k]


class LegCollisionChecker:
    """Distances between left and right leg links over all samples of a trajectory.

    pairs: (left link, right link) names to check (default PAIRS); slack [m]: boxes whose
    bound is below margin + slack are refined with fcl so that distances near the margin are
    exact; model: kinematics.RobotModel (default load_robot_model()).
    """

    def __init__(self, pairs=PAIRS, slack=0.01, model=None, urdf=None):
        if slack < 0 or not np.isfinite(slack):
            raise ValueError(f"slack must be finite and >= 0 [m], got {slack!r}")
        self.model = model or load_robot_model(urdf)
        self.shapes = leg_collision_shapes(urdf)
        self.pairs = tuple(tuple(p) for p in pairs)
        for a, b in self.pairs:
            for n in (a, b):
                if n not in self.shapes:
                    raise ValueError(f"unknown leg link {n!r} in pair {(a, b)}")
        self.slack = float(slack)
        links = sorted({n for p in self.pairs for n in p},
                       key=lambda n: self.model.body_index(n))
        self.links = tuple(links)
        self.bodies = [self.model.body_index(n) for n in links]
        # forward_kinematics needs every ancestor of the wanted bodies in the selection.
        need = set()
        for i in self.bodies:
            while i > 0:
                need.add(i)
                i = self.model.bodies[i].parent
        self._fk_bodies = sorted(need)
        self._terms = LinkTerms(self.model, self._fk_bodies)
        self._rows = np.array([self._terms.slot[i] for i in self.bodies])
        slot = {b: s + 1 for s, b in enumerate(self._fk_bodies)}
        self._slots = np.array([slot[i] for i in self.bodies])
        li = {n: i for i, n in enumerate(links)}
        self._ia = np.array([li[a] for a, _ in self.pairs], int)
        self._ib = np.array([li[b] for _, b in self.pairs], int)
        sh = [self.shapes[n] for n in links]
        seg = np.stack([s.segment for s in sh])                   # (L, 2, 3) link frame
        self._seg_start = seg[:, 0]
        self._seg_dir = seg[:, 1] - seg[:, 0]
        self._rad = np.array([s.segment_radius for s in sh])     # (L,)
        self._pair_exact = np.array([sh[i].exact and sh[j].exact
                                     for i, j in zip(self._ia, self._ib)])
        self._shape_origin = np.stack([s.origin for s in sh])
        self._shape_rot = np.stack([s.rot for s in sh])
        self._objects = [fcl.CollisionObject(s.fcl_geometry(), fcl.Transform()) for s in sh]
        # The plain request is exact for separated shapes (the signed one runs GJK/EPA, off by
        # ~1e-5 m on capsules); the signed one then gives the depth of a penetration.
        self._request = fcl.DistanceRequest()
        self._signed = fcl.DistanceRequest(enable_signed_distance=True)

    def link_poses(self, root_pos, root_rot, q):
        """Poses of the checked links: pos (N, L, 3) [m], rot (N, L, 3, 3) in odom."""
        pos, rot = forward_kinematics(self.model, root_pos, root_rot, q, self._fk_bodies)
        return pos[:, self._slots], rot[:, self._slots]

    def bound_distances(self, pos, rot):
        """(N, P) capsule distances [m]: exact for capsule pairs, a lower bound otherwise."""
        # Segment start and direction in odom, components first: (3, N, L).
        start = (pos + (rot * self._seg_start[None, :, None, :]).sum(-1)).transpose(2, 0, 1)
        direc = (rot * self._seg_dir[None, :, None, :]).sum(-1).transpose(2, 0, 1)
        d = _segment_distances(start[:, :, self._ia], direc[:, :, self._ia],
                               start[:, :, self._ib], direc[:, :, self._ib])
        return d - self._rad[self._ia] - self._rad[self._ib]

    def _transform(self, li, pos, rot):
        return fcl.Transform(rot @ self._shape_rot[li], pos + rot @ self._shape_origin[li])

    def fcl_distance(self, pair, pos, rot):
        """fcl distance [m] (negative: penetration depth) of pair index ``pair`` at one sample
        (pos (L, 3), rot (L, 3, 3))."""
        i, j = self._ia[pair], self._ib[pair]
        oa, ob = self._objects[i], self._objects[j]
        oa.setTransform(self._transform(i, pos[i], rot[i]))
        ob.setTransform(self._transform(j, pos[j], rot[j]))
        d = fcl.distance(oa, ob, self._request, fcl.DistanceResult())
        if d <= 0.0:
            d = min(0.0, fcl.distance(oa, ob, self._signed, fcl.DistanceResult()))
        return float(d)

    def sparse_bound_distances(self, pos, rot, every, threshold):
        """(N, P) capsule distances [m] as bound_distances (but of link poses pos (L, 3, N),
        rot (L, 3, 3, N), sample axis last), computed on every ``every``-th
        sample (and the last) and wherever a cheap bound is below ``threshold`` [m]; and the
        (N, P) mask of the computed entries.

        Between two computed samples a pair's distance changes by at most the largest
        endpoint displacements of its two segments, summed per step (every point of a
        segment moves by at most the larger of its endpoints' moves), so for computed
        samples j < k < l: d_k >= max(d_j - D(j, k), d_l - D(k, l)). The entries not
        computed hold that bound, which is at least ``threshold``."""
        n = pos.shape[-1]
        # pos (L, 3, N), rot (L, 3, 3, N) components first; segments (3, N, L).
        start = (pos + np.einsum("lcmn,lm->lcn", rot, self._seg_start)).transpose(1, 2, 0)
        direc = np.einsum("lcmn,lm->lcn", rot, self._seg_dir).transpose(1, 2, 0)
        coarse = np.unique(np.append(np.arange(0, n, every), n - 1))
        ia, ib = self._ia, self._ib
        rad = self._rad[ia] + self._rad[ib]
        d = np.empty((n, len(self.pairs)))
        sc, dc = start[:, coarse], direc[:, coarse]
        d[coarse] = _segment_distances(sc[:, :, ia], dc[:, :, ia], sc[:, :, ib],
                                       dc[:, :, ib]) - rad
        end = start + direc
        step = np.maximum(np.sqrt((np.diff(start, axis=1) ** 2).sum(0)),
                          np.sqrt((np.diff(end, axis=1) ** 2).sum(0)))         # (N-1, L)
        moved = np.zeros((n, len(self.pairs)))
        moved[1:] = np.cumsum(step[:, ia] + step[:, ib], axis=0)
        idx = np.arange(n)
        right = coarse[np.minimum(np.searchsorted(coarse, idx), coarse.size - 1)]
        left = coarse[np.searchsorted(coarse, idx, side="right") - 1]
        bound = np.maximum(d[left] - (moved - moved[left]), d[right] - (moved[right] - moved))
        computed = np.zeros(d.shape, bool)
        computed[coarse] = True
        d[~computed] = bound[~computed]
        ks, ps = np.nonzero(~computed & (bound < threshold))
        if ks.size:
            d[ks, ps] = _segment_distances(start[:, ks, ia[ps]], direc[:, ks, ia[ps]],
                                           start[:, ks, ib[ps]], direc[:, ks, ib[ps]]) - rad[ps]
            computed[ks, ps] = True
        return d, computed

    def check(self, root_pos, root_rot, q, margin, every=1):
        """CollisionReport for N samples (root_pos (N, 3), root_rot (N, 3, 3), q (N, 36));
        entries whose bound is below ``margin`` + slack [m] are refined with fcl.

        every > 1: capsule distances on every ``every``-th sample only, and wherever the
        bound between them (sparse_bound_distances) is below margin + slack: the same
        failures and fcl calls as every = 1, with the minimum over the computed entries."""
        computed = None
        if every > 1 and root_pos.shape[0] > 2:
            pc, rc = self._terms.poses(np.ascontiguousarray(root_pos.T),
                                       np.ascontiguousarray(root_rot.transpose(1, 2, 0)),
                                       np.ascontiguousarray(q.T))
            pc, rc = pc[self._rows], rc[self._rows]
            d, computed = self.sparse_bound_distances(pc, rc, every, margin + self.slack)
            pos, rot = _SampleView(pc), _SampleView(rc)
        else:
            pos, rot = self.link_poses(root_pos, root_rot, q)
            d = self.bound_distances(pos, rot)
        exact = np.broadcast_to(self._pair_exact, d.shape).copy()
        if computed is not None:
            exact &= computed
        ks, ps = np.nonzero(~np.broadcast_to(self._pair_exact, d.shape)
                            & (d < margin + self.slack))
        for k, p in zip(ks.tolist(), ps.tolist()):
            d[k, p] = self.fcl_distance(p, pos[k], rot[k])
        exact[ks, ps] = True
        return CollisionReport(d, exact, self.pairs, int(ks.size), computed)
