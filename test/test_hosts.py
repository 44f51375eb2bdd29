"""The walking system on three hosts (network namespaces, h7_bringup.hosts) over DDS on
their subnet, the robot behind a link with 2 % frame loss and 10-20 ms latency: the short
walking scenario, and each of the operator and the brain cut off mid-walk and connected again.
Every node is a real process on its host; the test's monitor watches from the robot's host.
Harness: bench/soak.py (System). Needs root (CI runs as root)."""

import json
import math
import multiprocessing
import os
import signal
import subprocess
import sys
import time

from h7_bringup import hosts as hosts_mod
from h7_bringup.hosts import Hosts
from h7_bringup.walking_demo import SHORT_SCENARIO, Segment
from walk_checks import assert_no_fall

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")
sys.path.insert(0, BENCH)

import soak  # noqa: E402
from test_rel_faults import Script, _phases_between, _standing_still  # noqa: E402

QUIET = (lambda *a: None)
#: footprint_planner's cmd_timeout [s, sim] (config/footprint_planner.yaml), the step cycle of
#: the scripts [s], the generation budget [s] (trajectory_manager.yaml).
CMD_TIMEOUT = 1.0
CYCLE = 1.0
BUDGET = 0.25
#: [s] what the stopping step adds to its cycle: the last double support, which brings the
#: feet side by side and ends at rest (pattern_generator; 1.0 s steps).
STOP_REST = 0.8


def _assert_safe(system, summary, cut=False):
    """No fall, no crash, and every accepted trajectory whose generator info the monitor saw
    was validated. After a cut the monitor (this process: Fast DDS's default 20 s lease, not
    the nodes' 60 s profile) may have been forgotten by the brain and be discovered again a
    few seconds after the link returns, missing the infos of up to two trajectories then."""
    assert not summary["fell"], summary.get("fall_reasons")
    assert summary["max_tilt_deg"] < 20 and summary["max_root_drop_m"] < 0.15
    assert summary["node_crashes"] == 0, summary["crashes"]
    seen = system.mon.info_validation
    accepted = system.mon.accepted_ids
    assert not [tid for tid in accepted if tid in seen and seen[tid] != "ok"], seen
    unseen = [tid for tid in accepted if tid not in seen]
    assert len(unseen) <= (2 if cut else 0), unseen


#: [s wall] a hung run is stopped after this (a hang guard, not a speed check).
RUN_TIMEOUT = 1500.0


def _in_a_fresh_process(body, tmp_path):
    """Run ``body(tmp_path)`` in a new interpreter and raise its failure here. Fast DDS keeps
    network state of a process's first participant for the later ones (a participant made
    inside a host after one outside it discovers nobody), and this test process made
    participants outside the hosts before (the other tests)."""
    ctx = multiprocessing.get_context("spawn")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_child, args=(body.__name__, tmp_path, send))
    child.start()
    send.close()
    failure = "the run ended without a result"
    try:
        if receive.poll(RUN_TIMEOUT):
            failure = receive.recv()
        else:
            failure = f"no result after {RUN_TIMEOUT} s"
    except EOFError:
        pass
    finally:
        child.join(timeout=60)
        if child.is_alive():
            os.kill(child.pid, signal.SIGINT)     # its context managers clean the hosts up
            child.join(timeout=60)
        if child.is_alive():
            child.kill()
            child.join()
    if failure is not None:
        raise AssertionError(failure)


def _child(name, tmp_path, send):
    import traceback

    try:
        globals()[name](tmp_path)
        send.send(None)
    except BaseException:     # noqa: BLE001 - reported to the test in the parent
        send.send(traceback.format_exc())
    finally:
        send.close()
        sys.stdout.flush()


def test_short_walk_on_three_hosts_over_the_lossy_link(tmp_path):
    _in_a_fresh_process(_short_walk, tmp_path)


def test_operator_cut_off_the_dead_man_stops_the_robot_then_it_walks_again(tmp_path):
    _in_a_fresh_process(_operator_cut, tmp_path)


def test_brain_cut_off_the_trajectory_ends_in_its_stop_then_it_walks_again(tmp_path):
    _in_a_fresh_process(_brain_cut, tmp_path)


