"""Benchmark of trajectory validation (paper sections 4.2, 4.3).

    python -m pattern_generator.validation_bench --json [--step-cycle S] [--repeat N]

Validates the connected 3-step trajectory of ``bench.connected_case`` (0.2 m forward steps,
``--step-cycle`` s each, the stopping step) on the generator's 5 ms grid: every sample, every
checked leg pair. Reports the self-collision check and the joint checks (IK, finite, ranges,
velocities) separately, the total, the total as a share of the motion time (median of
``--repeat`` runs, wall time in this process), the fcl calls and the closest leg distance.
The paper: 15-25 ms for 19 pairs on a 50 ms grid; the target here: < 0.5 % of motion time.
The last line printed is one JSON object.
"""

import argparse
import json
import statistics
import sys

from .bench import connected_case
from .collision import PAIRS
from .config import GeneratorConfig
from .generator import PatternGenerator
from .validation import ValidationMargins, validate

LIMIT_CHECKS = ("ik", "finite", "joint_range", "joint_velocity")


def run(cycle=1.0, repeat=7, dt=0.005):
    gen = PatternGenerator(GeneratorConfig(dt=dt))
    _, conn, steps = connected_case(gen, cycle)
    traj = gen.generate(conn, steps)
    margins = ValidationMargins()
    validate(traj, margins)                      # warm the caches (URDF, fcl objects)
    results = [validate(traj, margins) for _ in range(max(1, repeat))]
    med = {k: statistics.median(r.timing[k] for r in results)
           for k in results[0].timing}
    limits = statistics.median(sum(r.timing[k] for k in LIMIT_CHECKS) for r in results)
    r = results[-1]
    return {
        "step_cycle_s": cycle, "dt_s": dt, "samples": int(traj.t.size),
        "motion_time_s": traj.duration, "pairs": len(PAIRS),
        "ok": r.ok, "failures": [(f.check, f.time, f.amount, f.detail) for f in r.failures],
        "collision_time_s": med["self_collision"], "limits_time_s": limits,
        "total_time_s": med["total"], "time_ratio": med["total"] / traj.duration,
        "fcl_calls": r.fcl_calls, "min_distance_m": r.min_distance,
        "min_distance_pair": r.min_distance_pair, "repeat": len(results),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print only the JSON line")
    parser.add_argument("--step-cycle", type=float, default=1.0)
    parser.add_argument("--repeat", type=int, default=7, help="runs timed (median, >= 5)")
    args = parser.parse_args(argv)
    out = run(args.step_cycle, max(5, args.repeat))
    if not args.json:
        for k, v in out.items():
            print(f"{k}: {v}")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
