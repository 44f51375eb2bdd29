"""The multibody ZMP of Eq. 1 agrees with one computed from Pinocchio's inverse dynamics."""

import numpy as np
import pinocchio as pin

import h7_description as h7
from pattern_generator.kinematics import com_positions, forward_kinematics, load_robot_model
from pattern_generator.multibody_zmp import GRAVITY, multibody_zmp, spin_momentum
from pattern_generator.rotations import rpy_to_matrix


def _smooth(t, rng, n, amp):
    """Sums of sinusoids (len(t), n) with analytic first and second derivatives."""
    f = rng.uniform(0.3, 1.5, (3, n))
    ph = rng.uniform(0, 2 * np.pi, (3, n))
    a = rng.uniform(-amp, amp, (3, n))
    w = 2 * np.pi * f
    arg = w[None] * t[:, None, None] + ph[None]
    x = (a * np.sin(arg)).sum(1)
    v = (a * w * np.cos(arg)).sum(1)
    acc = (-a * w * w * np.sin(arg)).sum(1)
    return x, v, acc


def test_multibody_zmp_matches_pinocchio_rnea():
    rng = np.random.default_rng(11)
    dt = 0.005
    t = dt * np.arange(400)
    model = load_robot_model()
    pm = h7.load_pinocchio()
    pm.gravity.linear = np.array([0.0, 0.0, -GRAVITY])
    data = pm.createData()
    q0 = h7.reset_pose_array()
    qj, vj, aj = _smooth(t, rng, 36, 0.15)
    qj = qj + q0
    pr, vr, ar = _smooth(t, rng, 3, 0.03)
    pr = pr + [0.0, 0.0, 0.52]
    # Root orientation: a small roll-pitch-yaw motion (the rotational terms matter).
    def rot_at(tt):
        return rpy_to_matrix(_smooth(np.atleast_1d(tt), np.random.default_rng(12), 3, 0.1)[0])

    rot = rot_at(t)
    pos, r = forward_kinematics(model, pr, rot, qj)
    com = com_positions(model, pos, r)
    spin = spin_momentum(r, np.stack([b.inertia for b in model.bodies]), dt)
    zmp = multibody_zmp(com, model.masses, spin, dt).zmp
    # Pinocchio: free-flyer velocity/acceleration in the root's local frame from the
    # analytic derivatives (the angular ones by finite differences of the rotation on a
    # fine grid, which is exact enough).
    errs = []
    for k in range(5, 395, 13):
        h = 1e-4
        q = pin.neutral(pm)
        v = np.zeros(pm.nv)
        a = np.zeros(pm.nv)
        q[:3] = pr[k]
        q[3:7] = pin.Quaternion(rot[k]).coeffs()
        rm, rc, rp_ = rot_at(t[k] - h)[0], rot_at(t[k])[0], rot_at(t[k] + h)[0]
        w0 = pin.log3(rm.T @ rc) / h
        w1 = pin.log3(rc.T @ rp_) / h
        w_local = 0.5 * (w0 + w1)
        wdot_local = (w1 - w0) / h
        v_lin = rc.T @ vr[k]
        v[:3] = v_lin
        v[3:6] = w_local
        # Spatial acceleration of the free flyer: a_lin (local) = R^T a - w x v_local.
        a[:3] = rc.T @ ar[k] - np.cross(w_local, v_lin)
        a[3:6] = wdot_local
        for i, name in enumerate(h7.JOINT_NAMES):
            jid = pm.getJointId(name)
            q[pm.joints[jid].idx_q] = qj[k, i]
            v[pm.joints[jid].idx_v] = vj[k, i]
            a[pm.joints[jid].idx_v] = aj[k, i]
        tau = pin.rnea(pm, data, q, v, a)
        f_local = pin.Force(tau[:6])
        f_world = pin.SE3(rc, pr[k]).act(f_local)
        zx = -f_world.angular[1] / f_world.linear[2]
        zy = f_world.angular[0] / f_world.linear[2]
        errs.append(np.hypot(zx - zmp[k, 0], zy - zmp[k, 1]))
    # Rotations of the legs and arms are strong here, so this checks the spin terms too.
    assert max(errs) < 1e-4, max(errs)


def test_static_robot_zmp_is_com_projection():
    model = load_robot_model()
    n = 20
    q = np.tile(h7.reset_pose_array(), (n, 1))
    pos, r = forward_kinematics(model, np.tile([0.1, -0.2, 0.52], (n, 1)),
                                np.tile(np.eye(3), (n, 1, 1)), q)
    com = com_positions(model, pos, r)
    spin = spin_momentum(r, np.stack([b.inertia for b in model.bodies]), 0.005)
    zmp = multibody_zmp(com, model.masses, spin, 0.005).zmp
    c = (model.masses[:, None] * com[0]).sum(0) / model.total_mass
    assert np.allclose(zmp, c[:2], atol=1e-12)
