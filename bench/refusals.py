"""Which commands the generator refuses: the soak's random teleop, chained through the planner,
generator and validation cores step after step as the nodes chain them, without a simulator.

    python bench/refusals.py [--minutes 3] [--seed 11] [--json] [--show 10] [--no-degrade]

The same seeded scenario as ``bench/soak.py`` (velocities in and beyond the limits, step cycles
0.7-2.0 s, torso postures clamped as the generator node clamps them, arm presets, payloads).
Each walking trajectory connects to the last accepted one at its next connection time; a
refused one leaves the executing trajectory to finish with its stop, and planning resumes from
standing 0.25 s after its end (the manager asks every 0.25 s while the robot stands). It runs
about 30 times faster than the soak, so limits can be studied in minutes. Like the node, a
trajectory that fails validation is degraded (``pattern_generator.degrade``: scaled, longer
cycle, posture deferred) unless ``--no-degrade`` (the behaviour before degradation; the
wall-time budget is not applied here, so runs repeat). Last line with --json: generated,
accepted (nominal), degraded (by what was given up), refused by first failing check of the
nominal plan, the ZMP errors of accepted trajectories, and the first ``--show`` refusals with
their commands.
"""

import argparse
import collections
import json
import math
import os
import sys
from dataclasses import replace

import numpy as np

from footprint_planner.command import Command
from footprint_planner.footprint import Footprint as PlannedFootprint
from footprint_planner.footprint import FootPose, Stance
from footprint_planner.planner import FootprintPlanner
from pattern_generator.connection import connection_state
from pattern_generator.errors import PatternGeneratorError
from pattern_generator.degrade import Attempt, DegradeSettings, relaxed_plan, search
from pattern_generator.footprints import Footprint
from pattern_generator.generator import (PatternGenerator, generate_from_standing,
                                         standing_at_end, standing_state)
from pattern_generator.online import NodeSettings, step_cycles, steps_from_plan
from pattern_generator.upper_body import (UnknownPreset, payload_point_mass, preset_motion,
                                          preset_target)
from pattern_generator.validation import ValidationMargins, validate

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from soak import random_scenario  # noqa: E402

from h7_bringup.walking_demo import PAYLOAD_LINK, PAYLOAD_OFFSET  # noqa: E402

#: The manager's standing request period [s] (a new request while the robot stands).
STANDING_PERIOD = 0.25


class Script:
    """The scenario's segment in force at script time t [s]."""

    def __init__(self, segments):
        self.ends = np.cumsum([s.duration for s in segments])
        self.segments = segments

    def at(self, t):
        i = int(np.searchsorted(self.ends, t, side="right"))
        return self.segments[min(i, len(self.segments) - 1)]


def stance_of(conn):
    f = conn.feet
    return Stance(conn.time, conn.next_swing, FootPose(f["l"].x, f["l"].y, f["l"].yaw),
                  FootPose(f["r"].x, f["r"].y, f["r"].yaw))


class Chain:
    """Planner -> steps -> generator -> validation, connected as the nodes connect them."""

    def __init__(self, degrade=True):
        self.degrade = replace(DegradeSettings(), enabled=degrade, budget=math.inf)
        self.gen = PatternGenerator()
        self.planner = FootprintPlanner()
        self.settings = NodeSettings()
        self.margins = ValidationMargins()
        st = self.settings
        self.posture_limit = np.array([st.max_torso_roll, st.max_torso_pitch, st.max_torso_yaw])
        self.arms = "arms_down"

    def inputs(self, seg):
        """The generator's inputs for a segment, conditioned as the generator node does."""
        try:
            target = preset_target(seg.arms)
            self.arms = seg.arms
        except UnknownPreset:
            target = preset_target(self.arms)
        payload = ()
        if seg.payload_kg > 0:
            mass = min(seg.payload_kg, self.settings.max_payload_mass)
            payload = (payload_point_mass(self.gen.model, PAYLOAD_LINK, mass, PAYLOAD_OFFSET,
                                          self.settings.max_payload_mass),)
        return dict(torso_posture=np.clip(np.asarray(seg.torso, float), -self.posture_limit,
                                          self.posture_limit),
                    upper_body_target=target, upper_body_motion=preset_motion(self.arms),
                    payload=payload)

    def generate(self, conn, standing, seg, previous_traj=None):
        """(the search's Outcome, or None for an empty plan); ``previous_traj``: the
        executing trajectory (its posture is kept when the posture is deferred)."""
        p = conn.previous_next_landing
        previous = None if p is None or standing else PlannedFootprint(
            p.side, p.x, p.y, p.yaw, conn.time + 1.0)
        command = Command(seg.vx, seg.vy, seg.wz, seg.step_cycle)
        plan = self.planner.plan(stance_of(conn), command, previous, standing)
        if not plan.footprints:
            return None
        fps = [(Footprint(f.side, f.x, f.y, f.yaw), f.landing_time) for f in plan.footprints]
        ds = self.settings.double_support_share
        cycles = step_cycles(fps, conn.time, ds)
        kwargs = self.inputs(seg)

        def attempt(r):
            p = relaxed_plan(fps, conn.feet, cycles, conn.time, ds, r,
                             self.degrade.max_step_cycle)
            kw = dict(kwargs)
            if r.posture_deferred:      # as the node defers them
                kw.update(torso_posture=(previous_traj.torso_posture if previous_traj
                                         is not None else np.zeros(3)),
                          upper_body_target=conn.upper_body_goal,
                          upper_body_motion=(None if conn.upper_body_wave is None
                                             else kw["upper_body_motion"]))
            try:
                steps = steps_from_plan(p, conn.time, self.gen.cfg, ds)
                traj = (generate_from_standing(self.gen, conn, steps, **kw) if standing
                        else self.gen.generate(conn, steps, **kw))
            except (PatternGeneratorError, ValueError) as exc:
                return Attempt(r, failure="generation_failed", detail=str(exc))
            res = validate(traj, self.margins)
            return Attempt(r, traj, res, "" if res.ok else res.failures[0].check,
                           "" if res.ok else res.failures[0].detail)
        return search(attempt, self.degrade)


