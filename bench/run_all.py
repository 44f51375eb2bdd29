"""Run every benchmark and collect the results (``make bench``).

    .venv/bin/python bench/run_all.py [--out out/bench] [--skip sim_rtf,cost]

Runs, each as a subprocess with the venv's python: preview_control.py (the baseline's own
step/ramp tracking), accuracy.py, cost.py, sim_rtf.py (if present), and the optional
loop_timing.py / latency.py (if present, see the hooks below). Each script prints one JSON
object as its last line (sim_rtf.py writes its own JSON file, read from there). Collects them
into <out>/results.json, their PNGs into <out>/, and prints a markdown summary (also written
to <out>/summary.md). Exit status 1 if a benchmark failed or the accuracy target is missed.
"""

import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
#: Longest a single benchmark may run [s] before it is stopped and reported as failed.
TIMEOUT_S = 900.0


def python():
    """The venv's python (the one the project runs everything with), else this one."""
    venv = os.path.join(ROOT, ".venv", "bin", "python")
    return venv if os.access(venv, os.X_OK) else sys.executable


def parse_last_json(text):
    """The JSON object printed last: the last line if it parses, else the longest tail of
    the output that starts at a line beginning with '{' and parses (indented dumps)."""
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if lines:
        try:
            return json.loads(lines[-1])
        except ValueError:
            pass
    starts = [i for i, ln in enumerate(lines) if ln.startswith("{")]
    for i in starts:
        try:
            return json.loads("\n".join(lines[i:]))
        except ValueError:
            continue
    return None


