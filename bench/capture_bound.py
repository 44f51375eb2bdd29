"""The capturability bound of bench/push.py's pushes: the largest impulse that a ZMP anywhere
inside the support could survive, per phase and direction, for three sets of means.

    python bench/capture_bound.py [--json] [--edge-margin 0.015] [--compare docs/push_table.json]

prints the table (unless --json) and, last, one JSON line {"means": {means: {"min_Ns",
"by_direction", "by_phase"}}, ...}, bench/push.py's shape.

Linear inverted pendulum (omega = sqrt(g / z_c)), divergent component of motion
xi = c + c' / omega (Englsberger et al., IEEE T-RO 2015), capturability as in Koolen et al.
(IJRR 2012). With a push F, xi' = omega (xi - p) + F / (m omega), and a state is capturable
iff some ZMP path p(t) inside the support gives xi(t0) = int omega exp(-omega (t - t0)) p dt.
The walk's own desired ZMP is one such path. A push of impulse J [N s] over T_p [s] from t0
adds J / (m omega) (1 - exp(-omega T_p)) / (omega T_p) to xi(t0), so along a direction u the
largest impulse is

    J_max = m omega margin omega T_p / (1 - exp(-omega T_p)),
    margin = int omega exp(-omega (t - t0)) (max over the support at t of u.p - u.p_plan(t)) dt.

The support at t is the loaded soles' rectangles (less ``edge_margin``). The means:

- ``ankle``: the plan's landings and timing, what the Online Balancer alone has;
- ``stepping``: every landing from the push on moved as far along u as Figure 3's limits
  allow from where the other foot really is (footprint_planner.limits.clamp_landing), at the
  plan's times; a landing less than MIN_TIME_TO_LANDING after the push start stays;
- ``stepping_timing``: the better of ``stepping`` and ``stepping`` with a swing under way at
  the push landing EARLIEST_LANDING after it, the rest of the plan following that much
  earlier (a sooner landing helps a push towards the swing side, and hurts one towards the
  stance foot, which then lifts sooner).

It is an upper bound for the robot: the CoM height is held, the push acts at the CoM (a push
on base_link also turns the robot), the ZMP reaches the sole's edge at once and the axes are
decoupled. The walk, phases, push and directions are bench/push.py's. Frames: odom (the walk
goes along +x, so forward is +x and left +y).
"""

import argparse
import json
import math
import os
import sys

import numpy as np

from footprint_planner.footprint import side_sign
from footprint_planner.geometry import FootGeometry, relative, rotate
from footprint_planner.limits import StepLimits, clamp_landing
from online_balancer import BalancerGains

import h7_description as hd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from push import DIRECTIONS as PUSH_DIRECTIONS, PUSH_DURATION, STEP_INDEX  # noqa: E402
from walk_reference import walk_reference  # noqa: E402

GRAVITY = 9.81
COM_HEIGHT = BalancerGains().com_height   # [m] the LIPM height the Online Balancer uses
#: bench/push.py's directions, horizontal.
DIRECTIONS = {d: tuple(v[:2]) for d, v in PUSH_DIRECTIONS.items()}
MIN_TIME_TO_LANDING = 0.08   # [s] a swing this close to its landing cannot be redirected
EARLIEST_LANDING = 0.25      # [s] after the push, the soonest a swing under way can land
MEANS = ("ankle", "stepping", "stepping_timing")
SEARCH = np.linspace(0.0, 0.6, 121)   # [m] landing moves tried along u (clamped)


def robot_mass():
    """Total mass [kg] of the H7 model (h7_description's source numbers)."""
    return float(sum(v["mass"] for v in hd.source_model()["links"].values()))


def discounted(t, f, t0, omega):
    """int_t0^inf omega exp(-omega (t - t0)) f dt for samples f (N,) at times t (N,) [s],
    piecewise constant, the last value held for ever."""
    e = np.exp(-omega * (np.asarray(t, float) - t0))
    return float(np.sum(f[:-1] * (e[:-1] - e[1:])) + f[-1] * e[-1])


def impulse_of(margin, mass, omega, push_duration=PUSH_DURATION):
    """Impulse [N s] of a push lasting ``push_duration`` [s] whose DCM addition is ``margin``
    [m] (module docstring)."""
    wt = omega * push_duration
    return mass * omega * margin * (wt / -math.expm1(-wt) if wt > 0.0 else 1.0)


