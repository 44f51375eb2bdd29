"""footprint_planner_node as a real process: plan requests, dead-man, bad inputs."""

import math
import time

import pytest
from fp_helpers import to_frame
from fp_ros_harness import Harness, private_domain, start_process, stop_process
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Path
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from std_msgs.msg import Float64

W0 = 0.176
DOMAIN = private_domain()
#: Wall time [s] given to the node to take in the inputs published before a plan request:
#: /cmd_vel and the request travel on different topics, so without it a loaded machine can
#: deliver the request first and the node (rightly) plans for the previous command.
SETTLE_S = 0.3


def connect(h, clock=True):
    """Our endpoints to the node's, waited for on both sides of every topic."""
    h.replies = []
    h.node.create_subscription(Path, "/walking/footprints", h.replies.append, 10)
    h.cmd = h.node.create_publisher(Twist, "/cmd_vel", 10)
    h.cycle = h.node.create_publisher(Float64, "/walking/step_cycle", 10)
    h.req = h.node.create_publisher(Path, "/walking/plan_request", 10)
    assert h.spin_until(lambda: h.req.get_subscription_count() > 0
                        and h.cmd.get_subscription_count() > 0
                        and h.cycle.get_subscription_count() > 0
                        and h.clock_pub.get_subscription_count() > 0
                        and h.node.count_publishers("/walking/footprints") > 0,
                        clock=clock), "node not discovered"


@pytest.fixture(scope="module")
def system():
    proc = start_process("footprint_planner.node", DOMAIN)
    h = Harness(DOMAIN)
    try:
        connect(h)
        h.advance(0.3)
        h.proc = proc
        yield h
    finally:
        h.close()
        code, out = stop_process(proc)
        print(out)
    assert code == 0, out   # clean exit on SIGINT


def twist(vx=0.0, vy=0.0, wz=0.0):
    msg = Twist()
    msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
    return msg


def foot(frame, x, y, yaw=0.0, stamp=0.0):
    ps = PoseStamped()
    ps.header.frame_id = frame
    ps.header.stamp.sec = int(stamp)
    ps.header.stamp.nanosec = int(round((stamp - int(stamp)) * 1e9))
    ps.pose.position.x, ps.pose.position.y = x, y
    ps.pose.orientation.z, ps.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return ps


def request(h, kind, swing="l", previous=None):
    """Send a plan request at t2 = now + 0.25 s with the feet side by side; return the reply."""
    t2 = round(h.sim_time + 0.25, 3)
    msg = Path()
    msg.header.frame_id = kind
    msg.header.stamp.sec = int(t2)
    msg.header.stamp.nanosec = int(round((t2 - int(t2)) * 1e9))
    feet = {"l": foot("l_sole", 0.0, W0 / 2), "r": foot("r_sole", 0.0, -W0 / 2)}
    msg.poses = [feet[swing], feet["r" if swing == "l" else "l"]]
    if previous is not None:
        msg.poses.append(previous)
    h.spin_until(lambda: False, timeout=SETTLE_S)     # sim time stands still meanwhile
    h.replies.clear()
    h.req.publish(msg)
    stamp = (msg.header.stamp.sec, msg.header.stamp.nanosec)
    assert h.spin_until(lambda: any((r.header.stamp.sec, r.header.stamp.nanosec) == stamp
                                    for r in h.replies)), "no footprints came back"
    reply = [r for r in h.replies if (r.header.stamp.sec, r.header.stamp.nanosec) == stamp][0]
    return t2, reply


def poses(reply):
    out = []
    for ps in reply.poses:
        q = ps.pose.orientation
        yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y ** 2 + q.z ** 2))
        out.append((ps.header.frame_id, ps.pose.position.x, ps.pose.position.y, yaw,
                    ps.header.stamp.sec + ps.header.stamp.nanosec * 1e-9))
    return out


def assert_stop_plan(t2, reply, swing):
    """A stop: the stopping step, or a closing step and the stopping step after it, feet
    alternating from ``swing``, parallel, at the neutral width at the end."""
    assert reply.header.frame_id == "odom"
    fps = poses(reply)
    other = "r" if swing == "l" else "l"
    assert 1 <= len(fps) <= 2
    assert [f[0] for f in fps] == [f"{swing}_sole", f"{other}_sole"][:len(fps)]
    assert t2 < fps[0][4] and all(a[4] < b[4] for a, b in zip(fps, fps[1:]))
    before = fps[-2][1:4] if len(fps) == 2 else (0.0, W0 / 2 * (1 if other == "l" else -1), 0.0)
    _, ry, ryaw = to_frame(before, fps[-1][1:4])
    assert (abs(ry), ryaw) == pytest.approx((W0, 0.0), abs=1e-6)
    return fps


def assert_walking_plan(t2, reply, swing):
    assert reply.header.frame_id == "odom"
    fps = poses(reply)
    assert len(fps) == 3
    assert [f[0] for f in fps] == [f"{swing}_sole", f"{'r' if swing == 'l' else 'l'}_sole",
                                   f"{swing}_sole"]
    assert all(math.isfinite(v) for f in fps for v in f[1:])
    times = [f[4] for f in fps]
    assert t2 < times[0] < times[1] < times[2]
    # the stopping step brings the feet side by side at the neutral width
    rx, ry, ryaw = to_frame(fps[1][1:4], fps[2][1:4])
    assert (rx, abs(ry), ryaw) == pytest.approx((0.0, W0, 0.0), abs=1e-6)
    return fps


