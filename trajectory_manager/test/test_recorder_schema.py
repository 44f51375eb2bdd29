"""mcap_schema: ros2msg definitions built from the installed .msg files."""

import pytest

from mcap_ros2._dynamic import generate_dynamic

from trajectory_manager import mcap_schema
from trajectory_manager.recorder_errors import UnknownMessageType

# Every type on the project's topics (docs/interfaces.md).
PROJECT_TYPES = [
    "geometry_msgs/msg/Twist", "std_msgs/msg/Float64", "geometry_msgs/msg/Vector3",
    "std_msgs/msg/String", "geometry_msgs/msg/InertiaStamped", "std_msgs/msg/Header",
    "nav_msgs/msg/Path", "trajectory_msgs/msg/JointTrajectory",
    "diagnostic_msgs/msg/DiagnosticStatus", "sensor_msgs/msg/JointState",
    "geometry_msgs/msg/PointStamped", "rosgraph_msgs/msg/Clock", "sensor_msgs/msg/Imu",
    "geometry_msgs/msg/WrenchStamped", "nav_msgs/msg/Odometry",
    "diagnostic_msgs/msg/DiagnosticArray",
    # the recorder's derived view topics
    "tf2_msgs/msg/TFMessage", "visualization_msgs/msg/MarkerArray",
]


def _sections(text):
    """{type: body} of a ros2msg text; the first section under the key None."""
    out, key, body = {}, None, []
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        if lines[i] == "=" * 80:
            out[key] = "\n".join(body)
            key, body = lines[i + 1][len("MSG: "):], []
            assert lines[i + 1].startswith("MSG: ")
            i += 2
            continue
        body.append(lines[i])
        i += 1
    out[key] = "\n".join(body)
    return out


def test_twist_is_its_msg_text_then_vector3():
    text = mcap_schema.message_definition("geometry_msgs/msg/Twist")
    sections = _sections(text)
    assert list(sections) == [None, "geometry_msgs/Vector3"]
    assert sections[None] == mcap_schema.msg_text("geometry_msgs", "Twist")
    assert sections["geometry_msgs/Vector3"] == mcap_schema.msg_text("geometry_msgs", "Vector3")


def test_odometry_lists_every_nested_type_once():
    sections = _sections(mcap_schema.message_definition("nav_msgs/Odometry"))
    expected = {
        None, "std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/Pose", "geometry_msgs/Point", "geometry_msgs/Quaternion",
        "geometry_msgs/TwistWithCovariance", "geometry_msgs/Twist", "geometry_msgs/Vector3",
    }
    assert set(sections) == expected
    assert len(sections) == len(expected)  # no duplicates


def test_joint_trajectory_dependencies():
    deps = mcap_schema.field_dependencies(
        mcap_schema.msg_text("trajectory_msgs", "JointTrajectory"), "trajectory_msgs")
    assert deps == ["std_msgs/Header", "trajectory_msgs/JointTrajectoryPoint"]


def test_constants_comments_and_bounds_are_not_dependencies():
    text = (
        "# a comment with Pose words\n"
        "uint8 OK=0\n"
        "string NAME = 'x'\n"
        "string<=8 short\n"
        "Point[<=3] points  # same package\n"
        "builtin_interfaces/Duration[] d\n"
        "float64[9] covariance\n"
    )
    assert mcap_schema.field_dependencies(text, "geometry_msgs") == [
        "builtin_interfaces/Duration", "geometry_msgs/Point"]


@pytest.mark.parametrize("type_name", PROJECT_TYPES)
def test_every_project_type_parses_with_mcap_ros2(type_name):
    text = mcap_schema.message_definition(type_name)
    decoders = generate_dynamic(type_name, text)
    assert type_name in decoders


def test_type_name_spellings():
    assert mcap_schema.split_type_name("geometry_msgs/Twist") == ("geometry_msgs", "Twist")
    assert mcap_schema.full_type_name("geometry_msgs/Twist") == "geometry_msgs/msg/Twist"
    assert mcap_schema.full_type_name("nav_msgs/msg/Path") == "nav_msgs/msg/Path"


@pytest.mark.parametrize("bad", ["Twist", "std_srvs/srv/Trigger", "a/b/c/d", "", "1pkg/X"])
def test_malformed_type_names_raise(bad):
    with pytest.raises(UnknownMessageType) as e:
        mcap_schema.split_type_name(bad)
    assert repr(bad) in str(e.value)


def test_missing_definition_raises_with_the_type():
    with pytest.raises(UnknownMessageType) as e:
        mcap_schema.message_definition("no_such_msgs/msg/Nothing")
    assert "no_such_msgs/msg/Nothing" in str(e.value)


def test_tf_message_is_carried_when_no_package_installs_it():
    text = mcap_schema.message_definition("tf2_msgs/msg/TFMessage")
    sections = _sections(text)
    assert sections[None].strip() == "geometry_msgs/TransformStamped[] transforms"
    assert {"geometry_msgs/TransformStamped", "geometry_msgs/Transform", "std_msgs/Header",
            "builtin_interfaces/Time"} <= set(sections)
    # no other type is invented
    with pytest.raises(UnknownMessageType):
        mcap_schema.message_definition("tf2_msgs/msg/TFMessageX")


@pytest.mark.parametrize("type_name, expected", [
    ("sensor_msgs/msg/JointState", True), ("nav_msgs/msg/Odometry", True),
    ("visualization_msgs/msg/Marker", True), ("geometry_msgs/msg/PointStamped", True),
    ("std_msgs/msg/Header", False), ("rosgraph_msgs/msg/Clock", False),
    ("geometry_msgs/msg/Twist", False), ("tf2_msgs/msg/TFMessage", False),
    ("nope_msgs/msg/Missing", False),
])
def test_starts_with_header(type_name, expected):
    assert mcap_schema.starts_with_header(type_name) is expected


def test_header_stamp_from_cdr_bytes():
    import struct

    le = b"\x00\x01\x00\x00" + struct.pack("<iI", 12, 345) + b"rest"
    be = b"\x00\x00\x00\x00" + struct.pack(">iI", 12, 345)
    assert mcap_schema.header_stamp_ns(le) == 12_000_000_345
    assert mcap_schema.header_stamp_ns(be) == 12_000_000_345
    assert mcap_schema.header_stamp_ns(b"\x00\x01\x00\x00") is None
    assert mcap_schema.header_stamp_ns(
        b"\x00\x01\x00\x00" + struct.pack("<iI", 1, 2_000_000_000)) is None
