"""The referenced base attitude and the tilt from it (h7_description.attitude)."""

import math

import numpy as np
import pytest

import h7_description as hd


def _rot(axis, angle):
    k = np.zeros((3, 3))
    x, y, z = np.asarray(axis, float) / np.linalg.norm(axis)
    k[0, 1], k[0, 2], k[1, 2] = -z, y, -x
    k[1, 0], k[2, 0], k[2, 1] = z, -y, x
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * k @ k


def test_yaw_never_enters():
    r = _rot((1, 0, 0), 0.2) @ _rot((0, 1, 0), 0.1)
    for yaw in (0.0, 1.0, -2.5):
        turned = _rot((0, 0, 1), yaw) @ r
        assert hd.tilt_from(turned, np.eye(3)) == pytest.approx(hd.tilt_from(r, np.eye(3)),
                                                                abs=1e-12)
        assert hd.tilt_from(turned, r) == pytest.approx(0.0, abs=1e-7)


def test_the_lower_sole_flat_gives_the_base_attitude():
    """A base pitched 0.3 rad on its stance sole sees that sole turned -0.3 rad; the swing
    sole above it, turned otherwise, does not count."""
    base = _rot((0, 1, 0), 0.3)
    stance_in_base = base.T                       # the sole flat in the world
    swing_in_base = _rot((1, 0, 0), 0.5)
    pos = np.array([[0.0, 0.1, -0.55], [0.0, -0.1, -0.45]])
    att = hd.referenced_base_attitude(pos, np.stack([stance_in_base, swing_in_base]))
    np.testing.assert_allclose(att, base, atol=1e-12)
    assert hd.tilt_from(base, att) == pytest.approx(0.0, abs=1e-7)
    assert hd.tilt_from(_rot((0, 1, 0), 0.5), att) == pytest.approx(0.2)


def test_tilt_of_a_quaternion_vectorised_and_nan_for_garbage():
    def about_x(deg):
        a = math.radians(deg) / 2
        return (math.sin(a), 0.0, 0.0, math.cos(a))

    q = np.array([about_x(d) for d in (0, 10, 30, 19)])
    np.testing.assert_allclose(np.degrees(hd.tilt_of(q)), [0, 10, 30, 19], atol=1e-9)
    assert hd.tilt_of(2.0 * np.array(about_x(30))) == pytest.approx(math.radians(30))
    bad = hd.tilt_of([[0.0, 0.0, 0.0, 0.0], [math.nan, 0.0, 0.0, 1.0], [0, 0, 0, 1.0]])
    assert np.isnan(bad[:2]).all() and bad[2] == 0.0
    # The same angle as the tilt from an upright reference.
    r = hd.quaternion_matrix(about_x(25))
    assert hd.tilt_of(about_x(25)) == pytest.approx(hd.tilt_from(r, np.eye(3)))
