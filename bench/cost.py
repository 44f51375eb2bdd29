"""Generation (and validation) time against trajectory length and sample grid.

    .venv/bin/python bench/cost.py [--repeat 3] [--grids 0.002,0.005,0.01,0.05]
                                  [--max-steps 20] [--png out/bench/cost.png]
    .venv/bin/python bench/cost.py --side-by-side-only [--repeat 11]

Sweep: a forward walk from standing (0.2 m steps, 1.0 s cycle) of 1 .. --max-steps walking
steps plus the stopping step, on each grid, default GeneratorConfig otherwise (the iterations
stop at the ZMP tolerance, as online). Time = the trajectory's own generation_time_s (wall
time inside generate()), median of --repeat runs (more for the short cases); also the CPU
time of the process, robust against other processes sharing the 2 cores. Validation time:
wall time of ``pattern_generator.validation.validate(traj)`` when that module exists
(skipped otherwise, and the JSON says so). Fits: time = a * samples + b per grid (R^2) and
the slope of log(time) against log(samples) (1 = linear; a fixed cost per call lowers it on
short trajectories, so the slope over the longer half is given too).

The paper's configuration: the longest trajectory of the paper (2.0 s cycle: the commanded
step, one more and the 1.2 s stop = 5.2 s), connected at mid double support, 50 ms grid,
6 iterations always run (zmp_tolerance = 0); the paper reports 215 ms and "2.4 % of the
motion time" with 6 iterations on a dual Pentium III 1.1 GHz. Also the same case on the
default 5 ms grid with the default tolerance. Side by side: the generator and the point-mass pipeline (preview-control COM plan plus the
same leg IK, as bench/accuracy.py builds it) on the same connected 3-step forward walk, CPU
time (and wall time) of each in the same run and their ratio; ``--side-by-side-only`` runs
just that (seconds instead of minutes, to repeat it). Prints one JSON object as its last line.
"""

import argparse
import json
import os
import statistics
import sys
import time
import numpy as np

from pattern_generator.bench import connected_case, walk_steps
from pattern_generator.config import GeneratorConfig
from pattern_generator.generator import PatternGenerator, generate_from_standing, standing_state

#: Runs per point: at least --repeat, more for short cases up to this many, until their
#: sum reaches MIN_TOTAL_S [s].
MAX_REPEAT = 9
MIN_TOTAL_S = 0.15
PAPER = {"dt_s": 0.05, "iterations": 6, "motion_time_s": 5.2, "generation_time_s": 0.215,
         "time_ratio": 0.024, "zmp_error_mean_mm_after_3_to_6_iterations": 2.0}


def _validator():
    """validate(traj) of pattern_generator.validation, or (None, reason)."""
    try:
        from pattern_generator.validation import validate
    except Exception as exc:  # missing module, or one still being written
        return None, f"pattern_generator.validation.validate unavailable: {exc!r}"
    return validate, None


