"""Latency from a /cmd_vel change to (a) the first footprint plan that reflects it and (b) the
first executed motion that reflects it, over random command changes, in simulated seconds and
in steps.

    python bench/latency.py [--changes 12] [--seed 1] [--png out.png] [--json]
                            [--regeneration-period 0.2] [--on-command | --no-on-command]

The planner plans from the command in force when the generator's plan request reaches it, so
(a) is the time to the next plan request after the change; (b) is the start time t2 of the
first accepted trajectory planned after the change (where it takes over and its first step
carries the new command). The paper's bound: one step cycle plus the generation budget.
``--regeneration-period`` sets the trajectory manager's ``regeneration_period`` (default: the
manager's, 0: once per step, as in the paper); ``--on-command`` its
``regenerate_on_command`` (default: the manager's), which asks at once when the command
changes.
"""

import argparse
import json
import os
import random
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from system_probe import run_system  # noqa: E402

from h7_bringup.walking_demo import domain_id_arg  # noqa: E402
from trajectory_manager.params import ScheduleParams  # noqa: E402

BUDGET = 0.25


def schedule_for(seed, changes, period=(3.0, 5.0)):
    rng = random.Random(seed)
    times, cmds, t = [], [], 2.0
    for _ in range(changes):
        times.append(t)
        cycle = rng.choice([0.8, 1.0, 1.2])
        cmds.append((rng.uniform(0.05, 0.2), rng.uniform(-0.04, 0.04), rng.uniform(-0.2, 0.2),
                     cycle))
        t += rng.uniform(*period)

    def schedule(tt):
        k = int(np.searchsorted(times, tt, side="right")) - 1
        return (0.0, 0.0, 0.0, 1.0) if k < 0 else cmds[k]

    return schedule, t


def measure(probe):
    """Per change after the probe's first command (at rest): the latencies [s, sim].
    "After the change" is by the probe's arrival order: with regenerate_on_command the request
    goes out within the /clock period of the change, at the same sim time."""
    plans = [(t, seq) for t, _, seq in probe.footprints]
    asked = [seq for _, _, seq in probe.requests_plan]
    accepted = sorted(s for _, s in probe.accepted)
    rows = []
    for tc, cmd, seq_c in probe.changes[1:]:
        # The first footprints answering a plan request made after the change.
        first_ask = next((s for s in asked if s > seq_c), None)
        a = next((t for t, s in plans if first_ask is not None and s > first_ask), None)
        lat_a = None if a is None else float(a - tc)
        # First accepted trajectory whose generation was requested after the change (by its
        # connection time t2: a plan request inside a step is stamped with that step's
        # planner time instead).
        starts = [t2 for _, t2, s in probe.requests_generation if s > seq_c
                  and any(abs(t2 - a2) < 1e-6 for a2 in accepted)]
        lat_b = float(min(starts) - tc) if starts else None
        rows.append({"time": tc, "step_cycle": cmd[3], "footprint_latency_s": lat_a,
                     "motion_latency_s": lat_b,
                     "motion_latency_steps": None if lat_b is None else lat_b / cmd[3],
                     "bound_s": cmd[3] + BUDGET})
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--changes", type=int, default=12)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--png", default=None)
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--regeneration-period", type=float,
                        default=ScheduleParams.regeneration_period)
    parser.add_argument("--on-command", action=argparse.BooleanOptionalAction,
                        default=ScheduleParams.regenerate_on_command,
                        help="the manager's regenerate_on_command")
    parser.add_argument("--domain-id", type=domain_id_arg, default=None,
                        help="ROS_DOMAIN_ID for the run (default: a random one in 1..100)")
    args = parser.parse_args(argv)
    schedule, duration = schedule_for(args.seed, args.changes)
    probe, wall = run_system(schedule, duration + 3.0, tempfile.mkdtemp(prefix="latency_"),
                             manager_params={"regeneration_period": args.regeneration_period,
                                             "regenerate_on_command": args.on_command},
                             domain_id=args.domain_id)
    rows = measure(probe)
    a = [r["footprint_latency_s"] for r in rows if r["footprint_latency_s"] is not None]
    b = [r["motion_latency_s"] for r in rows if r["motion_latency_s"] is not None]
    within = [r["motion_latency_s"] <= r["bound_s"] + 1e-9 for r in rows
              if r["motion_latency_s"] is not None]
    out = {
        "regeneration_period": args.regeneration_period,
        "regenerate_on_command": args.on_command,
        "changes": len(rows), "fell": probe.fell(),
        "footprint_latency_s_median": float(np.median(a)) if a else None,
        "footprint_latency_s_max": float(np.max(a)) if a else None,
        "motion_latency_s_median": float(np.median(b)) if b else None,
        "motion_latency_s_max": float(np.max(b)) if b else None,
        "motion_latency_steps_max": max((r["motion_latency_steps"] for r in rows
                                         if r["motion_latency_steps"] is not None),
                                        default=None),
        "within_cycle_plus_budget_share": (sum(within) / len(within)) if within else None,
        "rows": rows,
    }
    if args.png and rows:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4))
        t = [r["time"] for r in rows]
        ax.plot(t, [r["footprint_latency_s"] for r in rows], "o", label="to first footprints")
        ax.plot(t, [r["motion_latency_s"] for r in rows], "s", label="to executed motion")
        ax.plot(t, [r["bound_s"] for r in rows], "k_", ms=14, label="cycle + budget")
        ax.set_xlabel("command change at sim time [s]")
        ax.set_ylabel("latency [s, sim]")
        ax.grid(True, alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.png, dpi=100)
    if not args.json:
        print(json.dumps(out, indent=2))
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
