"""The linear correction of the torso path (paper Eqs. 4-6).

Moving every link horizontally by x_e changes the ZMP by x_e - k x_e'' (Eq. 5) with
k = sum m z / sum m (z'' + g). Discretised by Eq. 6 on the sample grid this is a tridiagonal
system. ``solve_correction`` solves it for the ZMP error e (desired minus current):

* ``fixed=1`` (the paper): x_e = 0 at the first and the last sample, every interior equation
  exact; a tridiagonal solve (LAPACK via scipy.linalg.solve_banded).
* ``fixed=2``: x_e = 0 on the first two samples, so that the correction changes neither
  position nor velocity at the connection time, and zero velocity at the end with a free
  final position, so the robot comes to rest wherever its centre of mass stands above the
  final desired ZMP. The system then has one more equation than unknowns; it is solved in
  the least-squares sense through its pentadiagonal normal equations
  (scipy.linalg.solveh_banded), which spreads the unavoidable error over the time constant
  sqrt(k) after the connection instead of one sample.

``thomas`` is a plain reference implementation used by the tests.
"""

import functools

import numpy as np
from scipy.linalg import solve_banded, solveh_banded


def eq6_coefficients(k, dt, alpha=1.0):
    """Sub-, main and super-diagonal of Eq. 6 for every sample: (a, b, c), each (N,);
    ``alpha`` (N,) the ZMP's sensitivity to the offset itself (1 in Eq. 5)."""
    a = -k / (dt * dt)
    return a, alpha - 2.0 * a, a


def thomas(lower, diag, upper, rhs):
    """Solve a tridiagonal system (reference, O(N) Python loop). lower[0], upper[-1] unused."""
    n = diag.shape[0]
    c = np.empty(n)
    d = np.empty((n,) + rhs.shape[1:])
    c[0] = upper[0] / diag[0]
    d[0] = rhs[0] / diag[0]
    for i in range(1, n):
        m = diag[i] - lower[i] * c[i - 1]
        c[i] = upper[i] / m if i < n - 1 else 0.0
        d[i] = (rhs[i] - lower[i] * d[i - 1]) / m
    x = np.empty_like(d)
    x[-1] = d[-1]
    for i in range(n - 2, -1, -1):
        x[i] = d[i] - c[i] * x[i + 1]
    return x


@functools.lru_cache(maxsize=32)
def _structure(n, held):
    """The sparsity of the ``fixed=2`` system for n samples (cached: it depends only on n
    and held): unknown count m, rows, the u column of each row's 3 entries (x_{i-1}, x_i,
    x_{i+1}; clipped to 0 where the entry is a fixed zero, see ``valid``), and for each
    offset d = 0, 1, 2 of the normal equations (row, entry s, entry t, band column) index
    arrays of the products vals[row, s] * vals[row, t] that land on band row 2 - d."""
    m = n - 2 - max(int(held), 1)  # free unknowns x_2 .. x_{m+1}; the rest share x_{m+1}
    rows = np.arange(1, n)
    col = np.clip(np.arange(n + 1) - 2, -1, m - 1)  # x index -> u column (-1: fixed zero)
    cols = np.stack([col[rows - 1], col[rows], col[rows + 1]], axis=1)      # (n-1, 3)
    valid = cols >= 0
    cols = np.maximum(cols, 0)
    offset = cols[:, None, :] - cols[:, :, None]                         # t - s
    r, s_, t_ = np.nonzero(np.ones(offset.shape, bool))
    bands = []
    for off in (0, 1, 2):
        sel = (offset == off).ravel()
        bands.append((r[sel], s_[sel], t_[sel], cols[r[sel], s_[sel]] + off))
    return m, rows, cols, valid, tuple(bands)


