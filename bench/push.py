"""Push recovery: how hard a walking H7 can be pushed on base_link, per phase and direction,
for each controller.

    python bench/push.py [--quick] [--json] [--plot out/push.png] [--controllers ...]

A walk forward at 0.15 m/s with 1.0 s steps (bench/walk_reference.py: the system's cores
chained, played in-process) is pushed on ``base_link`` for 0.1 s, at 8 phases of a step (from
the start of its single support) and in 4 directions. For each cell the impulse is raised on
a coarse grid (``COARSE`` = 4 grid steps) until the robot falls within the 4 s after the
push, then on the fine grid (1 N s; 2 N s with --quick) inside the last coarse interval; the
cell's limit is the largest impulse below which every impulse tried survived. (The coarse pass
assumes survival is monotonic inside one coarse interval; the points it skips are not tried.)
Each trial restores the simulator state saved at the push time of one unpushed run.
``--gains name=value ...`` overrides BalancerGains fields of the balancer controllers (tuning);
``--phases`` and ``--directions`` select cells.

Controllers: ``open_loop`` (every feedback off, the sole feedback too), ``balancer`` (the
Online Balancer), ``balancer_model_error`` (the balancer on a simulator with
``model_error: realistic``, seed 1), ``step_adjustment`` (the balancer, and the next landing
moved toward the capture point after a push: bench/step_recovery.py).

--json prints one object: {"controllers": {name: {"min_survived_Ns", "by_direction",
"by_phase"}}} with by_phase a list of {"phase", "forward", "backward", "left", "right"}.
"""

import argparse
import json
import multiprocessing
import os
import sys
import time
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from step_recovery import StepRecovery  # noqa: E402
from walk_reference import walk_reference  # noqa: E402

from h7_sim_bridge.config import SimConfig  # noqa: E402
from h7_sim_bridge.model_error import preset, servo_latency  # noqa: E402
from h7_sim_bridge.pybullet_backend import PyBulletBackend  # noqa: E402
from h7_sim_bridge.sole_feedback import SoleFeedbackGains  # noqa: E402
from online_balancer import BalancerGains  # noqa: E402

DIRECTIONS = {"forward": (1.0, 0.0, 0.0), "backward": (-1.0, 0.0, 0.0),
              "left": (0.0, 1.0, 0.0), "right": (0.0, -1.0, 0.0)}
PUSH_LINK = "base_link"
PUSH_DURATION = 0.1      # [s]
WINDOW = 4.0             # [s] survived = no fall in this long after the push
STEP_INDEX = 4           # the pushed step (steady walking)
CHECK_EVERY = 20         # [ticks] fall check period
MAX_IMPULSE = 60.0       # [N s] a cell stops here
COARSE = 4               # coarse search step, in fine grid steps


def controller_config(name, gains=None):
    """SimConfig of a controller name; ``gains``: BalancerGains overrides {field: value}."""
    balancer = replace(BalancerGains(enabled=True), **(gains or {}))
    if name == "open_loop":
        return SimConfig(balancer=BalancerGains(enabled=False),
                         sole_feedback=SoleFeedbackGains(gain=0.0))
    if name in ("balancer", "step_adjustment"):
        return SimConfig(balancer=balancer)
    if name == "balancer_model_error":
        # The balancer knows the robot's servo latency (sim_params does the same for the demo).
        if "servo_latency" not in (gains or {}):
            balancer = replace(balancer, servo_latency=servo_latency("realistic"))
        return SimConfig(balancer=balancer, model_error=preset("realistic", seed=1))
    raise ValueError(f"unknown controller {name!r}")


class Player:
    """One simulator playing the reference; states saved at the push ticks."""

    def __init__(self, controller, ref, push_ticks, gains=None):
        self.ref = ref
        self.recovery = None
        self.sim = PyBulletBackend(controller_config(controller, gains))
        self.sim.reset()
        self.tokens = {}
        self.nominal_fell = None
        last = max(push_ticks)
        for k in range(last + 1):
            if k in push_ticks:
                self.tokens[k] = self.sim.save_state()
            self._tick(k)
            if k % CHECK_EVERY == 0 and self.sim.observe().fall.fallen:
                self.nominal_fell = k * ref.dt
                break
        if controller == "step_adjustment":
            self.recovery = StepRecovery(ref)

    def _tick(self, k):
        r = self.ref if self.recovery is None else self.recovery
        k = min(k, self.ref.n_ticks - 1)
        self.sim.set_joint_references(r.q[k], r.dq[k])
        z = r.zmp_in_base[k] if self.recovery is None else r.zmp[k]
        self.sim.set_zmp_reference(None if np.isnan(z[0]) else z)
        self.sim.step()

    def survives(self, tick, direction, impulse):
        """True if the push of ``impulse`` [N s] at ``tick`` leaves the robot standing."""
        self.sim.restore_state(self.tokens[tick])
        if self.recovery is not None:
            self.recovery.reset()
        force = np.asarray(DIRECTIONS[direction]) * impulse / PUSH_DURATION
        self.sim.apply_push(PUSH_LINK, force, duration=PUSH_DURATION)
        for k in range(tick, tick + int(WINDOW / self.ref.dt)):
            self._tick(k)
            if self.recovery is not None and self.sim.balancer_output is not None:
                self.recovery.check(k + 1, self.sim.balancer_output.dcm_error)
            if k % CHECK_EVERY == 0 and self.sim.observe().fall.fallen:
                return False
        return not self.sim.observe().fall.fallen


