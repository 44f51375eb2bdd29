"""measured_zmp / sole_cop / wrench_in_world: golden numbers."""

import numpy as np
import pytest

from h7_sim_bridge import InvalidReference, measured_zmp, sole_cop, wrench_in_world
from h7_description import quaternion_matrix

IDENT = np.array([[0, 0, 0, 1.0], [0, 0, 0, 1.0]])
SOLES = np.array([[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]])


def test_equal_load_zmp_between_feet():
    f = np.array([[0, 0, 200.0], [0, 0, 200.0]])
    zmp, valid = measured_zmp(SOLES, IDENT, f, np.zeros((2, 3)))
    assert valid
    np.testing.assert_allclose(zmp, [0, 0, 0], atol=1e-12)


def test_unequal_load_and_cop_offsets():
    # Left foot 300 N with its CoP 2 cm ahead (tau_y = -0.02 * 300), right 100 N at centre.
    f = np.array([[0, 0, 300.0], [0, 0, 100.0]])
    t = np.array([[0, -6.0, 0], [0, 0, 0]])
    zmp, valid = measured_zmp(SOLES, IDENT, f, t)
    assert valid
    np.testing.assert_allclose(zmp, [0.02 * 300 / 400, 0.1 * 200 / 400, 0], atol=1e-12)
    cop, ok = sole_cop(f, t)
    np.testing.assert_allclose(cop[0], [0.02, 0.0], atol=1e-12)
    assert ok.all()


def test_rotated_sole_frame():
    # Left sole yawed 90 deg: its +x is world +y; a CoP 1 cm along sole x is world +y.
    q = np.array([[0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)], [0, 0, 0, 1.0]])
    f = np.array([[0, 0, 100.0], [0, 0, 0]])
    t = np.array([[0, -1.0, 0], [0, 0, 0]])
    zmp, valid = measured_zmp(SOLES, q, f, t)
    np.testing.assert_allclose(zmp, [0, 0.11, 0], atol=1e-12)


def test_no_contact_is_flagged_and_finite():
    zmp, valid = measured_zmp(SOLES + [0.3, 0, 0], IDENT, np.zeros((2, 3)), np.zeros((2, 3)))
    assert not valid
    np.testing.assert_allclose(zmp, [0.3, 0, 0])


def test_vectorised_over_samples():
    n = 7
    f = np.tile([[0, 0, 200.0], [0, 0, 200.0]], (n, 1, 1))
    f[:, 1, 2] = np.linspace(0, 400, n)
    zmp, valid = measured_zmp(np.tile(SOLES, (n, 1, 1)), np.tile(IDENT, (n, 1, 1)), f,
                              np.zeros_like(f))
    assert zmp.shape == (n, 3) and valid.all()
    np.testing.assert_allclose(zmp[:, 1], 0.1 * (200 - f[:, 1, 2]) / (200 + f[:, 1, 2]))


def test_ground_height_and_horizontal_force():
    # Soles on a ground at z = 0.2; shear force must not move the ZMP at that height.
    soles = SOLES + [0, 0, 0.2]
    f = np.array([[30.0, 0, 200.0], [30.0, 0, 200.0]])
    zmp, _ = measured_zmp(soles, IDENT, f, np.zeros((2, 3)), ground_height=0.2)
    np.testing.assert_allclose(zmp, [0, 0, 0.2], atol=1e-12)


def test_wrench_in_world_moment_transfer():
    f_w, t_w = wrench_in_world([1.0, 0, 0], [0, 0, 0, 1.0], [0, 0, 10.0], [0, 0, 0])
    np.testing.assert_allclose(t_w, [0, -10.0, 0])


def test_quaternion_matrix_is_rotation():
    q = np.random.default_rng(0).normal(size=(5, 4))
    r = quaternion_matrix(q)
    np.testing.assert_allclose(r @ np.swapaxes(r, -1, -2), np.tile(np.eye(3), (5, 1, 1)),
                               atol=1e-12)


def test_bad_shape_raises_with_shape_in_message():
    with pytest.raises(InvalidReference, match=r"\(3, 3\)"):
        measured_zmp(np.zeros((3, 3)), IDENT, np.zeros((3, 3)), np.zeros((3, 3)))
