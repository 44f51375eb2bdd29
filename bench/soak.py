"""Soak: the whole walking system (lockstep) under seeded random teleop, watched for falls.

    python bench/soak.py --minutes M --seed S [--json] [--out DIR] [--record] [--window T0 T1]
                         [--sim-param NAME=VALUE ...]

Starts the four nodes (and optionally the recorder) as processes on a private ROS_DOMAIN_ID
and plays a random teleop script: velocities anywhere in and beyond the planner's range,
step cycles 0.7-2.0 s, torso postures (some beyond the generator's clamps), arm presets,
a payload in the right hand on and off, stops and restarts. A fall is what walking_demo
counts (root more than 0.15 m below standing, tilt over 20 deg from the referenced attitude,
the sim's fall diagnostic) or any link but the soles touching the ground (the sim's 'h7_sim_bridge: contacts').
The last line printed with --json is the summary: sim_minutes, steps, falls,
updates_accepted (degraded ones included), updates_degraded (the accepted updates the
generator had to make milder, by what it gave up), updates_rejected (by reason),
updates_accepted_share, generation_delivery_delay_s and generation_request_to_answer_s
(p50, p99, max wall seconds: request to the answer's arrival at the manager, without and with
the generator's own compute time), trajectories_executed_invalid (accepted trajectories whose
generator info, as the monitor saw it, did not say validation ok),
trajectories_executed_info_unseen (accepted ones whose info the monitor missed; the manager
itself refuses an OK answer without validation ok), zmp_outside_support_share, node_crashes,
real_time_factor.

The module is also the fault-test harness (test/test_rel_faults.py): ``System`` runs a
scenario with a hook called every loop (kill, stop or restart nodes), ``run`` returns the
summary.
"""

import argparse
import contextlib
import dataclasses
import json
import math
import os
import random
import signal
import sys
import time

import h7_description as h7
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from std_msgs.msg import String

from h7_bringup.launch import WALKING_NODES, NodeGroup, NodeSpec, private_domain_id
from h7_bringup.progress import ProgressLine
from h7_bringup.start_gate import start_simulation
from h7_bringup.walking_demo import (FEEDBACK, Monitor, Segment, domain_id_arg, node_param,
                                        recorder_spec, sim_param, sim_params, summarize)

#: Arm presets the random teleop picks from (one unknown name: must be ignored).
ARM_PRESETS = ("arms_down", "arms_forward", "right_hand_raised", "carrying", "no_such_preset")


def random_scenario(minutes, seed):
    """Seeded random teleop: Segments covering ``minutes`` of simulated time, starting with
    1 s of standing and ending with a 5 s stop."""
    rng = random.Random(seed)
    segs = [Segment(1.0, label="stand")]
    total, target = 1.0, minutes * 60.0 - 5.0
    torso, arms, payload = (0.0, 0.0, 0.0), "arms_down", 0.0
    while total < target:
        dur = min(rng.uniform(1.0, 6.0), max(target - total, 0.5))
        r = rng.random()
        if r < 0.15:
            vx = vy = wz = 0.0                                  # stop (and later restart)
            label = "stop"
        elif r < 0.25:
            # Far beyond the range (the planner clamps); sometimes absurd.
            scale = rng.choice((2.0, 10.0))
            vx, vy, wz = (rng.uniform(-0.25, 0.4) * scale, rng.uniform(-0.2, 0.2) * scale,
                          rng.uniform(-0.6, 0.6) * scale)
            label = "beyond range"
        else:
            vx, vy, wz = (rng.uniform(-0.15, 0.3), rng.uniform(-0.12, 0.12),
                          rng.uniform(-0.4, 0.4))
            label = "walk"
        cycle = rng.uniform(0.7, 2.0)
        if rng.random() < 0.3:
            torso = (rng.uniform(-0.25, 0.25), rng.uniform(-0.3, 0.3), rng.uniform(-0.35, 0.35))
            if rng.random() < 0.5:
                torso = (0.0, 0.0, 0.0)
        if rng.random() < 0.25:
            arms = rng.choice(ARM_PRESETS)
        if rng.random() < 0.2:
            payload = 0.0 if payload > 0.0 else round(rng.uniform(0.5, 2.5), 2)
        segs.append(Segment(round(dur, 3), round(vx, 4), round(vy, 4), round(wz, 4),
                            round(cycle, 3), label, tuple(round(a, 4) for a in torso), arms,
                            payload))
        total += dur
    segs.append(Segment(5.0, 0.0, 0.0, 0.0, 1.0, "final stop", (0.0, 0.0, 0.0), "arms_down",
                        0.0))
    return tuple(segs)