def test_fp_node_takes_a_command_sent_before_the_first_clock():
    """A /cmd_vel that arrives before any /clock (a loaded machine, a late clock) is followed:
    it counts from when sim time starts, not as a command 100 s old."""
    proc = start_process("footprint_planner.node", DOMAIN)
    h = Harness(DOMAIN)
    try:
        connect(h, clock=False)
        h.cycle.publish(Float64(data=1.0))
        h.cmd.publish(twist(0.2))
        h.spin_until(lambda: False, timeout=SETTLE_S, clock=False)
        h.advance(0.3)
        t2, reply = request(h, "walking", swing="r")
        assert_walking_plan(t2, reply, "r")           # a walk, not the dead-man's stopping step
    finally:
        h.close()
        code, out = stop_process(proc)
    assert code == 0, out
    assert "/cmd_vel received: following it" in out


def test_fp_node_plans_three_steps_right_side_first(system):
    h = system
    h.cycle.publish(Float64(data=1.0))
    h.cmd.publish(twist(0.2))
    h.advance(0.1)
    t2, reply = request(h, "walking", swing="r")
    fps = assert_walking_plan(t2, reply, "r")
    assert fps[0][4] == pytest.approx(t2 + 0.9, abs=1e-6)          # (1 - 0.2 / 2) * 1.0 s
    assert fps[2][4] == pytest.approx(t2 + 2.0 + 0.9 * 1.2, abs=1e-6)
    assert fps[0][1] == pytest.approx(0.1, abs=1e-6)                # accel-limited 0.1 m/s


def test_fp_node_previous_landing_limits_the_first_step(system):
    h = system
    h.cmd.publish(twist(0.25))
    h.advance(0.05)
    p = foot("l_sole", 0.0, W0 / 2, stamp=h.sim_time + 1.0)
    t2, reply = request(h, "walking", swing="l", previous=p)
    fps = assert_walking_plan(t2, reply, "l")
    assert math.hypot(fps[0][1] - 0.0, fps[0][2] - W0 / 2) == pytest.approx(0.04, abs=1e-6)


def test_fp_node_standing_zero_is_empty_and_dead_man_stops(system):
    h = system
    h.cmd.publish(twist(0.0))
    h.advance(0.05)
    _, reply = request(h, "standing")
    assert reply.poses == []
    h.cmd.publish(twist(0.2))
    h.advance(0.05)
    t2, reply = request(h, "standing")
    assert len(reply.poses) == 3
    h.advance(1.2)                               # > cmd_timeout of sim time without /cmd_vel
    t2, reply = request(h, "walking", swing="l")
    # dead-man: zero command -> a stop; the commanded path went on while these feet stayed
    # at x = 0, so a closing step towards its rest comes before the stopping step
    fps = assert_stop_plan(t2, reply, "l")
    assert len(fps) == 2 and fps[0][1] > 0.05


def test_fp_node_survives_bad_inputs(system):
    h = system
    h.cmd.publish(twist(math.nan, 0.1, 0.0))
    h.advance(0.05)
    t2, reply = request(h, "walking", swing="l")
    assert_stop_plan(t2, reply, "l")              # NaN -> zero command -> a stop
    h.cycle.publish(Float64(data=50.0))
    h.cmd.publish(twist(0.2))
    h.advance(0.05)
    t2, reply = request(h, "walking", swing="l")
    fps = assert_walking_plan(t2, reply, "l")
    # 50 s clamped to 2.0 s, from the second step (the first keeps the walk's 1.0 s)
    assert fps[1][4] - t2 == pytest.approx(1.0 + 0.9 * 2.0, abs=1e-6)
    # a 10 kHz flood of /cmd_vel for 1 s (10 000 messages, absurd and non-finite mixed in)
    values = [twist(1e6, 0.0, 0.0), twist(math.inf, -1e9, math.nan), twist(0.2, 3.0, -4.0)]
    start = time.monotonic()
    for i in range(1, 10001):
        h.cmd.publish(values[i % 3])
        if i % 100 == 0:                      # pace: 100 messages per 10 ms
            h.sim_time += 0.01
            h.publish_clock()
            h.executor.spin_once(timeout_sec=max(0.0, start + i / 10000 - time.monotonic()))
    assert i % 3 == 1
    h.cmd.publish(values[2])
    h.cycle.publish(Float64(data=math.nan))
    h.advance(0.1)
    assert h.proc.poll() is None, "node died"
    t2, reply = request(h, "walking", swing="r")
    fps = assert_walking_plan(t2, reply, "r")   # last flood command: clamped (0.2, 0.1, -0.3)
    assert fps[0][4] - t2 == pytest.approx(0.9 * 2.0, abs=1e-6)    # NaN cycle: keeps 2.0 s
    assert fps[0][3] < 0.0                                        # right foot turns right
    # a malformed request (one foot) is ignored, the node keeps answering
    bad = Path()
    bad.header.frame_id = "walking"
    bad.poses = [foot("l_sole", 0, 0)]
    h.req.publish(bad)
    h.advance(0.05)
    assert h.proc.poll() is None
    h.cycle.publish(Float64(data=1.0))
    h.advance(0.05)
    t2, reply = request(h, "walking", swing="l")
    assert len(reply.poses) == 3


def test_fp_node_rejects_bad_parameters(system):
    h = system
    client = h.node.create_client(SetParameters, "/footprint_planner_node/set_parameters")
    assert client.wait_for_service(timeout_sec=10.0)
    req = SetParameters.Request(parameters=[Parameter(
        name="step_limits.reach_radius",
        value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=-1.0))])
    future = client.call_async(req)
    assert h.spin_until(future.done)
    result = future.result().results[0]
    assert not result.successful and "reach_radius" in result.reason
    req.parameters[0].value.double_value = 0.2
    future = client.call_async(req)
    assert h.spin_until(future.done)
    assert future.result().results[0].successful
