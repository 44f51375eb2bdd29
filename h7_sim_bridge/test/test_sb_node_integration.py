"""The bridge node as a process over DDS, lockstep: it follows a chunk, waits at its end,
and survives bad chunks (logged)."""

import os
import subprocess
import sys
import time

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")
from builtin_interfaces.msg import Duration  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

import h7_description as hd  # noqa: E402

JOINT = "l_shoulder_pitch"
DT = 1e-3


def _domain():
    # A domain of our own, distinct from the session's (the root conftest picks 1..100).
    return 1 + (int(os.environ.get("ROS_DOMAIN_ID", "1")) + 50) % 100


def _chunk(t0, names, q, dq):
    msg = JointTrajectory()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(round(t0 * 1e9)), 10**9)
    msg.joint_names = names
    for k in range(len(q)):
        pt = JointTrajectoryPoint()
        pt.positions = [float(v) for v in q[k]]
        pt.velocities = [float(v) for v in dq[k]]
        pt.time_from_start = Duration(sec=0, nanosec=int(k * DT * 1e9))
        msg.points.append(pt)
    return msg


@pytest.fixture
def bridge(tmp_path, request):
    dom = _domain()
    env = dict(os.environ, ROS_DOMAIN_ID=str(dom), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    log = open(tmp_path / "node.log", "w+")
    extra = list(getattr(request, "param", ()))
    proc = subprocess.Popen(
        [sys.executable, "-m", "h7_sim_bridge.node", "--ros-args", "-p", "mode:=lockstep",
         "-p", "state_rate:=200.0", "-p", "diagnostics_rate:=2.0", *extra],
        env=env, stdout=log, stderr=subprocess.STDOUT)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=dom)
    node = rclpy.create_node("sb_probe", context=ctx)
    try:
        yield proc, node, ctx, tmp_path / "node.log"
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        log.close()