class Plan:
    """The walk reference's chained plan on its generator grid: times t (N,) [s], soles
    {side: (N, 3) x, y, yaw}, desired ZMP (N, 2) [m, odom], support (N,) (0 double, 1 left,
    2 right)."""

    def __init__(self, trajectories):
        t, soles, zmp, support = [], {"l": [], "r": []}, [], []
        for i, tr in enumerate(trajectories):
            end = trajectories[i + 1].start_time if i + 1 < len(trajectories) else math.inf
            m = tr.t < end - 1e-9
            t.append(tr.t[m])
            zmp.append(tr.zmp_desired[m])
            support.append(tr.support[m])
            for s in soles:
                soles[s].append(tr.soles[s][m][:, [0, 1, 3]])
        self.t = np.concatenate(t)
        self.zmp = np.concatenate(zmp)
        self.support = np.concatenate(support)
        self.soles = {s: np.concatenate(v) for s, v in soles.items()}
        self.dt = float(trajectories[0].dt)

    def loaded(self, side):
        """(N,) bool: the ``side`` sole carries the robot."""
        return np.isin(self.support, (0, 1 if side == "l" else 2))

    def landings(self, k0):
        """[(sample index, side)] of the landings after sample ``k0``."""
        s = self.support
        k = np.flatnonzero((s[1:] == 0) & (s[:-1] != 0)) + 1
        return [(int(i), "r" if s[i - 1] == 1 else "l") for i in k if i > k0]


def _farthest(stance, landing, side, u, limits, geometry):
    """The move (2,) [m, odom] of ``landing`` (3,) that goes farthest along ``u`` among the
    ones Figure 3's limits allow from ``stance`` (3,)."""
    rel = relative(np.asarray(stance, float), np.asarray(landing, float))
    u_local = np.array(rotate(u[0], u[1], -stance[2]))
    tries = np.tile(rel, (SEARCH.size, 1))
    tries[:, :2] += SEARCH[:, None] * u_local
    moved = clamp_landing(tries, side_sign(side), limits, geometry)[:, :2] - rel[:2]
    best = moved[int(np.argmax(moved @ u_local))]
    return np.array(rotate(best[0], best[1], stance[2]))


def _reach(soles, loaded, u, geometry, edge_margin):
    """(N,) farthest point along u of the loaded sole rectangles (soles (N, 3) per side)."""
    hl = geometry.sole_length / 2.0 - edge_margin
    hw = geometry.sole_width / 2.0 - edge_margin
    out = np.full(loaded["l"].shape, -np.inf)
    for side, pose in soles.items():
        c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
        # Farthest corner along u of a rectangle turned by yaw: |u.x_axis| hl + |u.y_axis| hw.
        far = pose[:, 0] * u[0] + pose[:, 1] * u[1] \
            + np.abs(c * u[0] + s * u[1]) * hl + np.abs(-s * u[0] + c * u[1]) * hw
        out = np.where(loaded[side], np.maximum(out, far), out)
    return out


def bound(plan, k0, u, means, mass, omega, limits, geometry, edge_margin=0.0):
    """Largest impulse [N s] along ``u`` (2,) of a push starting at sample ``k0`` with
    ``means`` "ankle", "stepping" or "early" (stepping with the earlier landing;
    ``stepping_timing`` is the better of the last two, module docstring)."""
    u = np.asarray(u, float)
    t0 = plan.t[k0]
    rows = np.arange(k0, plan.t.size)
    p_plan = plan.zmp[rows] @ u
    xi_plan = discounted(plan.t[rows], p_plan, t0, omega)
    src = rows.copy()
    if means == "early" and plan.support[k0] != 0:
        land = next(k for k, _ in plan.landings(k0))
        early = k0 + int(round(EARLIEST_LANDING / plan.dt))
        if early < land:
            src = np.where(rows < early, rows, np.minimum(rows + land - early, rows[-1]))
    soles = {s: plan.soles[s][src].copy() for s in "lr"}
    loaded = {s: plan.loaded(s)[src] for s in "lr"}
    if means != "ankle":
        offset = {"l": np.zeros(2), "r": np.zeros(2)}
        # Landings in the order the (retimed) plan makes them, each from the other foot moved.
        for k, side in plan.landings(k0):
            i = int(np.searchsorted(src, k))
            if i >= src.size or src[i] != k:
                continue                      # cut out by the earlier landing
            other = "r" if side == "l" else "l"
            stance = plan.soles[other][k] + np.r_[offset[other], 0.0]
            landing = plan.soles[side][k] + np.r_[offset[other], 0.0]
            if plan.t[rows[i]] - t0 >= MIN_TIME_TO_LANDING:
                offset[side] = offset[other] + _farthest(stance, landing, side, u, limits,
                                                         geometry)
            else:
                offset[side] = np.zeros(2)       # too late to redirect: the planned landing
            lifts = np.flatnonzero(~loaded[side][i:])
            end = i + (int(lifts[0]) if lifts.size else src.size - i)
            soles[side][i:end, :2] += offset[side]
    reach = _reach(soles, loaded, u, geometry, edge_margin)
    margin = discounted(plan.t[rows], reach, t0, omega) - xi_plan
    return impulse_of(max(margin, 0.0), mass, omega)


