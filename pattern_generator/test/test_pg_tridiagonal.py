"""The banded solvers of Eq. 6 agree with dense linear algebra."""

import numpy as np
import pytest

from pattern_generator.tridiagonal import eq6_coefficients, solve_correction, thomas


def _dense_eq6(k, dt):
    n = k.size
    a, b, c = eq6_coefficients(k, dt)
    m = np.zeros((n, n))
    for i in range(1, n - 1):
        m[i, i - 1], m[i, i], m[i, i + 1] = a[i], b[i], c[i]
    return m


def test_thomas_matches_dense_solve():
    rng = np.random.default_rng(0)
    n = 50
    lower, upper = rng.uniform(-1, 0, n), rng.uniform(-1, 0, n)
    diag = 3 + rng.uniform(0, 1, n)
    rhs = rng.normal(size=(n, 2))
    dense = np.diag(diag) + np.diag(lower[1:], -1) + np.diag(upper[:-1], 1)
    assert np.allclose(thomas(lower, diag, upper, rhs), np.linalg.solve(dense, rhs), atol=1e-12)


def test_paper_boundary_is_exact_tridiagonal_solve():
    rng = np.random.default_rng(1)
    n, dt = 300, 0.005
    k = 0.06 + 0.01 * rng.uniform(size=n)
    e = rng.normal(scale=1e-3, size=(n, 2))
    x = solve_correction(k, e, dt, fixed=1)
    m = _dense_eq6(k, dt)[1:-1, 1:-1]
    assert x[0] == pytest.approx([0, 0]) and x[-1] == pytest.approx([0, 0])
    assert np.allclose(x[1:-1], np.linalg.solve(m, e[1:-1]), atol=1e-12)
    # Every interior ZMP equation holds exactly.
    a, b, c = eq6_coefficients(k, dt)
    res = a[1:-1, None] * x[:-2] + b[1:-1, None] * x[1:-1] + c[1:-1, None] * x[2:] - e[1:-1]
    assert np.abs(res).max() < 1e-12


def test_velocity_boundary_is_least_squares():
    rng = np.random.default_rng(2)
    n, dt = 200, 0.005
    k = np.full(n, 0.06)
    e = np.cumsum(rng.normal(scale=1e-4, size=(n, 2)), axis=0)
    x = solve_correction(k, e, dt, fixed=2)
    assert np.all(x[:2] == 0)
    assert np.allclose(x[-1], x[-2])
    # Dense least squares of the same problem: unknowns x_2..x_{n-2}, x_{n-1} = x_{n-2},
    # rest after the end; equations of samples 1..n-1.
    a, b, c = eq6_coefficients(k, dt)
    m = n - 3
    A = np.zeros((n - 1, m))
    for i in range(1, n):
        for coef, j in ((a[i], i - 1), (b[i], i), (c[i], i + 1)):
            col = min(max(j - 2, -1), m - 1)
            if col >= 0:
                A[i - 1, col] += coef
    u = np.linalg.lstsq(A, e[1:], rcond=None)[0]
    assert np.allclose(x[2:-1], u, atol=1e-10)


def test_consistent_error_is_corrected_exactly():
    # If e is the Eq. 5 image of an offset that satisfies the boundary conditions, the
    # least-squares solution recovers that offset.
    n, dt = 400, 0.005
    t = dt * np.arange(n)
    k = np.full(n, 0.06)
    s = np.clip(t / t[-50], 0, 1)
    xe = np.stack([(s ** 3) * (10 - 15 * s + 6 * s * s) * 0.01, np.sin(np.pi * s) ** 4 * 0.01],
                  axis=1)
    xe[:2] = 0
    a, b, c = eq6_coefficients(k, dt)
    e = np.zeros_like(xe)
    e[1:-1] = a[1:-1, None] * xe[:-2] + b[1:-1, None] * xe[1:-1] + c[1:-1, None] * xe[2:]
    e[-1] = xe[-1] + 0 * xe[-1]  # at rest after the end
    x = solve_correction(k, e, dt, fixed=2)
    assert np.abs(x - xe).max() < 1e-6


def test_bad_boundary_mode():
    with pytest.raises(ValueError):
        solve_correction(np.ones(10), np.zeros((10, 2)), 0.005, fixed=3)


def _dense_system(k, alpha, dt, held, shift, weights):
    """The fixed=2 least-squares system written out densely: unknowns x_2 .. x_{n-1-held}
    (the held samples share the last), then the shift amplitudes."""
    n = k.shape[0]
    m = n - 2 - max(held, 1)
    a = -k / dt ** 2
    b = alpha - 2 * a
    cols = m + (0 if shift is None else shift.shape[1])
    A = np.zeros((n - 1, cols))
    for r, i in enumerate(range(1, n)):
        for coef, j in ((a[i], i - 1), (b[i], i), (a[i], i + 1)):
            if j >= 2:
                A[r, min(j - 2, m - 1)] += coef
        if shift is not None:
            A[r, m:] = -shift[i]
    w = np.sqrt(weights[1:])[:, None]
    return A * w, w, m


@pytest.mark.parametrize("held", [0, 4])
def test_held_shift_sensitivity_and_weights_are_the_weighted_least_squares(held):
    rng = np.random.default_rng(8)
    n = 120
    k = rng.uniform(0.03, 0.06, n)
    alpha = rng.uniform(0.8, 0.9, n)
    e = rng.normal(0.0, 0.01, (n, 2))
    weights = np.ones(n)
    weights[-1] = 30.0
    shift = None
    if held:
        shift = np.clip((np.arange(n) - 80) / 20.0, 0.0, 1.0)[:, None]
    out = solve_correction(k, e, 0.005, 2, held=held, shift=shift, alpha=alpha,
                           weights=weights)
    A, w, m = _dense_system(k, alpha, 0.005, held, shift, weights)
    ref = np.linalg.lstsq(A, e[1:] * w, rcond=None)[0]
    x = out[0] if held else out
    np.testing.assert_allclose(x[2:2 + m], ref[:m], atol=1e-9)
    np.testing.assert_allclose(x[2 + m:], np.broadcast_to(ref[m - 1], x[2 + m:].shape),
                               atol=1e-9)
    assert np.all(x[:2] == 0.0)
    if held:
        np.testing.assert_allclose(out[1], ref[m:], atol=1e-7)
