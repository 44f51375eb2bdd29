"""A sideways push in mid single support, over DDS with every node a real process: the Online
Balancer keeps the H7 walking; without any robot-side feedback the same push makes it fall,
and the manager's fall reaction stops the walk (one safe_stop with its reason, no further
generation requests). Harness: bench/soak.py (System)."""

import os
import sys

from geometry_msgs.msg import WrenchStamped
from std_msgs.msg import Header

from h7_bringup.walking_demo import Segment, sim_params

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")
sys.path.insert(0, BENCH)

import soak  # noqa: E402

QUIET = (lambda *a: None)
#: The push [N s] over 0.1 s on base_link towards the swing foot's side, 0.35 s into its
#: single support: bench/push.py's table (docs/push_table.json, phases 0.25-0.375 sideways)
#: has the open-loop robot surviving 7-9 N s there and the balanced one 13-14 N s. Scheduled
#: by sim time over DDS, the balanced robot survived 10 (three runs, tilt at most 2.1 deg), 12
#: and 13 N s (twice), and the open-loop one fell at 9 and 10 N s (twice) (README).
IMPULSE = 10.0
PUSH_DURATION = 0.1
INTO_SINGLE_SUPPORT = 0.35
#: The push is in this foot's swing, towards its side (one gait phase every run).
PUSHED_SWING_FOOT = "l"
#: Walk this long [s of script time] before looking for the single support to push in.
PUSH_AFTER = 5.0
SCENARIO = (Segment(1.0, label="stand"), Segment(9.0, 0.15, label="forward"),
            Segment(3.0, label="stop"))


class PushInSingleSupport:
    """Hook: at the first liftoff of PUSHED_SWING_FOOT after PUSH_AFTER, push
    INTO_SINGLE_SUPPORT later towards its side. The liftoff is the stamp [s, sim] of the first unloaded sole
    wrench, and the push is scheduled in sim time by its header stamp, so neither the wrench
    messages' nor the push's delivery delay moves it within the step. Records when and which
    way."""

    def __init__(self):
        self.pub = None
        self.pushed = None
        self.looking_since = None
        self.requests = []

    def __call__(self, system):
        mon = system.mon
        if self.pub is None:
            self.pub = mon.create_publisher(WrenchStamped, "/sim/external_wrench", 10)
            mon.create_subscription(Header, "/walking/generation_request",
                                    lambda m: self.requests.append(mon.now), 10)
        if self.pushed is not None or mon.t0 is None or system.script_time < PUSH_AFTER:
            return
        if self.looking_since is None:
            self.looking_since = mon.now
        side, other = PUSHED_SWING_FOOT, "r" if PUSHED_SWING_FOOT == "l" else "l"
        a, b = mon.contacts[side], mon.contacts[other]
        if not (a and b and a[-1][1] < 1.0 and b[-1][1] > 200.0):
            return
        k = len(a) - 1
        while k > 0 and a[k - 1][1] < 1.0:
            k -= 1
        if a[k][0] < self.looking_since:
            return     # lifted before we looked: its push time may be past
        start = a[k][0] + INTO_SINGLE_SUPPORT
        msg = WrenchStamped()
        msg.header.frame_id = "base_link"
        msg.header.stamp.sec = int(start)
        msg.header.stamp.nanosec = int(round((start - int(start)) * 1e9))
        msg.wrench.force.y = (1.0 if side == "l" else -1.0) * IMPULSE / PUSH_DURATION
        self.pub.publish(msg)
        self.pushed = (start, side, mon.now)


def _run(tmp_path, feedback):
    hook = PushInSingleSupport()
    params = sim_params(feedback)
    params["h7_sim_bridge"]["external_wrench_duration"] = PUSH_DURATION
    with soak.System(SCENARIO, str(tmp_path), params, log=QUIET) as system:
        assert system.spin(hook=hook, stop_on_fall=False, wall_timeout=900.0)
        summary = system.summary()
    assert hook.pushed is not None, "no single support found to push in"
    start, _, sent = hook.pushed
    # Sent (sim time of the monitor's clock) before the push was due: it starts on schedule.
    assert sent < start, hook.pushed
    return summary, hook, system


def test_the_balancer_survives_a_sideways_push_in_single_support(tmp_path):
    summary, hook, system = _run(tmp_path, "balancer")
    assert not summary["fell"], summary.get("fall_reasons")
    assert summary["max_tilt_deg"] < 20 and summary["max_root_drop_m"] < 0.15
    assert summary["safe_stops_after_fall"] == 0
    # It kept walking after the push: the root moved on over the next second.
    t_push = hook.pushed[0]
    assert system.mon.moved_between(t_push + 1.0, t_push + 2.5) > 0.1
    assert summary["node_crashes"] == 0


def test_without_feedback_the_same_push_is_a_fall_and_the_walk_stops(tmp_path):
    summary, hook, system = _run(tmp_path, "none")
    assert summary["fell"], "the open-loop robot survived the push: the test shows nothing"
    assert summary["safe_stops_after_fall"] == 1, summary["safe_stop_reasons"]
    assert "IMU tilt" in summary["safe_stop_reasons"][0]
    t_stop = system.mon.safe_stops[0][0]
    assert t_stop > hook.pushed[0]
    # No walking command after the reaction: no generation request, and the manager's phase
    # stays safe_stop.
    assert not [t for t in hook.requests if t > t_stop + 0.01], hook.requests
    assert system.mon.phases[-1][2] == "safe_stop", system.mon.phases
    assert not [p for (t, _, p) in system.mon.phases if t > t_stop and p != "safe_stop"]
    assert summary["node_crashes"] == 0