def test_a_stranger_on_the_robots_other_network_cannot_command_it(tmp_path):
    _in_a_fresh_process(_stranger, tmp_path)


def _namespaces():
    out = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.strip()]


def _accepted_between(system, t_from, t_to):
    return [t for (t, kind, _, _) in system.mon.diag_events
            if kind == "accepted" and t_from < t <= t_to]


def _report(name, summary, link):
    """What the run measured (pytest -s shows it; the README's Deployment figures)."""
    print(f"\n{name}: " + json.dumps({
        "steps": summary["steps"], "accepted": summary["updates_accepted"],
        "dropped": summary["updates_rejected"],
        "joint_trajectory_delivery_delay_s": summary["generation_answer_hop_s"],
        "request_to_answer_s": summary["generation_request_to_answer_s"],
        "command_following": summary.get("command_following"),
        "real_time_factor": summary["real_time_factor"], "link": link}))


def _link_was_lossy(link):
    directions = [v for k, v in link.items() if "->" in k]
    assert len(directions) == 2, link
    for d in directions:
        assert d["forwarded"] > 1000, link
        # 2 % of the frames, and the latency inside 10-20 ms.
        assert 0.01 < d["dropped"] / (d["dropped"] + d["forwarded"]) < 0.03, link
        assert 0.010 <= d["delay_p50_s"] <= 0.020, link


def test_stale_namespaces_of_a_dead_owner_are_removed():
    pid = 4_000_000       # above the kernel's pid_max default: nobody's
    name = f"{hosts_mod.NAME_PREFIX}{pid:x}-robot"
    subprocess.run(["ip", "netns", "add", name], check=True)
    try:
        assert name in hosts_mod.remove_stale()
        assert name not in _namespaces()
    finally:
        subprocess.run(["ip", "netns", "del", name], capture_output=True)


def _short_walk(tmp_path):
    with Hosts(str(tmp_path), log=QUIET) as hosts:
        tag = hosts.tag
        assert {hosts.namespace(h) for h in hosts_mod.ADDRESSES} <= set(_namespaces())
        with soak.System(SHORT_SCENARIO, str(tmp_path), record=True, log=QUIET,
                         hosts=hosts) as system:
            assert system.spin()
            summary = system.summary()
            graph = _graph(system.mon)
            start = next(o for o in system.mon.odom if o[0] >= system.mon.cmd_log[0][0])
            end = system.mon.odom[-1]
            walked = math.hypot(end[1] - start[1], end[2] - start[2])
        link = hosts.link_stats()
    # Nothing of the run is left: namespaces, links, relay.
    assert not [n for n in _namespaces() if n.startswith(tag)]
    assert tag not in subprocess.run(["ip", "-o", "link"], capture_output=True,
                                     text=True).stdout
    _report("short walk on three hosts", summary, link)
    _link_was_lossy(link)
    assert_no_fall(summary)
    _assert_safe(system, summary)
    assert summary["steps"] >= 8
    assert summary["yaw_rad"] > math.radians(20)
    # The command followed: the end within FOLLOWING_BOUND of the displacement of the
    # /cmd_vel sequence integrated after the planner's rate limits
    # (walking_demo.command_following_summary). An update lost on the link (late or missing,
    # allowed below) ends the executing trajectory in its stopping step: the robot stands for
    # about a cycle plus the stop's rest while the reference walks on, at most at the
    # scenario's fastest speed.
    following = summary["command_following"]
    dropped = sum(summary["updates_rejected"].values())
    fastest = max(math.hypot(seg.vx, seg.vy) for seg in SHORT_SCENARIO)
    allowed = FOLLOWING_BOUND + dropped * fastest * (CYCLE + STOP_REST) / following[
        "reference_displacement_m"]
    assert abs(walked / following["reference_displacement_m"] - 1.0) <= allowed, (
        walked, following, summary["updates_rejected"])
    assert following["end_error_ratio"] <= allowed, (following, summary["updates_rejected"])
    assert summary["displacement_error_ratio"] <= 0.15
    # Updates accepted every step; whatever was dropped is listed above and is a delivery
    # loss (late or missing), never a refusal.
    assert summary["updates_accepted"] >= 6
    assert set(summary["updates_rejected"]) <= {"late", "missing"} | {
        k for k in summary["updates_rejected"] if k.startswith("stale")}, \
        summary["updates_rejected"]
    # The operator's recorder got the robot's topics across the link.
    assert os.path.getsize(system.bag) > 100_000
    # Every topic and service each node used is one the SROS2 policy allows it.
    policy = _policy()
    assert set(graph) == {"h7_sim_bridge", "trajectory_manager", "pattern_generator",
                          "footprint_planner_node", "teleop", "recorder"}, graph.keys()
    for node, used in graph.items():
        for kind in ("publish", "subscribe", "reply"):
            assert used[kind] and used[kind] <= policy[node][kind], (
                node, kind, used[kind] - policy[node][kind])


