"""Seeing the robot walk: the demo with ``--live --view``, watched as a user would.

One short walk (``walking_demo --short --live PORT --view``, real node processes over DDS):

- a Foxglove WebSocket client (h7_viewer/ws_client.py: the Foxglove WebSocket protocol,
  decoded with the advertised ros2msg schemas) subscribes to /tf and /joint_states mid-walk
  and checks their rates (in simulated time: 50 Hz each, the server's max_rate and tf_period)
  and contents, and gets the latched /tf_static and
  /robot_description although it subscribed late;
- headless Chromium loads the meshcat browser view mid-walk and takes a screenshot, whose
  pixels where the robot stands must show the robot;
- the bag is read with mcap + mcap_ros2 (not the project's reader): /tf and /tf_static place
  every URDF link in odom, within 1e-6 m and 1e-6 of Pinocchio's forward kinematics of
  h7_description at the same /joint_states and /odom sample; /robot_description is the URDF;
  log times are the header stamps; the markers draw each foot's soles in its colour.
"""

import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

import h7_description as hd
from h7_viewer.ws_client import FoxgloveClient
from headless_chromium import screenshot

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCREEN = (640, 480)
MESHCAT_READY = ("typeof viewer !== 'undefined' && viewer.scene.getObjectByName('l_foot_link')"
                 " && viewer.scene.getObjectByName('footprints')")
#: Mid-walk: the root has moved this far forward [m] when the views are checked.
MID_WALK_X = 0.1
#: Rates served in simulated time [Hz]: /joint_states (h7_sim_bridge state_rate 200 Hz,
#: forwarded at the server's max_rate), /tf (1 / tf_period).
JOINT_STATES_HZ, TF_HZ = 50.0, 50.0
#: Generous bounds on wall time for start-up and the run on a loaded machine [s] (failsafes,
#: not assertions).
START_TIMEOUT, RUN_TIMEOUT = 240.0, 900.0


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _connect(url, proc, timeout):
    deadline = time.monotonic() + timeout
    while True:
        try:
            return FoxgloveClient(url)
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                raise
            time.sleep(0.5)


def _stamp(header):
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def _root_x(tf_msg):
    for t in tf_msg.transforms:
        if t.header.frame_id == "odom":
            return t.transform.translation.x
    return None


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    out = tmp_path_factory.mktemp("seeing_it")
    port = _free_port()
    log = open(out / "demo.log", "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "h7_bringup.walking_demo", "--short", "--out", str(out),
         "--live", str(port), "--view"], stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
    got = {"live": [], "port": port, "out": out}
    try:
        client = _connect(f"ws://127.0.0.1:{port}", proc, START_TIMEOUT)
        try:
            topics = ["/tf", "/joint_states", "/tf_static", "/robot_description"]
            client.wait_for_channels(topics + ["/walking/markers"], START_TIMEOUT)
            # Subscribe a moment after the advertisements, as the app does when a user opens
            # a panel (a subscription in the same instant as the advertisement can find the
            # server's channel table not yet updated: "unknown channel").
            client.receive(1.0)
            got["channels"] = dict(client.channels)
            client.subscribe(topics)
            # Until mid-walk, then 3 s more of wall time.
            deadline = time.monotonic() + RUN_TIMEOUT
            while time.monotonic() < deadline and proc.poll() is None:
                batch = client.receive(1.0)
                got["live"] += batch
                xs = [_root_x(m) for t, _, m in batch if t == "/tf"]
                if any(x is not None and x > MID_WALK_X for x in xs):
                    break
            got["live"] += client.receive(3.0)
            got["status"] = list(client.status)
        finally:
            client.close()
        with open(out / "view_url.txt", encoding="utf-8") as f:
            url = f.read().strip()
        got["url"] = url
        # ready when the page's meshcat viewer holds the robot's links and footprints
        screenshot(url, str(out / "browser_view.png"), SCREEN, ready=MESHCAT_READY)
        if os.environ.get("H7_SAVE_BROWSER_VIEW"):
            shutil.copy(out / "browser_view.png", os.environ["H7_SAVE_BROWSER_VIEW"])
        got["returncode"] = proc.wait(timeout=RUN_TIMEOUT)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        log.close()
    got["log"] = (out / "demo.log").read_text()
    return got


