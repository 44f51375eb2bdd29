"""Analytic inverse kinematics of the H7's 6-DOF legs, vectorised over samples.

Joint order per leg (h7_description): hip yaw, hip roll, hip pitch, knee pitch, ankle pitch,
ankle roll, toe pitch (held at 0). The three hip axes meet at the hip point and the two ankle
axes meet at the ankle, so the leg has a closed-form solution: the knee from the hip-ankle
distance, the ankle roll and pitch from the hip seen from the foot, the hip angles from the
remaining rotation. The right leg's yaw and roll axes point the other way in the URDF (as in
the source model), so its yaw and roll angles are the mirrored ones.
"""

from dataclasses import dataclass

import numpy as np

import h7_description as h7

#: Sign of each leg joint's axis relative to the left leg's (+z, +x, +y, +y, +y, +x, +y).
_AXIS_SIGN = {"l": np.ones(6), "r": np.array([-1.0, -1.0, 1.0, 1.0, 1.0, -1.0])}


@dataclass(frozen=True)
class LegIKResult:
    """q: (N, 7) joint angles [rad] in leg order (toe = 0); ok: (N,) True where solved.

    Where ``ok`` is False the knee is clipped to the nearest reachable angle, so ``q`` stays
    finite but does not reach the sole pose.
    """

    q: np.ndarray
    ok: np.ndarray


@dataclass(frozen=True)
class _Prepared:
    """LegIK.prepare's result: ankle (N, 3) and hip offset (N, 3) in odom [m], the sole
    rotations (N, 3, 3) and root_rot^T sole_rot (N, 3, 3)."""

    ankle: np.ndarray
    hip: np.ndarray
    sole_rot: np.ndarray
    m: np.ndarray
    sign: np.ndarray = None  # (N, 6) axis signs when legs are stacked (stack_prepared)


class LegIK:
    """Closed-form IK of one leg; the dimensions come from h7_description.leg_geometry()."""

    def __init__(self, side, geometry=None):
        g = geometry or h7.leg_geometry()
        self.side = side
        self.hip = g.hip_for(side)  # root frame [m]
        thigh, shank = np.array(g.thigh), np.array(g.shank)
        if abs(thigh[1]) > 1e-12 or abs(shank[0]) > 1e-12 or abs(shank[1]) > 1e-12:
            raise ValueError(f"leg geometry not supported: thigh {thigh}, shank {shank}")
        self.thigh = thigh
        self.shank = shank
        self.a = float(np.linalg.norm(thigh))
        self.b = float(np.linalg.norm(shank))
        # Angle of the thigh behind the vertical (the H7's 20 mm knee offset).
        self.alpha = float(np.arctan2(-thigh[0], -thigh[2]))
        self.ankle_to_sole = np.array(g.ankle_to_sole)
        self.sign = _AXIS_SIGN[side]

    def solve(self, root_pos, root_rot, sole_pos, sole_rot):
        """Leg angles for N samples.

        root_pos (N, 3), root_rot (N, 3, 3): base_link pose in odom; sole_pos (N, 3),
        sole_rot (N, 3, 3): pose of this leg's sole frame in odom. Returns LegIKResult.
        """
        return self.solve_prepared(self.prepare(root_rot, sole_pos, sole_rot), root_pos)

    def prepare(self, root_rot, sole_pos, sole_rot):
        """The part of the solution that does not depend on the root position (the
        generator's iterations move only the root horizontally): pass it to
        ``solve_prepared`` with each new root_pos (N, 3)."""
        ankle = sole_pos - np.einsum("nij,j->ni", sole_rot, self.ankle_to_sole)
        hip = np.einsum("nij,j->ni", root_rot, self.hip)
        m = np.einsum("nji,njk->nik", root_rot, sole_rot)
        return _Prepared(ankle=ankle, hip=hip, sole_rot=sole_rot, m=m)

    def stack_prepared(self, other, mine, theirs):
        """One _Prepared for this leg's ``mine`` and the ``other`` LegIK's ``theirs``
        (rows: this leg's samples, then the other's), so that both legs are solved in one
        vectorised pass of solve_prepared (with the root positions stacked the same way).
        The legs must mirror each other (same segment lengths)."""
        if (self.a, self.b, self.alpha) != (other.a, other.b, other.alpha) or not (
                np.array_equal(self.ankle_to_sole, other.ankle_to_sole)
                and np.array_equal(self.thigh, other.thigh)
                and np.array_equal(self.shank, other.shank)):
            raise ValueError("legs of different geometry cannot be stacked")
        n, k = mine.ankle.shape[0], theirs.ankle.shape[0]
        return _Prepared(
            ankle=np.concatenate([mine.ankle, theirs.ankle]),
            hip=np.concatenate([mine.hip, theirs.hip]),
            sole_rot=np.concatenate([mine.sole_rot, theirs.sole_rot]),
            m=np.concatenate([mine.m, theirs.m]),
            sign=np.concatenate([np.broadcast_to(self.sign, (n, 6)),
                                 np.broadcast_to(other.sign, (k, 6))]))

    def solve_prepared(self, prep, root_pos):
        """LegIKResult for the root positions (N, 3) [m] of a ``prepare``d sole and root
        rotation."""
        sole_rot, m = prep.sole_rot, prep.m
        hip = root_pos + prep.hip
        ankle = prep.ankle
        # Hip seen from the ankle, in the foot frame.
        r = np.einsum("nji,nj->ni", sole_rot, hip - ankle)
        c = np.linalg.norm(r, axis=1)
        cos_rel = (c * c - self.a ** 2 - self.b ** 2) / (2 * self.a * self.b)
        ok = (cos_rel <= 1.0) & (cos_rel >= -1.0) & np.all(np.isfinite(r), axis=1)
        q4 = self.alpha + np.arccos(np.clip(cos_rel, -1.0, 1.0))
        q6 = np.arctan2(r[:, 1], r[:, 2])
        # w = Ry(-q4) thigh + shank, in the x-z plane of the ankle pitch link.
        ck, sk = np.cos(q4), np.sin(q4)
        tx, tz = self.thigh[0], self.thigh[2]
        wx = tx * ck - tz * sk
        wz = tx * sk + tz * ck + self.shank[2]
        q5 = np.arctan2(wx, wz) - np.arctan2(-r[:, 0], -np.hypot(r[:, 1], r[:, 2]))
        q5 = (q5 + np.pi) % (2 * np.pi) - np.pi
        # Remaining rotation Rz(q1) Rx(q2) Ry(q3 + q4 + q5) = root_rot^T sole_rot Rx(-q6).
        c6, s6 = np.cos(q6), np.sin(q6)
        # Column mixing for m @ Rx(-q6): columns 1 and 2 rotate.
        m1 = c6[:, None] * m[:, :, 1] - s6[:, None] * m[:, :, 2]
        n21 = m1[:, 2]
        n01, n11 = m1[:, 0], m1[:, 1]
        n20, n22 = m[:, 2, 0], c6 * m[:, 2, 2] + s6 * m[:, 2, 1]
        q2 = np.arcsin(np.clip(n21, -1.0, 1.0))
        q1 = np.arctan2(-n01, n11)
        pitch = np.arctan2(-n20, n22)
        q3 = pitch - q4 - q5
        q3 = (q3 + np.pi) % (2 * np.pi) - np.pi
        q = np.stack([q1, q2, q3, q4, q5, q6], axis=1) * (self.sign if prep.sign is None
                                                          else prep.sign)
        q = np.concatenate([q, np.zeros((q.shape[0], 1))], axis=1)
        return LegIKResult(q=q, ok=ok)
