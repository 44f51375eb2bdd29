"""ZMP tracking and the balancer's estimate on the in-process walk, per robot-side feedback and
model error.

    python bench/tracking.py [--feedback balancer none sole] [--model-error none realistic]
                             [--only servo_delay,...] [--gains name=value ...] [--walk-time 12]
                             [--commands 'DURATION:VX,VY,WZ[,CYCLE];...']

The push bench's walk (bench/walk_reference.py: 0.15 m/s forward, 1.0 s steps, the system's
cores chained, nothing measured fed back into planning) is played into the simulator once per
(feedback, model error) pair, two pairs at a time. Every 5 ms of the walk it compares the
measured ZMP with the desired one:
- ``zmp_rms_mm``: in odom (includes the robot's drift from the plan), over the walk, and in
  double and single support;
- ``sole_zmp_rms_mm``: in single support, relative to the stance sole (x forward, y left in
  its frame; measured relative to the measured sole, desired relative to the planned one), the
  figure a drift does not enter, and ``sole_zmp_mean_mm`` its mean per stance sole (the part
  a bias explains);
and reports the balancer's DCM error (RMS per axis, its base-yaw frame), whether the robot
fell (and when) and its largest tilt. ``--commands`` walks a command sequence instead
(walking_demo's syntax, e.g. the demo's first four segments). ``--only`` switches on just the
named ModelError fields of the preset (the rest stay off), to find which error costs what.
Last line: one JSON object {"runs": [...]}.
"""

import argparse
import json
import math
import multiprocessing
import os
import sys
from dataclasses import fields, replace

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from walk_reference import trajectory_samples, walk_reference  # noqa: E402

from h7_sim_bridge.config import SimConfig  # noqa: E402
from h7_sim_bridge.model_error import PRESETS, ModelError  # noqa: E402
from h7_sim_bridge.pybullet_backend import PyBulletBackend  # noqa: E402
from h7_sim_bridge.sole_feedback import SoleFeedbackGains  # noqa: E402
from h7_bringup.walking_demo import scenario_from_commands  # noqa: E402
from online_balancer import BalancerGains  # noqa: E402

SAMPLE_EVERY = 5         # [ticks] measured ZMP sample period
FALL_CHECK_EVERY = 20    # [ticks]
SETTLE = 0.5             # [s] after the walk starts before samples count
SEED = 1                 # model error seed (the push bench's)


