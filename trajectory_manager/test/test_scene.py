"""Scene: /tf, /tf_static, /robot_description and markers from the walking topics (ROS-free)."""

import math
from types import SimpleNamespace as NS

import numpy as np
import pytest
from mcap_ros2._dynamic import generate_dynamic

import h7_description as hd
from trajectory_manager import mcap_schema
from trajectory_manager.recorder import encoder_for
from trajectory_manager.recorder_errors import RecorderError
from trajectory_manager.scene import (
    DELETEALL, Scene, SceneParams, convex_hull, h7_scene)

MS = 1_000_000


def _feed_sample(scene, ns, q=None, base=(0.0, 0.0, 0.8), quat=(0, 0, 0, 1)):
    q = hd.reset_pose_array() if q is None else q
    return scene.on_odom(ns, base, quat) + scene.on_joint_states(ns, list(hd.JOINT_NAMES), q)


def test_first_paired_sample_gives_description_static_tf_and_markers():
    s = h7_scene()
    assert s.on_joint_states(0, list(hd.JOINT_NAMES), hd.reset_pose_array()) == []
    out = s.on_odom(0, (0, 0, 0.8), (0, 0, 0, 1))
    assert [d.topic for d in out] == ["/robot_description", "/tf_static", "/tf",
                                      "/walking/markers"]
    with open(hd.urdf_path(), encoding="utf-8") as f:
        assert out[0].message["data"] == f.read()
    static = {t["child_frame_id"]: t for t in out[1].message["transforms"]}
    assert static["l_sole"]["header"]["frame_id"] == "l_foot_link"
    assert static["l_sole"]["transform"]["translation"]["z"] == pytest.approx(-0.08)
    tf = out[2].message["transforms"]
    assert tf[0]["header"]["frame_id"] == "odom" and tf[0]["child_frame_id"] == "base_link"
    assert len(tf) == 37 and all(d.time_ns == 0 for d in out)


def test_tf_period_and_pairing_by_stamp():
    s = h7_scene(SceneParams(tf_period=0.02, marker_period=0.04))
    topics = []
    for k in range(0, 21):  # 100 ms at 200 Hz
        ns = 5 * MS * k
        topics += [(d.topic, d.time_ns) for d in _feed_sample(s, ns)]
    tf_times = [t for top, t in topics if top == "/tf"]
    assert tf_times == [0, 20 * MS, 40 * MS, 60 * MS, 80 * MS, 100 * MS]
    assert [t for top, t in topics if top == "/walking/markers"] == [0, 40 * MS, 80 * MS]
    assert [top for top, _ in topics].count("/tf_static") == 1
    # an /odom of another tick does not pair with the last /joint_states
    assert s.on_odom(200 * MS, (0, 0, 0.8), (0, 0, 0, 1)) == []


def test_bad_input_is_skipped():
    s = h7_scene(SceneParams(tf_period=0.0))
    _feed_sample(s, 0)
    q = hd.reset_pose_array().copy()
    q[3] = math.nan
    assert s.on_joint_states(5 * MS, list(hd.JOINT_NAMES), q) == []
    assert s.on_joint_states(5 * MS, ["a", "b"], [0.0, 1.0]) == []
    assert s.skipped_joint_states == 2
    assert s.on_odom(5 * MS, (0, 0, 0.8), (0, 0, 0, 0)) == []
    assert s.on_odom(5 * MS, (math.nan, 0, 0.8), (0, 0, 0, 1)) == []
    # a good sample still works after them
    assert [d.topic for d in _feed_sample(s, 40 * MS)] == ["/tf", "/walking/markers"]


def test_invalid_parameters_and_frames():
    with pytest.raises(RecorderError, match="tf_period"):
        SceneParams(tf_period=-1.0)
    with pytest.raises(RecorderError, match="contact_force"):
        SceneParams(contact_force=0.0)
    with open(hd.urdf_path(), encoding="utf-8") as f:
        urdf = f.read()
    with pytest.raises(RecorderError, match="not a link"):
        Scene(urdf, {"l": "no_such_sole", "r": "r_sole"}, (0.2, 0.1))


