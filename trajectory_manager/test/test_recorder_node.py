"""The recorder as a real process: record what this test publishes, stop it, read it back.

The test publishes from its own private rclpy context (on a domain derived from the session's)
and runs ``python -m trajectory_manager.recorder_node`` as a subprocess on the same domain.
"""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

rclpy = pytest.importorskip("rclpy")

from builtin_interfaces.msg import Duration, Time  # noqa: E402
from geometry_msgs.msg import PointStamped, PoseStamped, Twist  # noqa: E402
from mcap_ros2.reader import read_ros2_messages  # noqa: E402
from nav_msgs.msg import Path as PathMsg  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from h7_description import JOINT_NAMES, LEFT_LEG  # noqa: E402
from trajectory_manager.bag_reader import is_complete, read_messages, summarize  # noqa: E402

N = 100  # messages per topic
T0 = 100.0  # sim time of the first message [s]
DT = 0.01  # sim time step [s]
QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
TOPICS = {
    "/cmd_vel": Twist,
    "/joint_states": JointState,
    "/joint_commands": JointTrajectory,
    "/zmp/measured": PointStamped,
    "/walking/footprints": PathMsg,
}


def _domain():
    """A domain of this test file's own, distinct from the session's."""
    return 1 + (int(os.environ.get("ROS_DOMAIN_ID", "0")) + 41) % 100


def _stamp(t):
    sec = int(t)
    return Time(sec=sec, nanosec=int(round((t - sec) * 1e9)))


def _messages(i):
    t = T0 + i * DT
    tw = Twist()
    tw.linear.x = 0.01 * i
    tw.angular.z = -0.001 * i
    js = JointState()
    js.header.stamp = _stamp(t)
    js.header.frame_id = "base_link"
    js.name = list(JOINT_NAMES)
    js.position = [0.001 * i + 0.01 * k for k in range(len(JOINT_NAMES))]
    js.velocity = [0.5] * len(JOINT_NAMES)
    jt = JointTrajectory()
    jt.header.stamp = _stamp(t)
    jt.joint_names = list(LEFT_LEG)
    for k in range(5):
        p = JointTrajectoryPoint()
        p.positions = [0.1 * i + k] * len(LEFT_LEG)
        p.time_from_start = Duration(sec=0, nanosec=k * 1_000_000)
        jt.points.append(p)
    pt = PointStamped()
    pt.header.stamp = _stamp(t)
    pt.header.frame_id = "odom"
    pt.point.x, pt.point.y = 0.002 * i, -0.05
    path = PathMsg()
    path.header.stamp = _stamp(t)
    path.header.frame_id = "odom"
    for k, side in enumerate(("l_sole", "r_sole", "l_sole")):
        ps = PoseStamped()
        ps.header.frame_id = side
        ps.pose.position.x = 0.2 * k + 0.001 * i
        ps.pose.orientation.w = 1.0
        path.poses.append(ps)
    return {"/cmd_vel": tw, "/joint_states": js, "/joint_commands": jt, "/zmp/measured": pt,
            "/walking/footprints": path}