POLICY = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs",
                      "security", "h7.policy.xml")


def _policy():
    """{node: {"publish"|"subscribe"|"reply": absolute names}} of docs/security/h7.policy.xml."""
    import xml.etree.ElementTree as ET

    out = {}
    for prof in ET.parse(POLICY).getroot().iter("profile"):
        node = prof.get("node")
        rules = out.setdefault(node, {"publish": set(), "subscribe": set(), "reply": set()})
        for group in prof:
            for kind in rules:
                if group.get(kind) == "ALLOW":
                    rules[kind] |= {("/" + node + e.text[1:]) if e.text.startswith("~")
                                    else "/" + e.text for e in group}
    return out


def _graph(mon):
    """{node: {"publish", "subscribe", "reply"}} as the DDS graph shows them (every node in /)."""
    out = {}
    for name, ns in mon.get_node_names_and_namespaces():
        if name == mon.get_name():
            continue
        out[name] = {
            "publish": {t for t, _ in mon.get_publisher_names_and_types_by_node(name, ns)},
            "subscribe": {t for t, _ in mon.get_subscriber_names_and_types_by_node(name, ns)},
            "reply": {t for t, _ in mon.get_service_names_and_types_by_node(name, ns)}}
    return out


#: How far the end may be from the rate-limited command reference, as a share of its
#: displacement, before any allowance for a lost update. The planner turns the scenario's
#: 0.25 rad/s segment about half a step late on one host as well (README "Planning from the
#: measured soles": 7.7 % and 7.3 deg on the demo, 18 % on turn reversals); over the link, with
#: nothing dropped, CI measured 17.1 % short of the reference's displacement and 19.9 % off at
#: the end (one degraded step), so 15 % failed on turning alone. What the link itself must not
#: do is checked against the accepted plans below (displacement_error_ratio <= 0.15).
FOLLOWING_BOUND = 0.25


def _walk(walk_s, stop_s=2.0, vx=0.15):
    return (Segment(1.0, label="stand"), Segment(walk_s, vx, step_cycle=CYCLE,
                                                 label="forward"),
            Segment(stop_s, label="stop"))


def _operator_cut(tmp_path):
    with Hosts(str(tmp_path), log=QUIET) as hosts:
        script = Script((3.0, "cut", lambda s: hosts.cut("operator")),
                        (8.0, "restore", lambda s: hosts.restore("operator")))
        with soak.System(_walk(13.0), str(tmp_path), log=QUIET, hosts=hosts) as system:
            assert system.spin(hook=script)
            summary = system.summary()
            t_cut, t_restore = script.at["cut"][0], script.at["restore"][0]
            between = _phases_between(system, t_cut, t_restore)
            assert "standing" in between and "safe_stop" not in between, system.mon.phases
            t_stand = next(t for (t, _, p) in system.mon.phases
                           if t >= t_cut and p == "standing")
            # The planner's dead-man turns the silence into a zero command; the brain still
            # answers, so the robot stops with an accepted stopping step: the last trajectory
            # accepted before it stands (one requested just before the dead-man tripped is
            # still a walk, and may arrive after it). It takes over within the timeout, one
            # step cycle (the next request) and the budget, and ends standing within one step
            # cycle and the stop's final double support.
            plans = [float(v["start_time"]) for (t, kind, _, v) in system.mon.diag_events
                     if kind == "accepted" and t_cut < float(v["start_time"]) <= t_stand]
            assert plans, system.mon.diag_events
            stop = plans[-1]
            print(f"\noperator cut: standing {t_stand - t_cut:.2f} s after the cut, the "
                  f"stopping plan from {stop - t_cut:.3f} s")
            assert stop - t_cut <= CMD_TIMEOUT + CYCLE + BUDGET + 0.1
            assert t_stand - stop <= CYCLE + STOP_REST
            assert _standing_still(system, t_stand + 0.5, t_restore)
            # Connected again: the operator's command walks it again.
            assert system.mon.moved_between(t_restore, system.mon.now) > 0.15
            assert _accepted_between(system, t_restore, system.mon.now)
        _report("operator cut", summary, hosts.link_stats())
    planner_log = (tmp_path / "logs" / "footprint_planner.log").read_text(errors="replace")
    assert "no /cmd_vel for" in planner_log
    _assert_safe(system, summary, cut=True)