def test_link_poses_put_the_soles_on_the_floor_when_standing():
    s = h7_scene()
    # h7_description's reset pose has the soles flat; place the root so that they touch z = 0
    _feed_sample(s, 0, base=(1.0, 2.0, 0.0))
    z = s.link_pose("l_sole")[0][2]
    _feed_sample(s, 20 * MS, base=(1.0, 2.0, -z))
    poses = s.link_poses()
    assert set(poses) == set(s.tree.links)
    for side in ("l_sole", "r_sole"):
        xyz, quat = poses[side]
        assert xyz[2] == pytest.approx(0.0, abs=1e-12)
        assert np.allclose(np.abs(quat), [0, 0, 0, 1], atol=1e-4)  # flat to 0.01 mrad
        assert np.allclose(xyz, s.link_pose(side)[0])
    assert poses["l_sole"][0][1] > 2.0 > poses["r_sole"][0][1]  # left is +y


def _msg(**kw):
    return NS(**kw)


def test_markers_footprints_zmps_and_support_polygon():
    s = h7_scene(SceneParams(tf_period=0.0))
    q = hd.reset_pose_array()
    _feed_sample(s, 0, q)
    fp = _msg(poses=[_msg(header=_msg(frame_id=side), pose=_msg(
        position=_msg(x=x, y=y, z=0.0), orientation=_msg(x=0.0, y=0.0, z=0.0, w=1.0)))
        for side, x, y in (("l_sole", 0.2, 0.1), ("r_sole", 0.4, -0.1), ("l_sole", 0.4, 0.1))])
    s.feed("/walking/footprints", fp)
    s.feed("/zmp/desired", _msg(point=_msg(x=0.01, y=0.02)))
    s.feed("/zmp/measured", _msg(point=_msg(x=0.03, y=0.04)))
    s.feed("/l_sole/wrench", _msg(wrench=_msg(force=_msg(z=300.0))))
    s.feed("/r_sole/wrench", _msg(wrench=_msg(force=_msg(z=10.0))))  # below contact_force
    _feed_sample(s, 5 * MS, q)
    m = s.markers(5 * MS)["markers"]
    assert m[0]["action"] == DELETEALL
    by_ns = {}
    for mk in m[1:]:
        by_ns.setdefault(mk["ns"], []).append(mk)
    feet = by_ns["footprints"]
    assert [f["pose"]["position"]["x"] for f in feet] == [0.2, 0.4, 0.4]
    assert feet[0]["color"] == feet[2]["color"] != feet[1]["color"]
    g = hd.leg_geometry()
    assert feet[0]["scale"]["x"] == pytest.approx(g.sole_length)
    assert by_ns["zmp_desired"][0]["pose"]["position"]["x"] == 0.01
    assert by_ns["zmp_measured"][0]["pose"]["position"]["y"] == 0.04
    # only the left sole carries: the polygon is its rectangle (4 corners + closing point)
    pts = by_ns["support_polygon"][0]["points"]
    assert len(pts) == 5 and pts[0] == pts[-1]
    xs = [p["x"] for p in pts]
    assert max(xs) - min(xs) == pytest.approx(g.sole_length)
    left = s.link_pose("l_sole")[0]
    assert np.mean([p["y"] for p in pts[:4]]) == pytest.approx(left[1])
    # both loaded: the hull spans both feet
    s.feed("/r_sole/wrench", _msg(wrench=_msg(force=_msg(z=300.0))))
    hull = s.support_polygon()
    right = s.link_pose("r_sole")[0]
    assert hull[:, 1].max() == pytest.approx(left[1] + g.sole_width / 2)
    assert hull[:, 1].min() == pytest.approx(right[1] - g.sole_width / 2)


def test_convex_hull():
    pts = [(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0.5)]
    hull = convex_hull(pts)
    assert len(hull) == 4 and (0.5, 0.5) not in map(tuple, hull)
    assert convex_hull([(0, 0)]).shape == (1, 2)


@pytest.mark.parametrize("topic", ["/tf", "/tf_static", "/robot_description",
                                   "/walking/markers"])
