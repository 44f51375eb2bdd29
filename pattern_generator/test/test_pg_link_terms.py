"""link_terms: the per-level link evaluation agrees with kinematics.forward_kinematics, and its
spin momentum (angular velocities from the joint rates) with spin_momentum's (differences of
the link rotations)."""

import numpy as np
import pytest

import h7_description as h7
from pattern_generator.kinematics import (com_positions, forward_kinematics, leg_bodies,
                                          load_robot_model)
from pattern_generator.link_terms import (LinkTerms, first_derivative_last, rigid_spin,
                                          root_angular_velocity, second_derivative_last)
from pattern_generator.multibody_zmp import first_derivative, second_derivative, spin_momentum
from pattern_generator.rotations import rpy_to_matrix

DT = 0.005


def _motion(n=300, seed=4):
    rng = np.random.default_rng(seed)
    t = DT * np.arange(n)
    f = rng.uniform(0.3, 1.2, (3, 36))
    q = h7.reset_pose_array() + (0.2 * np.sin(2 * np.pi * f[0] * t[:, None] + f[1])
                                 * f[2])
    rpy = 0.1 * np.sin(np.outer(t, [1.1, 0.7, 0.5]) * 2 * np.pi)
    pos = np.column_stack([0.1 * t, 0.02 * np.sin(3 * t), 0.55 + 0.01 * np.cos(4 * t)])
    return pos, rpy_to_matrix(rpy), q


@pytest.mark.parametrize("which", ["legs", "all"])
def test_poses_and_coms_match_forward_kinematics(which):
    model = load_robot_model()
    bodies = leg_bodies(model) if which == "legs" else list(range(1, len(model.bodies)))
    pos, rot, q = _motion()
    terms = LinkTerms(model, bodies)
    p, r, com, _ = terms.evaluate(pos.T.copy(), rot.transpose(1, 2, 0).copy(),
                                  np.zeros((3, q.shape[0])), q.T.copy(), np.zeros(q.T.shape))
    ref_pos, ref_rot = forward_kinematics(model, pos, rot, q, bodies)
    ref_com = com_positions(model, ref_pos, ref_rot, bodies)
    sel = [0] + [b for b in bodies if b]
    for i, b in enumerate(sel):
        row = terms.slot[b]
        np.testing.assert_allclose(p[row].T, ref_pos[:, i], atol=1e-12)
        np.testing.assert_allclose(r[row].transpose(2, 0, 1), ref_rot[:, i], atol=1e-12)
        if b:
            np.testing.assert_allclose(com[row - 1].T, ref_com[:, i], atol=1e-12)
    p2, r2 = terms.poses(pos.T.copy(), rot.transpose(1, 2, 0).copy(), q.T.copy())
    np.testing.assert_array_equal(p2, p)
    np.testing.assert_array_equal(r2, r)


def test_spin_from_joint_rates_matches_rotation_differences():
    model = load_robot_model()
    bodies = list(range(1, len(model.bodies)))
    pos, rot, q = _motion()
    rc = rot.transpose(1, 2, 0).copy()
    w = root_angular_velocity(rc, DT)
    qt = q.T.copy()
    _, _, _, spin = LinkTerms(model, bodies).evaluate(pos.T.copy(), rc, w, qt,
                                                      first_derivative_last(qt, DT))
    inertias = np.stack([b.inertia for b in model.bodies])
    spin = spin + rigid_spin(rc, inertias[0], w)
    _, ref_rot = forward_kinematics(model, pos, rot, q)
    ref = spin_momentum(ref_rot, inertias, DT)
    # Two discretisations of the same angular velocities: O(dt^2) apart inside the grid.
    inner = slice(2, -2)
    scale = np.abs(ref[inner]).max()
    assert scale > 1e-3
    assert np.abs(spin.T[inner] - ref[inner]).max() < 1e-3 * scale


def test_root_angular_velocity_of_a_constant_rate_turn():
    t = DT * np.arange(50)
    rpy = np.column_stack([np.zeros_like(t), np.zeros_like(t), 0.8 * t])
    w = root_angular_velocity(rpy_to_matrix(rpy).transpose(1, 2, 0).copy(), DT)
    np.testing.assert_allclose(w[2], 0.8, rtol=1e-4)
    np.testing.assert_allclose(w[:2], 0.0, atol=1e-12)


def test_derivatives_along_the_last_axis_match_axis_0():
    x = np.random.default_rng(2).normal(size=(40, 3))
    np.testing.assert_allclose(first_derivative_last(x.T, DT).T, first_derivative(x, DT))
    np.testing.assert_allclose(second_derivative_last(x.T, DT).T, second_derivative(x, DT))


def test_non_principal_axis_is_refused():
    model = load_robot_model()
    b = model.bodies[2]
    bent = type(b)(**{**b.__dict__, "axis": np.array([0.6, 0.0, 0.8])})
    bodies = list(model.bodies)
    bodies[2] = bent
    with pytest.raises(ValueError, match="not principal"):
        LinkTerms(type(model)(tuple(bodies), model.frames), [2])
