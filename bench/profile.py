"""Where the time of one generation goes: CPU time by stage (issue: generation speed).

    .venv/bin/python bench/profile.py [--repeat 15] [--step-cycle 1.0] [--markdown]

The case is the one of ``python -m pattern_generator.bench``: the trajectory connected at the
mid double support of a first one (0.2 m forward steps, the commanded step, one more and the
stopping step: 3.2 s on the 5 ms grid at a 1.0 s cycle). Each stage is the median over
``--repeat`` runs (after one warm-up) of its thread CPU time (``time.thread_time``: robust to
the other jobs sharing the cores, which wall time is not):

* generation, as ``PatternGenerator.generate`` records it in ``traj.info['stage_cpu_s']``:
  timeline and desired ZMP, initial motion (posture, upper-body joints), initial torso path
  (pendulum and hip-height limit), upper-body kinematics (once per generation), then summed
  over the passes: leg IK, leg kinematics (poses, COMs, spin momentum), Eq. 1, the banded
  solve, the hip-height limit after the first correction; the output arrays; and the CPU time
  of each pass;
* validation, the same functions ``validation.validate`` runs, timed one by one: the joint
  checks (IK flag, finite values, ranges, velocities), the collision bound (link poses and
  capsule distances of every pair and sample), the exact fcl distances it leaves; and the
  whole ``validate()``;
* message conversion: the trajectory into a ``trajectory_msgs/JointTrajectory`` as the node
  builds it (one point per sample, positions and velocities).

Prints the table (``--markdown``: as a markdown table) and one JSON object as its last line.
"""

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

from pattern_generator.bench import connected_case
from pattern_generator.config import GeneratorConfig
from pattern_generator.generator import PatternGenerator
from pattern_generator.validation import (COLLISION_SAMPLE_EVERY, ValidationMargins,
                                          default_checker, validate)

#: Generation stages in the order they run, with the label of the table.
GENERATION_STAGES = (
    ("timeline", "timeline, desired ZMP, swing feet"),
    ("initial_motion", "initial motion (posture, upper-body joints)"),
    ("initial_torso", "initial torso path (pendulum, hip-height limit)"),
    ("upper_body_kinematics", "upper-body kinematics (once)"),
    ("ik", "leg IK (all passes)"),
    ("leg_kinematics", "leg kinematics: poses, COMs, spin (all passes)"),
    ("eq1", "Eq. 1 (all passes)"),
    ("solve", "banded solve (all corrections)"),
    ("torso_height", "hip-height limit again (after the 1st correction)"),
    ("output", "output arrays (velocities, Trajectory)"),
)


def _cpu(fn, *args):
    t0 = time.thread_time()
    out = fn(*args)
    return time.thread_time() - t0, out


def _joint_checks(traj, margins):
    """The joint part of validate(): what it runs without the collision check."""
    return validate(traj, ValidationMargins(
        joint_range_margin=margins.joint_range_margin,
        joint_velocity_fraction=margins.joint_velocity_fraction,
        collision_distance=margins.collision_distance,
        collision_slack=margins.collision_slack, check_collision=False))


def _collision_bound(checker, traj, margins):
    """Link poses and capsule distances as validate() has LegCollisionChecker.check compute
    them (every COLLISION_SAMPLE_EVERY-th sample and near the margin)."""
    pos, rot = checker._terms.poses(np.ascontiguousarray(traj.root_pos.T),
                                    np.ascontiguousarray(traj.root_rot.transpose(1, 2, 0)),
                                    np.ascontiguousarray(traj.q.T))
    pos, rot = pos[checker._rows], rot[checker._rows]
    d, _ = checker.sparse_bound_distances(pos, rot, COLLISION_SAMPLE_EVERY,
                                          margins.collision_distance + checker.slack)
    return d, pos, rot


def _fcl(checker, d, pos, rot, margins):
    """The exact fcl distances the bound leaves (as LegCollisionChecker.check refines)."""
    exact = np.broadcast_to(checker._pair_exact, d.shape)
    ks, ps = np.nonzero(~exact & (d < margins.collision_distance + checker.slack))
    for k, p in zip(ks.tolist(), ps.tolist()):
        checker.fcl_distance(p, pos[..., k], rot[..., k])
    return int(ks.size)


def _message(traj):
    """JointTrajectory as pattern_generator.node builds it (one point per sample)."""
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    jt = JointTrajectory()
    jt.joint_names = list(traj.joint_names)
    rel = traj.t - traj.t[0]
    for k in range(traj.t.size):
        ns = int(round(rel[k] * 1e9))
        jt.points.append(JointTrajectoryPoint(
            positions=traj.q[k].tolist(), velocities=traj.qd[k].tolist(),
            time_from_start=Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)))
    return jt


