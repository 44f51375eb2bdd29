"""The bridge node in-process: parameters, payload and command callbacks, lockstep gating."""

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")
from geometry_msgs.msg import InertiaStamped  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from h7_sim_bridge.node import SimBridgeNode  # noqa: E402


@pytest.fixture
def node():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    n = SimBridgeNode(context=ctx, parameter_overrides=[Parameter("mode", value="lockstep")])
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(n)
    try:
        yield n, ex
    finally:
        n.destroy_node()
        rclpy.shutdown(context=ctx)


def _payload(m, link="r_hand_link", z=-0.18):
    msg = InertiaStamped()
    msg.header.frame_id = link
    msg.inertia.m = m
    msg.inertia.com.z = z
    return msg


def test_parameters_validated(node):
    n, _ = node
    res = n.set_parameters([Parameter("timestep", value=0.002)])
    assert not res[0].successful and "fixed at start" in res[0].reason
    res = n.set_parameters([Parameter("state_rate", value=-5.0)])
    assert not res[0].successful and "-5" in res[0].reason
    res = n.set_parameters([Parameter("servo.position_gain", value=3.0)])
    assert not res[0].successful
    res = n.set_parameters([Parameter("state_rate", value=100.0),
                            Parameter("fall.max_tilt", value=0.5)])
    assert res[0].successful and n.loop.rates.state_every == 10
    assert n._backend.config.fall.max_tilt == 0.5


def test_payload_callback(node):
    n, _ = node
    n._on_payload(_payload(2.0))
    assert n._backend.payload == (2.0, "r_hand_link", (0.0, 0.0, -0.18))
    n._on_payload(_payload(float("nan")))
    n._on_payload(_payload(1.0, link="no_link"))
    assert n.stats["payload_rejected"] == 2
    assert n._backend.payload[0] == 2.0  # bad requests leave the payload as it was
    n._on_payload(_payload(0.0))
    assert n._backend.payload is None


def test_lockstep_gating_by_references(node):
    n, ex = node
    # No references yet: free-running (paced).
    assert n.loop.can_step() and n.loop.paced()
    n.spin_loop(ex, until=lambda: n._backend.ticks >= 20)
    msg = JointTrajectory()
    msg.header.stamp.nanosec = 21_000_000  # tick 21
    msg.joint_names = ["l_elbow_pitch"]
    for k in range(10):
        pt = JointTrajectoryPoint(positions=[-0.01 * k])
        pt.time_from_start.nanosec = k * 1_000_000
        msg.points.append(pt)
    n._on_commands(msg)
    assert n.stats["chunks_accepted"] == 1 and not n.loop.paced()
    n.spin_loop(ex, until=lambda: not n.loop.can_step())
    assert n._backend.ticks == 30
    assert not n.loop.can_step()
    ref = n._backend.joint_references[0]
    assert ref[n._backend.joint_names.index("l_elbow_pitch")] == pytest.approx(-0.09)
    # Empty chunk: rejected, counted.
    n._on_commands(JointTrajectory(joint_names=["l_elbow_pitch"]))
    assert n.stats["chunks_rejected"] == 1
    assert np.isfinite(n.real_time_factor())


def test_the_balancer_is_switched_at_run_time_and_its_gains_stay_fixed(node):
    n, _ = node
    assert n._backend.balancer is None                      # started off (the default)
    res = n.set_parameters([Parameter("balancer.enabled", value=True)])
    assert res[0].successful
    assert n._backend.balancer.on and n._backend.config.balancer.enabled
    res = n.set_parameters([Parameter("balancer.dcm_gain", value=3.0)])
    assert not res[0].successful and "fixed at start" in res[0].reason
    res = n.set_parameters([Parameter("balancer.enabled", value="yes")])
    assert not res[0].successful and n._backend.balancer.on
    res = n.set_parameters([Parameter("balancer.enabled", value=False)])
    assert res[0].successful and not n._backend.balancer.on
