"""The Foxglove server in-process, over real DDS, with a Foxglove WebSocket client: as its own
node (foxglove_node) and in the recorder's process (live_recorder_node, which also writes the
bag)."""

import os
import threading
import time

import pytest

rclpy = pytest.importorskip("rclpy")

from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

import h7_description as hd  # noqa: E402
from h7_viewer.foxglove_node import FoxgloveServerNode  # noqa: E402
from h7_viewer.live_recorder_node import LiveRecorderNode  # noqa: E402
from h7_viewer.ws_client import FoxgloveClient  # noqa: E402

PERIOD = 0.005  # [s] sample period of the published states (200 Hz)


@pytest.fixture(params=["foxglove_node", "live_recorder_node"])
def server(request, tmp_path):
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=1 + (int(os.environ.get("ROS_DOMAIN_ID", "0")) + 47)
               % 100)
    if request.param == "foxglove_node":
        node = FoxgloveServerNode(context=ctx, cli_args=[
            "--ros-args", "-p", "port:=0", "-p", "use_sim_time:=false"])
    else:
        node = LiveRecorderNode(context=ctx, cli_args=[
            "--ros-args", "-p", "live.port:=0", "-p", "use_sim_time:=false",
            "-p", f"output:={tmp_path / 'live.mcap'}"])
    pub_js = node.create_publisher(JointState, "/joint_states", 10)
    pub_od = node.create_publisher(Odometry, "/odom", 10)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    stop = threading.Event()

    def spin_until_stopped():
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.05)

    # rclpy's Executor.shutdown destroys its guard condition without waiting for a spin in
    # another thread to leave rcl_wait (a segfault in CI), so the spinning thread is joined
    # before anything the wait set holds is destroyed.
    spin = threading.Thread(target=spin_until_stopped, daemon=True)
    spin.start()

    def publish():
        k = 0
        while not stop.is_set():
            ns = 1_000_000_000 + k * int(PERIOD * 1e9)
            js = JointState()
            js.header.stamp.sec, js.header.stamp.nanosec = divmod(ns, 1_000_000_000)
            js.name = list(hd.JOINT_NAMES)
            js.position = [0.01 * (k % 50)] * 36
            od = Odometry()
            od.header.stamp = js.header.stamp
            od.pose.pose.position.x = 0.001 * k
            od.pose.pose.orientation.w = 1.0
            pub_js.publish(js)
            pub_od.publish(od)
            k += 1
            time.sleep(PERIOD)

    pub = threading.Thread(target=publish, daemon=True)
    pub.start()
    yield node
    stop.set()
    pub.join()
    spin.join(timeout=5)
    node.close()
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=ctx)


def test_serves_joint_states_tf_and_the_latched_description(server):
    client = FoxgloveClient(f"ws://127.0.0.1:{server.live.port}")
    try:
        topics = ["/joint_states", "/tf", "/tf_static", "/robot_description"]
        client.wait_for_channels(topics, timeout=60.0)
        assert client.channels["/tf"]["schemaName"] == "tf2_msgs/msg/TFMessage"
        client.receive(1.0)  # as the app: subscribe a moment after the advertisement
        client.subscribe(topics)
        got = client.receive(3.0)
    finally:
        client.close()
    by = {}
    for topic, t, m in got:
        by.setdefault(topic, []).append((t, m))
    assert len(by["/joint_states"]) > 5 and len(by["/tf"]) > 5
    # both at most 50 Hz of message time (max_rate, tf_period) out of 200 Hz published
    for topic in ("/joint_states", "/tf"):
        times = [t for t, _ in by[topic]]
        assert min(b - a for a, b in zip(times, times[1:])) >= 20_000_000 - 500_000, topic
    t, js = by["/joint_states"][-1]
    assert t == js.header.stamp.sec * 1_000_000_000 + js.header.stamp.nanosec
    assert list(js.name) == list(hd.JOINT_NAMES)
    t, tf = by["/tf"][-1]
    root = tf.transforms[0]
    assert (root.header.frame_id, root.child_frame_id) == ("odom", "base_link")
    # the latched ones were sent before this client subscribed, and came again
    with open(hd.urdf_path(), encoding="utf-8") as f:
        assert by["/robot_description"][0][1].data == f.read()
    assert {x.child_frame_id for x in by["/tf_static"][0][1].transforms} >= {"l_sole", "r_sole"}
    if isinstance(server, LiveRecorderNode):
        # The same process wrote the bag: every /joint_states sample (200 Hz, not the 50 Hz
        # served) and the scene.
        from mcap.reader import make_reader

        time.sleep(0.5)
        server.close()
        with open(server.path, "rb") as f:
            counts = {}
            for _, channel, _ in make_reader(f).iter_messages():
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
        assert counts["/joint_states"] > 4 * len(by["/joint_states"]), counts
        assert counts["/tf"] > 5 and counts["/robot_description"] == 1, counts