def solve_correction(k, e, dt, fixed=2, held=0, shift=None, alpha=None, weights=None):
    """Torso offset x_e (N, D) [m] for the ZMP error e (N, D) [m] and coefficients k (N,).

    ``fixed=2`` only:
    held: the last ``held`` samples are the final pose held after the stop (the caller
    extends the grid by them): they share the offset of the last sample before them, and
    their ZMP equations (x_e'' = 0 there: the held robot's ZMP is its COM projection) make
    the robot come to rest with its COM above the final desired ZMP. With held = 0 the last
    sample is at rest after the end (x_{N-1} = x_{N-2}).
    shift (N, P): also solve for s (P, D), how far the desired ZMP moves along each of
    these profiles (the stop's, see the generator): the equations become
    x_e - k x_e'' - shift s = e. Returns (x_e, s) then.
    alpha (N,): the ZMP moves by alpha x_e - k x_e'' (the sensitivity of the multibody ZMP,
    see the generator); default 1 (Eq. 5).
    weights (N,): weight of each sample's equation in the least squares (default 1; a
    held sample standing for several identical ones).
    """
    n = k.shape[0]
    a, b, c = eq6_coefficients(k, dt, 1.0 if alpha is None else alpha)
    x = np.zeros_like(e)
    if fixed == 1:
        ab = np.zeros((3, n - 2))
        ab[0, 1:] = c[1:-2]
        ab[1] = b[1:-1]
        ab[2, :-1] = a[2:-1]
        x[1:-1] = solve_banded((1, 1), ab, e[1:-1])
        return x
    if fixed != 2:
        raise ValueError(f"fixed must be 1 or 2, got {fixed!r}")
    # Unknowns u = x_2 .. x_{n-2}; x_0 = x_1 = 0 (connection: same position and velocity);
    # x_{n-1} = x_{n-2} and at rest after the end (the stop: zero velocity, free position,
    # so that the robot ends where its centre of mass stands above the final desired ZMP).
    # Rows: the ZMP equations of samples 1 .. n-1, three entries each (x_{i-1}, x_i,
    # x_{i+1}); the normal equations A^T A u = A^T e are assembled from those entries with
    # bincount (pentadiagonal: entries of one row are at most 2 columns apart).
    m, rows, cols, valid, bands = _structure(n, int(held))
    vals = np.where(valid, np.stack([a[rows], b[rows], c[rows]], axis=1), 0.0)
    e_rows = e[rows]
    if weights is not None:
        root_w = np.sqrt(np.asarray(weights, float)[rows])
        vals = vals * root_w[:, None]
        e_rows = e_rows * root_w[:, None]
    ab = np.zeros((3, m))
    for off, (r, s_, t_, j) in enumerate(bands):
        # (A^T A)[j, j + off] lives at ab[2 - off, j + off] (upper form).
        ab[2 - off] = np.bincount(j, vals[r, s_] * vals[r, t_], minlength=m)[:m]
    rhs = np.stack([np.bincount(cols.ravel(), (vals * e_rows[:, j][:, None]).ravel(),
                                minlength=m) for j in range(e.shape[1])], axis=1)
    if shift is None:
        u = solveh_banded(ab, rhs)
    else:
        # Bordered system: u = z1 + Z2 s from one banded factorisation, then s from the
        # equations of the extra columns (their Schur complement, P x P).
        rho = np.asarray(shift, float).reshape(n, -1)[rows]                # (n-1, P)
        if weights is not None:
            rho = rho * root_w[:, None]
        at_rho = np.stack([np.bincount(cols.ravel(), (vals * rho[:, [j]]).ravel(), minlength=m)
                           for j in range(rho.shape[1])], axis=1)
        z = solveh_banded(ab, np.column_stack([rhs, at_rho]))
        z1, z2 = z[:, :e.shape[1]], z[:, e.shape[1]:]

        def a_times(u):
            return np.einsum("rc,rcd->rd", vals, u[cols])               # A u, (n-1, D)
        schur = rho.T @ (rho - a_times(z2))
        s_shift = np.linalg.solve(schur, rho.T @ (a_times(z1) - e_rows))    # (P, D)
        u = z1 + z2 @ s_shift
    x[2:2 + m] = u
    x[2 + m:] = u[-1]
    return x if shift is None else (x, s_shift)