def test_demo_walks_with_the_views_on(walk):
    assert walk["returncode"] == 0, walk["log"][-3000:]


# -- live: the Foxglove WebSocket server ---------------------------------------------------


def _series(walk, topic):
    return [(t, m) for top, t, m in walk["live"] if top == topic]


def test_live_joint_states_and_tf_arrive_at_their_rates_and_decode(walk):
    js, tf = _series(walk, "/joint_states"), _series(walk, "/tf")
    assert len(js) > 25 and len(tf) > 25, (len(js), len(tf), walk["status"])
    for series, hz in ((js, JOINT_STATES_HZ), (tf, TF_HZ)):
        stamps = np.array([_stamp(m.header if hasattr(m, "header") else m.transforms[0].header)
                           for _, m in series])
        # log time = the sample's stamp (simulated time), increasing, at the nominal rate
        assert [t for t, _ in series] == stamps.tolist()
        assert np.all(np.diff(stamps) > 0)
        rate = (len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-9)
        assert 0.9 * hz <= rate <= 1.05 * hz, rate
    last = js[-1][1]
    assert list(last.name) == list(hd.JOINT_NAMES)
    assert len(last.position) == 36 and np.all(np.isfinite(last.position))
    # /tf: the root in odom and every moving joint's child link
    children = {t.child_frame_id for t in tf[-1][1].transforms}
    assert "base_link" in children and {"l_foot_link", "r_foot_link"} <= children
    assert len(tf[-1][1].transforms) == 1 + 36
    # mid-walk: the robot walked forward while we watched
    xs = [_root_x(m) for _, m in tf]
    assert max(xs) > MID_WALK_X


def test_live_latched_description_and_static_frames_reach_a_late_subscriber(walk):
    (_, desc), = _series(walk, "/robot_description")[:1]
    with open(hd.urdf_path(), encoding="utf-8") as f:
        assert desc.data == f.read()
    static = _series(walk, "/tf_static")
    assert static, "no /tf_static"
    children = {t.child_frame_id for t in static[0][1].transforms}
    assert {"l_sole", "r_sole", "imu_link"} <= children
    assert walk["channels"]["/walking/markers"]["schemaName"] == \
        "visualization_msgs/msg/MarkerArray"


# -- the browser view ----------------------------------------------------------------------


def test_browser_view_shows_the_robot(walk):
    from PIL import Image

    img = np.asarray(Image.open(walk["out"] / "browser_view.png").convert("RGB"), float)
    assert img.shape[:2] == (SCREEN[1], SCREEN[0])
    h, w, _ = img.shape
    # The camera follows the robot: it stands in the middle of the picture. Its body is grey
    # (the URDF's material), which the blue sky-and-floor background never is.
    box = img[int(0.1 * h):int(0.75 * h), int(0.3 * w):int(0.7 * w)]
    spread = box.max(axis=2) - box.min(axis=2)
    grey = (spread < 30) & (box.mean(axis=2) > 70)
    assert grey.mean() > 0.04, grey.mean()
    # ... and not everywhere: the picture is not one flat colour.
    assert img.reshape(-1, 3).std(axis=0).max() > 20


# -- the bag, read independently -----------------------------------------------------------


@pytest.fixture(scope="module")
def bag(walk):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out = {}
    with open(walk["out"] / "walk.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, ros in reader.iter_decoded_messages(
                topics=["/tf", "/tf_static", "/robot_description", "/joint_states", "/odom",
                        "/walking/markers", "/zmp/measured", "/imu"]):
            out.setdefault(channel.topic, []).append((message.log_time, ros))
    return out