@pytest.fixture
def ros():
    """A private rclpy context + node, spun in a thread, on this file's domain."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=_domain())
    node = rclpy.create_node("recorder_test_publisher", context=ctx)
    executor = rclpy.executors.SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.05)

    # rclpy's Executor.shutdown destroys its guard condition without waiting for a spin in
    # another thread to leave rcl_wait (a segfault in CI), so the thread is stopped and joined
    # before anything the wait set holds is destroyed.
    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    try:
        yield node
    finally:
        stop.set()
        thread.join(timeout=5)
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)


def _start_recorder(output, *extra):
    env = dict(os.environ, ROS_DOMAIN_ID=str(_domain()),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        [sys.executable, "-m", "trajectory_manager.recorder_node", "--ros-args",
         "-p", f"output:={output}", *extra],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _stop(proc, sig=signal.SIGINT, timeout=15):
    if proc.poll() is None:
        proc.send_signal(sig)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    return out


def _wait_matched(publishers, minimum, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if all(p.get_subscription_count() >= minimum.get(t, 1) for t, p in publishers.items()):
            return
        time.sleep(0.05)
    counts = {t: p.get_subscription_count() for t, p in publishers.items()}
    raise AssertionError(f"recorder never subscribed: {counts}")


def test_records_every_message_and_closes_on_sigint(ros, tmp_path):
    out = str(tmp_path / "run.mcap")
    pubs = {t: ros.create_publisher(cls, t, QOS) for t, cls in TOPICS.items()}
    clock_pub = ros.create_publisher(Clock, "/clock", QOS)
    proc = _start_recorder(out)  # default topics, default use_sim_time (true)
    try:
        # /clock: the recorder's time source and its recording subscription
        _wait_matched(dict(pubs, **{"/clock": clock_pub}), {"/clock": 2})
        clock_pub.publish(Clock(clock=_stamp(T0 - DT)))
        time.sleep(0.5)  # the recorder's clock is now at T0 - DT
        for i in range(N):
            clock_pub.publish(Clock(clock=_stamp(T0 + i * DT)))
            for topic, msg in _messages(i).items():
                pubs[topic].publish(msg)
            time.sleep(0.002)
        time.sleep(1.0)  # delivery
    finally:
        log = _stop(proc)
    assert proc.returncode == 0, log
    assert is_complete(out), log

    # mcap_ros2: counts exact, fields round-trip
    got = {}
    for m in read_ros2_messages(out):
        got.setdefault(m.channel.topic, []).append(m)
    assert {t: len(v) for t, v in got.items()} == {**{t: N for t in TOPICS}, "/clock": N + 1}
    for i in (0, 37, N - 1):
        sent = _messages(i)
        js = got["/joint_states"][i].ros_msg
        assert list(js.name) == list(JOINT_NAMES)
        assert js.position == pytest.approx(list(sent["/joint_states"].position))
        assert (js.header.stamp.sec, js.header.stamp.nanosec) == (
            sent["/joint_states"].header.stamp.sec, sent["/joint_states"].header.stamp.nanosec)
        jt = got["/joint_commands"][i].ros_msg
        assert list(jt.joint_names) == list(LEFT_LEG)
        assert [p.positions[0] for p in jt.points] == pytest.approx(
            [0.1 * i + k for k in range(5)])
        assert jt.points[3].time_from_start.nanosec == 3_000_000
        assert got["/cmd_vel"][i].ros_msg.linear.x == pytest.approx(0.01 * i)
        assert got["/zmp/measured"][i].ros_msg.point.x == pytest.approx(0.002 * i)
        fp = got["/walking/footprints"][i].ros_msg
        assert [p.header.frame_id for p in fp.poses] == ["l_sole", "r_sole", "l_sole"]
        assert fp.poses[2].pose.position.x == pytest.approx(0.4 + 0.001 * i)
    # log time = header.stamp where the message has one, else the receive time; publish
    # time = receive time on the sim clock (within the published clock range)
    for t in TOPICS:
        times = [m.log_time_ns * 1e-9 for m in got[t]]
        assert min(times) >= T0 - DT - 1e-9 and max(times) <= T0 + N * DT
        received = [m.publish_time_ns * 1e-9 for m in got[t]]
        assert min(received) >= T0 - DT - 1e-9 and max(received) <= T0 + N * DT
        if hasattr(got[t][0].ros_msg, "header"):
            assert [m.log_time_ns for m in got[t]] == [
                m.ros_msg.header.stamp.sec * 10**9 + m.ros_msg.header.stamp.nanosec
                for m in got[t]]

    # rosbags, with the schemas from the bag
    with AnyReader([Path(out)]) as reader:
        # (the scene's channels are there from the start; without /odom they stay empty)
        counts = {c.topic: c.msgcount for c in reader.connections if c.msgcount}
        assert counts == {**{t: N for t in TOPICS}, "/clock": N + 1}
        conns = [c for c in reader.connections if c.topic == "/joint_commands"]
        last = None
        for conn, _, raw in reader.messages(connections=conns):
            last = reader.deserialize(raw, conn.msgtype)
        assert last.points[4].positions[0] == pytest.approx(0.1 * (N - 1) + 4)
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types["/walking/footprints"] == "nav_msgs/msg/Path"


def test_sigkill_loses_at_most_the_last_second(ros, tmp_path):
    out = str(tmp_path / "killed.mcap")
    pub = ros.create_publisher(Twist, "/cmd_vel", QOS)
    js_pub = ros.create_publisher(JointState, "/joint_states", QOS)
    proc = _start_recorder(out, "-p", "use_sim_time:=false", "-p", "flush_period:=0.5")
    sent = []  # wall time of each /cmd_vel publish
    try:
        _wait_matched({"/cmd_vel": pub, "/joint_states": js_pub}, {})
        start = time.monotonic()
        i = 0
        while time.monotonic() - start < 3.0:
            m = Twist()
            m.linear.x = float(i)
            pub.publish(m)
            js_pub.publish(_messages(i % N)["/joint_states"])
            sent.append(time.monotonic())
            i += 1
            time.sleep(0.005)
        kill_time = time.monotonic()
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        _stop(proc)
    assert not is_complete(out)
    msgs = list(read_messages(out, "/cmd_vel"))
    must_have = sum(1 for t in sent if t <= kill_time - 1.0)
    assert len(msgs) >= must_have > 100
    # what was read is exactly the first len(msgs) messages, in order
    assert [m.message.linear.x for m in msgs] == [float(k) for k in range(len(msgs))]
    s = summarize(out)
    assert not s.complete
    assert s.topic("/cmd_vel").count == len(msgs)
    assert s.topic("/joint_states").count >= must_have - 1
