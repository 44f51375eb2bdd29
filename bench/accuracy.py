"""Multibody ZMP accuracy of the generator against cart-table preview control (the baseline).

    .venv/bin/python bench/accuracy.py [--scenarios forward,turning] [--repeat 5]
                                      [--png out/bench/accuracy_zmp_error.png]

Each scenario is what every online update does: a trajectory from standing (2 steps and the
stop), then the trajectory connected to it at its mid double support (the commanded step, one
more, the stopping step: the paper's 3 steps). The connected trajectory is the one measured;
the first one, from standing, is reported too (``from_standing``: the generator's own error and
the RNEA check).

* Ours: the generator's connected trajectory after 0 iterations (its initial guess, the
  linear inverted pendulum), after 1 iteration, and converged (default configuration).
* Baseline: Kajita's preview control (bench/preview_control.py) of the cart-table model with
  z_c = the COM height in the walking posture, run continuously from standing at rest over
  the generator's planned desired ZMP of the first trajectory up to the connection and then
  of the connected one (as hrpsys' GaitGenerator runs it: one controller, a queue of
  references). Its COM path becomes the torso's horizontal path by subtracting the
  whole-body COM offset from the root, computed by forward kinematics in the same posture
  (the trajectory's torso rotation, height and upper body, the legs standing under the hip:
  it cannot know where the swing leg goes, the cart-table model has no legs).
  Torso height and rotation, soles and upper-body joints are the generator's.

Both are then evaluated by the same code (``evaluate_zmp``): legs by the same analytic IK,
forward kinematics of every link plus the carried point masses, multibody ZMP (paper Eq. 1)
with the same finite differences. Error = |desired ZMP - multibody ZMP| per sample [m].
The converged trajectory is also checked independently (``RneaCheck``): Pinocchio's RNEA on
its samples (interior samples), and the held pose after its stop (the COM projection).
Prints one JSON object as its last line.
"""

import argparse
import json
import os
import statistics
import sys
import time
from dataclasses import replace

import numpy as np

import h7_description as h7
from pattern_generator.config import GeneratorConfig
from pattern_generator.connection import connection_state
from pattern_generator.gait import desired_zmp
from pattern_generator.generator import (HELD_POSE_DURATION, LEG_COLUMNS, PatternGenerator,
                                         PointMass, generate_from_standing, standing_state)
from pattern_generator.kinematics import com_positions, forward_kinematics
from pattern_generator.leg_ik import LegIK
from pattern_generator.link_terms import (LinkTerms, first_derivative_last, rigid_spin,
                                          root_angular_velocity)
from pattern_generator.multibody_zmp import multibody_zmp
from pattern_generator.rotations import yaw_to_matrix

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "pattern_generator", "test"))

from pg_helpers import forward_steps  # noqa: E402
from preview_control import preview_gains, run_preview_control  # noqa: E402

#: Hand payload of the payload scenario: 1 kg, 0.18 m below the right hand link's origin.
PAYLOAD_MASS = 1.0
PAYLOAD_OFFSET = (0.0, 0.0, -0.18)
PAYLOAD_LINK = "r_hand_link"
#: Ratio baseline / converged mean error the generator must reach on every scenario.
TARGET_RATIO = 10.0

#: name -> step length [m], step cycle [s], turn [rad/step], lateral [m/step], torso pitch
#: [rad], payload in the right hand. One parameter changes from the forward walk each time.
SCENARIOS = {
    "forward": dict(length=0.2, cycle=1.0),
    "turning": dict(length=0.0, cycle=1.0, turn=0.3),
    "side_stepping": dict(length=0.0, cycle=1.0, lateral=0.05),
    "slow_cycle_2s": dict(length=0.2, cycle=2.0),
    "payload_1kg_right_hand": dict(length=0.2, cycle=1.0, payload=True),
    "torso_pitch_10deg": dict(length=0.2, cycle=1.0, pitch=np.radians(10.0)),
}


