"""The 1 kHz execution path: tick regularity of the simulator's clock and of the manager's
reference stream, real-time factor, in lockstep and real-time modes, over walking.

    python bench/loop_timing.py [--seconds 60] [--png out.png] [--json]

Each mode runs the four walking nodes as processes and a 0.15 m/s forward walk for
``--seconds`` of simulated time: ``lockstep``, ``realtime`` (paced at 1.0) and
``realtime_half`` (paced at 0.5), ``realtime_clock200`` (paced at 1.0, /clock at 200 Hz). Per mode it also counts the manager's update events
(accepted, late, missing, ...). Periods are wall time between successive /clock messages
(``clock_rate`` of simulated time, 200 Hz by default) seen by a subscriber process, and the manager's own statistics of
its chunk sends (/diagnostics 'trajectory_manager: ticks'). 'missed' counts periods longer
than two /clock periods.
"""

import argparse
import json
import os
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from system_probe import period_stats, run_system  # noqa: E402

TICK = 0.001
MODES = {
    "lockstep": ({"mode": "lockstep"}, {"wait_for_generation": True}),
    # Real time: the simulator does not wait, so the references go further ahead than any
    # stall of the manager process on a loaded machine (a splice re-sends from t2 anyway).
    "realtime": ({"mode": "realtime"}, {"wait_for_generation": False, "lookahead": 0.5}),
    # Paced at half of wall time: a rate every machine can hold, so the cycle runs on
    # wall-clock deadlines (the 250 ms budget is 0.5 s of wall time).
    "realtime_half": ({"mode": "realtime", "real_time_factor": 0.5},
                      {"wait_for_generation": False, "lookahead": 0.5}),
    # /clock at 200 Hz instead of every tick: every node wakes for each /clock message, and
    # on two cores that fan-out is where much of a real-time tick's wall time goes.
    "realtime_clock200": ({"mode": "realtime", "clock_rate": 200.0},
                          {"wait_for_generation": False, "lookahead": 0.5}),
}
#: Manager events counted per run (their /diagnostics names end in ": <kind>"); rejected
#: ones are counted per reason (late, wrong_connection, ...).
EVENT_KINDS = ("accepted", "refused", "missing", "cancelled", "watchdog")


def walk(t):
    return (0.15, 0.0, 0.0, 1.0) if t > 1.0 else (0.0, 0.0, 0.0, 1.0)


def last_values(probe, name):
    for _, n, values in reversed(probe.diag):
        if n == name:
            return values
    return {}


def run_mode(mode, seconds, out_dir):
    sim_params, mgr_params = MODES[mode]
    probe, wall = run_system(walk, seconds, os.path.join(out_dir, mode), sim_params, mgr_params)
    sim_s = probe.script_time
    # /clock comes every 1/clock_rate of sim time (the bridge's default 200 Hz, 5 ticks).
    clock_period = 1.0 / float(sim_params.get("clock_rate", 200.0))
    clock = period_stats(probe.clock_wall, clock_period)
    mgr = last_values(probe, "trajectory_manager: ticks")
    sim = last_values(probe, "h7_sim_bridge: status")
    # Real-time mode: a tick's wall period should be the tick itself; lockstep: as fast as
    # the slowest process allows.
    events = {k: sum(1 for _, n, _ in probe.diag if n == f"trajectory_manager: {k}")
              for k in EVENT_KINDS}
    for _, n, values in probe.diag:
        if n == "trajectory_manager: rejected":
            key = f"rejected_{values.get('reason', '?')}"
            events[key] = events.get(key, 0) + 1
    return {
        "sim_seconds": sim_s, "wall_seconds": wall,
        "real_time_factor": sim_s / wall if wall > 0 else None,
        "real_time_factor_target": sim_params.get("real_time_factor", 1.0)
        if sim_params.get("mode") == "realtime" else None,
        "fell": probe.fell(), "updates_accepted": len(probe.accepted),
        "manager_events": events, "load_average_after": os.getloadavg()[0],
        "clock_period": clock,
        "manager_chunks": {k: mgr.get(k) for k in ("chunks_total", "period_mean_s",
                                                   "period_max_s", "max_stall_s", "cost_mean_s",
                                                   "cost_max_s", "starved", "resends")},
        "sim_tick_cost_ms": sim.get("tick_cost_ms"),
        "_periods": np.diff(np.asarray(probe.clock_wall)),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--modes", default="lockstep,realtime")
    parser.add_argument("--png", default=None)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    out_dir = tempfile.mkdtemp(prefix="loop_timing_")
    results = {m: run_mode(m, args.seconds, out_dir) for m in args.modes.split(",")}
    if args.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(8, 4))
        for m, r in results.items():
            p = np.sort(r["_periods"] * 1e3)
            if p.size:
                ax.loglog(p, 1.0 - np.arange(p.size) / p.size, label=m)
        ax.set_xlabel("/clock period [ms wall]")
        ax.set_ylabel("share of periods longer")
        ax.set_title("1 kHz simulated clock as seen by a subscriber")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.png, dpi=100)
    for r in results.values():
        r.pop("_periods")
    out = {"seconds": args.seconds, **results}
    if not args.json:
        print(json.dumps(out, indent=2))
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
