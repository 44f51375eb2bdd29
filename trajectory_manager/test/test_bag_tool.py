"""The bag tool on a synthetic walking bag written with BagWriter: info, echo, plot."""

import io
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

from h7_description import JOINT_NAMES, LEFT_LEG, RIGHT_LEG

from trajectory_manager import bag, bag_plots
from trajectory_manager.bag_reader import summarize
from trajectory_manager.recorder import BagWriter, WriterOptions

T0 = 50.0  # sim time of the first sample [s]
HIP_Y = 0.088  # half stance width [m]
WEIGHT = 540.0  # robot weight [N]
# Support schedule of the synthetic walk: (start [s], phase); three steps of 0.2 m.
SCHEDULE = [(0.0, "double"), (0.5, "left"), (1.1, "double"), (1.3, "right"), (1.9, "double"),
            (2.1, "left"), (2.7, "double")]
END = 3.5
RATE = 100.0  # [Hz]
COUNTS = {"/zmp/desired": 350, "/zmp/measured": 350, "/odom": 350, "/l_sole/wrench": 350,
          "/r_sole/wrench": 350, "/joint_states": 700, "/walking/executed": 350,
          "/walking/planned_footprints": 3, "/walking/phase": 2, "/clock": 350,
          "/balancer/correction": 350}
CORRECTION_PEAK = 0.02  # [rad] of the synthetic balancer correction (right hip roll)


def _stamp(t):
    sec = int(t)
    return {"sec": sec, "nanosec": int(round((t - sec) * 1e9)) % 1_000_000_000}


def _phase_at(t):
    starts = np.array([s for s, _ in SCHEDULE])
    names = [p for _, p in SCHEDULE]
    return [names[i] for i in np.searchsorted(starts, t, side="right") - 1]


def _desired_zmp(t):
    # foot centres: left (0, +y), right swings to 0.2, left to 0.4, right to 0.4 (stop)
    keys_t = [0.0, 0.5, 1.1, 1.3, 1.9, 2.1, 2.7, 3.0, END]
    keys_x = [0.0, 0.0, 0.0, 0.2, 0.2, 0.4, 0.4, 0.4, 0.4]
    keys_y = [0.0, HIP_Y, HIP_Y, -HIP_Y, -HIP_Y, HIP_Y, HIP_Y, 0.0, 0.0]
    return np.interp(t, keys_t, keys_x), np.interp(t, keys_t, keys_y)