class SoakMonitor(Monitor):
    """walking_demo's Monitor plus what a soak needs: every generator info (validation per
    trajectory id), accepted ids, phases and contact diagnostics."""

    def __init__(self, scenario, teleop=True):
        super().__init__(scenario, teleop=teleop)
        self.info_validation = {}     # trajectory_id -> "validation" value of its info
        self.info_degraded = {}       # trajectory_id -> what its generator gave up (degraded)
        self.delivery = []            # (delivery delay, request to answer) [s wall]
        self.accepted_ids = []
        self.phases = []              # (sim time, wall time, phase) on every change
        self.contact_events = []      # (sim time, ground links other than feet, self coll.)
        self.watchdog_events = []     # (sim time, wall time, level, message)
        self.diag_events = []         # (sim time, name, level, values) of manager decisions
        self.sim_status = {}          # values of the last 'h7_sim_bridge: status'
        self.create_subscription(DiagnosticStatus, "/walking/trajectory_info", self._on_info,
                                 50)
        self.create_subscription(String, "/walking/phase", self._on_phase, 10)

    def _on_info(self, msg):
        values = {kv.key: kv.value for kv in msg.values}
        tid = values.get("trajectory_id")
        if tid and "validation" in values:
            self.info_validation[tid] = values["validation"]
        if tid and values.get("degraded"):
            self.info_degraded[tid] = values["degraded"]

    def _on_phase(self, msg):
        if not self.phases or self.phases[-1][2] != msg.data:
            self.phases.append((self.now, time.monotonic(), msg.data))

    def _on_diag(self, msg):
        super()._on_diag(msg)
        for st in msg.status:
            values = {kv.key: kv.value for kv in st.values}
            level = st.level[0] if isinstance(st.level, bytes) else st.level
            if st.name == "h7_sim_bridge: contacts" and level != 0:
                links = values.get("ground_links_other_than_feet", "")
                self.contact_events.append((self.now, links,
                                            values.get("leg_self_collisions", "")))
            elif st.name == "trajectory_manager: accepted":
                self.accepted_ids.append(values.get("trajectory_id", ""))
            elif st.name == "h7_sim_bridge: status":
                self.sim_status = values
            elif st.name == "trajectory_manager: delivery":
                try:
                    self.delivery.append((float(values["delivery_delay_wall_s"]),
                                          float(values["request_to_answer_wall_s"]),
                                          float(values.get("request_hop_wall_s", "nan")),
                                          float(values.get("answer_hop_wall_s", "nan"))))
                except (KeyError, ValueError):
                    pass
            elif st.name == "trajectory_manager: watchdog":
                self.watchdog_events.append((self.now, time.monotonic(), level, st.message))
            if st.name.startswith("trajectory_manager: "):
                self.diag_events.append((self.now, st.name.split(": ")[1], level, values))

    def moved_between(self, t_from, t_to):
        """Distance [m] the root travelled (path length) between two sim times."""
        pts = [(x, y) for (t, x, y, *_) in self.odom if t_from <= t <= t_to]
        return sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(pts, pts[1:]))