def _limit(survives, grid):
    """Largest impulse [N s] of the search (see the module docstring): coarse steps of
    COARSE x ``grid``, then ``grid`` steps inside the first coarse interval that failed."""
    survived, j = 0.0, COARSE * grid
    while j <= MAX_IMPULSE + 1e-9 and survives(j):
        survived, j = j, j + COARSE * grid
    if j > MAX_IMPULSE + 1e-9:
        return survived
    k = survived + grid
    while k < j - 1e-9 and survives(k):
        survived, k = k, k + grid
    return survived


def _cells(controller, ref, push_ticks, cells, grid, out, gains=None):
    player = Player(controller, ref, set(push_ticks), gains)
    if player.nominal_fell is not None:
        for cell in cells:
            out.put((controller, cell, 0.0, f"nominal walk fell at {player.nominal_fell:.2f} s"))
        return
    for phase_i, direction in cells:
        survived = _limit(lambda j: player.survives(push_ticks[phase_i], direction, j), grid)
        out.put((controller, (phase_i, direction), survived, ""))


def run(controllers, phases, grid, workers=2, gains=None, directions=tuple(DIRECTIONS)):
    ref = walk_reference()
    ss = ref.single_support_starts()
    t0 = ss[STEP_INDEX]
    cycle_ticks = int(round(1.0 / ref.dt))
    push_ticks = [int(t0 + round(p * cycle_ticks)) for p in phases]
    jobs = []
    for c in controllers:
        cells = [(i, d) for i in range(len(phases)) for d in directions]
        for w in range(workers):
            jobs.append((c, cells[w::workers]))
    ctx = multiprocessing.get_context("fork")
    out = ctx.Queue()
    results, notes = {}, {}
    running = []
    pending = list(jobs)
    while pending or running:
        while pending and len(running) < workers:
            c, cells = pending.pop(0)
            pr = ctx.Process(target=_cells, args=(c, ref, push_ticks, cells, grid, out, gains))
            pr.start()
            running.append(pr)
        try:
            c, cell, value, note = out.get(timeout=1.0)
            results[(c, cell)] = value
            if note:
                notes[c] = note
        except Exception:  # noqa: BLE001 - queue.Empty: poll the processes
            pass
        running = [pr for pr in running if pr.is_alive() or pr.join() or False]
    while not out.empty():
        c, cell, value, note = out.get()
        results[(c, cell)] = value
    summary = {}
    for c in controllers:
        by_phase = []
        for i, ph in enumerate(phases):
            row = {"phase": ph}
            row.update({d: results.get((c, (i, d)), float("nan")) for d in directions})
            by_phase.append(row)
        by_dir = {d: min(r[d] for r in by_phase) for d in directions}
        summary[c] = {"min_survived_Ns": min(by_dir.values()), "by_direction": by_dir,
                      "by_phase": by_phase}
        if c in notes:
            summary[c]["note"] = notes[c]
    return summary


def plot(summary, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(DIRECTIONS), figsize=(14, 3.6), sharey=True)
    for ax, d in zip(axes, DIRECTIONS):
        for c, s in summary.items():
            ph = [r["phase"] for r in s["by_phase"]]
            ax.plot(ph, [r[d] for r in s["by_phase"]], "o-", label=c)
        ax.set_title(f"push {d}")
        ax.set_xlabel("phase of the step (0 = single support starts)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("largest impulse survived [N s]")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="4 phases, 2 N s grid")
    ap.add_argument("--json", action="store_true", help="print the summary as one JSON line")
    ap.add_argument("--plot", default="", help="write the plot here (PNG)")
    ap.add_argument("--controllers", nargs="+",
                    default=["open_loop", "balancer", "balancer_model_error"])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--gains", nargs="*", default=[], metavar="NAME=VALUE",
                    help="BalancerGains overrides for the balancer controllers")
    ap.add_argument("--phases", type=float, nargs="+", help="phases of the step to push at")
    ap.add_argument("--directions", nargs="+", choices=sorted(DIRECTIONS),
                    default=list(DIRECTIONS))
    args = ap.parse_args(argv)
    phases = [0.0, 0.25, 0.5, 0.75] if args.quick else [i / 8 for i in range(8)]
    if args.phases:
        phases = args.phases
    grid = 2.0 if args.quick else 1.0
    gains = {}
    for item in args.gains:
        name, _, value = item.partition("=")
        gains[name] = float(value)
    t = time.perf_counter()
    summary = run(args.controllers, phases, grid, args.workers, gains, args.directions)
    wall = time.perf_counter() - t
    if args.plot:
        plot(summary, args.plot)
    if args.json:
        print(json.dumps({"controllers": summary, "grid_Ns": grid, "gains": gains,
                          "wall_s": round(wall, 1)}))
    else:
        for c, s in summary.items():
            print(f"{c}: min {s['min_survived_Ns']} N s, by direction {s['by_direction']}"
                  + (f" ({s['note']})" if "note" in s else ""))
            for r in s["by_phase"]:
                print(f"   phase {r['phase']:.3f}: " + " ".join(
                    f"{d} {r[d]}" for d in args.directions))
        print(f"wall time {wall:.0f} s, grid {grid} N s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