class Evaluator:
    """The one multibody ZMP evaluation both methods go through."""

    def __init__(self, generator):
        self.model = generator.model
        self.dt = generator.cfg.dt
        self.ik = {s: LegIK(s) for s in ("l", "r")}
        self.masses = self.model.masses
        self.inertias = np.stack([b.inertia for b in self.model.bodies])
        self.links = LinkTerms(self.model, range(1, len(self.model.bodies)))

    def legs(self, root_pos, root_rot, soles, q):
        """q (N, 36) with both legs solved for the soles (dict side -> (N, 4) x, y, z, yaw),
        and (N,) True where both reached."""
        q = q.copy()
        ok = np.ones(q.shape[0], bool)
        for s in ("l", "r"):
            res = self.ik[s].solve(root_pos, root_rot, soles[s][:, :3],
                                   yaw_to_matrix(soles[s][:, 3]))
            q[:, LEG_COLUMNS[s]] = res.q
            ok &= res.ok
        return q, ok

    def com(self, root_pos, root_rot, q, payload):
        """Whole-body COM (N, 3) [m] with the point masses, and the per-body COMs
        (N, B + P, 3), masses (B + P,), body rotations (N, B, 3, 3)."""
        pos, rot = forward_kinematics(self.model, root_pos, root_rot, q)
        com = com_positions(self.model, pos, rot)
        masses = self.masses
        if payload:
            extra = np.stack([pos[:, p.body] + rot[:, p.body] @ np.asarray(p.offset)
                              for p in payload], axis=1)
            com = np.concatenate([com, extra], axis=1)
            masses = np.concatenate([masses, [p.mass for p in payload]])
        total = (masses[None, :, None] * com).sum(1) / masses.sum()
        return total, com, masses, rot

    def zmp(self, root_xy, traj, payload):
        """Multibody ZMP (N, 2) [m] of the torso horizontal path ``root_xy`` (N, 2) with the
        torso height, rotation, soles and upper body of ``traj``; and IK success (N,).
        The last pose is held for HELD_POSE_DURATION after the end, as the trajectory
        manager holds it (so the differences at the end are central ones, not one-sided)."""
        n = root_xy.shape[0]
        h = int(round(HELD_POSE_DURATION / self.dt))

        def held(x):
            return np.concatenate([x, np.repeat(x[-1:], h, axis=0)])

        root_pos = held(np.column_stack([root_xy, traj.root_pos[:, 2]]))
        root_rot = held(traj.root_rot)
        soles = {s: held(v) for s, v in traj.soles.items()}
        q, ok = self.legs(root_pos, root_rot, soles, held(traj.q))
        _, com, masses, rot = self.com(root_pos, root_rot, q, payload)
        zmp = multibody_zmp(com, masses, self.spin(root_rot, q), self.dt).zmp
        return zmp[:n], ok[:n]

    def spin(self, root_rot, q):
        """Spin momentum (N, 3) of every link, angular velocities from the joint rates (as
        the generator takes them; Pinocchio's RNEA gets them the same way from the samples)."""
        rot = np.ascontiguousarray(root_rot.transpose(1, 2, 0))
        w = root_angular_velocity(rot, self.dt)
        qt = np.ascontiguousarray(q.T)
        _, _, _, spin = self.links.evaluate(np.zeros((3, q.shape[0])), rot, w, qt,
                                            first_derivative_last(qt, self.dt))
        return (spin + rigid_spin(rot, self.inertias[0], w)).T

    def stance_com_offset(self, traj, stance, payload):
        """Whole-body COM relative to the root (N, 3) [m, odom axes] in the trajectory's
        posture (torso rotation and height, upper body) with both soles flat on the ground
        at ``stance`` = {side: (2,) sole position in the root's heading frame}."""
        n = traj.t.size
        yaw = traj.root_rpy[:, 2]
        rz = yaw_to_matrix(yaw)
        root_pos = np.column_stack([np.zeros((n, 2)), traj.root_pos[:, 2]])
        soles = {}
        for s, xy in stance.items():
            p = np.einsum("nij,j->ni", rz[:, :2, :2], np.asarray(xy))
            soles[s] = np.column_stack([p, np.zeros(n), yaw])
        q, _ = self.legs(root_pos, traj.root_rot, soles, traj.q)
        total, _, _, _ = self.com(root_pos, traj.root_rot, q, payload)
        return total - root_pos


