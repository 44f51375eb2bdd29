"""The node's parameter callback validates run-time changes (in-process, no DDS traffic)."""

import os

import pytest
import rclpy
from rclpy.parameter import Parameter

from trajectory_manager.node import TrajectoryManagerNode, to_sec, to_stamp


@pytest.fixture
def node():
    context = rclpy.Context()
    domain = 1 + (int(os.environ.get("ROS_DOMAIN_ID", "1")) + 43) % 100
    rclpy.init(context=context, domain_id=domain)
    n = TrajectoryManagerNode(context=context)
    try:
        yield n
    finally:
        n.destroy_node()
        rclpy.shutdown(context=context)


def test_declares_every_parameter_with_its_default(node):
    assert node.get_parameter("generation_budget").value == 0.25
    assert node.get_parameter("lookahead").value == 0.05
    assert node.get_parameter("require_feedback").value is True


def test_valid_change_reaches_the_core_and_invalid_ones_are_rejected(node):
    ok = node.set_parameters([Parameter("generation_budget", value=0.3)])[0]
    assert ok.successful and node.manager.params.schedule.generation_budget == 0.3
    assert node.manager.scheduler.params.generation_budget == 0.3
    bad = node.set_parameters([Parameter("lookahead", value=0.001)])[0]
    assert not bad.successful and "lookahead" in bad.reason and "0.001" in bad.reason
    assert node.streamer.params.lookahead == 0.05
    tick = node.set_parameters([Parameter("tick", value=0.002)])[0]
    assert not tick.successful and "tick" in tick.reason
    neg = node.set_parameters([Parameter("max_position_jump", value=-1.0)])[0]
    assert not neg.successful


def test_stamp_conversion_round_trips_to_the_nanosecond():
    for t in (0.0, 0.25, 1.001, 12345.678901234):
        assert to_sec(to_stamp(t)) == pytest.approx(t, abs=1e-9)
    assert to_stamp(1.9999999999).sec == 2