def run_script(name, args=(), result_file=None, timeout=TIMEOUT_S):
    """Run bench/<name>.py with ``args``; returns a record with its JSON result (read from
    ``result_file`` if given and written, else parsed from stdout)."""
    path = os.path.join(HERE, f"{name}.py")
    rec = {"script": os.path.relpath(path, ROOT), "args": list(args)}
    if not os.path.exists(path):
        rec.update(status="absent")
        return rec
    env = dict(os.environ)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env["MPLBACKEND"] = "Agg"
    t0 = time.perf_counter()
    try:
        proc = subprocess.run([python(), path, *args], cwd=ROOT, env=env, capture_output=True,
                              text=True, timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        rec.update(status="timeout", wall_time_s=time.perf_counter() - t0,
                   stderr_tail=(exc.stderr or b"")[-2000:].decode(errors="replace")
                   if isinstance(exc.stderr, bytes) else (exc.stderr or "")[-2000:])
        return rec
    rec["wall_time_s"] = time.perf_counter() - t0
    rec["returncode"] = proc.returncode
    result = None
    if result_file and os.path.exists(result_file):
        with open(result_file) as f:
            result = json.load(f)
    if result is None:
        result = parse_last_json(proc.stdout)
    rec["result"] = result
    rec["status"] = "ok" if proc.returncode == 0 and result is not None else "failed"
    if rec["status"] != "ok":
        rec["stderr_tail"] = proc.stderr[-2000:]
    return rec


# ------------------------------------------------------------------------------------------
# HOOKS for the 1 kHz-path and latency benchmarks (the lead adds bench/loop_timing.py and
# bench/latency.py). Convention: the script prints one JSON object as its last line and
# accepts --png <file>; add its arguments here and a summary in ``summary_hooks``.
# ------------------------------------------------------------------------------------------
def run_loop_timing(out):
    """bench/loop_timing.py (1 kHz execution path), if it exists."""
    return run_script("loop_timing", ["--png", os.path.join(out, "loop_timing.png")])


def run_latency(out):
    """bench/latency.py (command-to-motion latency), if it exists."""
    return run_script("latency", ["--png", os.path.join(out, "latency.png")])


HOOKS = {"loop_timing": run_loop_timing, "latency": run_latency}


def summary_hooks(results):
    lines = []
    for name in HOOKS:
        rec = results.get(name)
        if rec is None or rec["status"] == "absent":
            continue
        lines += [f"## {name}", "", f"status: {rec['status']}", ""]
        res = rec.get("result") or {}
        scalars = {k: v for k, v in res.items() if isinstance(v, (int, float, str, bool))}
        if scalars:
            lines += ["| key | value |", "|---|---|"]
            lines += [f"| {k} | {_fmt(v)} |" for k, v in scalars.items()]
            lines.append("")
    return lines


# ------------------------------------------------------------------------------------------
def _fmt(v, digits=3):
    if isinstance(v, float):
        return f"{v:.{digits}g}" if abs(v) < 1e-2 or abs(v) >= 1e4 else f"{v:.{digits}f}"
    return str(v)


def summary_accuracy(rec):
    res = rec.get("result")
    if not res:
        return ["## accuracy", "", f"status: {rec['status']}", ""]
    lines = ["## Multibody ZMP error: preview control vs this generator (connected trajectory, "
             f"{res['dt_s'] * 1e3:g} ms grid)", "",
             "| scenario | baseline mean / max [mm] | initial guess mean / max | 1 iteration "
             "mean / max | converged mean / max | iterations | ratio baseline / converged "
             "(mean) | baseline time [ms] | generation time [ms] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, r in res["scenarios"].items():
        def mm(key):
            return f"{r[key]['mean_mm']:.3f} / {r[key]['max_mm']:.3f}"
        lines.append(f"| {name} | {mm('baseline')} | {mm('initial_guess')} | "
                     f"{mm('first_iteration')} | {mm('converged')} | "
                     f"{r['converged']['iterations']} | "
                     f"{r['ratio_mean_baseline_over_converged']:.1f} | "
                     f"{r['baseline_time_s'] * 1e3:.1f} | "
                     f"{r['converged']['generation_time_s'] * 1e3:.1f} |")
    lines += ["", f"Smallest ratio {res['min_ratio_mean']:.1f} (target >= "
              f"{res['target_ratio']:g}: {'met' if res['target_met'] else 'MISSED'}).", ""]
    return lines


def summary_cost(rec):
    res = rec.get("result")
    if not res:
        return ["## cost", "", f"status: {rec['status']}", ""]
    lines = ["## Generation cost against samples (1-20 steps + stop, from standing)", "",
             "| grid | wall: us/sample, fixed [ms], R^2 | cpu: us/sample, fixed [ms], R^2 | "
             "log-log slope (cpu, all / longer half) | validation us/sample, R^2 |",
             "|---|---|---|---|---|"]
    for grid, f in list(res["fits"].items()) + [("all", res["fit_all_grids"])]:
        c = f["cpu_time"]
        v = f.get("validation")
        vs = f"{v['a_s_per_sample'] * 1e6:.2f}, {v['r2']:.4f}" if v else "-"
        lines.append(f"| {grid} | {f['a_s_per_sample'] * 1e6:.1f}, {f['b_s'] * 1e3:.2f}, "
                     f"{f['r2']:.4f} | {c['a_s_per_sample'] * 1e6:.1f}, {c['b_s'] * 1e3:.2f}, "
                     f"{c['r2']:.4f} | {c['loglog_slope']:.2f} / "
                     f"{c['loglog_slope_longer_half']:.2f} | {vs} |")
    lines += ["", f"Validation: {res['validation']}.", "",
              "## The paper's configuration (5.2 s trajectory: 2.0 s cycle, 3 steps)", "",
              "| case | grid [ms] | iterations | wall [ms] | cpu [ms] | cpu / motion time | "
              "mean ZMP error per iteration [mm] |", "|---|---|---|---|---|---|---|"]
    p = res["paper_comparison"]["paper"]
    lines.append(f"| paper (Pentium III 1.1 GHz) | {p['dt_s'] * 1e3:g} | {p['iterations']} | "
                 f"{p['generation_time_s'] * 1e3:.0f} | - | {p['time_ratio'] * 100:.1f} % | "
                 f"< {p['zmp_error_mean_mm_after_3_to_6_iterations']:g} after 3-6 |")
    for label, r in res["paper_comparison"].items():
        if label == "paper":
            continue
        lines.append(f"| {label} | {r['dt_s'] * 1e3:g} | {r['iterations']} | "
                     f"{r['generation_time_s'] * 1e3:.1f} | "
                     f"{r['generation_cpu_time_s'] * 1e3:.1f} | "
                     f"{r['cpu_time_ratio'] * 100:.2f} % | "
                     f"{', '.join(f'{v:.2f}' for v in r['zmp_error_mean_mm_per_iteration'])} |")
    lines.append("")
    return lines


def summary_generic(name, rec, depth=2):
    lines = [f"## {name}", "", f"status: {rec['status']}"
             + (f", {rec['wall_time_s']:.1f} s" if "wall_time_s" in rec else ""), ""]
    res = rec.get("result")
    if isinstance(res, dict):
        flat = {}

        def walk(prefix, d, level):
            for k, v in d.items():
                key = f"{prefix}.{k}" if prefix else k
                if isinstance(v, dict) and level < depth:
                    walk(key, v, level + 1)
                elif isinstance(v, (int, float, bool, str)):
                    flat[key] = v
        walk("", res, 1)
        if flat:
            lines += ["| key | value |", "|---|---|"]
            lines += [f"| {k} | {_fmt(v)} |" for k, v in flat.items()]
            lines.append("")
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join("out", "bench"), help="output directory")
    ap.add_argument("--skip", default="", help="comma-separated benchmarks not to run")
    args = ap.parse_args(argv)
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    skip = {s for s in args.skip.split(",") if s}
    jobs = {
        "preview_control": lambda: run_script(
            "preview_control", ["--png", os.path.join(out, "preview_control.png")]),
        "accuracy": lambda: run_script(
            "accuracy", ["--png", os.path.join(out, "accuracy_zmp_error.png")]),
        "cost": lambda: run_script("cost", ["--png", os.path.join(out, "cost.png")]),
        "sim_rtf": lambda: run_script(
            "sim_rtf", ["--out", os.path.join(out, "sim_rtf.json")],
            result_file=os.path.join(out, "sim_rtf.json")),
    }
    jobs.update({name: (lambda f=f: f(out)) for name, f in HOOKS.items()})
    results = {}
    for name, job in jobs.items():
        if name in skip:
            results[name] = {"status": "skipped"}
            continue
        print(f"running {name} ...", file=sys.stderr, flush=True)
        results[name] = job()
        print(f"  {name}: {results[name]['status']}"
              + (f" ({results[name]['wall_time_s']:.1f} s)"
                 if "wall_time_s" in results[name] else ""), file=sys.stderr, flush=True)
    results["_meta"] = {"python": python(), "cpu_count": os.cpu_count(),
                        "load_average": os.getloadavg(), "time": time.time()}
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump(results, f, indent=2)

    lines = [f"# Benchmarks ({os.cpu_count()} CPUs, results in {out}/results.json)", ""]
    if results["accuracy"].get("status") not in ("skipped", "absent"):
        lines += summary_accuracy(results["accuracy"])
    if results["cost"].get("status") not in ("skipped", "absent"):
        lines += summary_cost(results["cost"])
    for name in ("preview_control", "sim_rtf"):
        if results[name].get("status") not in ("skipped", "absent"):
            lines += summary_generic(name, results[name])
    lines += summary_hooks(results)
    text = "\n".join(lines)
    print(text)
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write(text + "\n")
    failed = [n for n, r in results.items() if n != "_meta"
              and r.get("status") in ("failed", "timeout")]
    acc = (results["accuracy"].get("result") or {})
    if failed:
        print(f"\nFAILED: {', '.join(failed)}", file=sys.stderr)
    if acc and not acc.get("target_met", True):
        print("\nthe accuracy target is missed", file=sys.stderr)
    return 1 if failed or (acc and not acc.get("target_met", True)) else 0


if __name__ == "__main__":
    sys.exit(main())