def test_derived_messages_encode_and_decode_with_their_schema(topic):
    s = h7_scene()
    s._footprints = [("l", (0.1, 0.1, 0.0), (0, 0, 0, 1))]
    d = {x.topic: x for x in _feed_sample(s, 1234 * MS)}[topic]
    data = encoder_for(d.type_name)(d.message)
    decoded = generate_dynamic(d.type_name, mcap_schema.message_definition(d.type_name))[
        d.type_name](data)
    if topic in ("/tf", "/tf_static"):
        assert len(decoded.transforms) == len(d.message["transforms"])
        t0 = decoded.transforms[0]
        assert (t0.header.stamp.sec, t0.header.stamp.nanosec) == (1, 234 * MS)
        assert t0.child_frame_id == d.message["transforms"][0]["child_frame_id"]
    elif topic == "/walking/markers":
        assert [mk.ns for mk in decoded.markers][:2] == ["", "footprints"]
    else:
        assert decoded.data.startswith("<?xml")


def test_pairs_samples_delivered_out_of_order():
    # A loaded machine: /joint_states of three ticks arrive before their /odom messages.
    s = h7_scene(SceneParams(tf_period=0.0))
    q = hd.reset_pose_array()
    for k in range(3):
        assert s.on_joint_states(5 * MS * k, list(hd.JOINT_NAMES), q) == []
    tf = []
    for k in range(3):
        tf += [d.time_ns for d in s.on_odom(5 * MS * k, (0.01 * k, 0, 0.8), (0, 0, 0, 1))
               if d.topic == "/tf"]
    assert tf == [0, 5 * MS, 10 * MS]
    # each /tf took the root pose of its own tick
    assert s.link_pose("base_link")[0][0] == pytest.approx(0.02)


def test_wants_only_what_can_change_an_output():
    s = h7_scene(SceneParams(tf_period=0.02, marker_period=0.04))
    assert s.wants("/joint_states", 0) and s.wants("/zmp/measured", None)
    _feed_sample(s, 0)  # /tf and markers at 0
    assert not s.wants("/joint_states", 5 * MS) and not s.wants("/odom", 15 * MS)
    assert s.wants("/joint_states", 20 * MS) and s.wants("/odom", 20 * MS)
    assert not s.wants("/l_sole/wrench", 5 * MS)       # next markers at 40 ms
    assert not s.wants("/l_sole/wrench", 20 * MS)
    assert s.wants("/l_sole/wrench", 25 * MS) and s.wants("/zmp/desired", 35 * MS)
    assert s.wants("/walking/footprints", 1 * MS)
    # feeding only what it wants gives the same /tf and markers times as feeding everything
    a, b = h7_scene(), h7_scene()
    out_a, out_b = [], []
    for k in range(40):
        ns = 5 * MS * k
        for scene, out, filt in ((a, out_a, False), (b, out_b, True)):
            for topic in ("/odom", "/joint_states"):
                if filt and not scene.wants(topic, ns):
                    continue
                if topic == "/odom":
                    out += [(d.topic, d.time_ns) for d in scene.on_odom(ns, (0, 0, 0.8),
                                                                         (0, 0, 0, 1))]
                else:
                    out += [(d.topic, d.time_ns) for d in scene.on_joint_states(
                        ns, list(hd.JOINT_NAMES), hd.reset_pose_array())]
    assert out_a == out_b and len(out_a) > 10


@pytest.mark.parametrize("topic", ["/tf", "/tf_static"])
def test_fast_tf_encoder_gives_the_dynamic_encoders_bytes(topic):
    from trajectory_manager.scene import encode_tf

    s = h7_scene()
    rng = np.random.default_rng(3)
    q = hd.reset_pose_array() + rng.normal(0, 0.1, 36)
    d = {x.topic: x for x in _feed_sample(s, 1_234_567_891, q, base=(0.1, -0.2, 0.7),
                                          quat=(0.1, 0.0, 0.2, 0.97))}[topic]
    assert encode_tf(d.message) == encoder_for(d.type_name)(d.message)
    assert encode_tf({"transforms": []}) == encoder_for(d.type_name)({"transforms": []})