class RneaCheck:
    """The multibody ZMP recomputed independently of the generator's code: Pinocchio's
    recursive Newton-Euler (``pin.rnea``) on the H7 URDF with a free-flyer root, from the
    trajectory's samples (joint and root velocities and accelerations by central finite
    differences on its grid; the root's angular ones from ``pin.log3`` of consecutive
    rotations). The ZMP is where the ground reaction's moment has no horizontal part:
    x = -n_y / f_z, y = n_x / f_z of the root wrench in odom. The end samples (one-sided
    differences) are left out; the held pose after the stop is static, its ZMP the COM
    projection (``pin.centerOfMass``)."""

    def __init__(self, model):
        import pinocchio as pin

        self.pin = pin
        self.base = h7.load_pinocchio()
        self.base.gravity.linear = np.array([0.0, 0.0, -9.80665])
        self.ids = [self.base.getJointId(n) for n in h7.JOINT_NAMES]
        self.qi = [self.base.joints[j].idx_q for j in self.ids]
        self.vi = [self.base.joints[j].idx_v for j in self.ids]
        self.model = model

    def _with_payload(self, payload):
        pm = self.base.copy()
        for p in payload:
            jid = pm.getJointId(self.model.bodies[p.body].joint) if p.body else 1
            pm.inertias[jid] = pm.inertias[jid] + self.pin.Inertia(
                p.mass, np.asarray(p.offset, float), np.zeros((3, 3)))
        return pm

    def zmp_error(self, traj, payload=()):
        """(interior error (N-2,), held-pose error (1,)) [m] against traj.zmp_desired."""
        pin = self.pin
        pm = self._with_payload(payload)
        data = pm.createData()
        dt = traj.dt
        rot, pos, qj = traj.root_rot, traj.root_pos, traj.q
        errs = []
        for k in range(1, traj.t.size - 1):
            q = pin.neutral(pm)
            v = np.zeros(pm.nv)
            a = np.zeros(pm.nv)
            q[:3] = pos[k]
            q[3:7] = pin.Quaternion(rot[k]).coeffs()
            w0 = pin.log3(rot[k - 1].T @ rot[k]) / dt
            w1 = pin.log3(rot[k].T @ rot[k + 1]) / dt
            w = 0.5 * (w0 + w1)
            v_lin = rot[k].T @ (pos[k + 1] - pos[k - 1]) / (2 * dt)
            acc = rot[k].T @ (pos[k + 1] - 2 * pos[k] + pos[k - 1]) / (dt * dt)
            v[:3], v[3:6] = v_lin, w
            a[:3], a[3:6] = acc - np.cross(w, v_lin), (w1 - w0) / dt
            q[self.qi] = qj[k]
            v[self.vi] = (qj[k + 1] - qj[k - 1]) / (2 * dt)
            a[self.vi] = (qj[k + 1] - 2 * qj[k] + qj[k - 1]) / (dt * dt)
            f = pin.SE3(rot[k], pos[k]).act(pin.Force(pin.rnea(pm, data, q, v, a)[:6]))
            zmp = np.array([-f.angular[1], f.angular[0]]) / f.linear[2]
            errs.append(np.linalg.norm(zmp - traj.zmp_desired[k]))
        q = pin.neutral(pm)
        q[:3] = pos[-1]
        q[3:7] = pin.Quaternion(rot[-1]).coeffs()
        q[self.qi] = qj[-1]
        com = pin.centerOfMass(pm, data, q)
        held = np.array([np.linalg.norm(com[:2] - traj.zmp_desired[-1])])
        return np.array(errs), held


def build_case(gen, name):
    """(first trajectory, connection, steps of the connected one, generate() kwargs)."""
    sc = SCENARIOS[name]
    kw = dict(turn=sc.get("turn", 0.0), lateral=sc.get("lateral", 0.0), cfg=gen.cfg)
    payload = ()
    if sc.get("payload"):
        payload = (PointMass(gen.model.body_index(PAYLOAD_LINK), np.array(PAYLOAD_OFFSET),
                             PAYLOAD_MASS),)
    gkw = dict(torso_posture=(0.0, sc.get("pitch", 0.0), 0.0), payload=payload)
    st = standing_state()
    first = generate_from_standing(gen, st, forward_steps(st.feet, "r", 2, sc["length"],
                                                          sc["cycle"], **kw), **gkw)
    conn = connection_state(first)
    steps = forward_steps(conn.feet, conn.next_swing, 2, sc["length"], sc["cycle"], **kw)
    return st, first, conn, steps, gkw


def _stats(err):
    return {"mean_mm": float(err.mean() * 1e3), "max_mm": float(err.max() * 1e3)}


def baseline_torso(ev, gains, ref, x0, s0, traj, stance, payload):
    """The baseline's torso path over ``traj``'s samples: preview control from state x0
    (3, 2) / integral s0 (2,) over ``ref`` (N, 2), minus the stance COM offset; also the legs
    (the whole joint trajectory the baseline delivers). Returns (root_xy, preview result)."""
    res = run_preview_control(gains, ref, x0, s0)
    offset = ev.stance_com_offset(traj, stance, payload)
    root_xy = res.com - offset[:, :2]
    ev.legs(np.column_stack([root_xy, traj.root_pos[:, 2]]), traj.root_rot, traj.soles, traj.q)
    return root_xy, res