def profile(cycle=1.0, repeat=15, dt=0.005):
    gen = PatternGenerator(GeneratorConfig(dt=dt))
    _, conn, steps = connected_case(gen, cycle)
    margins = ValidationMargins()
    checker = default_checker(margins.collision_distance, margins.collision_slack)
    traj = gen.generate(conn, steps)
    validate(traj, margins)
    try:
        _message(traj)
        have_msgs = True
    except ImportError:
        have_msgs = False
    stages = {k: [] for k, _ in GENERATION_STAGES}
    passes, totals, val = [], [], {k: [] for k in ("joint_checks", "collision_bound", "fcl",
                                                   "validate", "message")}
    fcl_calls = 0
    for _ in range(repeat):
        c, traj = _cpu(gen.generate, conn, steps)
        totals.append(c)
        for k in stages:
            stages[k].append(traj.info["stage_cpu_s"].get(k, 0.0))
        passes.append(traj.info["iteration_cpu_s"])
        val["joint_checks"].append(_cpu(_joint_checks, traj, margins)[0])
        c, (d, pos, rot) = _cpu(_collision_bound, checker, traj, margins)
        val["collision_bound"].append(c)
        c, fcl_calls = _cpu(_fcl, checker, d, pos, rot, margins)
        val["fcl"].append(c)
        val["validate"].append(_cpu(validate, traj, margins)[0])
        if have_msgs:
            val["message"].append(_cpu(_message, traj)[0])
    med = statistics.median
    gen_cpu = med(totals)
    out = {
        "case": {"step_cycle_s": cycle, "dt_s": dt, "samples": int(traj.t.size),
                 "motion_time_s": traj.duration, "iterations": traj.iterations,
                 "zmp_error_mean_mm": float(traj.zmp_error.mean() * 1e3)},
        "repeat": repeat,
        "generation_stages_cpu_s": {k: med(v) for k, v in stages.items()},
        "pass_cpu_s": [med(p[i] for p in passes if i < len(p))
                       for i in range(max(len(p) for p in passes))],
        "generation_cpu_s": gen_cpu,
        "validation_cpu_s": {k: med(v) for k, v in val.items() if k != "message" and v},
        "fcl_calls": fcl_calls,
        "message_cpu_s": med(val["message"]) if val["message"] else None,
        "load_average": os.getloadavg(), "cpu_count": os.cpu_count(),
    }
    total = gen_cpu + out["validation_cpu_s"]["validate"]
    out["generation_plus_validation_cpu_s"] = total
    out["cpu_time_ratio"] = total / traj.duration
    return out


def table(out):
    """Rows (label, ms, share of generation + validation [%])."""
    total = out["generation_plus_validation_cpu_s"]
    rows = [(label, out["generation_stages_cpu_s"][k]) for k, label in GENERATION_STAGES]
    rows += [(f"pass {i}" + (" (IK, kinematics, Eq. 1, solve)" if i == 0 else ""), p)
             for i, p in enumerate(out["pass_cpu_s"])]
    rows.append(("**generate() total**", out["generation_cpu_s"]))
    v = out["validation_cpu_s"]
    rows += [("validation: joint limits (IK flag, finite, ranges, velocities)",
              v["joint_checks"]),
             ("validation: collision bound (link poses, capsule distances, bound between)",
              v["collision_bound"]),
             (f"validation: fcl ({out['fcl_calls']} calls)", v["fcl"]),
             ("**validate() total**", v["validate"]),
             ("**generation + validation**", total)]
    if out["message_cpu_s"] is not None:
        rows.append(("message conversion (JointTrajectory, not in the ratio)",
                     out["message_cpu_s"]))
    return [(label, s * 1e3, 100 * s / total) for label, s in rows]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--step-cycle", type=float, default=1.0)
    ap.add_argument("--dt", type=float, default=0.005)
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args(argv)
    out = profile(args.step_cycle, max(1, args.repeat), args.dt)
    c = out["case"]
    print(f"{c['samples']} samples, {c['motion_time_s']:.2f} s, {c['iterations']} iterations, "
          f"mean ZMP error {c['zmp_error_mean_mm']:.3f} mm; median of {out['repeat']} runs, "
          f"thread CPU time; load average {out['load_average'][0]:.2f} on "
          f"{out['cpu_count']} cores")
    if args.markdown:
        print("| stage | CPU [ms] | share |\n|---|---|---|")
    for label, ms, share in table(out):
        if args.markdown:
            print(f"| {label} | {ms:.2f} | {share:.0f} % |")
        else:
            print(f"{label:66s} {ms:7.2f} ms {share:5.1f} %")
    print(f"generation + validation / motion time: {100 * out['cpu_time_ratio']:.3f} %")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
