"""Falls on the realistic robot's uneven floor: one walk, many seeded robots and floors.

    python bench/floor_falls.py [--walk side|mixed|forward] [--seeds 1:9] [--floor-step 0.005]
                                [--gains name=value ...] [--workers 2]

A walk (bench/walk_reference.py: the system's cores chained, played in-process, nothing
measured fed back into planning) is played into the simulator with the Online Balancer on
``model_error: realistic``, once per seed. The seed draws the robot's mass and CoM errors,
its sensor biases and its floor tiles (h7_sim_bridge.model_error); ``--floor-step`` [m] sets
the tiles' height range (+/-, the preset's 0.005 by default; 0 is a flat floor). Each run
stops at its first fall. The walks:
- ``side`` (the default): 12 s of the soak's command beyond the planner's range that dropped
  its robot at 105.9-107.7 s (0.10, -0.10 m/s, -0.25 rad/s at 1.13 s steps), scaled by the
  planner to its largest side step and turn;
- ``mixed``: 5 s each of that, a slow backward turn at 1.98 s steps with the arms forward, and
  a fast forward turn at 0.75 s steps;
- ``forward``: 12 s at 0.15 m/s, 1.0 s steps (the push bench's walk).

It prints each seed's fall time and the count of falls; the last line is one JSON object
{"walk", "floor_step_m", "gains", "falls", "runs": [{"seed", "fell_at_s"}]}. The runs are
deterministic for a seed, but chaotic: any change (a gain, one more sensor read) gives
another walk, so compare counts over many seeds, not single runs.
"""

import argparse
import json
import multiprocessing
import os
import sys
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from tracking import _gain, sim_config  # noqa: E402
from walk_reference import walk_reference  # noqa: E402

from h7_bringup.walking_demo import Segment  # noqa: E402
from h7_sim_bridge.model_error import PRESETS, ModelError  # noqa: E402
from h7_sim_bridge.pybullet_backend import PyBulletBackend  # noqa: E402

SIDE = Segment(12.0, 0.10, -0.10, -0.25, 1.13)
WALKS = {
    "side": (SIDE,),
    "mixed": (replace(SIDE, duration=5.0),
              Segment(5.0, -0.07, -0.05, -0.27, 1.98, arms="arms_forward"),
              Segment(5.0, 0.26, 0.04, 0.25, 0.75)),
    "forward": (Segment(12.0, 0.15, 0.0, 0.0, 1.0),),
}
FALL_CHECK_EVERY = 20    # [ticks]

_REF = {}


def run_one(job):
    """(seed, fall time [s] or None) of one walk; ``job`` = (walk, seed, floor_step, gains)."""
    walk, seed, floor_step, gains = job
    if walk not in _REF:
        _REF[walk] = walk_reference(segments=WALKS[walk])
    ref = _REF[walk]
    error = ModelError(seed=seed, **{**PRESETS["realistic"], "floor_step": floor_step})
    sim = PyBulletBackend(sim_config("balancer", error, gains))
    sim.reset()
    try:
        for k in range(ref.n_ticks):
            sim.set_joint_references(ref.q[k], ref.dq[k])
            z = ref.zmp_in_base[k]
            sim.set_zmp_reference(None if np.isnan(z[0]) else z)
            sim.step()
            if k % FALL_CHECK_EVERY == 0 and sim.observe().fall.fallen:
                return seed, round(k * ref.dt, 3)
        return seed, None
    finally:
        sim.close()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--walk", choices=sorted(WALKS), default="side")
    ap.add_argument("--seeds", default="1:9", help="A:B, the seeds A..B-1")
    ap.add_argument("--floor-step", type=float, default=PRESETS["realistic"]["floor_step"],
                    help="[m] tile heights within +/- this")
    ap.add_argument("--gains", nargs="*", type=_gain, default=[], metavar="NAME=VALUE",
                    help="BalancerGains overrides")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    a, b = (int(v) for v in args.seeds.split(":"))
    gains = dict(args.gains)
    jobs = [(args.walk, s, args.floor_step, gains) for s in range(a, b)]
    with multiprocessing.get_context("spawn").Pool(max(1, args.workers)) as pool:
        runs = pool.map(run_one, jobs)
    for seed, fell in runs:
        print(f"seed {seed:3d}: " + ("no fall" if fell is None else f"fell at {fell:.2f} s"))
    falls = sum(fell is not None for _, fell in runs)
    print(f"{args.walk} walk, floor +/-{1e3 * args.floor_step:.1f} mm, gains {gains}: "
          f"{falls} falls in {len(runs)} runs")
    print(json.dumps({"walk": args.walk, "floor_step_m": args.floor_step, "gains": gains,
                      "falls": falls,
                      "runs": [{"seed": s, "fell_at_s": f} for s, f in runs]}))


if __name__ == "__main__":
    main()
