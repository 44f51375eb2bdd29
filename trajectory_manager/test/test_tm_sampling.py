"""Cubic Hermite sampling: exact on cubics, accurate on smooth motion, hold rules, vectorised."""

import numpy as np
import pytest

from trajectory_manager import InvalidQuery, ceil_to_tick, make_trajectory, sample_trajectory
from trajectory_manager.sampling import hermite
from trajectory_manager.synthetic import arm_bump, arm_bump_trajectory

N_J = 36


def _cubic(t):
    """A different cubic per joint: p = a + b t + c t^2 + d t^3."""
    j = np.arange(N_J)[None, :]
    a, b, c, d = 0.01 * j, 0.2 - 0.01 * j, -0.3 + 0.02 * j, 0.15 - 0.005 * j
    t = t[:, None]
    return a + b * t + c * t**2 + d * t**3, b + 2 * c * t + 3 * d * t**2


def test_hermite_reproduces_a_cubic_exactly_on_a_non_uniform_grid():
    tfs = np.array([0.0, 0.005, 0.012, 0.02, 0.05, 0.3])
    pos, vel = _cubic(tfs)
    q = np.linspace(0.0, 0.3, 1001)
    p_exp, v_exp = _cubic(q)
    p, v = hermite(tfs, pos, vel, q)
    assert p.shape == (1001, N_J)
    np.testing.assert_allclose(p, p_exp, atol=1e-12)
    np.testing.assert_allclose(v, v_exp, atol=1e-10)


def test_hermite_hits_the_grid_samples():
    tfs = 0.005 * np.arange(50)
    pos, vel = _cubic(tfs)
    p, v = hermite(tfs, pos, vel, tfs)
    np.testing.assert_allclose(p, pos, atol=1e-13)
    np.testing.assert_allclose(v, vel, atol=1e-10)


def test_smooth_motion_at_1khz_within_tolerance_of_the_analytic_one():
    traj = arm_bump_trajectory("a", 1.0, duration=1.0, motion_duration=0.6, amplitude=0.3)
    times = 1.0 + 0.001 * np.arange(1001)
    s = sample_trajectory(traj, times)
    p_exp, v_exp = arm_bump(times, 1.0, 0.6, 0.3)
    assert s.valid.all()
    # Hermite error ~ h^4 max|q''''| / 384 = 0.005^4 * 0.3 (2 pi / 0.6)^4 / 384 ~ 6e-9 rad.
    assert np.max(np.abs(s.positions - p_exp)) < 1e-7
    assert np.max(np.abs(s.velocities - v_exp)) < 1e-4


def test_before_start_is_invalid_and_after_end_holds_the_final_sample():
    tfs = 0.005 * np.arange(11)
    pos, vel = _cubic(tfs)
    vel[-1] = 0.3  # even if the last velocity were not zero, after the end it is zero
    traj = make_trajectory("c", 2.0, tfs, pos, vel, 2.02, 2.05)
    s = sample_trajectory(traj, np.array([1.999, 2.0, 2.05, 2.2, 10.0]))
    np.testing.assert_array_equal(s.valid, [False, True, True, True, True])
    assert np.isnan(s.positions[0]).all() and np.isnan(s.velocities[0]).all()
    np.testing.assert_allclose(s.positions[2:], np.tile(pos[-1], (3, 1)), atol=1e-12)
    np.testing.assert_array_equal(s.velocities[3:], 0.0)


def test_nan_query_time_raises_with_the_value():
    traj = arm_bump_trajectory("a", 0.0)
    with pytest.raises(InvalidQuery, match="nan"):
        sample_trajectory(traj, np.array([0.1, np.nan]))


def test_ceil_to_tick_rounds_up_to_whole_ticks_and_keeps_exact_ticks():
    assert ceil_to_tick(0.2504, 0.001) == pytest.approx(0.251, abs=1e-12)
    assert ceil_to_tick(0.25, 0.001) == pytest.approx(0.25, abs=1e-12)
    assert ceil_to_tick(0.1 + 0.2, 0.001) == pytest.approx(0.3, abs=1e-12)
