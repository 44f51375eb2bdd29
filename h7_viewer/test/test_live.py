"""live: the Foxglove server's configuration, channel schemas and latched messages."""

import os
import subprocess
import sys

import pytest
import yaml

from h7_viewer.live import VIEW_TOPICS, LatchedCache, LiveConfig, MessageClock, channel_schema
from trajectory_manager.recorder_errors import RecorderError

HERE = os.path.dirname(os.path.abspath(__file__))


def test_config_file_documents_the_defaults():
    with open(os.path.join(HERE, "..", "config", "foxglove_server.yaml"), encoding="utf-8") as f:
        p = yaml.safe_load(f)["foxglove_server"]["ros__parameters"]
    d = LiveConfig()
    assert (p["host"], p["port"], tuple(p["topics"])) == (d.host, d.port, d.topics)
    assert (p["discovery_period"], p["queue_depth"], p["latch_period"], p["scene"]) == (
        d.discovery_period, d.queue_depth, d.latch_period, d.scene)
    assert p["max_rate"] == d.max_rate
    sp = d.scene_params
    assert (p["tf_period"], p["marker_period"], p["contact_force"]) == (
        sp.tf_period, sp.marker_period, sp.contact_force)
    assert p["use_sim_time"] is False     # times come from the messages (MessageClock)
    assert "/clock" not in VIEW_TOPICS and "/joint_states" in VIEW_TOPICS


@pytest.mark.parametrize("kwargs, words", [
    ({"port": 70000}, "port"), ({"queue_depth": 0}, "queue_depth"),
    ({"latch_period": 0.0}, "latch_period"), ({"max_rate": -1.0}, "max_rate"), ({"topics": ("no_slash",)}, "absolute"),
])
def test_bad_config_raises(kwargs, words):
    with pytest.raises(RecorderError, match=words):
        LiveConfig(**kwargs)


def test_channel_schema_is_the_ros2msg_text():
    name, data = channel_schema("tf2_msgs/TFMessage")
    assert name == "tf2_msgs/msg/TFMessage"
    assert data.decode().startswith("geometry_msgs/TransformStamped[] transforms")
    assert b"MSG: geometry_msgs/Transform" in data


def test_rate_limit_decimates_by_message_time():
    from h7_viewer.live import RateLimit

    r = RateLimit(50.0)
    taken = [k for k in range(0, 200_000_001, 5_000_000) if r.take("/joint_states", k)]
    assert taken == list(range(0, 200_000_001, 20_000_000))
    assert r.take("/imu", 5_000_000)              # topics are independent
    assert r.take("/joint_states", 1_000_000)     # time went back (a new run): taken
    assert all(RateLimit(0).take("/x", 0) for _ in range(3))


def test_latched_messages_go_again_once_per_subscription():
    c = LatchedCache(("/tf_static", "/robot_description"))
    c.subscribed("/tf_static")
    assert c.due() == []  # nothing stored yet: nothing to send
    c.store("/tf_static", b"a", 5)
    c.store("/tf", b"x", 6)  # not latched: never kept
    c.subscribed("/tf_static")
    c.subscribed("/tf")
    assert c.due() == [("/tf_static", b"a", 5)]
    assert c.due() == []
    c.store("/tf_static", b"b", 7)
    c.subscribed("/tf_static")
    assert c.due() == [("/tf_static", b"b", 7)]


def test_core_modules_do_not_import_rclpy():
    code = ("import sys\nimport h7_viewer.live, h7_viewer.meshcat_scene, h7_viewer.ws_client\n"
            "assert 'rclpy' not in sys.modules\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_foxglove_layout_uses_only_topics_the_project_has():
    import json

    from trajectory_manager.recorder import PROJECT_TOPICS
    from trajectory_manager.scene import DERIVED_TOPICS

    with open(os.path.join(HERE, "..", "..", "docs", "foxglove_layout.json"),
              encoding="utf-8") as f:
        layout = json.load(f)
    kinds = {k.split("!")[0] for k in layout["configById"]}
    assert {"3D", "Plot", "StateTransitions"} <= kinds
    known = set(PROJECT_TOPICS) | set(DERIVED_TOPICS)
    used = set()
    for cfg in layout["configById"].values():
        used |= set(cfg.get("topics", {}))
        used |= {p["value"].split(".")[0] for p in cfg.get("paths", [])}
    assert used and used <= known, used - known
    three_d = next(v for k, v in layout["configById"].items() if k.startswith("3D!"))
    assert three_d["followTf"] == "base_link"
    assert three_d["topics"]["/robot_description"]["visible"]
    assert three_d["topics"]["/walking/markers"]["visible"]


def test_message_clock_stamps_unstamped_messages_with_the_latest_stamp():
    from trajectory_manager.recorder import encoder_for

    def point(sec, nanosec):
        return encoder_for("geometry_msgs/msg/PointStamped")(
            {"header": {"stamp": {"sec": sec, "nanosec": nanosec}, "frame_id": "odom"}})
    phase = encoder_for("std_msgs/msg/String")({"data": "walking"})
    clock = MessageClock()
    assert clock.log_time("std_msgs/msg/String", phase) == 0          # nothing seen yet
    assert clock.log_time("geometry_msgs/msg/PointStamped", point(12, 5_000_000)) == 12_005_000_000
    assert clock.log_time("std_msgs/msg/String", phase) == 12_005_000_000
    # An unset stamp does not move the clock; a restarted simulation (earlier stamp) does.
    assert clock.log_time("geometry_msgs/msg/PointStamped", point(0, 0)) == 12_005_000_000
    assert clock.log_time("geometry_msgs/msg/PointStamped", point(1, 0)) == 1_000_000_000
    assert clock.log_time("std_msgs/msg/String", phase) == 1_000_000_000
