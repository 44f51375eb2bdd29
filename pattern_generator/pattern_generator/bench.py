"""Benchmark CLI of the pattern generator (paper sections 2.2, 4.1, 4.3, Table 1).

    python -m pattern_generator.bench --json [--step-cycle S] [--dt D] [--steps N]
    python -m pattern_generator.bench --table1 [--json]

The main case: a forward walk of 0.2 m steps, one step per ``--step-cycle`` s (double support
20 % of the cycle), 3 steps (the commanded one, one more, the stopping step of 1.2 s) on the
``--dt`` grid, generated to connect at the mid double support of a previous trajectory, which
is what every online update does. The first trajectory from standing is reported too.
``time_ratio``: generation plus validation (``validation.validate``, what the node runs
before it publishes) over the motion time, wall time in this process, median of ``--repeat``
runs after one warm-up; ``cpu_time_ratio`` the same in CPU time (robust to other jobs on the
machine). ``zmp_error_held_*``: the ZMP error over 0.5 s of the last pose held after the stop
(``PatternGenerator.held_pose_zmp_error``), which the trajectory's own one-sided differences
at its end do not show.
"""

import argparse
import json
import os
import statistics
import sys
import time
from dataclasses import replace

import numpy as np

from .config import GeneratorConfig
from .connection import connection_state
from .footprints import Footprint, Step
from .gait import stopping_step
from .generator import PatternGenerator, generate_from_standing, standing_state
from .validation import validate

DS_SHARE = 0.2


def walk_steps(feet, first_swing, n_walk, length, cycle, cfg, dt):
    """``n_walk`` forward steps of ``length`` [m] and the stopping step."""
    ds = round(cycle * DS_SHARE / dt) * dt
    feet = dict(feet)
    side = first_swing
    steps = []
    for i in range(n_walk + 1):
        other = "r" if side == "l" else "l"
        sup = feet[other]
        last = i == n_walk
        x = sup.x + (0.0 if last else length)
        y = sup.y + (0.176 if side == "l" else -0.176)
        fp = Footprint(side, x, y, 0.0)
        steps.append(stopping_step(fp, cfg, cycle - ds) if last else Step(fp, cycle - ds, ds))
        feet[side] = fp
        side = other
    return steps


def connected_case(gen, cycle, length=0.2, n_walk=2):
    """(previous trajectory, connection state, steps of the connected trajectory)."""
    cfg = gen.cfg
    st = standing_state()
    first = generate_from_standing(gen, st, walk_steps(st.feet, "r", 2, length, cycle, cfg,
                                                       cfg.dt))
    c = connection_state(first)
    return first, c, walk_steps(c.feet, c.next_swing, n_walk, length, cycle, cfg, cfg.dt)


def jumps(old, new):
    """Largest position and velocity jump over joints and root at new's start."""
    k = old.index_at(new.start_time)
    dq = max(np.abs(new.q[0] - old.q[k]).max(), np.abs(new.root_pos[0] - old.root_pos[k]).max(),
             np.abs(new.root_rpy[0] - old.root_rpy[k]).max())
    dv = max(np.abs(new.qd[0] - old.qd[k]).max(), np.abs(new.root_vel[0] - old.root_vel[k]).max())
    return float(dq), float(dv)


def _stats(traj, gen):
    e = traj.zmp_error
    held = gen.held_pose_zmp_error(traj)
    return {
        "zmp_error_held_mean_mm": float(held.mean() * 1e3),
        "zmp_error_held_max_mm": float(held.max() * 1e3),
        "motion_time_s": traj.duration,
        "iterations": traj.iterations,
        "zmp_error_mean_mm": float(e.mean() * 1e3),
        "zmp_error_max_mm": float(e.max() * 1e3),
        "zmp_error_mean_mm_per_iteration": [round(v * 1e3, 4) for v in traj.zmp_error_history],
        "ik_ok": bool(traj.ik_ok.all()),
    }