def make_walking_bag(path):
    """A 3.5 s, three-step walk on the project's topics with plausible numbers."""
    t = np.arange(int(END * RATE)) / RATE
    zx, zy = _desired_zmp(t)
    phase = _phase_at(t)
    left_share = np.clip(0.5 + (zy / HIP_Y) * 0.5, 0.0, 1.0)
    fz_l = np.where([p == "right" for p in phase], 0.0, WEIGHT * left_share)
    fz_l = np.where([p == "left" for p in phase], WEIGHT, fz_l)
    fz_r = WEIGHT - fz_l
    w = BagWriter(path, WriterOptions(flush_period=0.5))
    lands = [("l_sole", 0.0, HIP_Y), ("r_sole", 0.2, -HIP_Y), ("l_sole", 0.4, HIP_Y),
             ("r_sole", 0.4, -HIP_Y)]
    for k in range(3):  # one plan per trajectory, overlapping landings (replans)
        poses = [{"header": {"frame_id": f, "stamp": _stamp(T0 + 1.1 + 0.8 * (k + j))},
                  "pose": {"position": {"x": x, "y": y}, "orientation": {"w": 1.0}}}
                 for j, (f, x, y) in enumerate(lands[k:k + 3] if k < 2 else lands[2:])]
        w.write_message("/walking/planned_footprints", "nav_msgs/msg/Path",
                        {"header": {"frame_id": "odom", "stamp": _stamp(T0 + 0.8 * k)},
                         "poses": poses}, int((T0 + 0.8 * k) * 1e9))
    w.write_message("/walking/phase", "std_msgs/msg/String", {"data": "walking"}, int(T0 * 1e9))
    for i, ti in enumerate(t):
        ts = T0 + ti
        ns = int(round(ts * 1e9))
        hdr = {"stamp": _stamp(ts), "frame_id": "odom"}
        w.write_message("/clock", "rosgraph_msgs/msg/Clock", {"clock": _stamp(ts)}, ns)
        w.write_message("/zmp/desired", "geometry_msgs/msg/PointStamped",
                        {"header": hdr, "point": {"x": zx[i], "y": zy[i]}}, ns)
        w.write_message("/zmp/measured", "geometry_msgs/msg/PointStamped",
                        {"header": hdr, "point": {"x": zx[i] + 0.01 * np.sin(7 * ti),
                                                  "y": zy[i] + 0.008 * np.cos(5 * ti)}}, ns + 1)
        w.write_message("/odom", "nav_msgs/msg/Odometry",
                        {"header": hdr, "child_frame_id": "base_link",
                         "pose": {"pose": {"position": {"x": 0.4 * ti / END, "y": 0.3 * zy[i],
                                                        "z": 0.75},
                                           "orientation": {"w": 1.0}}}}, ns + 2)
        for side, fz in (("l", fz_l[i]), ("r", fz_r[i])):
            w.write_message(f"/{side}_sole/wrench", "geometry_msgs/msg/WrenchStamped",
                            {"header": {"stamp": _stamp(ts), "frame_id": f"{side}_sole"},
                             "wrench": {"force": {"z": fz}}}, ns + 3)
        q = {n: 0.0 for n in JOINT_NAMES}
        for j, n in enumerate(LEFT_LEG):
            q[n] = 0.3 * np.sin(2 * np.pi * ti / 1.6 + j)
        w.write_message("/walking/executed", "sensor_msgs/msg/JointState",
                        {"header": {"stamp": _stamp(ts)}, "name": list(JOINT_NAMES),
                         "position": [q[n] for n in JOINT_NAMES]}, ns + 4)
        legs = list(LEFT_LEG) + list(RIGHT_LEG)
        w.write_message("/balancer/correction", "sensor_msgs/msg/JointState",
                        {"header": {"stamp": _stamp(ts)}, "name": legs,
                         "position": [CORRECTION_PEAK * np.sin(2 * np.pi * ti / 1.6)
                                      if n == "r_hip_roll" else 0.001 for n in legs]}, ns + 6)
        for half in (0.0, 0.005):  # measured at 200 Hz, 15 ms behind
            tm = ti + half
            qm = [0.3 * np.sin(2 * np.pi * (tm - 0.015) / 1.6 + LEFT_LEG.index(n))
                  if n in LEFT_LEG else 0.0 for n in JOINT_NAMES]
            w.write_message("/joint_states", "sensor_msgs/msg/JointState",
                            {"header": {"stamp": _stamp(T0 + tm)}, "name": list(JOINT_NAMES),
                             "position": qm, "velocity": [0.0] * len(JOINT_NAMES)},
                            int(round((T0 + tm) * 1e9)) + 5)
    w.write_message("/walking/phase", "std_msgs/msg/String", {"data": "standing"},
                    int((T0 + END) * 1e9))
    w.close()
    return path


@pytest.fixture(scope="module")
def walking_bag(tmp_path_factory):
    return make_walking_bag(str(tmp_path_factory.mktemp("bag") / "walk.mcap"))


def _run(argv):
    out = io.StringIO()
    code = bag.main(argv, out=out)
    return code, out.getvalue()


def test_info_lists_counts_and_rates(walking_bag):
    code, text = _run(["info", walking_bag])
    assert code == 0
    for topic, n in COUNTS.items():
        (line,) = [ln for ln in text.splitlines() if ln.split()[:1] == [topic]]
        assert int(line.split()[2]) == n, line
    assert "complete:    yes" in text
    assert "duration:    3.500 s" in text  # last phase message at T0 + END
    code, js = _run(["info", walking_bag, "--json"])
    d = json.loads(js)
    rates = {t["topic"]: t["rate_hz"] for t in d["topics"]}
    assert rates["/zmp/desired"] == pytest.approx(100.0, rel=1e-6)
    assert rates["/joint_states"] == pytest.approx(200.0, rel=1e-3)
    assert d["message_count"] == sum(COUNTS.values())
    assert d["start_ns"] == int(T0 * 1e9)