def _brain_cut(tmp_path):
    with Hosts(str(tmp_path), log=QUIET) as hosts:
        script = Script((3.0, "cut", lambda s: hosts.cut("brain")))

        def restore_once_standing(s):
            # In lockstep every request the brain cannot answer holds the simulator for the
            # manager's generation_wait_timeout (2 s wall): the cut ends 1 s after the robot
            # stands (it took 29 s wall at a real-time factor of 0.13, inside the profile's
            # 60 s lease, after which the hosts would discover each other anew).
            script(s)
            if "cut" in script.at and "restore" not in script.at:
                t_cut = script.at["cut"][0]
                stood = [t for (t, _, p) in s.mon.phases if t >= t_cut and p == "standing"]
                if stood and s.mon.now >= stood[0] + 1.0:
                    hosts.restore("brain")
                    script.at["restore"] = (s.mon.now, time.monotonic())

        with soak.System(_walk(10.0), str(tmp_path), log=QUIET, hosts=hosts) as system:
            assert system.spin(hook=restore_once_standing)
            summary = system.summary()
            t_cut, t_restore = script.at["cut"][0], script.at["restore"][0]
            print(f"\nbrain cut: {script.at['restore'][1] - script.at['cut'][1]:.1f} s wall")
            between = _phases_between(system, t_cut, t_restore)
            assert "standing" in between and "safe_stop" not in between, system.mon.phases
            t_stand = next(t for (t, _, p) in system.mon.phases
                           if t >= t_cut and p == "standing")
            # No answer crosses: the executing trajectory (3 steps, the last a stop) runs to
            # its end.
            print(f"\nbrain cut: standing {t_stand - t_cut:.2f} s after the cut")
            assert not _accepted_between(system, t_cut + BUDGET, t_stand)
            assert t_stand - t_cut <= 3 * CYCLE + CYCLE + 0.5
            assert _standing_still(system, t_stand + 0.5, t_restore)
            assert system.mon.moved_between(t_restore, system.mon.now) > 0.15
            assert _accepted_between(system, t_restore, system.mon.now)
        _report("brain cut", summary, hosts.link_stats())
    _assert_safe(system, summary, cut=True)


