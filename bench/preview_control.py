"""Cart-table ZMP preview control (Kajita et al., ICRA 2003), the baseline of the benchmarks.

    .venv/bin/python bench/preview_control.py [--png out/bench/preview_control.png]

The cart-table model: a cart of the whole robot's mass runs on a massless table of height
z_c [m] (the centre-of-mass height), state x = (position [m], velocity [m/s], acceleration
[m/s^2]) along one horizontal axis, input u = jerk [m/s^3] held over each sample step dt:

    x_{k+1} = A x_k + B u_k,     p_k = C x_k = x_k - (z_c / g) xddot_k   (the ZMP [m]).

The controller minimises sum Q (p - p_ref)^2 + R (u_k - u_{k-1})^2 on the incremental
(integral) system of Katayama et al. 1985, as in Kajita's paper and hrpsys' GaitGenerator
(Q = 1, R = 1e-6, preview 1.6 s). With P the solution of the discrete algebraic Riccati
equation of the augmented system (A~, B~, C~ = [1 0 0 0]),

    u_k = -G_i sum_{i<=k} (p_i - p_ref_i) - G_x x_k - sum_{j=1..N_L} G_d(j) p_ref_{k+j},

with G_i, G_x the state-feedback gains and G_d the preview gains, G_d(1) = -G_i,
G_d(j) = (R + B~' P B~)^-1 B~' (A_c')^{j-1} (-P I~), A_c the closed-loop matrix.
Both horizontal axes are independent and run together as the columns of (3, 2) states.

When run as a script: tracks a step and a ramp of the ZMP reference and prints one JSON
object (the errors) as its last line.
"""

import argparse
import json
import sys
import time
from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_discrete_are

GRAVITY = 9.80665  # [m/s^2], the value of pattern_generator.multibody_zmp

#: Kajita 2003 / hrpsys defaults: weight of the ZMP error [1/m^2], of the jerk increment
#: [s^6/m^2], preview horizon [s].
DEFAULT_Q = 1.0
DEFAULT_R = 1e-6
DEFAULT_PREVIEW_S = 1.6