def _watch(bridge):
    """Record the bridge's /clock [s] and JOINT's /joint_states (stamp [s], position [rad]);
    returns (clock, states, spin_for(seconds, until=None)), which spins the probe node and
    fails with the bridge's log if the bridge process died."""
    from rclpy.executors import SingleThreadedExecutor

    proc, node, ctx, log_path = bridge
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    clock, states = [], []
    node.create_subscription(Clock, "/clock",
                             lambda m: clock.append(m.clock.sec + 1e-9 * m.clock.nanosec), 100)
    j = hd.JOINT_NAMES.index(JOINT)
    node.create_subscription(
        JointState, "/joint_states",
        lambda m: states.append((m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec,
                                 m.position[j])), 100)

    def spin_for(seconds, until=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end and not (until and until()):
            ex.spin_once(timeout_sec=0.01)
            assert proc.poll() is None, log_path.read_text()

    return clock, states, spin_for


def test_lockstep_follows_chunk_and_rejects_bad_ones(bridge):
    proc, node, ctx, log_path = bridge
    clock, states, spin_for = _watch(bridge)
    status = {}
    node.create_subscription(
        DiagnosticArray, "/diagnostics",
        lambda m: status.update({v.key: v.value for s in m.status if s.name.endswith("status")
                                 for v in s.values}), 10)
    pub = node.create_publisher(JointTrajectory, "/joint_commands", 10)

    # Before any reference the sim free-runs holding the reset pose.
    spin_for(30.0, until=lambda: len(clock) > 50 and pub.get_subscription_count() > 0)
    assert clock, "no /clock from the bridge: " + log_path.read_text()

    # Chunk: 0.6 s raising the arm by 0.3 rad (smooth), 100 ms ahead of sim time, with an
    # unknown joint name in it (ignored) and the names not in JOINT_NAMES order.
    t0 = round(clock[-1] + 0.1, 3)
    n = 600
    w = np.pi / (n * DT)
    t = DT * np.arange(n)
    q = 0.15 * (1 - np.cos(w * t))
    dq = 0.15 * w * np.sin(w * t)
    names = ["bogus_joint", JOINT]
    pub.publish(_chunk(t0, names, np.c_[np.zeros(n), q], np.c_[np.zeros(n), dq]))
    # A NaN chunk (rejected whole: must not cut the good one) and a ragged one.
    bad = _chunk(t0 + 0.3, [JOINT], np.full((10, 1), np.nan), np.zeros((10, 1)))
    pub.publish(bad)
    ragged = _chunk(t0 + 0.3, [JOINT, "l_elbow_pitch"], np.zeros((3, 2)), np.zeros((3, 2)))
    ragged.points[1].positions = [0.0]
    pub.publish(ragged)
    t_end = t0 + (n - 1) * DT
    spin_for(30.0, until=lambda: clock and clock[-1] >= t_end - 1e-9)
    spin_for(1.0)
    # Lockstep: time stops exactly where the references end.
    assert clock[-1] == pytest.approx(t_end, abs=1.5 * DT)
    last = clock[-1]
    spin_for(1.0)
    assert clock[-1] == last
    assert status.get("chunks_rejected") == "2" and status.get("chunks_accepted") == "1"
    # /joint_states follows the reference.
    st = np.array([s for s in states if t0 + 0.05 <= s[0] <= t_end])
    assert len(st) > 50
    ref = np.interp(st[:, 0], t0 + t, q)
    assert np.abs(st[:, 1] - ref).max() < 0.01
    assert st[-1, 1] == pytest.approx(0.3, abs=0.01)
    # Still alive, bad inputs logged.
    assert proc.poll() is None
    text = log_path.read_text()
    assert "chunk rejected" in text and "not finite" in text
    # (the ragged chunk's error is the same log line within the 1 s throttle)
    assert "unknown joints ignored: ['bogus_joint']" in text


CONTROLLER_TOPIC = "/h7_controller/joint_trajectory"


@pytest.mark.parametrize("bridge", [("-p", f"command_topic:={CONTROLLER_TOPIC}")],
                         indirect=True)
def test_a_controller_topic_and_a_zero_stamp_start_now_as_in_ros2_control(bridge):
    """command_topic: the bridge takes a joint_trajectory_controller's topic instead of
    /joint_commands; a zero header.stamp starts the trajectory at once, and coarse points
    (50 ms) with velocities are followed along their spline."""
    proc, node, ctx, log_path = bridge
    clock, states, spin_for = _watch(bridge)
    pub = node.create_publisher(JointTrajectory, CONTROLLER_TOPIC, 10)
    old = node.create_publisher(JointTrajectory, "/joint_commands", 10)

    spin_for(30.0, until=lambda: len(clock) > 50 and pub.get_subscription_count() > 0)
    assert pub.get_subscription_count() == 1 and old.get_subscription_count() == 0
    # 0.6 s raising the arm by 0.3 rad, a point every 50 ms with its velocity, stamp 0.
    spacing, n = 0.05, 13
    w = np.pi / ((n - 1) * spacing)
    t = spacing * np.arange(n)
    q = 0.15 * (1 - np.cos(w * t))
    dq = 0.15 * w * np.sin(w * t)
    msg = _chunk(0.0, [JOINT], q[:, None], dq[:, None])
    for k, pt in enumerate(msg.points):
        pt.time_from_start = Duration(sec=0, nanosec=int(round(t[k] * 1e9)))
    sent_at = clock[-1]
    pub.publish(msg)
    spin_for(30.0, until=lambda: clock and clock[-1] >= sent_at + t[-1] + 0.3)
    # It started at the sim time it arrived (within the few ticks DDS took), not at 0.
    moving = [s for s in states if s[1] > 0.01]
    assert moving, log_path.read_text()[-2000:]
    # The curve passes 0.01 rad this long after its start (the servo lags a little more).
    start = moving[0][0] - np.arccos(1 - 0.01 / 0.15) / w
    assert sent_at < start < sent_at + 0.25, (sent_at, start)
    # Followed along the spline: against the smooth curve from the start it took.
    st = np.array([s for s in states if start + 0.05 <= s[0] <= start + t[-1] - 0.05])
    ref = 0.15 * (1 - np.cos(w * (st[:, 0] - start)))
    assert len(st) > 50 and np.abs(st[:, 1] - ref).max() < 0.03
    assert states[-1][1] == pytest.approx(0.3, abs=0.01)


@pytest.mark.parametrize("param", ["sole_feedback.gain:=-1.0", "mode:=sideways",
                                   "contact.lateral_friction:=0.0"])
def test_bad_start_parameter_is_one_clear_line_and_exit_code_1(param):
    env = dict(os.environ, ROS_DOMAIN_ID=str(_domain()),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    out = subprocess.run([sys.executable, "-m", "h7_sim_bridge.node", "--ros-args", "-p", param],
                         env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 1, out.stderr[-2000:]
    assert "Traceback" not in out.stderr, out.stderr[-2000:]
    name = param.split(":=")[0].split(".")[-1]
    assert any(line.startswith("[h7_sim_bridge] cannot start: ") and name.split("_")[-1] in line
               for line in out.stderr.splitlines()), out.stderr[-2000:]


@pytest.mark.parametrize("bridge", [("-p", "start_paused:=true")], indirect=True)
def test_a_paused_bridge_holds_tick_0_until_unpaused(bridge):
    from std_srvs.srv import Trigger

    proc, node, ctx, log_path = bridge
    clock, states, spin_for = _watch(bridge)
    client = node.create_client(Trigger, "/sim/unpause")
    spin_for(30.0, until=lambda: client.service_is_ready()
             and node.count_publishers("/joint_states") > 0)
    spin_for(1.5)
    # Paused: time stands at 0 and no state is published (a bag gets no copies of tick 0).
    assert set(clock) <= {0.0} and states == []
    future = client.call_async(Trigger.Request())
    spin_for(10.0, until=future.done)
    assert future.result().success and future.result().message == "started"
    spin_for(30.0, until=lambda: clock and clock[-1] > 0.5)
    assert clock and clock[-1] > 0.5, "the simulation did not start: " + log_path.read_text()
    assert states and states[0][0] < 0.1
    again = client.call_async(Trigger.Request())
    spin_for(10.0, until=again.done)
    assert again.result().message == "already running"
    assert "paused until /sim/unpause" in log_path.read_text()


def test_the_balancer_is_switched_on_and_off_through_the_parameter_service(bridge):
    """As `ros2 param set /h7_sim_bridge balancer.enabled true` does it: over the node's
    set_parameters service. Off (the default) nothing is corrected or published; on, the
    corrections are published at balancer_rate; back off, they ramp out to exact zeros."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    proc, node, ctx, log_path = bridge
    clock, states, spin_for = _watch(bridge)
    corrections = []
    node.create_subscription(JointState, "/balancer/correction",
                             lambda m: corrections.append(np.array(m.position)), 100)
    spin_for(30.0, until=lambda: len(clock) > 50)
    assert clock, "no /clock from the bridge: " + log_path.read_text()
    assert corrections == []
    client = AsyncParameterClient(node, "h7_sim_bridge")
    assert client.wait_for_services(timeout_sec=20.0)

    def set_enabled(value):
        future = client.set_parameters([Parameter("balancer.enabled", value=value)])
        spin_for(20.0, until=future.done)
        assert future.done() and future.result().results[0].successful

    set_enabled(True)
    spin_for(30.0, until=lambda: len(corrections) > 30)
    assert len(corrections) > 30
    refused = client.set_parameters([Parameter("balancer.dcm_gain", value=3.0)])
    spin_for(20.0, until=refused.done)
    assert not refused.result().results[0].successful
    set_enabled(False)
    t_off = clock[-1]
    n = len(corrections)
    # After switch_time (0.5 s) of sim time, the balancer adds nothing.
    spin_for(60.0, until=lambda: clock[-1] > t_off + 1.0 and len(corrections) > n + 60)
    np.testing.assert_array_equal(corrections[-1], 0.0)
    text = log_path.read_text()
    assert "balancer on (over 0.5 s)" in text and "balancer off (over 0.5 s)" in text
    assert proc.poll() is None
