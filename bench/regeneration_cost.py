"""What regenerating inside a step costs: the share of each regeneration period that one
generation + validation takes (CPU time, in-process), and its model-ZMP error.

    python bench/regeneration_cost.py [--period 0.2]

Along a 0.15 m/s walk (bench/walk_reference.py), every ``--period`` of each step a trajectory
connecting inside the executing step (the same landings) is generated and validated from the
walk's own state. Last line: one JSON object.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from walk_reference import walk_reference  # noqa: E402

from pattern_generator.connection import connection_state  # noqa: E402
from pattern_generator.generator import PatternGenerator  # noqa: E402
from pattern_generator.validation import ValidationMargins, validate  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--period", type=float, default=0.2)
    period = ap.parse_args(argv).period
    ref = walk_reference(walk_time=8.0)
    gen = PatternGenerator()
    cpu, err = [], []
    for tr in ref.trajectories[2:-2]:          # steady walking, not the start or the stop
        t = tr.start_time + 0.05
        while tr.next_connection_time and t < tr.next_connection_time - 0.25:
            tc = tr.start_time + round((t - tr.start_time) / tr.dt) * tr.dt
            conn = connection_state(tr, tc)
            c0 = time.process_time()
            new = gen.generate(conn, list(tr.steps))
            ok = validate(new, ValidationMargins()).ok
            cpu.append(time.process_time() - c0)
            if not ok:
                raise RuntimeError(f"regeneration at {tc:.3f} s refused by validation")
            err.append(new.zmp_error.mean())
            t += period
    cpu = np.array(cpu)
    print(json.dumps({"generations": int(cpu.size), "period_s": period,
                      "cpu_ms_median": 1e3 * float(np.median(cpu)),
                      "cpu_ms_max": 1e3 * float(cpu.max()),
                      "share_of_period_median": float(np.median(cpu)) / period,
                      "zmp_error_mean_mm_max": 1e3 * float(max(err)),
                      "load_average_1min": os.getloadavg()[0]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
