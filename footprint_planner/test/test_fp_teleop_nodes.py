"""teleop_keyboard and joy_teleop as real processes: keys / Joy in, commands out, dead-man.

Both teleops run on system time (a human drives them), so no /clock here."""

import os
import pty

import pytest
from fp_ros_harness import Harness, private_domain, start_process, stop_process
from geometry_msgs.msg import Twist, Vector3
from sensor_msgs.msg import Joy
from std_msgs.msg import Float64, String

DOMAIN = private_domain()


def twist_tuple(msg):
    return (msg.linear.x, msg.linear.y, msg.angular.z)


@pytest.fixture
def harness():
    h = Harness(DOMAIN, "fp_teleop_test")
    try:
        yield h
    finally:
        h.close()


def started(h, module, *ros_args, **kwargs):
    proc = start_process(module, DOMAIN, *ros_args, **kwargs)
    h.twists = []
    h.node.create_subscription(Twist, "/cmd_vel", lambda m: h.twists.append(twist_tuple(m)), 10)
    return proc


def wait_twist(h, predicate, after=0):
    """Spin until a /cmd_vel received after index ``after`` satisfies predicate."""
    ok = h.spin_until(lambda: any(predicate(t) for t in h.twists[after:]))
    return ok


def test_fp_keyboard_node_keys_topic_and_dead_man(harness):
    h = harness
    proc = started(h, "footprint_planner.teleop_keyboard_node", "-p", "key_timeout:=0.6")
    try:
        keys = h.node.create_publisher(String, "/teleop/keys", 10)
        assert h.spin_until(lambda: keys.get_subscription_count() > 0 and h.twists)
        assert h.twists[-1] == (0.0, 0.0, 0.0)                   # no key yet: zero
        n = len(h.twists)
        keys.publish(String(data="i"))
        assert wait_twist(h, lambda t: t == pytest.approx((0.1, 0.0, 0.0)), n)
        n = len(h.twists)
        keys.publish(String(data="qJ"))                           # faster, then side step
        assert wait_twist(h, lambda t: t == pytest.approx((0.0, 0.11, 0.0)), n)
        n = len(h.twists)
        keys.publish(String(data="k"))
        assert wait_twist(h, lambda t: t == (0.0, 0.0, 0.0), n)
        n = len(h.twists)
        keys.publish(String(data="l"))                            # turn right ...
        assert wait_twist(h, lambda t: t == pytest.approx((0.0, 0.0, -0.22)), n)
        n = len(h.twists)
        # ... and no more keys: the dead-man brings it back to zero
        assert wait_twist(h, lambda t: t == (0.0, 0.0, 0.0), n)
        k = n + next(i for i, t in enumerate(h.twists[n:]) if t == (0.0, 0.0, 0.0))
        assert all(t == (0.0, 0.0, 0.0) for t in h.twists[k:])   # and stays there
        # garbage and a flood of keys do not kill it
        keys.publish(String(data="\x1b[A\x7f" + "i" * 10000))
        n = len(h.twists)
        assert wait_twist(h, lambda t: t[0] > 0.0, n)
        assert proc.poll() is None
    finally:
        code, out = stop_process(proc)
    assert code == 0, out


def test_fp_joy_node_maps_joy_and_stops_without_it(harness):
    h = harness
    proc = started(h, "footprint_planner.joy_teleop_node", "-p", "limits.joy_timeout:=0.5")
    postures, arms, cycles = [], [], []
    h.node.create_subscription(Vector3, "/walking/torso_posture",
                               lambda m: postures.append((m.x, m.y, m.z)), 10)
    h.node.create_subscription(String, "/walking/arm_posture", lambda m: arms.append(m.data),
                               10)
    h.node.create_subscription(Float64, "/walking/step_cycle", lambda m: cycles.append(m.data),
                               10)
    try:
        pub = h.node.create_publisher(Joy, "/joy", 10)
        assert h.spin_until(lambda: pub.get_subscription_count() > 0 and h.twists)

        def send(axes, pressed=()):
            pub.publish(Joy(axes=axes, buttons=[1 if i in pressed else 0 for i in range(12)]))
            h.spin_until(lambda: False, timeout=0.05)

        n = len(h.twists)
        for _ in range(3):
            send([0.0, 1.0, -1.0, 0.5])                            # forward + twist right
        assert wait_twist(h, lambda t: t == pytest.approx((0.25, 0.0, -0.3)), n)
        send([0.0, 0.0, 0.0, 0.5], pressed=(3,))                   # lever + pitch button
        assert h.spin_until(lambda: (0.0, pytest.approx(0.15), 0.0) in postures)
        send([0.0, 0.0, 0.0, 0.5], pressed=(9,))                   # carrying preset
        assert h.spin_until(lambda: "carrying" in arms)
        send([0.0, 0.0, 0.0, 0.5])
        send([0.0, 0.0, 0.0, 0.5], pressed=(11,))                  # longer step cycle
        assert h.spin_until(lambda: pytest.approx(1.1) in cycles)
        send([float("nan"), 9.0, 0.0])                             # NaN, out of range, short
        n = len(h.twists)
        assert wait_twist(h, lambda t: t == pytest.approx((0.25, 0.0, 0.0)), n)
        # no more /joy: zero velocity after joy_timeout, posture and preset kept
        n = len(h.twists)
        assert wait_twist(h, lambda t: t == (0.0, 0.0, 0.0), n)
        m = len(arms)
        assert h.spin_until(lambda: len(arms) > m)                 # refreshed every 1 s
        assert arms[-1] == "carrying" and cycles[-1] == pytest.approx(1.1)
        assert postures[-1] == pytest.approx((0.0, 0.15, 0.0))
        assert proc.poll() is None
    finally:
        code, out = stop_process(proc)
    assert code == 0, out


def test_fp_keyboard_node_reads_a_terminal(harness):
    """stdin a pseudo-terminal: keys typed there drive /cmd_vel (cbreak mode)."""
    h = harness
    master, slave = pty.openpty()
    proc = started(h, "footprint_planner.teleop_keyboard_node", stdin=slave)
    try:
        assert h.spin_until(lambda: len(h.twists) > 0)
        n = len(h.twists)
        os.write(master, b"u")
        assert wait_twist(h, lambda t: t == pytest.approx((0.1, 0.0, 0.2)), n)
        n = len(h.twists)
        os.write(master, b" ")
        assert wait_twist(h, lambda t: t == (0.0, 0.0, 0.0), n)
    finally:
        code, out = stop_process(proc)
        os.close(master)
        os.close(slave)
    assert code == 0, out