def run(phases, edge_margin=0.0, means=MEANS):
    """{means: {"min_Ns", "by_direction", "by_phase"}}, bench/push.py's JSON shape."""
    ref = walk_reference()
    plan = Plan(ref.trajectories)
    t_push0 = ref.single_support_starts()[STEP_INDEX] * ref.dt
    omega = math.sqrt(GRAVITY / COM_HEIGHT)
    mass, limits, geometry = robot_mass(), StepLimits(), FootGeometry.from_h7()
    # Each cell's bound per set of means, each computed once ("early" only for the timing).
    cells = {}
    for ph in phases:
        k0 = int(np.searchsorted(plan.t, t_push0 + ph * 1.0 - 1e-9))
        for d, u in DIRECTIONS.items():
            j = {b: bound(plan, k0, u, b, mass, omega, limits, geometry, edge_margin)
                 for b in ("ankle", "stepping", "early")}
            j["stepping_timing"] = max(j["stepping"], j["early"])
            cells[ph, d] = j
    out = {}
    for m in means:
        by_phase = [{"phase": ph, **{d: round(cells[ph, d][m], 1) for d in DIRECTIONS}}
                    for ph in phases]
        by_dir = {d: min(r[d] for r in by_phase) for d in DIRECTIONS}
        out[m] = {"min_Ns": min(by_dir.values()), "by_direction": by_dir,
                  "by_phase": by_phase}
    return out


def compare(result, table):
    """{controller: {"min_share", "by_phase"}}: each measured limit of ``table`` (bench/push.py's
    JSON object) as a share of this bound's ``ankle`` cell at the same phase and direction
    (a phase the bound has no row for is left out)."""
    ankle = {row["phase"]: row for row in result["ankle"]["by_phase"]}
    out = {}
    for name, c in table["controllers"].items():
        rows = []
        for row in c["by_phase"]:
            b = ankle.get(row["phase"])
            if b is None:
                continue
            rows.append({"phase": row["phase"], **{
                d: round(row[d] / b[d], 3) for d in DIRECTIONS if d in row and b[d] > 0.0}})
        shares = [v for r in rows for k, v in r.items() if k != "phase"]
        out[name] = {"min_share": min(shares) if shares else None, "by_phase": rows}
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print only the JSON line")
    ap.add_argument("--edge-margin", type=float, default=0.0,
                    help="[m] the ZMP stays this far inside each sole (the balancer: 0.015)")
    ap.add_argument("--compare", default="",
                    help="bench/push.py --json output: print its limits as shares of the bound")
    args = ap.parse_args(argv)
    phases = [i / 8 for i in range(8)]
    result = run(phases, args.edge_margin)
    out = {"means": result, "edge_margin_m": args.edge_margin, "com_height_m": COM_HEIGHT,
           "mass_kg": round(robot_mass(), 3)}
    if args.compare:
        with open(args.compare) as f:
            out["measured_share_of_ankle_bound"] = compare(result, json.load(f))
    line = json.dumps(out)
    if not args.json:
        print(f"mass {robot_mass():.1f} kg, LIPM height {COM_HEIGHT} m, push "
              f"{PUSH_DURATION} s, edge margin {args.edge_margin} m; largest impulse [N s] "
              "fwd / back / left / right")
        for m, r in result.items():
            print(f"{m}: min {r['min_Ns']}, by direction {r['by_direction']}")
            for row in r["by_phase"]:
                print(f"   phase {row['phase']:.3f}: " + " / ".join(
                    f"{row[d]:5.1f}" for d in DIRECTIONS))
        for name, c in out.get("measured_share_of_ankle_bound", {}).items():
            print(f"{name} / ankle bound: min {c['min_share']}")
            for row in c["by_phase"]:
                print(f"   phase {row['phase']:.3f}: " + " / ".join(
                    f"{row.get(d, float('nan')):5.2f}" for d in DIRECTIONS))
    print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