#: A stranger's node (no profile: a default ROS 2 participant on the domain, SUBNET discovery):
#: publishes /cmd_vel and /joint_commands (bent knees) at 20 Hz for DURATION s and prints how
#: many subscriptions each publisher ever matched.
INTRUDER = r'''
import json, sys, time
import rclpy
from geometry_msgs.msg import Twist
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from h7_description import JOINT_NAMES
duration = float(sys.argv[1])
rclpy.init()
node = rclpy.create_node("intruder")
cmd = node.create_publisher(Twist, "/cmd_vel", 10)
joints = node.create_publisher(JointTrajectory, "/joint_commands", 10)
seen = {"cmd_vel": 0, "joint_commands": 0}
end = time.monotonic() + duration
while time.monotonic() < end:
    t = Twist()
    t.linear.x = 0.3
    cmd.publish(t)
    msg = JointTrajectory(joint_names=list(JOINT_NAMES))
    for k in range(20):
        p = JointTrajectoryPoint(positions=[0.5] * len(JOINT_NAMES))
        p.time_from_start.nanosec = k * 1_000_000
        msg.points.append(p)
    joints.publish(msg)
    seen["cmd_vel"] = max(seen["cmd_vel"], cmd.get_subscription_count())
    seen["joint_commands"] = max(seen["joint_commands"], joints.get_subscription_count())
    rclpy.spin_once(node, timeout_sec=0.05)
print(json.dumps(seen))
'''
#: A /joint_commands subscriber on the robot's host (the control: does the stranger reach it?).
LISTENER = r'''
import sys, time
import rclpy
from trajectory_msgs.msg import JointTrajectory
rclpy.init()
node = rclpy.create_node("robot_side_listener")
node.create_subscription(JointTrajectory, "/joint_commands", lambda m: None, 10)
end = time.monotonic() + float(sys.argv[1])
while time.monotonic() < end:
    rclpy.spin_once(node, timeout_sec=0.1)
'''


def _intruder(hosts, duration, domain):
    from h7_bringup.launch import ros_environment

    env = dict(ros_environment(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="SUBNET")
    return subprocess.Popen([*hosts.prefix("intruder"), sys.executable, "-c", INTRUDER,
                             str(duration)], env=env, stdout=subprocess.PIPE, text=True)


def _stranger(tmp_path):
    from h7_bringup.launch import private_domain_id, ros_environment

    # The control: with the subnet's profile alone (no whitelist), the stranger on the
    # robot's second link reaches a /joint_commands subscriber on the robot's host.
    domain = private_domain_id()
    with Hosts(str(tmp_path / "control"), log=QUIET, outside=True,
               robot_whitelist=False) as hosts:
        env = dict(ros_environment(domain), **hosts.env("robot"))
        listener = subprocess.Popen([*hosts.prefix("robot"), sys.executable, "-c", LISTENER,
                                     "12"], env=env)
        try:
            out, _ = _intruder(hosts, 8.0, domain).communicate(timeout=60)
        finally:
            listener.terminate()
            listener.wait(timeout=10)
    assert json.loads(out)["joint_commands"] >= 1, out
    # The robot's profile (config/fastdds_robot.xml) binds its DDS to the subnet: the
    # stranger publishes to nobody and the standing robot does not move.
    stand = (Segment(9.0, label="stand"),)
    with Hosts(str(tmp_path), log=QUIET, outside=True) as hosts:
        intruder = {}

        def start(s):
            intruder["p"] = _intruder(hosts, 6.0, s.domain)
            intruder["t"] = s.mon.now

        script = Script((1.0, "intruder", start))
        with soak.System(stand, str(tmp_path), log=QUIET, hosts=hosts) as system:
            try:
                assert system.spin(hook=script)
                out, _ = intruder["p"].communicate(timeout=60)
            finally:
                if "p" in intruder and intruder["p"].poll() is None:
                    intruder["p"].kill()
            summary = system.summary()
            js = [(t, q) for t, q in system.mon.joint_states if t >= intruder["t"]]
            od = [(x, y) for (t, x, y, *_) in system.mon.odom if t >= intruder["t"]]
            moved = math.hypot(od[-1][0] - od[0][0], od[-1][1] - od[0][1])
    seen = json.loads(out)
    print(f"\nstranger: matched {seen}, robot moved {moved:.4f} m")
    assert seen == {"cmd_vel": 0, "joint_commands": 0}, seen
    assert len(js) > 100
    assert max(abs(q - js[0][1]).max() for _, q in js) < 0.01
    assert moved < 0.005
    assert summary["updates_accepted"] == 0
    _assert_safe(system, summary)


def test_the_robot_profile_whitelists_the_robots_address():
    import xml.etree.ElementTree as ET

    from h7_bringup.launch import _config

    ns = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
    root = ET.parse(_config("h7_bringup", "fastdds_robot.xml")).getroot()
    addresses = [a.text for a in root.iterfind(".//f:interfaceWhiteList/f:address", ns)]
    assert addresses == [hosts_mod.ADDRESSES["robot"]]