def _se3(t):
    import pinocchio as pin

    r, p = t.transform.rotation, t.transform.translation
    return pin.SE3(pin.Quaternion(r.w, r.x, r.y, r.z).toRotationMatrix(),
                   np.array([p.x, p.y, p.z]))


def test_bag_tf_places_every_link_as_pinocchio_does(bag):
    import pinocchio as pin

    static = {t.child_frame_id: t for _, m in bag["/tf_static"] for t in m.transforms}
    js = {_stamp(m.header): m for _, m in bag["/joint_states"]}
    odom = {_stamp(m.header): m for _, m in bag["/odom"]}
    model = hd.load_pinocchio()
    data = model.createData()
    links = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
    assert len(links) == 44
    tfs = bag["/tf"]
    checked = 0
    for k in (len(tfs) // 4, len(tfs) // 2, 3 * len(tfs) // 4):  # samples mid-walk
        _, msg = tfs[k]
        edges = dict(static)
        edges.update({t.child_frame_id: t for t in msg.transforms})
        # resolve every link to odom through the tree of transforms
        world = {"odom": pin.SE3.Identity()}

        def resolve(frame, depth=0):
            if frame not in world:
                assert depth < 64 and frame in edges, f"{frame} has no transform to odom"
                parent = edges[frame].header.frame_id
                world[frame] = resolve(parent, depth + 1) * _se3(edges[frame])
            return world[frame]

        for link in links:
            resolve(link)
        # forward kinematics at the same sample
        ns = _stamp(msg.transforms[0].header)
        j, o = js[ns], odom[ns]
        q = np.zeros(model.nq)
        p, r = o.pose.pose.position, o.pose.pose.orientation
        q[:7] = [p.x, p.y, p.z, r.x, r.y, r.z, r.w]
        for name, value in zip(j.name, j.position):
            q[model.joints[model.getJointId(name)].idx_q] = value
        pin.framesForwardKinematics(model, data, q)
        for link in links:
            fk = data.oMf[model.getFrameId(link)]
            assert np.abs(world[link].translation - fk.translation).max() < 1e-6, link
            assert np.abs(world[link].rotation - fk.rotation).max() < 1e-6, link
        checked += 1
    assert checked == 3


def test_bag_robot_description_is_the_urdf(bag):
    (_, desc), = bag["/robot_description"]
    with open(hd.urdf_path(), encoding="utf-8") as f:
        urdf = f.read()
    assert desc.data == urdf
    import pinocchio as pin

    model = pin.buildModelFromXML(desc.data, pin.JointModelFreeFlyer())
    assert [model.names[i] for i in range(2, model.njoints)] == \
        [n for n in hd.load_pinocchio().names[2:]]


def test_bag_log_times_are_the_header_stamps(bag):
    for topic in ("/joint_states", "/odom", "/imu", "/zmp/measured", "/tf"):
        times = np.array([t for t, _ in bag[topic]])
        stamps = np.array([_stamp(m.header if hasattr(m, "header") else
                                  m.transforms[0].header) for _, m in bag[topic]])
        assert np.array_equal(times, stamps), topic
        # no two samples share a log time (the receive times did, a fifth of them)
        assert np.unique(times).size == times.size, topic


def test_bag_markers_draw_the_feet_apart_and_the_zmps(bag):
    arrays = [m for _, m in bag["/walking/markers"]]
    assert len(arrays) > 50
    seen = set()
    colours = {}
    for arr in arrays:
        assert arr.markers[0].action == 3  # DELETEALL: every array redraws the scene
        for mk in arr.markers[1:]:
            assert mk.header.frame_id == "odom"
            seen.add(mk.ns)
            if mk.ns == "footprints":
                colours.setdefault((mk.color.r, mk.color.g, mk.color.b), 0)
                colours[(mk.color.r, mk.color.g, mk.color.b)] += 1
    assert {"footprints", "zmp_desired", "zmp_measured", "support_polygon"} <= seen
    assert len(colours) == 2  # one colour per foot
