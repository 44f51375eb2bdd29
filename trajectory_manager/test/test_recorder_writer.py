"""BagWriter: MCAP ros2 profile, readable by mcap_ros2 and rosbags, flushed on time."""

import os
from pathlib import Path

import pytest
import yaml

from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader

from trajectory_manager.bag_reader import is_complete, iter_raw, summarize
from trajectory_manager.recorder import BagWriter, QosProfile, WriterOptions
from trajectory_manager.recorder_errors import BagClosed, RecorderError, UnknownTopic


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def _write_sample(path, n=200, **options):
    with BagWriter(path, WriterOptions(**options)) as w:
        for i in range(n):
            t = i * 10_000_000
            w.write_message("/cmd_vel", "geometry_msgs/msg/Twist",
                            {"linear": {"x": 0.001 * i}, "angular": {"z": -0.002 * i}}, t)
            w.write_message(
                "/joint_states", "sensor_msgs/msg/JointState",
                {"header": {"stamp": {"sec": i // 100, "nanosec": (i % 100) * 10_000_000},
                            "frame_id": "base_link"},
                 "name": ["l_hip_yaw", "l_knee_pitch"], "position": [0.1 * i, -0.2 * i],
                 "velocity": [1.0, 2.0], "effort": []}, t + 1)
    return path


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_mcap_ros2_reads_back_every_message(tmp_path, compression):
    path = _write_sample(str(tmp_path / "a.mcap"), compression=compression)
    msgs = list(read_ros2_messages(path))
    assert len(msgs) == 400
    js = [m for m in msgs if m.channel.topic == "/joint_states"]
    assert len(js) == 200
    assert js[57].ros_msg.position == pytest.approx([5.7, -11.4])
    assert js[57].ros_msg.header.frame_id == "base_link"
    assert js[57].ros_msg.header.stamp.nanosec == 570_000_000
    assert js[57].log_time_ns == 570_000_001
    tw = [m for m in msgs if m.channel.topic == "/cmd_vel"]
    assert tw[199].ros_msg.angular.z == pytest.approx(-0.398)


def test_profile_encodings_and_qos_metadata(tmp_path):
    path = str(tmp_path / "b.mcap")
    with BagWriter(path) as w:
        w.add_topic("/clock", "rosgraph_msgs/Clock",
                    qos_profiles=[QosProfile(reliability="best_effort", depth=1)],
                    type_hash="RIHS01_abc")
        w.write_message("/clock", "rosgraph_msgs/msg/Clock", {"clock": {"sec": 3}}, 3_000_000_000)
    with open(path, "rb") as f:
        reader = make_reader(f)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
    (channel,) = summary.channels.values()
    schema = summary.schemas[channel.schema_id]
    assert channel.message_encoding == "cdr"
    assert schema.encoding == "ros2msg"
    assert schema.name == "rosgraph_msgs/msg/Clock"
    assert b"MSG: builtin_interfaces/Time" in schema.data
    qos = yaml.safe_load(channel.metadata["offered_qos_profiles"])
    assert qos[0]["reliability"] == "best_effort" and qos[0]["depth"] == 1
    assert qos[0]["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert channel.metadata["topic_type_hash"] == "RIHS01_abc"
    assert summary.statistics.message_count == 1


def test_rosbags_reads_back_with_the_bag_definitions(tmp_path):
    path = _write_sample(str(tmp_path / "c.mcap"), n=50)
    with AnyReader([Path(path)]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert counts == {"/cmd_vel": 50, "/joint_states": 50}
        last = None
        for conn, _, raw in reader.messages(connections=[
                c for c in reader.connections if c.topic == "/joint_states"]):
            last = reader.deserialize(raw, conn.msgtype)
    assert list(last.name) == ["l_hip_yaw", "l_knee_pitch"]
    assert last.position[1] == pytest.approx(-9.8)


def test_chunks_close_every_flush_period(tmp_path):
    clock = FakeClock()
    path = str(tmp_path / "d.mcap")
    w = BagWriter(path, WriterOptions(flush_period=0.5), monotonic=clock)
    sizes = []
    for i in range(300):  # 3 s at 100 Hz
        clock.t = 0.01 * i
        w.write_message("/cmd_vel", "geometry_msgs/msg/Twist", {"linear": {"x": 1.0}},
                        i * 10_000_000)
        sizes.append(os.path.getsize(path))
    # one flush per 0.5 s of writing, the file growing in steps
    assert 5 <= w.flush_count <= 6
    assert sizes[-1] > sizes[0]
    # what is on disk now (no footer yet) holds every message older than one flush period
    on_disk = sum(1 for _ in iter_raw(path))
    assert on_disk >= 300 - 50
    assert not is_complete(path)
    w.close()
    assert is_complete(path)
    assert summarize(path).message_count == 300


def test_header_alone_is_a_readable_empty_bag(tmp_path):
    path = str(tmp_path / "e.mcap")
    w = BagWriter(path)
    w.add_topic("/cmd_vel", "geometry_msgs/msg/Twist")
    s = summarize(path)  # killed right after start: header only
    assert s.message_count == 0 and not s.complete and s.profile == "ros2"
    w.close()


def test_errors_carry_the_value(tmp_path):
    w = BagWriter(str(tmp_path / "f.mcap"))
    with pytest.raises(UnknownTopic) as e:
        w.write("/nope", b"\x00\x01\x00\x00", 0)
    assert "/nope" in str(e.value)
    w.close()
    w.close()  # idempotent
    with pytest.raises(BagClosed):
        w.write_message("/cmd_vel", "geometry_msgs/msg/Twist", {}, 0)
    with pytest.raises(RecorderError) as e:
        WriterOptions(compression="bzip9")
    assert "bzip9" in str(e.value)
    with pytest.raises(RecorderError):
        WriterOptions(flush_period=0.0)


def test_negative_times_clamp_to_zero(tmp_path):
    path = str(tmp_path / "g.mcap")
    with BagWriter(path) as w:
        w.write_message("/cmd_vel", "geometry_msgs/msg/Twist", {}, -5)
    (raw,) = list(iter_raw(path))
    assert raw.log_time_ns == 0 and raw.publish_time_ns == 0


def test_log_time_is_the_header_stamp_where_there_is_one():
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    from trajectory_manager.recorder import log_time_ns

    js = JointState()
    js.header.stamp.sec, js.header.stamp.nanosec = 7, 5_000_000
    assert log_time_ns("sensor_msgs/msg/JointState", serialize_message(js), 99) == 7_005_000_000
    # an unset stamp (0) and a type without a header: the receive time
    assert log_time_ns("sensor_msgs/msg/JointState", serialize_message(JointState()), 99) == 99
    clock = Clock()
    clock.clock.sec = 3
    assert log_time_ns("rosgraph_msgs/msg/Clock", serialize_message(clock), 99) == 99