def cart_table_matrices(dt, z_c):
    """A (3, 3), B (3,), C (3,) of the discretised cart-table model (jerk held over dt)."""
    a = np.array([[1.0, dt, dt * dt / 2.0], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    b = np.array([dt ** 3 / 6.0, dt * dt / 2.0, dt])
    c = np.array([1.0, 0.0, -z_c / GRAVITY])
    return a, b, c


@dataclass(frozen=True)
class PreviewGains:
    """Gains of the preview controller: integral g_i [m/s^3 per m s], state g_x (3,),
    preview g_d (N_L,) on p_ref_{k+1} .. p_ref_{k+N_L}; the model matrices a, b, c."""

    dt: float
    z_c: float
    g_i: float
    g_x: np.ndarray
    g_d: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray


def preview_gains(dt, z_c, preview_s=DEFAULT_PREVIEW_S, q=DEFAULT_Q, r=DEFAULT_R):
    """Solve the Riccati equation of the augmented system and return PreviewGains."""
    if not (dt > 0 and z_c > 0 and preview_s > 0 and q > 0 and r > 0):
        raise ValueError(f"preview control needs dt, z_c, preview, Q, R > 0, got "
                         f"{dt}, {z_c}, {preview_s}, {q}, {r}")
    a, b, c = cart_table_matrices(dt, z_c)
    # Augmented state (p_k, x_k - x_{k-1}): the ZMP error is integrated through p itself.
    at = np.zeros((4, 4))
    at[0, 0] = 1.0
    at[0, 1:] = c @ a
    at[1:, 1:] = a
    bt = np.concatenate([[c @ b], b])[:, None]
    it = np.array([1.0, 0.0, 0.0, 0.0])[:, None]
    qt = q * (it @ it.T)
    p = solve_discrete_are(at, bt, qt, np.array([[r]]))
    inv = 1.0 / (r + (bt.T @ p @ bt).item())
    g_i = inv * (bt.T @ p @ it).item()
    g_x = inv * (bt.T @ p @ at[:, 1:])[0]
    ac = at - bt @ (inv * (bt.T @ p @ at))
    n_l = int(round(preview_s / dt))
    g_d = np.empty(n_l)
    x = -ac.T @ p @ it
    g_d[0] = -g_i
    for j in range(1, n_l):
        g_d[j] = inv * (bt.T @ x).item()
        x = ac.T @ x
    return PreviewGains(dt, z_c, g_i, g_x, g_d, a, b, c)


@dataclass(frozen=True)
class PreviewResult:
    """states (N, 3, D): position, velocity, acceleration of the COM per axis;
    zmp (N, D): the cart-table ZMP C x_k; jerk (N, D): the input u_k."""

    states: np.ndarray
    zmp: np.ndarray
    jerk: np.ndarray

    @property
    def com(self):
        return self.states[:, 0]


def run_preview_control(gains, zmp_ref, x0=None, s0=None):
    """Run the controller over a ZMP reference.

    zmp_ref: (N, D) [m] reference on the sample grid; after its end the last value is held
    for the preview window. x0: (3, D) initial cart state (default: at rest above
    zmp_ref[0]). s0: (D,) initial integral of the ZMP error [m] (default 0).
    Returns PreviewResult with the N samples k = 0 .. N-1.

    The controller is a recursive filter (each input depends on the state it produced), so
    the time loop is inherent to the method; it runs on one (4, 4) closed-loop matrix.
    """
    ref = np.asarray(zmp_ref, float)
    if ref.ndim == 1:
        ref = ref[:, None]
    if ref.shape[0] < 1 or not np.all(np.isfinite(ref)):
        raise ValueError(f"zmp_ref must be finite (N, D) samples, got shape {ref.shape}")
    n, d = ref.shape
    n_l = gains.g_d.size
    x0 = np.vstack([ref[0], np.zeros((2, d))]) if x0 is None else np.asarray(x0, float)
    s0 = np.zeros(d) if s0 is None else np.asarray(s0, float)
    ext = np.concatenate([ref, np.repeat(ref[-1:], n_l, axis=0)])
    # Feedforward of the previewed reference, sum_j G_d(j) p_ref_{k+j}, for every k at once.
    windows = np.lib.stride_tricks.sliding_window_view(ext[1:n + n_l], n_l, axis=0)
    ff = windows @ gains.g_d                                        # (N, D)
    a, b, c, g_i, g_x = gains.a, gains.b, gains.c, gains.g_i, gains.g_x
    # Closed loop on z_k = (x_k, s_{k-1}), s the running sum of p - p_ref:
    #   s_k = s_{k-1} + C x_k - ref_k,  u_k = -g_i s_k - g_x x_k - ff_k.
    m = np.zeros((4, 4))
    m[:3, :3] = a - np.outer(b, g_i * c + g_x)
    m[:3, 3] = -b * g_i
    m[3, :3] = c
    m[3, 3] = 1.0
    w = np.empty((n, 4, d))
    w[:, :3] = b[None, :, None] * (g_i * ref - ff)[:, None, :]
    w[:, 3] = -ref
    z = np.empty((n, 4, d))
    zk = np.vstack([x0, s0[None]])
    for k in range(n):
        z[k] = zk
        zk = m @ zk + w[k]
    states = z[:, :3]
    zmp = np.einsum("j,njd->nd", c, states)
    s = z[:, 3] + zmp - ref
    jerk = -g_i * s - np.einsum("j,njd->nd", g_x, states) - ff
    return PreviewResult(states=states, zmp=zmp, jerk=jerk)


def _demo(dt=0.005, z_c=0.8):
    gains = preview_gains(dt, z_c)
    n = int(round(6.0 / dt))
    t = dt * np.arange(n)
    step = np.where(t >= 1.0, 0.1, 0.0)
    ramp = np.clip((t - 1.0) * 0.1, 0.0, 0.2)
    out = {"dt_s": dt, "z_c_m": z_c, "g_i": gains.g_i, "g_x": gains.g_x.tolist(),
           "preview_samples": int(gains.g_d.size)}
    t0 = time.perf_counter()
    res = run_preview_control(gains, np.column_stack([step, ramp]))
    out["run_time_s_per_sample"] = (time.perf_counter() - t0) / n
    err = np.abs(res.zmp - np.column_stack([step, ramp]))
    settled = t >= 3.5
    out["step_max_error_mm"] = float(err[:, 0].max() * 1e3)
    out["step_steady_error_mm"] = float(err[settled, 0].max() * 1e3)
    out["ramp_max_error_mm"] = float(err[:, 1].max() * 1e3)
    out["ramp_steady_error_mm"] = float(err[settled, 1].max() * 1e3)
    return out, t, res, np.column_stack([step, ramp])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, default=0.005, help="sample step [s]")
    ap.add_argument("--zc", type=float, default=0.8, help="COM height [m]")
    ap.add_argument("--png", default=None, help="plot the step/ramp tracking here")
    args = ap.parse_args(argv)
    out, t, res, ref = _demo(args.dt, args.zc)
    if args.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
        for i, name in enumerate(("step", "ramp")):
            ax[i].plot(t, ref[:, i], "k--", label="ZMP reference")
            ax[i].plot(t, res.zmp[:, i], label="cart-table ZMP")
            ax[i].plot(t, res.com[:, i], label="COM")
            ax[i].set_ylabel(f"{name} [m]")
            ax[i].legend(loc="lower right")
        ax[1].set_xlabel("t [s]")
        fig.tight_layout()
        fig.savefig(args.png, dpi=100)
        out["png"] = args.png
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