class System:
    """The walking system of one run: nodes, monitor, expected deaths; a context manager
    that stops every process it started, also on failure.

    ``hosts``: an entered h7_bringup.hosts.Hosts: every node runs on its host
    (hosts.PLACEMENT), the teleop script as a node of its own on the operator's
    (scripted_teleop_node), and the monitor, which then only watches, on the robot's host."""

    def __init__(self, scenario, out_dir, extra_params=None, record=False, domain_id=None,
                 log=print, hosts=None):
        self.scenario = tuple(scenario)
        self.out_dir = out_dir
        self.log = log
        os.makedirs(out_dir, exist_ok=True)
        self.domain = domain_id if domain_id is not None else private_domain_id()
        self.specs = {}
        for s in WALKING_NODES:
            params = dict((extra_params or {}).get(s.name, {}))
            if s.name == "h7_sim_bridge":
                params.setdefault("start_paused", True)   # started once every node is up
            self.specs[s.name] = NodeSpec(s.name, s.module, s.package, s.config, params)
        self.bag = os.path.join(out_dir, "walk.mcap")
        if record:
            if os.path.exists(self.bag):
                os.remove(self.bag)
            self.specs["recorder"] = recorder_spec(self.bag)
        self.hosts = hosts
        if hosts is not None:
            from h7_bringup.hosts import PLACEMENT
            from h7_bringup.scripted_teleop_node import save_scenario

            script = os.path.join(out_dir, "teleop_scenario.json")
            save_scenario(self.scenario, script)
            self.specs["teleop"] = NodeSpec("teleop", "h7_bringup.scripted_teleop_node",
                                            "h7_sim_bridge", args=(script,))
            for name, spec in self.specs.items():
                host = PLACEMENT[name]
                self.specs[name] = dataclasses.replace(spec, prefix=hosts.prefix(host),
                                                       env=hosts.env(host))
        self.group = NodeGroup(self.specs.values(), self.domain, os.path.join(out_dir, "logs"))
        self.expected_down = set()    # nodes the caller killed or stopped on purpose
        self.crashes = []             # (name, exit code, sim time) of unexpected exits
        self.mon = None
        self.sim0 = self.wall0 = None

    # -- faults -------------------------------------------------------------------------
    def kill(self, name, sig=signal.SIGKILL):
        self.expected_down.add(name)
        self.group.kill(name, sig)
        self.log(f"soak: {name} killed ({sig.name}) at script time {self.script_time:.2f} s")

    def restart(self, name):
        spec = self.specs[name]
        if name == "h7_sim_bridge":           # nobody would unpause it again
            spec = dataclasses.replace(spec, params=dict(spec.params, start_paused=False))
        self.group.start(spec)
        self.expected_down.discard(name)
        self.log(f"soak: {name} restarted at script time {self.script_time:.2f} s")

    def signal(self, name, sig):
        os.killpg(self.group.procs[name].pid, sig)

    @property
    def script_time(self):
        return self.mon.script_time if self.mon is not None else 0.0

    # -- running ------------------------------------------------------------------------
    def __enter__(self):
        os.environ["ROS_DOMAIN_ID"] = str(self.domain)
        self._env_before = os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE")
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        self._where = contextlib.ExitStack()
        try:
            self.group.start_all()
            if self.hosts is not None:
                # The monitor watches from the robot's host; this thread stays there until
                # the exit, so whatever sockets DDS opens for it are there.
                os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SUBNET"
                self._where.enter_context(self.hosts.inside("robot"))
            rclpy.init()
            self.mon = SoakMonitor(self.scenario, teleop=self.hosts is None)
            start_simulation(self.mon, len(self.specs), started=lambda: self.mon.now > 0.0,
                             log=self.log)
        except BaseException:
            self._where.close()
            self.group.stop()
            raise
        self.wall0 = time.monotonic()
        return self

    def __exit__(self, *exc):
        try:
            if self.mon is not None:
                self.mon.destroy_node()
            rclpy.try_shutdown()
        finally:
            self._where.close()
            os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = self._env_before or "LOCALHOST"
            self.codes = self.group.stop()
        return False

    def _check_crashes(self):
        for name, p in self.group.procs.items():
            code = p.poll()
            if code is not None and name not in self.expected_down and \
                    name not in {c[0] for c in self.crashes}:
                self.crashes.append((name, code, self.mon.now))
                self.log(f"soak: node {name} exited with {code} at sim {self.mon.now:.2f} s")

    def spin(self, until=None, hook=None, wall_timeout=None, stop_on_crash=True,
             stop_on_fall=True):
        """Spin until script time ``until`` [s] (default: the scenario's end); ``hook(self)``
        is called every loop. Returns False on a wall timeout, a crash, or (with
        ``stop_on_fall``) the manager's fall reaction."""
        duration = sum(s.duration for s in self.scenario)
        until = duration if until is None else until
        # A hang guard, not a speed check: lockstep runs at whatever pace the machine allows
        # (real-time factor 0.08 at load 28 on 2 cores made 6 wall s per sim s too short).
        deadline = time.monotonic() + (wall_timeout if wall_timeout is not None
                                       else 90.0 + 20.0 * until)
        while time.monotonic() < deadline:
            rclpy.spin_once(self.mon, timeout_sec=0.02)
            if self.sim0 is None and self.mon.now > 0:
                self.sim0, self.wall0 = self.mon.now, time.monotonic()
            if hook is not None:
                hook(self)
            self._check_crashes()
            if self.crashes and stop_on_crash:
                return False
            if self.mon.t0 is not None and self.mon.script_time >= until:
                return True
            if self.mon.safe_stops and stop_on_fall:
                # The manager reacted to a fall: the run is over, nothing more is driven.
                self.log(f"soak: fall reaction at sim {self.mon.safe_stops[0][0]:.2f} s "
                         f"({self.mon.safe_stops[0][1]}): the run stops here")
                return False
        self.log(f"soak: wall timeout at script time {self.script_time:.2f} s")
        return False

    def summary(self):
        """walking_demo's summary plus the soak fields."""
        mon = self.mon
        wall = time.monotonic() - (self.wall0 or time.monotonic())
        sim = (mon.now - self.sim0) if self.sim0 is not None else 0.0
        g = h7.leg_geometry()
        s = summarize(mon, wall, sim, g.sole_length, g.sole_width)
        ground = [(t, links) for t, links, _ in mon.contact_events if links]
        if ground:
            s.setdefault("fall_reasons", []).append(
                f"links other than the soles on the ground at {ground[0][0]:.2f} s: "
                f"{ground[0][1]}")
        fell = bool(s.get("fell", True) or ground)
        # An info the monitor missed (its subscription matched after the generator's first
        # answer) is not evidence of an invalid trajectory: the manager refuses an OK answer
        # without validation "ok" itself. Those ids are counted apart.
        invalid = [tid for tid in mon.accepted_ids
                   if tid in mon.info_validation and mon.info_validation[tid] != "ok"]
        unseen = [tid for tid in mon.accepted_ids if tid not in mon.info_validation]
        degraded = {}
        for tid in mon.accepted_ids:
            if tid in mon.info_degraded:
                degraded[mon.info_degraded[tid]] = degraded.get(mon.info_degraded[tid], 0) + 1
        answered = s.get("updates_accepted", 0) + sum(s.get("updates_rejected", {}).values())
        inside = s.get("zmp_inside_support_share")
        s.update({
            "sim_minutes": sim / 60.0,
            "steps": s.get("steps_walked", 0),
            "falls": int(fell),
            "fell": fell,
            "ground_contacts_other_than_soles": ground,
            "leg_self_collision_events": [(t, c) for t, _, c in mon.contact_events if c],
            "updates_degraded": dict(sorted(degraded.items())),
            "updates_accepted_share": (s.get("updates_accepted", 0) / answered
                                       if answered else None),
            "generation_delivery_delay_s": _percentiles([d[0] for d in mon.delivery]),
            "generation_request_to_answer_s": _percentiles([d[1] for d in mon.delivery]),
            "generation_request_hop_s": _percentiles([d[2] for d in mon.delivery
                                                      if math.isfinite(d[2])]),
            "generation_answer_hop_s": _percentiles([d[3] for d in mon.delivery
                                                     if math.isfinite(d[3])]),
            "trajectories_executed_invalid": len(invalid),
            "invalid_ids": invalid,
            "trajectories_executed_info_unseen": len(unseen),
            "info_unseen_ids": unseen,
            "zmp_outside_support_share": None if inside is None else 1.0 - inside,
            "node_crashes": len(self.crashes),
            "safe_stops_after_fall": len(mon.safe_stops),
            "safe_stop_reasons": [r for _, r in mon.safe_stops],
            "crashes": self.crashes,
            "nodes_alive": self.group.alive(),
            "phases": mon.phases,
            "domain_id": self.domain,
        })
        return s


