"""ZMP distribution: CoPs inside the soles, force shares that put the net ZMP on the command."""

import numpy as np
import pytest

from online_balancer import clip_to_sole, distribute

HL, HW, M = 0.12, 0.065, 0.01


def test_command_inside_one_sole_loads_that_sole_alone_at_the_command():
    # Left sole frame: the point 2 cm ahead of its centre; right sole frame: 0.18 m to its left.
    zmp = np.array([[0.02, 0.0], [0.02, 0.18]])
    cop, share = distribute(zmp, [True, True], HL, HW, M)
    np.testing.assert_allclose(share, [1.0, 0.0])
    np.testing.assert_allclose(cop[0], [0.02, 0.0])


def test_command_between_the_feet_is_split_by_distance():
    zmp = np.array([[0.0, -0.06], [0.0, 0.12]])   # 6 cm right of the left sole centre
    cop, share = distribute(zmp, [True, True], HL, HW, M)
    d_l, d_r = 0.06 - (HW - M), 0.12 - (HW - M)
    np.testing.assert_allclose(share, [d_r / (d_l + d_r), d_l / (d_l + d_r)])
    assert share.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(cop, [[0.0, -(HW - M)], [0.0, HW - M]])


def test_one_loaded_sole_takes_everything_clipped_inside():
    cop, share = distribute(np.array([[0.5, 0.5], [0.0, 0.0]]), [False, True], HL, HW, M)
    np.testing.assert_allclose(share, [0.0, 1.0])
    assert np.all(np.abs(cop[:, 0]) <= HL - M) and np.all(np.abs(cop[:, 1]) <= HW - M)


def test_no_loaded_sole_has_no_share():
    _, share = distribute(np.zeros((2, 2)), [False, False], HL, HW, M)
    np.testing.assert_array_equal(share, 0.0)


def test_clip_keeps_the_margin():
    out = clip_to_sole(np.array([[1.0, -1.0]]), HL, HW, M)
    np.testing.assert_allclose(out, [[HL - M, -(HW - M)]])
