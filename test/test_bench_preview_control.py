"""The benchmark's baseline (cart-table ZMP preview control) and a smoke run of accuracy.py."""

import os
import sys

import numpy as np
import pytest

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")
sys.path.insert(0, BENCH)

import preview_control as pc  # noqa: E402
from pattern_generator.multibody_zmp import second_derivative  # noqa: E402

DT = 0.005
Z_C = 0.73  # about the H7's COM height while walking [m]


@pytest.fixture(scope="module")
def gains():
    return pc.preview_gains(DT, Z_C)


def _times(duration=6.0):
    return DT * np.arange(int(round(duration / DT)))


def test_gains_shape_and_decay(gains):
    assert gains.g_d.size == round(pc.DEFAULT_PREVIEW_S / DT)
    assert gains.g_d[0] == pytest.approx(-gains.g_i)
    assert gains.g_i > 0
    # Preview gains fade over the window: the last one is a small share of the largest.
    assert abs(gains.g_d[-1]) < 0.01 * np.abs(gains.g_d).max()


def test_step_reference_steady_state(gains):
    t = _times()
    ref = np.where(t >= 1.0, 0.1, 0.0)
    res = pc.run_preview_control(gains, ref)
    err = np.abs(res.zmp[:, 0] - ref)
    assert err[t >= 3.0].max() < 1e-3
    # At rest above the reference at the end: COM there, velocity and acceleration ~0.
    assert res.com[-1, 0] == pytest.approx(0.1, abs=1e-4)
    assert np.abs(res.states[-1, 1:, 0]).max() < 1e-3


def test_ramp_and_two_axes_together(gains):
    t = _times()
    ramp = np.clip((t - 1.0) * 0.1, 0.0, 0.2)
    step = np.where(t >= 2.0, -0.05, 0.0)
    res = pc.run_preview_control(gains, np.column_stack([ramp, step]))
    err = np.abs(res.zmp - np.column_stack([ramp, step]))
    # During the ramp (after the start-up and before its end) it tracks within 1 mm.
    during = (t > 1.5) & (t < 2.9)
    assert err[during, 0].max() < 1e-3
    assert err[t >= 4.0].max() < 1e-3
    # Each axis alone gives the same result (the axes are independent).
    alone = pc.run_preview_control(gains, ramp)
    np.testing.assert_allclose(alone.com[:, 0], res.com[:, 0], atol=1e-12)


def test_output_is_the_cart_table_model(gains):
    t = _times(4.0)
    s = np.clip((t - 1.0) / 0.5, 0.0, 1.0)
    ref = 0.1 * s ** 3 * (10 - 15 * s + 6 * s * s)
    res = pc.run_preview_control(gains, ref)
    # Re-simulating the model with the returned jerk reproduces the states exactly.
    a, b, c = pc.cart_table_matrices(DT, Z_C)
    x = res.states[0, :, 0].copy()
    for k in range(t.size - 1):
        x = a @ x + b * res.jerk[k, 0]
        assert np.allclose(x, res.states[k + 1, :, 0], atol=1e-9)
    np.testing.assert_allclose(res.zmp[:, 0], res.states[:, :, 0] @ c, atol=1e-12)
    # The ZMP of the COM path itself, x - z_c/g x'' by finite differences, is the model's
    # (up to dt/6 times the jerk increments: < 0.5 mm after the first samples).
    com = res.com[:, 0]
    p = com - Z_C / pc.GRAVITY * second_derivative(com, DT)
    assert np.abs(p - res.zmp[:, 0])[5:].max() < 5e-4


def test_starts_from_a_given_state(gains):
    t = _times(4.0)
    ref = np.full(t.size, 0.02)
    x0 = np.array([[0.0], [0.1], [0.0]])  # moving at 0.1 m/s
    res = pc.run_preview_control(gains, ref[:, None], x0=x0)
    np.testing.assert_allclose(res.states[0], x0)
    assert abs(res.zmp[-1, 0] - 0.02) < 1e-3


def test_bad_input(gains):
    with pytest.raises(ValueError, match="finite"):
        pc.run_preview_control(gains, np.array([0.0, np.nan, 0.0]))
    with pytest.raises(ValueError, match="finite"):
        pc.run_preview_control(gains, np.zeros((0, 2)))
    with pytest.raises(ValueError, match="-0.1"):
        pc.preview_gains(DT, -0.1)


def test_accuracy_smoke_forward():
    import accuracy

    out = accuracy.run(["forward"], repeat=1)
    r = out["scenarios"]["forward"]
    # Both methods go through one evaluator, which reproduces the generator's own ZMP.
    assert r["evaluator_vs_generator_max_diff_mm"] < 1e-6
    # The baseline tracks its own (cart-table) model, so the multibody error is the model's.
    assert r["baseline_cart_table_mean_mm"] < 1.0
    assert r["baseline_ik_ok"] == 1.0 and r["converged"]["ik_ok"] == 1.0
    # (One Newton-like correction can already be the converged result.)
    assert r["converged"]["mean_mm"] <= r["first_iteration"]["mean_mm"] \
        < r["initial_guess"]["mean_mm"]
    assert r["converged"]["mean_mm"] <= 0.2 and r["converged"]["max_mm"] <= 1.0
    # The independent recomputation (Pinocchio RNEA) agrees, and the held pose after the
    # stop keeps the ZMP in place.
    assert r["rnea_check"]["interior_mean_mm"] <= 0.2 and r["rnea_check"]["interior_max_mm"] <= 1.0
    assert r["rnea_check"]["held_pose_mm"] <= 2.0
    # The first trajectory, from standing at rest, meets the same bounds.
    f = r["from_standing"]
    assert f["mean_mm"] <= 0.2 and f["max_mm"] <= 1.0
    assert f["rnea_check"]["interior_mean_mm"] <= 0.2 and f["rnea_check"]["interior_max_mm"] <= 1.0
    assert f["rnea_check"]["held_pose_mm"] <= 2.0
    assert r["converged"]["mean_mm"] < r["baseline"]["mean_mm"] / accuracy.TARGET_RATIO
    assert r["converged"]["max_mm"] < r["baseline"]["max_mm"]
