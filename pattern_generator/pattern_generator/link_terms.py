"""What Eq. 1 needs of a set of links, for N samples at once: each link's centre of mass and
the links' total spin angular momentum.

The bodies are processed one tree level at a time, and within a level all links turning
about the same principal axis together (the H7's left and right legs and arms mirror each
other, so a level is usually one pair): one numpy pass then covers both legs. Arrays keep
the sample axis last, components first (pos (B, 3, N), rotations (B, 3, 3, N)), so every
operation is one contiguous pass over N.

Angular velocities come from the joint rates, w_child = w_parent + axis_world * qd (the
finite-difference joint rates of the sample grid, as Pinocchio's RNEA gets them), instead of
differentiating every link's rotation matrix: two operations per link instead of a
(N, 3, 3) finite difference and three contractions. The spin of link i is
h_i = R_i I_i R_i^T w_i about its COM.
"""

import numpy as np


def first_derivative_last(x, dt):
    """dx/dt along the last axis (central, second-order one-sided at the ends), as
    multibody_zmp.first_derivative does along axis 0."""
    d = np.empty_like(x)
    d[..., 1:-1] = (x[..., 2:] - x[..., :-2]) / (2 * dt)
    d[..., 0] = (-3 * x[..., 0] + 4 * x[..., 1] - x[..., 2]) / (2 * dt)
    d[..., -1] = (3 * x[..., -1] - 4 * x[..., -2] + x[..., -3]) / (2 * dt)
    return d


def second_derivative_last(x, dt):
    """d2x/dt2 along the last axis (as multibody_zmp.second_derivative along axis 0)."""
    a = np.empty_like(x)
    a[..., 1:-1] = (x[..., 2:] - 2 * x[..., 1:-1] + x[..., :-2]) / (dt * dt)
    a[..., 0] = (2 * x[..., 0] - 5 * x[..., 1] + 4 * x[..., 2] - x[..., 3]) / (dt * dt)
    a[..., -1] = (2 * x[..., -1] - 5 * x[..., -2] + 4 * x[..., -3] - x[..., -4]) / (dt * dt)
    return a


def root_angular_velocity(rot, dt):
    """World angular velocity (3, N) [rad/s] of rotations (3, 3, N): the skew part of
    dR/dt R^T (finite differences along N)."""
    rdot = first_derivative_last(rot, dt)
    w = np.einsum("imn,jmn->ijn", rdot, rot)
    return 0.5 * np.stack([w[2, 1] - w[1, 2], w[0, 2] - w[2, 0], w[1, 0] - w[0, 1]])