def test_info_on_a_killed_bag(walking_bag, tmp_path):
    data = open(walking_bag, "rb").read()
    cut = tmp_path / "killed.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])
    code, text = _run(["info", str(cut)])
    assert code == 0 and "complete:    no" in text
    s = summarize(str(cut))
    assert 0 < s.topic("/joint_states").count < 700


def test_echo_json_lines_parse_with_field_names(walking_bag):
    code, text = _run(["echo", walking_bag, "/zmp/measured", "--json", "--limit", "5"])
    assert code == 0
    lines = [json.loads(ln) for ln in text.splitlines()]
    assert len(lines) == 5
    assert lines[2]["topic"] == "/zmp/measured"
    msg = lines[2]["message"]
    assert set(msg) == {"header", "point"}
    assert msg["header"]["frame_id"] == "odom"
    assert msg["header"]["stamp"] == {"sec": 50, "nanosec": 20_000_000}
    assert msg["point"]["x"] == pytest.approx(0.01 * np.sin(0.14))
    assert lines[2]["log_time_ns"] == 50_020_000_001


def test_echo_yaml_documents(walking_bag):
    code, text = _run(["echo", walking_bag, "/walking/phase"])
    assert code == 0
    docs = [d for d in yaml.safe_load_all(text) if d is not None]
    assert docs == [{"data": "walking"}, {"data": "standing"}]
    code, text = _run(["echo", walking_bag, "/joint_states", "--limit", "1"])
    (doc,) = [d for d in yaml.safe_load_all(text) if d is not None]
    assert doc["name"] == list(JOINT_NAMES) and len(doc["position"]) == len(JOINT_NAMES)


def test_echo_unknown_topic_fails_clearly(walking_bag, capsys):
    code, _ = _run(["echo", walking_bag, "/nope"])
    assert code == 1
    assert "/nope" in capsys.readouterr().err


def test_plot_writes_four_nontrivial_pngs(walking_bag, tmp_path):
    out = tmp_path / "plots"
    code, text = _run(["plot", walking_bag, "--out", str(out)])
    assert code == 0, text
    for name in ("top_view.png", "zmp.png", "joints_l_leg.png", "balancer.png"):
        png = out / name
        assert png.exists(), text
        assert png.stat().st_size > 20_000
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_skips_what_is_missing(tmp_path):
    path = str(tmp_path / "only_cmd.mcap")
    with BagWriter(path) as w:
        w.write_message("/cmd_vel", "geometry_msgs/msg/Twist", {}, 0)
        w.write_message("/zmp/desired", "geometry_msgs/msg/PointStamped",
                        {"point": {"x": 0.1}}, 1)
    code, text = _run(["plot", path, "--out", str(tmp_path / "p")])
    assert code == 0
    assert "wrote" in text and "zmp.png" in text
    assert "skipped joint plot" in text
    assert not (tmp_path / "p" / "joints_l_leg.png").exists()
    empty = str(tmp_path / "empty.mcap")
    BagWriter(empty).close()
    code, text = _run(["plot", empty, "--out", str(tmp_path / "q")])
    assert code == 1 and text.count("skipped") == 4
    assert "no /balancer/correction" in text


def test_balancer_corrections_are_read_per_leg_joint(walking_bag):
    data = bag_plots.load(walking_bag)
    q = data.correction.values()
    legs = list(LEFT_LEG) + list(RIGHT_LEG)
    assert q.shape == (COUNTS["/balancer/correction"], len(legs))
    col = legs.index("r_hip_roll")
    assert np.abs(q[:, col]).max() == pytest.approx(CORRECTION_PEAK, rel=0.01)
    others = np.delete(q, col, axis=1)
    assert np.allclose(others, 0.001)