def _yaw_frame(yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([np.stack([c, s], -1), np.stack([-s, c], -1)], -2)   # (.., 2, 2) R^T


def desired_zmp(ref):
    """(world (M, 2), relative to the planned stance sole in its frame (M, 2)) [m] of the
    reference's ticks; NaN outside the trajectories (and, for the second, in double
    support)."""
    t = ref.dt * np.arange(ref.n_ticks)
    world = np.full((t.size, 2), np.nan)
    rel = np.full((t.size, 2), np.nan)
    for tr, plays, _, i in trajectory_samples(ref.trajectories, t):
        live = t[plays] <= tr.end_time
        rows, i = np.flatnonzero(plays)[live], i[live]
        world[rows] = tr.zmp_desired[i]
        for code, side in ((1, "l"), (2, "r")):
            m = tr.support[i] == code
            sole = tr.soles[side][i[m]]
            rel[rows[m]] = np.einsum("kij,kj->ki", _yaw_frame(sole[:, 3]),
                                     tr.zmp_desired[i[m]] - sole[:, :2])
    return world, rel


def sim_config(feedback, model_error, gains):
    if feedback == "balancer":
        # The balancer knows the robot's servo latency, as walking_demo.sim_params sets it.
        gains = {"servo_latency": model_error.servo_delay, **gains}
        return SimConfig(balancer=replace(BalancerGains(enabled=True), **gains),
                         model_error=model_error)
    if feedback == "none":
        return SimConfig(balancer=BalancerGains(enabled=False),
                         sole_feedback=SoleFeedbackGains(gain=0.0), model_error=model_error)
    if feedback == "sole":
        return SimConfig(balancer=BalancerGains(enabled=False), model_error=model_error)
    raise ValueError(f"unknown feedback {feedback!r}")


def model_error_of(name, only):
    if name == "none":
        return ModelError()
    values = PRESETS[name]
    if only:
        known = {f.name for f in fields(ModelError)}
        unknown = set(only) - known
        if unknown:
            raise ValueError(f"unknown ModelError fields {sorted(unknown)}")
        values = {k: v for k, v in values.items() if k in only}
    return ModelError(seed=SEED, **values)


def _mean(e):
    """Per-axis mean [mm] of errors (M, 2) [m]: the part of the error a bias explains."""
    if e.size == 0:
        return None
    return [round(1e3 * float(v), 1) for v in e.mean(0)]


def _rms(e, axis=None):
    if e.size == 0:
        return None
    if axis is None:
        return round(1e3 * float(np.sqrt((e ** 2).sum(1).mean())), 1)
    return [round(1e3 * float(v), 1) for v in np.sqrt((e ** 2).mean(0))]


_REF = {}


def run_one(job):
    """One walk: the record of the module docstring."""
    feedback, me_name, only, gains, walk = job
    if walk not in _REF:
        # A walk time [s], or a command sequence (the scenario's stand and stop left out).
        _REF[walk] = walk_reference(walk_time=walk) if not isinstance(walk, str) else \
            walk_reference(segments=scenario_from_commands(walk)[1:-1])
    ref = _REF[walk]
    world, rel = desired_zmp(ref)
    sim = PyBulletBackend(sim_config(feedback, model_error_of(me_name, only), gains))
    sim.reset()
    start = 1.0 + SETTLE
    err_world, err_sole, support, dcm, stance = [], [], [], [], []
    fell, tilt = None, 0.0
    for k in range(ref.n_ticks):
        sim.set_joint_references(ref.q[k], ref.dq[k])
        z = ref.zmp_in_base[k]
        sim.set_zmp_reference(None if np.isnan(z[0]) else z)
        sim.step()
        t = k * ref.dt
        out = sim.balancer_output
        if out is not None and t > start and not np.isnan(world[k, 0]):
            dcm.append(out.dcm_error)
        if k % SAMPLE_EVERY == 0 and t > start and not np.isnan(world[k, 0]):
            o = sim.observe()
            if o.zmp_valid:
                err_world.append(o.zmp[:2] - world[k])
                support.append(ref.support[k])
                if ref.support[k] > 0:
                    j = ref.support[k] - 1
                    x, y, zq, w = o.sole_orientations[j]
                    yaw = math.atan2(2 * (w * zq + x * y), 1 - 2 * (y * y + zq * zq))
                    d = _yaw_frame(np.array(yaw)) @ (o.zmp[:2] - o.sole_positions[j, :2])
                    err_sole.append(d - rel[k])
                    stance.append(j)
        if k % FALL_CHECK_EVERY == 0:
            o = sim.observe()
            tilt = max(tilt, math.degrees(o.fall.tilt))
            if o.fall.fallen:
                fell = round(t, 2)
                break
    sim.close()
    ew, sup = np.array(err_world).reshape(-1, 2), np.array(support)
    return {"feedback": feedback, "model_error": me_name, "only": list(only), "gains": gains,
            "fell_at_s": fell, "max_tilt_deg": round(tilt, 1),
            "zmp_rms_mm": {"all": _rms(ew), "double": _rms(ew[sup == 0]),
                           "single": _rms(ew[sup > 0])},
            "sole_zmp_rms_mm": _rms(np.array(err_sole).reshape(-1, 2), axis=0),
            "sole_zmp_mean_mm": {side: _mean(np.array(err_sole).reshape(-1, 2)[
                np.array(stance, int) == j]) for j, side in enumerate(("left", "right"))},
            "dcm_error_rms_mm": _rms(np.array(dcm).reshape(-1, 2), axis=0),
            "dcm_error_mean_mm": _mean(np.array(dcm).reshape(-1, 2))}


def _gain(text):
    name, value = text.split("=", 1)
    if name not in {f.name for f in fields(BalancerGains)}:
        raise argparse.ArgumentTypeError(f"unknown balancer gain {name!r}")
    return name, float(value)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--feedback", nargs="+", default=["none", "balancer"],
                    choices=["balancer", "none", "sole"])
    ap.add_argument("--model-error", nargs="+", default=["none", "realistic"],
                    choices=sorted(PRESETS))
    ap.add_argument("--only", default="", help="comma-separated ModelError fields to keep")
    ap.add_argument("--gains", nargs="*", type=_gain, default=[],
                    help="BalancerGains overrides name=value")
    ap.add_argument("--walk-time", type=float, default=12.0, help="[s] of walking")
    ap.add_argument("--commands", default="",
                    help="walk 'DURATION:VX,VY,WZ[,CYCLE];...' instead (s, m/s, rad/s, s)")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    only = tuple(x for x in a.only.split(",") if x)
    if a.commands:
        try:
            scenario_from_commands(a.commands)
        except ValueError as exc:
            ap.error(str(exc))
    walk = a.commands or a.walk_time
    jobs = [(fb, me, only, dict(a.gains), walk) for me in a.model_error
            for fb in a.feedback]
    with multiprocessing.Pool(min(a.workers, len(jobs))) as pool:
        runs = []
        for r in pool.imap(run_one, jobs):
            print(f"{r['feedback']:9s} {r['model_error']:10s} fell {r['fell_at_s']} "
                  f"zmp {r['zmp_rms_mm']} sole {r['sole_zmp_rms_mm']} "
                  f"dcm {r['dcm_error_rms_mm']}", file=sys.stderr, flush=True)
            runs.append(r)
    print(json.dumps({"runs": runs}))


if __name__ == "__main__":
    main()