class LinkTerms:
    """COMs and spin momentum of ``bodies`` (indices into model.bodies, each one's parent
    the root or in the list) of a kinematics.RobotModel, the root pose given per sample.
    Every joint axis must be a principal axis of its link (true of the H7)."""

    def __init__(self, model, bodies):
        self.model = model
        self.bodies = list(bodies)
        slot = {0: 0}
        depth = {0: 0}
        for b in self.bodies:
            depth[b] = depth[model.bodies[b].parent] + 1
        keyed = []
        for b in self.bodies:
            axis = model.bodies[b].axis
            k = int(np.argmax(np.abs(axis)))
            if abs(abs(axis[k]) - 1.0) > 1e-12:
                raise ValueError(f"{model.bodies[b].name}: joint axis {axis} is not principal")
            keyed.append((depth[b], k, b))
        keyed.sort()
        order = [b for _, _, b in keyed]
        for i, b in enumerate(order):
            slot[b] = i + 1
        self.order = order
        self.slot = slot  # body index -> row in the pos/rot arrays (root = 0)
        self.groups = []
        i = 0
        while i < len(keyed):
            j = i
            while j < len(keyed) and keyed[j][:2] == keyed[i][:2]:
                j += 1
            members = [b for _, _, b in keyed[i:j]]
            bs = [model.bodies[b] for b in members]
            k = keyed[i][1]
            inertia = np.stack([b.inertia for b in bs])
            diagonal = np.count_nonzero(inertia - inertia * np.eye(3)) == 0
            parents = np.array([slot[b.parent] for b in bs])
            # Rows are contiguous; so are the parents of a chain level (views, no copies).
            contiguous = np.all(np.diff(parents) == 1)
            self.groups.append(dict(
                rows=np.arange(i + 1, j + 1),
                slice=slice(i + 1, j + 1), com_slice=slice(i, j),
                parents=parents, from_root=bool(np.all(parents == 0)),
                parent_index=(slice(parents[0], parents[-1] + 1) if contiguous
                              else (slice(0, 1) if np.all(parents == 0) else parents)),
                joints=np.array([b.joint_index for b in bs]),
                k=k, a=(k + 1) % 3, b=(k + 2) % 3,
                sign=np.array([np.sign(b.axis[k]) for b in bs])[:, None],
                origin=np.stack([b.origin for b in bs]),
                com=np.stack([b.com for b in bs]),
                inertia_diag=np.diagonal(inertia, axis1=1, axis2=2)[:, :, None]
                if diagonal else None,
                inertia=inertia))
            i = j
        self.masses = np.array([model.bodies[b].mass for b in order])

    def poses(self, root_pos, root_rot, q):
        """Poses of the bodies for N samples: pos (B+1, 3, N) [m], rot (B+1, 3, 3, N) in
        odom, rows in ``self.slot`` order (root first); arguments as in ``evaluate``."""
        n = root_pos.shape[-1]
        nb = len(self.order) + 1
        pos = np.empty((nb, 3, n))
        rot = np.empty((nb, 3, 3, n))
        pos[0], rot[0] = root_pos, root_rot
        for g in self.groups:
            rows, par = g["slice"], g["parent_index"]
            pr = rot[par]
            if g["from_root"]:
                pos[rows] = pos[0] + np.einsum("imn,gm->gin", rot[0], g["origin"])
            else:
                pos[rows] = pos[par] + np.einsum("gimn,gm->gin", pr, g["origin"])
            angle = q[g["joints"]]
            s = (np.sin(angle) * g["sign"])[:, None]
            c = np.cos(angle)[:, None]
            k, a, b = g["k"], g["a"], g["b"]
            r = rot[rows]
            r[:, :, k] = pr[:, :, k]
            r[:, :, a] = c * pr[:, :, a] + s * pr[:, :, b]
            r[:, :, b] = c * pr[:, :, b] - s * pr[:, :, a]
        return pos, rot

    def evaluate(self, root_pos, root_rot, root_w, q, qd):
        """Poses, COMs and spin of the bodies for N samples.

        root_pos (3, N) [m], root_rot (3, 3, N), root_w (3, N) [rad/s] world angular
        velocity of the root; q, qd (36, N) joint angles [rad] and rates [rad/s]
        (h7_description.JOINT_NAMES rows; only the bodies' joints are read).
        Returns (pos (B+1, 3, N), rot (B+1, 3, 3, N), com (B, 3, N), spin (3, N)), rows of
        pos/rot in ``self.slot`` order (root first), com in ``self.order``.
        """
        n = root_pos.shape[-1]
        nb = len(self.order) + 1
        pos = np.empty((nb, 3, n))
        rot = np.empty((nb, 3, 3, n))
        w = np.empty((nb, 3, n))
        com = np.empty((nb - 1, 3, n))
        spin = np.zeros((3, n))
        pos[0], rot[0], w[0] = root_pos, root_rot, root_w
        for g in self.groups:
            rows, par = g["slice"], g["parent_index"]
            pr = rot[par]                          # (G, 3, 3, N), a view for a chain
            if g["from_root"]:
                p = pos[0] + np.einsum("imn,gm->gin", rot[0], g["origin"])
            else:
                p = pos[par] + np.einsum("gimn,gm->gin", pr, g["origin"])
            angle = q[g["joints"]]                                  # (G, N)
            s = (np.sin(angle) * g["sign"])[:, None]
            c = np.cos(angle)[:, None]
            k, a, b = g["k"], g["a"], g["b"]
            r = rot[rows]                          # written in place
            r[:, :, k] = pr[:, :, k]
            r[:, :, a] = c * pr[:, :, a] + s * pr[:, :, b]
            r[:, :, b] = c * pr[:, :, b] - s * pr[:, :, a]
            ww = w[rows]
            np.add(w[par], pr[:, :, k] * (g["sign"] * qd[g["joints"]])[:, None], out=ww)
            pos[rows] = p
            com[g["com_slice"]] = p + np.einsum("gimn,gm->gin", r, g["com"])
            wb = np.einsum("gimn,gin->gmn", r, ww)                  # R^T w, (G, 3, N)
            if g["inertia_diag"] is not None:
                iw = g["inertia_diag"] * wb
            else:
                iw = np.einsum("gml,gln->gmn", g["inertia"], wb)
            spin += np.einsum("gimn,gmn->in", r, iw)
        return pos, rot, com, spin


def rigid_spin(rot, inertia, w):
    """Spin (3, N) of one body with rotations (3, 3, N), inertia (3, 3) about its COM in
    body axes and world angular velocity w (3, N)."""
    wb = np.einsum("imn,in->mn", rot, w)
    return np.einsum("imn,mn->in", rot, inertia @ wb)
