"""The trajectory manager driving the robot through a ros2_control joint_trajectory_controller's
topic: the manager sends its chunks on ``/h7_controller/joint_trajectory`` with a point every
10 ms (``command_topic``, ``point_spacing``), and the sim bridge takes that topic
(``command_topic``) as a controller would, interpolating the coarse points. Every node is a
real process over DDS (bench/soak.py's System). docs/ros2_control.md has the mapping."""

import os
import sys

import numpy as np
from trajectory_msgs.msg import JointTrajectory

from h7_bringup.walking_demo import Segment
from walk_checks import assert_no_fall

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")
sys.path.insert(0, BENCH)

import soak  # noqa: E402

QUIET = (lambda *a: None)
TOPIC = "/h7_controller/joint_trajectory"
#: [s] the manager's point spacing on the controller topic, and its chunk length
#: (trajectory_manager.yaml's chunk_duration).
SPACING = 0.01
CHUNK = 0.02
SCENARIO = (Segment(1.0, label="stand"), Segment(5.0, 0.12, label="forward"),
            Segment(3.5, label="stop"))


class Watch:
    """Hook: counts what goes out on /joint_commands and records the controller messages'
    start stamps and point times."""

    def __init__(self):
        self.ready = False
        self.old = 0
        self.messages = []    # (start [s], [time_from_start [s]])

    def __call__(self, system):
        if self.ready:
            return
        mon = system.mon
        mon.create_subscription(JointTrajectory, "/joint_commands", self._on_old, 10)
        mon.create_subscription(JointTrajectory, TOPIC, self._on_new, 50)
        self.ready = True

    def _on_old(self, msg):
        self.old += 1

    def _on_new(self, msg):
        t = [p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in msg.points]
        self.messages.append((msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec, t))


def test_the_manager_walks_the_robot_through_a_joint_trajectory_controller_topic(tmp_path):
    params = {"trajectory_manager": {"command_topic": TOPIC, "point_spacing": SPACING},
              "h7_sim_bridge": {"command_topic": TOPIC}}
    watch = Watch()
    with soak.System(SCENARIO, str(tmp_path), params, log=QUIET) as system:
        assert system.spin(hook=watch)
        summary = system.summary()
        walked = system.mon.moved_between(system.mon.cmd_log[0][0], system.mon.now)
    assert_no_fall(summary)
    assert summary["node_crashes"] == 0
    assert summary["steps"] >= 4 and walked > 0.3, (summary["steps"], walked)
    assert set(summary["updates_rejected"]) <= {"late", "missing"}, summary["updates_rejected"]
    # Nothing on the simulator's own topic: the controller topic carried the walk.
    assert watch.old == 0
    assert len(watch.messages) > 100
    # Full chunks carry a point every 10 ms and their last tick: 0, 10, 19 ms.
    full = [t for _, t in watch.messages if len(t) == 3]
    assert len(full) > 0.8 * len(watch.messages)
    np.testing.assert_allclose(full[0], [0.0, SPACING, CHUNK - 0.001], atol=1e-9)
    # The measured ZMP follows the plan about as it does with a point every tick.
    assert summary["zmp_desired_vs_measured_rms_mm"] < 40.0, summary[
        "zmp_desired_vs_measured_rms_mm"]