def run(cycle=1.0, dt=0.005, repeat=7, max_iterations=None, n_walk=2):
    cfg = GeneratorConfig(dt=dt)
    if max_iterations is not None:
        cfg = replace(cfg, max_iterations=max_iterations)
    gen = PatternGenerator(cfg)
    first, conn, steps = connected_case(gen, cycle, n_walk=n_walk)
    times, cpu, vtimes, vcpu = [], [], [], []
    validate(gen.generate(conn, steps))  # warm-up (first-call allocations, lazy set-up)
    for _ in range(repeat):
        c0 = time.process_time()
        traj = gen.generate(conn, steps)
        c1 = time.process_time()
        w0 = time.perf_counter()
        result = validate(traj)
        vtimes.append(time.perf_counter() - w0)
        vcpu.append(time.process_time() - c1)
        cpu.append(c1 - c0)
        times.append(traj.generation_time_s)
    out = _stats(traj, gen)
    gt = statistics.median(times)
    total = statistics.median(g + v for g, v in zip(times, vtimes))
    total_cpu = statistics.median(g + v for g, v in zip(cpu, vcpu))
    dq, dv = jumps(first, traj)
    near = traj.zmp_error[: max(1, int(round(0.3 / dt)))]
    out.update({
        "step_cycle_s": cycle, "dt_s": dt, "samples": int(traj.t.size),
        "generation_time_s": gt, "validation_time_s": statistics.median(vtimes),
        "valid": bool(result.ok),
        # Generation plus validation: what an update costs before it can be published.
        "time_ratio": total / traj.duration,
        # CPU time of this process: the cost itself, unlike wall time not inflated when other
        # jobs share the cores.
        "generation_cpu_time_s": statistics.median(cpu),
        "validation_cpu_time_s": statistics.median(vcpu),
        "cpu_time_ratio": total_cpu / traj.duration,
        "connection_position_jump": dq, "connection_velocity_jump": dv,
        "zmp_error_near_connection_max_mm": float(near.max() * 1e3),
        "from_standing": _stats(first, gen),
        "load_average": os.getloadavg(), "cpu_count": os.cpu_count(),
    })
    return out


def table1(n_steps=(2, 3, 4, 5, 6), cycle=1.0, length=0.2):
    """Torso x, y [mm] and velocity [mm/s] at the end of the first step (mid double support)
    against the number of generated steps, relative to the middle of the feet there."""
    gen = PatternGenerator()
    rows = []
    for n in n_steps:
        first, conn, steps = connected_case(gen, cycle, length, n_walk=n - 1)
        traj = gen.generate(conn, steps)
        k = traj.index_at(traj.next_connection_time) if traj.next_connection_time else -1
        mid = 0.5 * (traj.soles["l"][k, :2] + traj.soles["r"][k, :2])
        p = (traj.root_pos[k, :2] - mid) * 1e3
        v = traj.root_vel[k, :2] * 1e3
        rows.append({"steps": n, "x_mm": float(p[0]), "y_mm": float(p[1]),
                     "vx_mm_s": float(v[0]), "vy_mm_s": float(v[1])})
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--step-cycle", type=float, default=1.0)
    parser.add_argument("--dt", type=float, default=0.005)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--max-iterations", type=int, default=None)
    parser.add_argument("--steps", type=int, default=3, help="steps generated (>= 2)")
    parser.add_argument("--table1", action="store_true", help="reproduce the paper's Table 1")
    args = parser.parse_args(argv)
    if args.table1:
        rows = table1()
        print("steps   x[mm]     y[mm]    vx[mm/s]  vy[mm/s]")
        for r in rows:
            print(f"{r['steps']:5d} {r['x_mm']:9.4f} {r['y_mm']:9.4f} {r['vx_mm_s']:9.3f} "
                  f"{r['vy_mm_s']:9.3f}")
        if args.json:
            print(json.dumps({"table1": rows}))
        return 0
    out = run(args.step_cycle, args.dt, args.repeat, args.max_iterations, args.steps - 1)
    if not args.json:
        for k, v in out.items():
            print(f"{k}: {v}")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