def _timed_validation(validate, traj, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        validate(traj)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def fit(samples, times):
    """(a [s/sample], b [s], R^2, log-log slope, log-log slope of the longer half) of times
    against samples. A fixed cost per call b pulls the log-log slope below 1 where a * N is
    not yet much larger than b; the longer half shows the asymptotic growth."""
    x, y = np.asarray(samples, float), np.asarray(times, float)
    a, b = np.polyfit(x, y, 1)
    r2 = 1.0 - ((y - (a * x + b)) ** 2).sum() / max(((y - y.mean()) ** 2).sum(), 1e-300)
    slope = np.polyfit(np.log(x), np.log(y), 1)[0]
    upper = x >= np.median(x)
    slope_upper = np.polyfit(np.log(x[upper]), np.log(y[upper]), 1)[0]
    return float(a), float(b), float(r2), float(slope), float(slope_upper)


def sweep(grids, steps, repeat, validate):
    rows = []
    st = standing_state()
    for dt in grids:
        gen = PatternGenerator(GeneratorConfig(dt=dt))
        for n in steps:
            s = walk_steps(st.feet, "r", n, 0.2, 1.0, gen.cfg, dt)
            times, cpu = [], []
            # Short cases run more often (up to MAX_REPEAT, MIN_TOTAL_S of runs), so that
            # the median of the few-millisecond points is not one other process' time slice.
            while len(times) < repeat or (len(times) < MAX_REPEAT
                                          and sum(times) < MIN_TOTAL_S):
                c0 = time.process_time()
                tr = generate_from_standing(gen, st, s)
                cpu.append(time.process_time() - c0)
                times.append(tr.generation_time_s)
            row = {"dt_s": dt, "walking_steps": n, "samples": int(tr.t.size),
                   "motion_time_s": tr.duration, "iterations": tr.iterations,
                   "generation_time_s": statistics.median(times),
                   "generation_time_min_s": min(times),
                   "generation_cpu_time_s": statistics.median(cpu),
                   "zmp_error_mean_mm": float(tr.zmp_error.mean() * 1e3)}
            if validate is not None:
                try:
                    validate(tr)  # first call outside the timing (lazy set-up)
                    row["validation_time_s"] = _timed_validation(validate, tr, repeat)
                except Exception as exc:
                    row["validation_error"] = repr(exc)
            rows.append(row)
    return rows


def paper_case(repeat, validate):
    out = {"paper": PAPER}
    # The paper's stop is 1.2 s after any step (stopping_swing_share = 0: the stopping swing
    # is not lengthened after long steps as it is by default).
    for label, cfg in (("paper_config_50ms_6it", GeneratorConfig(dt=0.05, max_iterations=6,
                                                                 zmp_tolerance=0.0,
                                                                 stopping_swing_share=0.0)),
                       ("default_5ms", GeneratorConfig(stopping_swing_share=0.0))):
        gen = PatternGenerator(cfg)
        _, conn, steps = connected_case(gen, 2.0, 0.2, n_walk=2)
        times, cpu = [], []
        for _ in range(max(repeat, 5)):
            c0 = time.process_time()
            tr = gen.generate(conn, steps)
            cpu.append(time.process_time() - c0)
            times.append(tr.generation_time_s)
        gt = statistics.median(times)
        r = {"dt_s": cfg.dt, "samples": int(tr.t.size), "motion_time_s": tr.duration,
             "iterations": tr.iterations, "generation_time_s": gt,
             "time_ratio": gt / tr.duration, "generation_time_min_s": min(times),
             "generation_cpu_time_s": statistics.median(cpu),
             "cpu_time_ratio": statistics.median(cpu) / tr.duration,
             "zmp_error_mean_mm_per_iteration": [round(v * 1e3, 4)
                                                 for v in tr.zmp_error_history],
             "zmp_error_max_mm": float(tr.zmp_error.max() * 1e3)}
        if validate is not None:
            try:
                validate(tr)
                r["validation_time_s"] = _timed_validation(validate, tr, repeat)
            except Exception as exc:
                r["validation_error"] = repr(exc)
        out[label] = r
    return out


def side_by_side(repeat, validate, scenario="forward"):
    """The generator and the point-mass pipeline in one run, on the same connected 3-step
    case (bench/accuracy.py's ``scenario``): the generator's generate() (and validate()),
    against preview control of the cart-table model from its state at the connection plus
    the stance COM offsets and the same leg IK (accuracy.baseline_torso; its gains, computed
    once per COM height, are left out). CPU time of this process, median of the runs; the
    ZMP errors of both on the multibody model (accuracy.Evaluator)."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import accuracy
    from pattern_generator.gait import desired_zmp
    from preview_control import preview_gains, run_preview_control

    gen = PatternGenerator()
    ev = accuracy.Evaluator(gen)
    st, first, conn, steps, gkw = accuracy.build_case(gen, scenario)
    payload = gkw["payload"]
    traj = gen.generate(conn, steps, **gkw)
    k = first.index_at(conn.time)
    plan_first, _ = desired_zmp(first.timeline, first.t - first.t[0])
    ref = np.concatenate([plan_first[:k], traj.zmp_desired])
    stance = {s: np.array([st.feet[s].x, st.feet[s].y]) - st.root_pos[:2] for s in ("l", "r")}
    offset = ev.stance_com_offset(traj, stance, payload)
    gains = preview_gains(gen.cfg.dt, float(offset[:, 2].mean() + traj.root_pos[:, 2].mean()))
    com0 = ev.com(first.root_pos[:1], first.root_rot[:1], first.q[:1], payload)[0]
    full = run_preview_control(gains, ref, np.vstack([com0[0, :2], np.zeros((2, 2))]))
    s_k = (full.zmp[:k] - ref[:k]).sum(0)
    gen_cpu, val_cpu, base_cpu, gen_wall, base_wall = [], [], [], [], []
    for _ in range(max(repeat, 7)):
        c0, w0 = time.process_time(), time.perf_counter()
        traj = gen.generate(conn, steps, **gkw)
        c1, w1 = time.process_time(), time.perf_counter()
        if validate is not None:
            validate(traj)
        c2, w2 = time.process_time(), time.perf_counter()
        root_xy, _ = accuracy.baseline_torso(ev, gains, traj.zmp_desired, full.states[k], s_k,
                                             traj, stance, payload)
        c3, w3 = time.process_time(), time.perf_counter()
        gen_cpu.append(c1 - c0)
        val_cpu.append(c2 - c1)
        base_cpu.append(c3 - c2)
        gen_wall.append(w1 - w0)
        base_wall.append(w3 - w2)
    med = statistics.median
    zmp_b, _ = ev.zmp(root_xy, traj, payload)
    out = {"scenario": scenario, "motion_time_s": traj.duration, "samples": int(traj.t.size),
           "generator_cpu_s": med(gen_cpu), "validation_cpu_s": med(val_cpu),
           "point_mass_pipeline_cpu_s": med(base_cpu),
           "ratio_generator_over_point_mass": med(gen_cpu) / med(base_cpu),
           "generator_wall_s": med(gen_wall), "point_mass_pipeline_wall_s": med(base_wall),
           "ratio_generator_over_point_mass_wall": med(gen_wall) / med(base_wall),
           "ratio_generator_plus_validation_over_point_mass":
               (med(gen_cpu) + med(val_cpu)) / med(base_cpu),
           "generator_zmp_error_mean_mm": float(traj.zmp_error.mean() * 1e3),
           "point_mass_zmp_error_mean_mm": float(
               np.linalg.norm(traj.zmp_desired - zmp_b, axis=1).mean() * 1e3)}
    return out


def _print_side_by_side(sb):
    print(f"side by side ({sb['scenario']}, {sb['motion_time_s']:.1f} s, cpu): generator "
          f"{sb['generator_cpu_s'] * 1e3:.1f} ms (+ validation {sb['validation_cpu_s'] * 1e3:.1f}"
          f" ms), point-mass pipeline {sb['point_mass_pipeline_cpu_s'] * 1e3:.1f} ms: ratio "
          f"{sb['ratio_generator_over_point_mass']:.2f} "
          f"({sb['ratio_generator_plus_validation_over_point_mass']:.2f} with validation); wall "
          f"{sb['generator_wall_s'] * 1e3:.1f} vs {sb['point_mass_pipeline_wall_s'] * 1e3:.1f} ms"
          f" (ratio {sb['ratio_generator_over_point_mass_wall']:.2f}); ZMP error "
          f"{sb['generator_zmp_error_mean_mm']:.3f} vs {sb['point_mass_zmp_error_mean_mm']:.2f} mm")


def _fit_dict(x, y):
    a, b, r2, slope, upper = fit(x, y)
    return {"a_s_per_sample": a, "b_s": b, "r2": r2, "loglog_slope": slope,
            "loglog_slope_longer_half": upper}


def _fits(sel):
    """Fits of one set of rows: wall time (median) and CPU time against samples, and wall
    time against samples * (iterations + 1) (one multibody evaluation per sample and pass:
    removes the variation of the iteration count); validation time against samples."""
    n = [r["samples"] for r in sel]
    f = _fit_dict(n, [r["generation_time_s"] for r in sel])
    f["cpu_time"] = _fit_dict(n, [r["generation_cpu_time_s"] for r in sel])
    f["per_evaluation"] = _fit_dict([r["samples"] * (r["iterations"] + 1) for r in sel],
                                    [r["generation_time_s"] for r in sel])
    if all("validation_time_s" in r for r in sel):
        f["validation"] = _fit_dict(n, [r["validation_time_s"] for r in sel])
    return f


def plot(rows, fits, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for i, dt in enumerate(sorted({r["dt_s"] for r in rows})):
        sel = [r for r in rows if r["dt_s"] == dt]
        x = np.array([r["samples"] for r in sel])
        y = np.array([r["generation_time_s"] for r in sel])
        c = np.array([r["generation_cpu_time_s"] for r in sel])
        f = fits[f"{dt * 1e3:g}ms"]["cpu_time"]
        ax[0].loglog(x, c * 1e3, "o", color=f"C{i}",
                     label=f"{dt * 1e3:g} ms grid (cpu, log-log slope {f['loglog_slope']:.2f})")
        ax[0].loglog(x, y * 1e3, ".", color=f"C{i}", alpha=0.4)
        xs = np.linspace(x.min(), x.max(), 50)
        ax[0].loglog(xs, (f["a_s_per_sample"] * xs + f["b_s"]) * 1e3, "-", color=f"C{i}",
                     lw=0.8)
        if "validation_time_s" in sel[0]:
            v = np.array([r.get("validation_time_s", np.nan) for r in sel])
            ax[0].loglog(x, v * 1e3, "x", color=f"C{i}", alpha=0.6)
        m = np.array([r["motion_time_s"] for r in sel])
        ax[1].plot(m, c / m * 100, "o-", color=f"C{i}", label=f"{dt * 1e3:g} ms grid")
    ax[0].set_xlabel("samples")
    ax[0].set_ylabel("time [ms] (o gen. cpu, . gen. wall, x validation)")
    ax[0].grid(True, which="both", alpha=0.3)
    ax[0].legend(fontsize=8)
    ax[1].axhline(PAPER["time_ratio"] * 100, color="k", ls="--", lw=0.8,
                  label="paper: 2.4 % (50 ms, 6 it.)")
    ax[1].set_xlabel("motion time [s]")
    ax[1].set_ylabel("generation cpu time / motion time [%]")
    ax[1].grid(True, alpha=0.3)
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def run(grids=(0.002, 0.005, 0.01, 0.05), steps=tuple(range(1, 21)), repeat=3, png=None):
    validate, why = _validator()
    load_start = os.getloadavg()
    t0 = time.perf_counter()
    rows = sweep(grids, steps, repeat, validate)
    fits = {f"{dt * 1e3:g}ms": _fits([r for r in rows if r["dt_s"] == dt]) for dt in grids}
    fit_all = _fits(rows)
    out = {"repeat": repeat, "rows": rows, "fits": fits,
           "fit_all_grids": fit_all,
           "validation": "measured" if validate is not None else f"skipped: {why}",
           "paper_comparison": paper_case(repeat, validate),
           "side_by_side": side_by_side(repeat, validate), "cpu_count": os.cpu_count(),
           "load_average_start": load_start,
           "load_average_end": os.getloadavg()}
    out["wall_time_s"] = time.perf_counter() - t0
    if png:
        plot(rows, fits, png)
        out["png"] = png
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per point (median), >= 1")
    ap.add_argument("--grids", default="0.002,0.005,0.01,0.05", help="sample steps [s]")
    ap.add_argument("--max-steps", type=int, default=20, help="walking steps 1 .. this")
    ap.add_argument("--png", default=None, help="write the log-log plot here")
    ap.add_argument("--side-by-side-only", action="store_true",
                    help="only the generator against the point-mass pipeline")
    args = ap.parse_args(argv)
    if args.side_by_side_only:
        load_start = os.getloadavg()
        sb = side_by_side(max(1, args.repeat), _validator()[0])
        _print_side_by_side(sb)
        print(json.dumps({"side_by_side": sb, "load_average_start": load_start,
                          "load_average_end": os.getloadavg(), "cpu_count": os.cpu_count()}))
        return 0
    grids = tuple(float(g) for g in args.grids.split(",") if g)
    out = run(grids, tuple(range(1, args.max_steps + 1)), max(1, args.repeat), args.png)
    for k, f in list(out["fits"].items()) + [("all", out["fit_all_grids"])]:
        c = f["cpu_time"]
        print(f"{k:>4s}: wall = {f['a_s_per_sample'] * 1e6:.1f} us * N + {f['b_s'] * 1e3:.2f} ms"
              f" (R^2 {f['r2']:.4f}, log-log {f['loglog_slope']:.2f}); cpu = "
              f"{c['a_s_per_sample'] * 1e6:.1f} us * N + {c['b_s'] * 1e3:.2f} ms (R^2 "
              f"{c['r2']:.4f}, log-log {c['loglog_slope']:.2f}, longer half "
              f"{c['loglog_slope_longer_half']:.2f})")
    for k, r in out["paper_comparison"].items():
        if k != "paper":
            print(f"{k}: {r['generation_time_s'] * 1e3:.1f} ms wall, "
                  f"{r['generation_cpu_time_s'] * 1e3:.1f} ms cpu for {r['motion_time_s']:.1f} s "
                  f"({100 * r['cpu_time_ratio']:.2f} %), {r['iterations']} iterations, mean ZMP "
                  f"error {r['zmp_error_mean_mm_per_iteration'][-1]:.3f} mm")
    _print_side_by_side(out["side_by_side"])
    print(f"validation: {out['validation']}")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
