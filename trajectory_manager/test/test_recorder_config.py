"""RecorderConfig, select_topics, resolve_output (the recorder node's ROS-free decisions)."""

import datetime
import os

import pytest
import yaml

from trajectory_manager.recorder import (
    INFINITE_DURATION, PROJECT_TOPICS, RecorderConfig, WriterOptions, offered_profile,
    requested_policies, resolve_output, select_topics)
from trajectory_manager.recorder_errors import RecorderError
from trajectory_manager.scene import DERIVED_TOPICS

GRAPH = [
    ("/cmd_vel", ["geometry_msgs/msg/Twist"]),
    ("/joint_states", ["sensor_msgs/msg/JointState"]),
    ("/parameter_events", ["rcl_interfaces/msg/ParameterEvent"]),
    ("/rosout", ["rcl_interfaces/msg/Log"]),
    ("/mixed", ["std_msgs/msg/String", "std_msgs/msg/Float64"]),
]


def test_default_topics_are_the_interface_contract():
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "..", "..", "docs", "interfaces.md"), encoding="utf-8") as f:
        doc = f.read()
    table = [line.split("|")[1] for line in doc.splitlines() if line.startswith("| `/")]
    documented = set()
    for cell in table:
        documented.update(part.strip(" `") for part in cell.split(","))
    # The recorder's own derived topics (scene.DERIVED_TOPICS) are documented there too.
    assert set(PROJECT_TOPICS) | set(DERIVED_TOPICS) == documented
    assert RecorderConfig().topics == PROJECT_TOPICS


def test_select_listed_topics_present_in_the_graph():
    cfg = RecorderConfig(topics=("/cmd_vel", "/odom"))
    assert select_topics(GRAPH, cfg) == [("/cmd_vel", "geometry_msgs/msg/Twist")]
    assert select_topics(GRAPH, cfg, subscribed={"/cmd_vel"}) == []


def test_select_all_topics_minus_excluded_and_ambiguous():
    cfg = RecorderConfig(all_topics=True)
    assert [t for t, _ in select_topics(GRAPH, cfg)] == ["/cmd_vel", "/joint_states", "/rosout"]


def test_config_file_matches_the_defaults():
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "..", "config", "recorder.yaml"), encoding="utf-8") as f:
        params = yaml.safe_load(f)["recorder"]["ros__parameters"]
    d, w = RecorderConfig(), WriterOptions()
    assert tuple(params["topics"]) == d.topics
    assert params["all_topics"] == d.all_topics and tuple(params["exclude"]) == d.exclude
    assert params["output"] == d.output
    assert params["discovery_period"] == d.discovery_period
    assert params["queue_depth"] == d.queue_depth
    assert (params["chunk_size"], params["compression"], params["flush_period"]) == (
        w.chunk_size, w.compression, w.flush_period)
    assert params["use_sim_time"] is True
    sp = d.scene_params
    assert params["scene"] is d.scene is True
    assert (params["tf_period"], params["marker_period"], params["contact_force"]) == (
        sp.tf_period, sp.marker_period, sp.contact_force)


def test_output_date_and_no_overwrite(tmp_path):
    now = datetime.datetime(2026, 3, 4, 5, 6, 7)
    template = str(tmp_path / "{date}.mcap")
    first = resolve_output(template, now)
    assert first == str(tmp_path / "2026-03-04_05-06-07.mcap")
    open(first, "w").close()
    second = resolve_output(template, now)
    assert second == str(tmp_path / "2026-03-04_05-06-07_1.mcap")


@pytest.mark.parametrize("kwargs", [
    {"discovery_period": 0.0}, {"queue_depth": 0}, {"topics": ("cmd_vel",)},
    {"exclude": (3,)},
])
def test_bad_config_raises_with_the_value(kwargs):
    with pytest.raises(RecorderError) as e:
        RecorderConfig(**kwargs)
    assert repr(next(iter(kwargs.values()))).strip("(),") in str(e.value)


class _Policy:
    def __init__(self, name):
        self.name = name


class _Duration:
    def __init__(self, ns):
        self.nanoseconds = ns


def _offered(reliability="RELIABLE", durability="VOLATILE", deadline_ns=2**63 - 1):
    """A publisher endpoint's QoS as rclpy gives it (enum members with ``name``)."""
    class Qos:
        pass
    q = Qos()
    q.history, q.depth = _Policy("KEEP_LAST"), 7
    q.reliability, q.durability = _Policy(reliability), _Policy(durability)
    q.deadline, q.lifespan = _Duration(deadline_ns), _Duration(1_500_000_000)
    q.liveliness, q.liveliness_lease_duration = _Policy("AUTOMATIC"), _Duration(-1)
    q.avoid_ros_namespace_conventions = False
    return q


def test_offered_profiles_in_rosbag2_terms_and_the_policies_asked_for():
    p = offered_profile(_offered())
    assert (p.history, p.depth, p.reliability, p.durability) == ("keep_last", 7, "reliable",
                                                                   "volatile")
    assert p.deadline == INFINITE_DURATION and p.lifespan == (1, 500_000_000)
    assert p.liveliness_lease_duration == INFINITE_DURATION          # negative: infinite
    latched = offered_profile(_offered(durability="TRANSIENT_LOCAL"))
    best_effort = offered_profile(_offered(reliability="BEST_EFFORT"))
    assert requested_policies([p]) == (True, False)
    assert requested_policies([latched]) == (True, True)
    # one publisher without it and the subscription must not ask for it, or it would not match
    assert requested_policies([latched, p]) == (True, False)
    assert requested_policies([p, best_effort]) == (False, False)
