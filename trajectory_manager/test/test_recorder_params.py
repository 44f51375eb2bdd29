"""The recorder node's parameters in-process: defaults, run-time validation."""

import os

import pytest

rclpy = pytest.importorskip("rclpy")

from rclpy.parameter import Parameter  # noqa: E402

from trajectory_manager.bag_reader import is_complete, summarize  # noqa: E402
from trajectory_manager.recorder import PROJECT_TOPICS  # noqa: E402
from trajectory_manager.recorder_node import RecorderNode  # noqa: E402


@pytest.fixture
def ctx():
    context = rclpy.Context()
    # a domain of its own: this node must not see other tests' publishers
    rclpy.init(context=context, domain_id=1 + (int(os.environ.get("ROS_DOMAIN_ID", "0")) + 43)
               % 100)
    yield context
    rclpy.shutdown(context=context)


def _node(ctx, tmp_path, *overrides):
    return RecorderNode(context=ctx, cli_args=[
        "--ros-args", "-p", f"output:={tmp_path / 'p.mcap'}", *overrides])


def test_defaults(ctx, tmp_path):
    node = _node(ctx, tmp_path)
    try:
        node._discover()
        # /clock is in the graph (our own time source subscribes it) but has no publisher
        assert "/clock" not in node.writer.topics
        assert node.get_parameter("use_sim_time").value is True
        assert tuple(node.get_parameter("topics").value) == PROJECT_TOPICS
        assert node.get_parameter("flush_period").value == 0.5
        assert node.path == str(tmp_path / "p.mcap")
    finally:
        node.close()
        node.destroy_node()
    assert is_complete(str(tmp_path / "p.mcap"))
    assert summarize(str(tmp_path / "p.mcap")).message_count == 0


def test_use_sim_time_false_is_kept(ctx, tmp_path):
    node = _node(ctx, tmp_path, "-p", "use_sim_time:=false")
    try:
        assert node.get_parameter("use_sim_time").value is False
    finally:
        node.close()
        node.destroy_node()


def test_run_time_changes(ctx, tmp_path):
    node = _node(ctx, tmp_path)
    try:
        (r,) = node.set_parameters([Parameter("output", value="elsewhere.mcap")])
        assert not r.successful and "output" in r.reason
        (r,) = node.set_parameters([Parameter("flush_period", value=2.0)])
        assert not r.successful
        (r,) = node.set_parameters([Parameter("discovery_period", value=-1.0)])
        assert not r.successful and "-1.0" in r.reason
        (r,) = node.set_parameters([Parameter("topics", value=["no_slash"])])
        assert not r.successful and "no_slash" in r.reason
        results = node.set_parameters([Parameter("topics", value=["/cmd_vel"]),
                                       Parameter("all_topics", value=True)])
        assert all(r.successful for r in results)
        assert node.config.topics == ("/cmd_vel",) and node.config.all_topics
    finally:
        node.close()
        node.destroy_node()