def run(minutes, seed, show=10, degrade=True):
    """The summary dict (see the module docstring)."""
    script = Script(random_scenario(minutes, seed))
    chain = Chain(degrade)
    t, end = 1.0, minutes * 60.0
    executing, standing = None, standing_state(1.0)
    counts, refusals, zmp = collections.Counter(), [], []
    degraded, scales = collections.Counter(), []
    last = None
    while t < end:
        seg = script.at(t)
        conn = standing if executing is None else connection_state(executing)
        outcome = chain.generate(conn, executing is None, seg, executing or last)
        if outcome is None:                     # zero command while standing
            t += STANDING_PERIOD
            standing = replace(standing, time=t)
            continue
        counts["generated"] += 1
        result = outcome.attempts[0].result
        if outcome.best is not None:
            traj = outcome.best.trajectory
            last = traj
            if outcome.degraded:
                degraded[outcome.best.relaxation.reason] += 1
                scales.append(outcome.best.relaxation.scale)
            else:
                counts["accepted"] += 1
            zmp.append((traj.zmp_error.mean(), traj.zmp_error.max()))
            if traj.next_connection_time is not None:
                executing, t = traj, traj.next_connection_time
            else:                               # a stop: stands at its end
                t = traj.end_time + STANDING_PERIOD
                executing, standing = None, standing_at_end(traj, t)
            continue
        a0 = outcome.attempts[0]
        first = result.failures[0] if result is not None else None
        counts[f"refused:{a0.failure}"] += 1
        refusals.append({
            "t2": round(conn.time, 3), "check": a0.failure, "detail": a0.detail,
            "after_t2_s": round(first.time - conn.time, 3) if first else None,
            "amount": round(float(first.amount), 4) if first else None,
            "attempts": len(outcome.attempts),
            "command": [seg.vx, seg.vy, seg.wz, seg.step_cycle], "torso": list(seg.torso),
            "arms": seg.arms, "payload_kg": seg.payload_kg, "from_standing": executing is None})
        if executing is None:                   # refused from standing: ask again later
            t += STANDING_PERIOD
            standing = replace(standing, time=t)
        else:                                   # the executing trajectory runs to its stop
            t = executing.end_time + STANDING_PERIOD
            executing, standing = None, standing_at_end(executing, t)
    z = np.array(zmp) * 1e3 if zmp else np.zeros((1, 2))
    n = max(counts["generated"], 1)
    return {
        "minutes": minutes, "seed": seed, "degrade": degrade,
        "generated": counts["generated"],
        "accepted": counts["accepted"], "degraded": dict(sorted(degraded.items())),
        "refusal_rate": sum(v for k, v in counts.items() if k.startswith("refused:")) / n,
        "degraded_command_scale": {"median": float(np.median(scales)) if scales else None,
                                   "min": float(min(scales)) if scales else None},
        "refused": {k.split(":", 1)[1]: v for k, v in sorted(counts.items())
                    if k.startswith("refused:")},
        "zmp_error_mean_mm": {"median": float(np.median(z[:, 0])),
                              "p90": float(np.percentile(z[:, 0], 90)),
                              "max": float(z[:, 0].max())},
        "zmp_error_max_mm": {"median": float(np.median(z[:, 1])),
                             "p90": float(np.percentile(z[:, 1], 90)),
                             "max": float(z[:, 1].max())},
        "refusals": refusals[:show],
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=3.0, help="simulated minutes")
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--show", type=int, default=10, help="refusals listed")
    parser.add_argument("--json", action="store_true", help="last line: the summary as JSON")
    parser.add_argument("--no-degrade", action="store_true",
                        help="refuse on the first invalid trajectory (before degradation)")
    args = parser.parse_args(argv)
    out = run(args.minutes, args.seed, args.show, not args.no_degrade)
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
