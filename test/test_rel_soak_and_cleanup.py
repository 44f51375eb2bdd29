"""bench/soak.py in CI (a short soak: JSON fields, no fall, crash or invalid trajectory) and
nothing left behind: after a run that fails half-way, no process of that run remains."""

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BENCH = os.path.join(ROOT, "bench")
sys.path.insert(0, BENCH)

import soak  # noqa: E402

from h7_bringup.walking_demo import Segment  # noqa: E402


def _processes_with_domain(domain):
    """PIDs of live processes (zombies excluded) whose environment has this ROS_DOMAIN_ID and
    that run one of our node modules (read from /proc, no psutil)."""
    found = []
    needle = f"ROS_DOMAIN_ID={domain}".encode()
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            with open(f"/proc/{pid}/environ", "rb") as f:
                env = f.read().split(b"\0")
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ")
            with open(f"/proc/{pid}/stat", "rb") as f:
                state = f.read().rsplit(b")", 1)[1].split()[0]
        except OSError:
            continue
        if needle in env and state != b"Z" and any(
                m in cmd for m in (b"h7_sim_bridge", b"trajectory_manager", b"pattern_generator",
                                   b"footprint_planner")):
            found.append((int(pid), cmd.decode(errors="replace")))
    return found


def test_rel_soak_cli_short(tmp_path):
    out = subprocess.run([sys.executable, os.path.join(BENCH, "soak.py"), "--minutes", "0.3",
                          "--seed", "3", "--json", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    last = json.loads(out.stdout.strip().splitlines()[-1])
    for key in soak.SOAK_KEYS:
        assert key in last, key
    assert last["sim_minutes"] == pytest.approx(0.3, abs=0.05)
    assert last["falls"] == 0, last["fall_reasons"]
    assert last["node_crashes"] == 0
    assert last["trajectories_executed_invalid"] == 0
    assert last["steps"] >= 4 and last["updates_accepted"] >= 3
    assert last["zmp_outside_support_share"] is not None
    assert last["zmp_outside_support_share"] <= 0.05
    assert 0.0 < last["real_time_factor"]
    assert out.returncode == 0, out.stderr[-2000:]


def test_rel_random_scenario_is_seeded_and_covers_the_ranges():
    a, b = soak.random_scenario(5.0, 11), soak.random_scenario(5.0, 11)
    assert a == b and a != soak.random_scenario(5.0, 12)
    assert sum(s.duration for s in a) == pytest.approx(300.0, abs=6.0)
    assert any(s.vx == s.vy == s.wz == 0.0 for s in a[1:-1])            # stops
    assert any(abs(s.vx) > 0.4 or abs(s.wz) > 0.6 for s in a)           # beyond the range
    assert all(0.7 <= s.step_cycle <= 2.0 for s in a)
    assert {s.arms for s in a} >= {"arms_down", "no_such_preset"}
    assert any(s.payload_kg > 0 for s in a) and a[-1].payload_kg == 0.0


class _Boom(RuntimeError):
    pass


def test_rel_failed_run_leaves_no_process_behind(tmp_path):
    def fail(system):
        if system.script_time > 0.3:
            raise _Boom("a test failing half-way")

    system = soak.System((Segment(5.0, 0.1),), str(tmp_path), record=True,
                         log=lambda *a: None)
    ours = set()
    with pytest.raises(_Boom):
        with system:
            # (Another run on this machine could share the random domain: count ours only.)
            mine = {p.pid for p in system.group.procs.values()}
            ours = {pid for pid, _ in _processes_with_domain(system.domain)}
            assert mine <= ours and len(mine) == 5
            system.spin(hook=fail)
    left = [p for p in _processes_with_domain(system.domain) if p[0] in ours]
    assert left == []
    assert all(p.poll() is not None for p in system.group.procs.values())


def test_rel_the_30_minute_soaks_fall_window_walks_to_the_end(tmp_path):
    """The one fall the 30-minute soak found (seed 11, at 949.65 s), replayed from standing:
    2.14 kg hung on the raised right hand while walking at 0.85 s steps with the torso rolled
    8.8 deg. Open-loop playback fell here (the feet rocked on their outer edges, each step
    about twice the previous); with the simulator's sole feedback it walks to the end and
    tilts little beyond the commanded torso roll."""
    scenario = soak.scenario_window(soak.random_scenario(30, 11), 930, 952)
    # The window still holds what made it fall: the load hung on while walking.
    loads = [s.payload_kg for s in scenario]
    switch = next(i for i in range(1, len(loads)) if loads[i] > 2.0 and loads[i - 1] == 0.0)
    assert scenario[switch].vx != 0.0 and scenario[switch].arms == "right_hand_raised"
    summary = soak.run(scenario, str(tmp_path), log=lambda *a: None)
    assert summary["finished"]
    assert not summary["fell"], summary["fall_reasons"]
    assert summary["steps_walked"] >= 25
    # 8.8 deg of commanded roll plus what the walk adds (9.3-9.9 deg measured).
    assert summary["max_tilt_deg"] < 12.0, summary["max_tilt_deg"]
