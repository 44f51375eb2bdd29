"""The balancer's desired-ZMP buffer: interpolation, replacement from a later message, gaps."""

import numpy as np
import pytest

from h7_sim_bridge.balancer_reference import BalancerReferenceBuffer
from h7_sim_bridge.errors import InvalidReference


def _z(t):
    return np.stack([t, 2 * t, -0.5 + 0 * t], axis=1)


def test_interpolates_and_a_later_message_replaces_from_its_start():
    b = BalancerReferenceBuffer(max_gap=0.05)
    t = 0.005 * np.arange(5)
    b.insert(t, _z(t))
    np.testing.assert_allclose(b.at(0.0075), [0.0075, 0.015, -0.5])
    t2 = 0.01 + 0.005 * np.arange(3)
    b.insert(t2, _z(t2) + 1.0)
    np.testing.assert_allclose(b.at(0.01), [1.01, 1.02, 0.5])
    np.testing.assert_allclose(b.at(0.005), [0.005, 0.01, -0.5])


def test_no_reference_far_from_any_sample():
    b = BalancerReferenceBuffer(max_gap=0.05)
    assert b.at(1.0) is None
    b.insert(np.array([1.0, 1.2]), _z(np.array([1.0, 1.2])))
    assert b.at(1.1) is None and b.at(1.3) is None and b.at(1.24) is not None
    b.discard_before(1.25)
    assert b.at(1.0) is None and b.at(1.24) is not None  # the last sample before stays


@pytest.mark.parametrize("t,z", [(np.array([0.0, 0.0]), np.zeros((2, 3))),
                                 (np.array([0.0]), np.zeros((1, 2))),
                                 (np.array([np.nan]), np.zeros((1, 3)))])
def test_bad_reference_is_refused(t, z):
    with pytest.raises(InvalidReference):
        BalancerReferenceBuffer().insert(t, z)