def _percentiles(values):
    """{"p50", "p99", "max", "n"} of ``values`` [s] (None when empty)."""
    if not values:
        return {"p50": None, "p99": None, "max": None, "n": 0}
    v = sorted(values)

    def pct(q):  # nearest rank
        return v[min(len(v) - 1, max(0, math.ceil(q / 100.0 * len(v)) - 1))]
    return {"p50": pct(50), "p99": pct(99), "max": v[-1], "n": len(v)}


def run(scenario, out_dir, extra_params=None, record=False, hook=None, log=print,
        progress=None, domain_id=None):
    """Run ``scenario`` with ``hook`` (see System.spin); returns the summary dict (also in
    ``out_dir/summary.json``). ``progress``: a ProgressLine (default: on stderr, shown on a
    terminal only); ``domain_id``: the ROS_DOMAIN_ID (default: a random private one)."""
    if progress is None:
        progress = ProgressLine("soak", sum(s.duration for s in scenario))

    def step(sysm):
        if hook is not None:
            hook(sysm)
        if sysm.mon.t0 is not None and progress.due():
            progress.update(sysm.script_time, sysm.mon.planned_steps(end=sysm.mon.now),
                            int(sysm.mon.fell))

    with System(scenario, out_dir, extra_params, record, log=log, domain_id=domain_id) as sysm:
        interrupted = False
        try:
            finished = sysm.spin(hook=step)
        except KeyboardInterrupt:
            # Ctrl-C / SIGTERM: what ran so far is still a result; report it as unfinished.
            finished, interrupted = False, True
            log(f"soak: interrupted at script time {sysm.script_time:.2f} s")
        progress.close()
        summary = sysm.summary()
        summary["finished"] = finished
        summary["interrupted"] = interrupted
    summary["exit_codes"] = sysm.codes
    with open(os.path.join(out_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1, default=str)
    return summary


SOAK_KEYS = ("sim_minutes", "steps", "falls", "updates_accepted", "updates_degraded",
             "updates_rejected", "updates_accepted_share", "generation_delivery_delay_s",
             "generation_request_to_answer_s", "generation_request_hop_s",
             "generation_answer_hop_s",
             "trajectories_executed_invalid", "zmp_outside_support_share", "node_crashes",
             "safe_stops_after_fall", "real_time_factor")


def scenario_window(scenario, t0, t1):
    """The segments of ``scenario`` overlapping [t0, t1] [s], after 1 s of standing and
    followed by a 4 s stop."""
    out, start = [Segment(1.0, label="stand")], 0.0
    for seg in scenario:
        if start + seg.duration > t0 and start < t1:
            out.append(seg)
        start += seg.duration
    out.append(Segment(4.0, label="stop"))
    return out


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=5.0, help="simulated minutes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="last line: the summary as JSON")
    parser.add_argument("--out", default="out/soak")
    parser.add_argument("--record", action="store_true", help="record an MCAP bag")
    parser.add_argument("--window", type=float, nargs=2, metavar=("T0", "T1"),
                        help="replay only the segments of [T0, T1] s of the scenario, from "
                             "standing (to reproduce what a long run found)")
    parser.add_argument("--feedback", choices=sorted(FEEDBACK), default="sole",
                        help="robot-side feedback (walking_demo.FEEDBACK)")
    parser.add_argument("--model-error", choices=["none", "realistic"], default="none",
                        help="simulated robot different from the model (seeded by --seed)")
    parser.add_argument("--sim-param", action="append", default=[], type=sim_param,
                        metavar="NAME=VALUE", help="set an h7_sim_bridge parameter (repeat), "
                        "e.g. balancer.posture_gain=1.0")
    parser.add_argument("--param", action="append", default=[], type=node_param,
                        metavar="NODE:NAME=VALUE", help="set any walking node's parameter "
                        "(repeat), e.g. trajectory_manager:regeneration_period=0.0")
    parser.add_argument("--domain-id", type=domain_id_arg, default=None,
                        help="ROS_DOMAIN_ID for the run (default: a random one in 1..100)")
    args = parser.parse_args(argv)
    signal.signal(signal.SIGTERM, _interrupt)
    scenario = random_scenario(args.minutes, args.seed)
    if args.window:
        scenario = scenario_window(scenario, *args.window)
    log = (lambda *a: print(*a, file=sys.stderr)) if args.json else print
    params = sim_params(args.feedback, args.model_error, args.seed)
    params["h7_sim_bridge"].update(dict(args.sim_param))
    for node, name, value in args.param:
        params.setdefault(node, {})[name] = value
    summary = run(scenario, args.out, params, record=args.record, log=log,
                  domain_id=args.domain_id)
    summary["seed"] = args.seed
    out = {k: summary.get(k) for k in SOAK_KEYS}
    out.update({"seed": args.seed, "feedback": args.feedback, "model_error": args.model_error,
                "fall_reasons": summary.get("fall_reasons", []),
                "finished": summary["finished"], "interrupted": summary["interrupted"],
                "out": args.out})
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k}: {v}")
    bad = out["falls"] or out["node_crashes"] or out["trajectories_executed_invalid"]
    return 1 if bad or not summary["finished"] else 0


if __name__ == "__main__":
    sys.exit(main())
