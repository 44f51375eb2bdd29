"""The manager node's leg odometry plumbing (in-process, callbacks called directly): each
/joint_states sample is paired with the /imu and sole forces of the same stamp, whatever the
order they come in, and the estimate goes out on /walking/measured_soles."""

import math

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.context import Context
from sensor_msgs.msg import Imu, JointState

import h7_description as hd
from trajectory_manager.node import TrajectoryManagerNode


@pytest.fixture
def node():
    ctx = Context()
    rclpy.init(context=ctx)
    n = TrajectoryManagerNode(context=ctx)
    n.sent = []
    n.pub_soles.publish = n.sent.append
    yield n
    n.destroy_node()
    rclpy.shutdown(context=ctx)


def _stamp(msg, t):
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
    return msg


def _imu(t, yaw):
    m = _stamp(Imu(), t)
    m.orientation.z, m.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return m


def _joints(t):
    m = _stamp(JointState(), t)
    m.name = list(hd.JOINT_NAMES)[::-1]          # any order
    m.position = [float(v) for v in np.array(hd.reset_pose_array(), float)[::-1]]
    return m


def _force(t, fz):
    m = _stamp(WrenchStamped(), t)
    m.wrench.force.z = fz
    return m


def _base_yaw(path):
    o = path.poses[2].pose.orientation
    return math.atan2(2 * (o.w * o.z + o.x * o.y), 1 - 2 * (o.y * o.y + o.z * o.z))


def test_the_imu_of_the_same_stamp_is_used_in_any_order(node):
    l_cb = r_cb = None
    l_cb = node._sole_wrench_callback(0)
    r_cb = node._sole_wrench_callback(1)
    # t = 1.00: everything in order; the estimate starts facing +x.
    node._on_imu(_imu(1.00, 0.0))
    l_cb(_force(1.00, 300.0))
    r_cb(_force(1.00, 250.0))
    node._on_joint_states(_joints(1.00))
    assert len(node.sent) == 1 and abs(_base_yaw(node.sent[0])) < 1e-9
    assert node.sent[0].poses[0].header.frame_id == "l_sole"
    # t = 1.02: the joints come before their IMU (yaw 0.1) and a later IMU (yaw 0.3): the
    # one of their own stamp is used.
    node._on_imu(_imu(1.01, 0.05))
    node._on_joint_states(_joints(1.02))
    assert len(node.sent) == 1            # waits for the IMU of 1.02
    l_cb(_force(1.02, 300.0))
    r_cb(_force(1.02, 250.0))
    node._on_imu(_imu(1.02, 0.1))
    node._on_imu(_imu(1.03, 0.3))
    assert len(node.sent) == 2
    assert _base_yaw(node.sent[1]) == pytest.approx(0.1, abs=1e-9)
    # t = 1.04: its IMU is never received; a later one comes: the nearest is used (1.035).
    node._on_joint_states(_joints(1.04))
    l_cb(_force(1.05, 300.0))
    r_cb(_force(1.05, 250.0))
    node._on_imu(_imu(1.035, 0.2))
    node._on_imu(_imu(1.05, 0.4))
    assert len(node.sent) == 3
    assert _base_yaw(node.sent[2]) == pytest.approx(0.2, abs=1e-9)
    # Samples closer than odometry.publish_period (10 ms) to the last are skipped.
    node._on_joint_states(_joints(1.045))
    node._on_imu(_imu(1.045, 0.2))
    assert len(node.sent) == 3


def test_no_estimate_without_an_imu_and_bad_joints_are_dropped(node):
    node._on_joint_states(_joints(1.0))
    assert not node.sent
    node._on_imu(_imu(1.0, 0.0))
    bad = _joints(1.1)
    bad.position = bad.position[:-1]
    node._on_joint_states(bad)
    node._on_imu(_imu(1.1, 0.0))
    assert not node.sent