def test_support_phases_from_sole_forces():
    t = np.arange(351) / RATE
    data = bag_plots.BagData()
    phases = bag_plots.support_phases(
        t, np.where((t >= 1.3) & (t < 1.9), 0.0, 300.0),
        t, np.where(((t >= 0.5) & (t < 1.1)) | ((t >= 2.1) & (t < 2.7)), 0.0, 300.0), 20.0)
    assert [p for _, _, p in phases] == ["double", "left", "double", "right", "double", "left",
                                         "double"]
    assert [round(a, 2) for a, _, _ in phases] == [0.0, 0.5, 1.1, 1.3, 1.9, 2.1, 2.7]
    assert data.topics == set()


def test_phases_of_the_synthetic_walk(walking_bag):
    data = bag_plots.load(walking_bag)
    tl, tr = data.fz["l"].times() - T0, data.fz["r"].times() - T0
    phases = bag_plots.support_phases(tl, data.fz["l"].values()[:, 0], tr,
                                      data.fz["r"].values()[:, 0], 20.0)
    single = [(a, p) for a, _, p in phases if p in ("left", "right")]
    assert [p for _, p in single] == ["left", "right", "left"]
    # the unloading foot drops below 20 N a little before lift-off (force shared linearly)
    assert [a for a, _ in single] == pytest.approx([0.5, 1.3, 2.1], abs=0.05)
    fps = bag_plots.unique_footprints(data.footprints["/walking/planned_footprints"])
    assert sorted((s, round(x, 3)) for s, x, _, _ in fps) == [
        ("l", 0.0), ("l", 0.4), ("r", 0.2), ("r", 0.4)]


def test_splice_chunks_later_replaces_from_its_first_point():
    a = (np.arange(10) * 0.001, np.zeros((10, 1)))
    b = (0.004 + np.arange(10) * 0.001, np.ones((10, 1)))
    t, q = bag_plots.splice_chunks([a, b])
    assert len(t) == 14 and np.all(np.diff(t) > 0)
    assert q[:4, 0].tolist() == [0.0] * 4 and q[4:, 0].tolist() == [1.0] * 10


def test_sole_corners_rotate_about_the_centre():
    c = bag_plots.sole_corners(1.0, 2.0, np.pi / 2, 0.2, 0.1)
    assert c[0] == pytest.approx([1.0 - 0.05, 2.0 + 0.1])
    assert c.mean(axis=0) == pytest.approx([1.0, 2.0])


def test_command_line_entry(walking_bag):
    r = subprocess.run([sys.executable, "-m", "trajectory_manager.bag", "info", walking_bag],
                       capture_output=True, text=True, check=True)
    assert "/joint_states" in r.stdout
    r = subprocess.run([sys.executable, "-m", "trajectory_manager.bag", "info",
                        os.devnull + "_missing.mcap"], capture_output=True, text=True)
    assert r.returncode == 1 and "cannot read bag" in r.stderr


def test_recover_makes_a_killed_bag_readable_everywhere(walking_bag, tmp_path):
    from pathlib import Path

    from mcap_ros2.reader import read_ros2_messages
    from rosbags.highlevel import AnyReader

    from trajectory_manager.bag_reader import is_complete, iter_raw

    data = open(walking_bag, "rb").read()
    killed = tmp_path / "killed.mcap"
    killed.write_bytes(data[: len(data) // 2])
    expected = sum(1 for _ in iter_raw(str(killed)))
    assert expected > 100
    fixed = str(tmp_path / "fixed.mcap")
    code, text = _run(["recover", str(killed), fixed])
    assert code == 0 and f"{expected} messages" in text
    assert is_complete(fixed)
    assert sum(1 for _ in read_ros2_messages(fixed)) == expected
    with AnyReader([Path(fixed)]) as reader:
        assert sum(c.msgcount for c in reader.connections) == expected
    before = {r.topic: r.channel.metadata for r in iter_raw(str(killed))}
    after = {r.topic: r.channel.metadata for r in iter_raw(fixed)}
    assert before == after  # offered_qos_profiles kept
    code, _ = _run(["recover", fixed, fixed])
    assert code == 1