def run_scenario(gen, ev, name, repeat=5, variants=None, rnea_check=None):
    """Numbers of one scenario; also the error series for the plot (key '_series')."""
    rnea_check = rnea_check or RneaCheck(gen.model)
    st, first, conn, steps, gkw = build_case(gen, name)
    payload = gkw["payload"]
    ours = {}
    for label, g in variants.items():
        times = []
        for _ in range(repeat if label == "converged" else 1):
            tr = g.generate(conn, steps, **gkw)
            times.append(tr.generation_time_s)
        ours[label] = (tr, statistics.median(times))
    second = ours["converged"][0]
    plan = second.zmp_desired
    # The connected trajectory's desired ZMP is the plan (no start from rest; its stop's
    # final ZMP moved to where the robot can come to rest, PatternGenerator); the first
    # trajectory's plan up to the connection is rebuilt from its timeline (its stored one
    # adds the start's bump, which preview control does not need: it anticipates).
    k = first.index_at(conn.time)
    plan_first, _ = desired_zmp(first.timeline, first.t - first.t[0])
    plan_second, _ = desired_zmp(second.timeline, second.t - second.t[0])
    before_stop = int(round(second.timeline.phases[-1].ramp_start / gen.cfg.dt))
    assert np.allclose(plan_second[:before_stop], plan[:before_stop], atol=1e-12)
    ref = np.concatenate([plan_first[:k], plan])

    stance = {s: np.array([st.feet[s].x, st.feet[s].y]) - st.root_pos[:2] for s in ("l", "r")}
    offset = ev.stance_com_offset(second, stance, payload)
    z_c = float(offset[:, 2].mean() + second.root_pos[:, 2].mean())
    t0 = time.perf_counter()
    gains = preview_gains(gen.cfg.dt, z_c)
    gains_time = time.perf_counter() - t0
    com0, _, _, _ = ev.com(first.root_pos[:1], first.root_rot[:1], first.q[:1], payload)
    x0 = np.vstack([com0[0, :2], np.zeros((2, 2))])
    full = run_preview_control(gains, ref, x0)
    # The same controller continued from its state at the connection (what a per-trajectory
    # run costs); it reproduces the continuous run's samples.
    s_k = (full.zmp[:k] - ref[:k]).sum(0)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        root_xy_b, res = baseline_torso(ev, gains, plan, full.states[k], s_k, second, stance,
                                        payload)
        times.append(time.perf_counter() - t0)
    assert np.allclose(res.com, full.com[k:k + plan.shape[0]], atol=1e-9)

    zmp_b, ok_b = ev.zmp(root_xy_b, second, payload)
    out = {"samples": int(second.t.size), "duration_s": second.duration, "z_c_m": z_c,
           "baseline": _stats(np.linalg.norm(plan - zmp_b, axis=1)),
           "baseline_cart_table_mean_mm": float(
               np.linalg.norm(plan - res.zmp, axis=1).mean() * 1e3),
           "baseline_ik_ok": float(ok_b.mean()),
           "baseline_time_s": statistics.median(times), "baseline_gains_time_s": gains_time}
    series = {"t": second.t - second.t[0], "baseline": np.linalg.norm(plan - zmp_b, axis=1)}
    for label, (tr, gt) in ours.items():
        zmp, ok = ev.zmp(tr.root_pos[:, :2], tr, payload)
        err = np.linalg.norm(plan - zmp, axis=1)
        out[label] = _stats(err)
        out[label]["ik_ok"] = float(ok.mean())
        series[label] = err
    out["converged"]["iterations"] = second.iterations
    rnea, held = rnea_check.zmp_error(second, payload)
    out["converged"]["held_pose_max_mm"] = float(second.zmp_error_held.max() * 1e3)
    out["rnea_check"] = {"interior_mean_mm": float(rnea.mean() * 1e3),
                         "interior_max_mm": float(rnea.max() * 1e3),
                         "held_pose_mm": float(held.max() * 1e3)}
    out["converged"]["generation_time_s"] = ours["converged"][1]
    out["generator_history_mean_mm"] = [round(v * 1e3, 4) for v in second.zmp_error_history]
    out["evaluator_vs_generator_max_diff_mm"] = float(
        np.abs(ev.zmp(second.root_pos[:, :2], second, payload)[0] - second.zmp).max() * 1e3)
    out["ratio_mean_baseline_over_converged"] = (out["baseline"]["mean_mm"]
                                                 / out["converged"]["mean_mm"])
    out["ratio_max_baseline_over_converged"] = (out["baseline"]["max_mm"]
                                                / out["converged"]["max_mm"])
    # The first trajectory, from standing at rest, against its own desired ZMP (the plan
    # plus the start's bump the generator solves for).
    rnea_f, held_f = rnea_check.zmp_error(first, payload)
    out["from_standing"] = {
        **_stats(first.zmp_error), "iterations": first.iterations,
        "held_pose_max_mm": float(first.zmp_error_held.max() * 1e3),
        "rnea_check": {"interior_mean_mm": float(rnea_f.mean() * 1e3),
                       "interior_max_mm": float(rnea_f.max() * 1e3),
                       "held_pose_mm": float(held_f.max() * 1e3)}}
    out["_series"] = series
    return out


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(results)
    cols = min(3, len(names))
    rows = (len(names) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 3.4 * rows), squeeze=False)
    style = {"baseline": ("C3", "preview control"), "initial_guess": ("C7", "initial guess"),
             "first_iteration": ("C1", "1 iteration"), "converged": ("C0", "converged")}
    for ax, name in zip(axes.flat, names):
        s = results[name]["_series"]
        for key, (color, label) in style.items():
            ax.semilogy(s["t"], np.maximum(s[key] * 1e3, 1e-4), color=color, label=label, lw=1)
        ax.set_title(name)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("|ZMP error| [mm]")
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def run(names=None, repeat=5, png=None, dt=0.005):
    cfg = GeneratorConfig(dt=dt)
    gen = PatternGenerator(cfg)
    variants = {"initial_guess": PatternGenerator(replace(cfg, max_iterations=0)),
                "first_iteration": PatternGenerator(replace(cfg, max_iterations=1)),
                "converged": gen}
    ev = Evaluator(gen)
    check = RneaCheck(gen.model)
    results = {n: run_scenario(gen, ev, n, repeat, variants, check)
               for n in (names or SCENARIOS)}
    if png:
        plot(results, png)
    for r in results.values():
        r.pop("_series")
    ratios = [r["ratio_mean_baseline_over_converged"] for r in results.values()]
    out = {"dt_s": dt, "repeat": repeat, "scenarios": results,
           "min_ratio_mean": min(ratios), "target_ratio": TARGET_RATIO,
           "target_met": bool(min(ratios) >= TARGET_RATIO), "cpu_count": os.cpu_count(),
           "total_mass_kg": float(gen.model.total_mass), "robot": h7.BASE_LINK}
    if png:
        out["png"] = png
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default=",".join(SCENARIOS),
                    help="comma-separated subset of: " + ", ".join(SCENARIOS))
    ap.add_argument("--repeat", type=int, default=5, help="timing runs (median)")
    ap.add_argument("--png", default=None, help="write the ZMP-error plot here")
    args = ap.parse_args(argv)
    names = [n for n in args.scenarios.split(",") if n]
    unknown = set(names) - set(SCENARIOS)
    if unknown:
        ap.error(f"unknown scenarios {sorted(unknown)}")
    out = run(names, args.repeat, args.png)
    for name, r in out["scenarios"].items():
        print(f"{name:24s} baseline {r['baseline']['mean_mm']:7.3f} / "
              f"{r['baseline']['max_mm']:7.3f} mm   initial {r['initial_guess']['mean_mm']:7.3f}"
              f"   1 it {r['first_iteration']['mean_mm']:6.3f}   converged "
              f"{r['converged']['mean_mm']:6.3f} / {r['converged']['max_mm']:6.3f} mm   "
              f"ratio {r['ratio_mean_baseline_over_converged']:6.1f}   RNEA "
              f"{r['rnea_check']['interior_mean_mm']:.3f} / {r['rnea_check']['interior_max_mm']:.3f}"
              f" mm, held {r['rnea_check']['held_pose_mm']:.3f} mm")
        f = r["from_standing"]
        print(f"{'':24s} from standing: {f['iterations']} it, {f['mean_mm']:.3f} / "
              f"{f['max_mm']:.3f} mm, RNEA {f['rnea_check']['interior_mean_mm']:.3f} / "
              f"{f['rnea_check']['interior_max_mm']:.3f} mm, held "
              f"{f['rnea_check']['held_pose_mm']:.3f} mm")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
