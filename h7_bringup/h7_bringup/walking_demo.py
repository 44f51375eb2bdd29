"""The walking demo (``make demo``): the simulated H7 under scripted teleop, headless.

    python -m h7_bringup.walking_demo --out out/demo [--gui] [--no-record] [--short]
        [--variant walk|upper_body|payload|bottle] [--video] [--live [PORT]] [--view]

Starts the sim bridge (lockstep), trajectory manager, pattern generator, footprint planner and
the MCAP recorder as separate processes on a private ROS_DOMAIN_ID, plays a teleop script on
/cmd_vel, /walking/step_cycle, /walking/torso_posture, /walking/arm_posture and
/walking/payload, watches the robot and writes ``summary.json``, the bag ``walk.mcap`` and its
plots into the output folder. Variants (scripts):

- ``walk`` (default): stand, walk forward, speed up, turn left, side-step right, walk
  backward, step cycles 0.8 s and 1.4 s, stop;
- ``upper_body``: torso roll, pitch and yaw of +/-10 degrees, then the arm presets, while
  walking (Figures 7-9);
- ``payload``: a 1 kg load in the right hand, set and cleared while walking (Figure 10);
- ``bottle``: walking while the right arm swings a 1 kg bottle at 1 Hz (Figure 10).

``--video`` also writes ``walk.gif``: the recorded walk replayed kinematically (bag_video).
``--live`` serves the run to the Foxglove app on ``ws://127.0.0.1:8765`` (h7_viewer's recorder
with the Foxglove server in its process; with ``--no-record``, h7_viewer's server node),
``--view`` shows it in a browser (h7_viewer's meshcat view; its address is printed and written
to ``view_url.txt``). On a terminal one progress line shows how far the run is.
"""

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass

import numpy as np
import yaml
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import InertiaStamped, PointStamped, Twist, Vector3, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String

import h7_description as hd
from h7_sim_bridge.fall import FallThresholds
from h7_sim_bridge.model_error import servo_latency
from walking_common.messages import yaw_from_quaternion

from . import upper_body_report as ubr
from .launch import RECORDER_ENV, WALKING_NODES, NodeGroup, NodeSpec, private_domain_id

#: The largest ROS_DOMAIN_ID whose Fast DDS ports fit in UDP's range.
MAX_DOMAIN_ID = 232
from .progress import ProgressLine
from .start_gate import start_simulation

#: Standing height drop that counts as a fall [m]: the simulator's definition
#: (h7_sim_bridge.fall.FallThresholds), applied again to the whole /odom record. Its tilt
#: criterion is from the attitude the references give the base (a torso posture tilts it on
#: purpose), which /odom alone does not know: the simulator's fall report carries it.
FALL_DROP = FallThresholds().max_root_drop
#: Two start times closer than this [ns] name the same trajectory: the manager's accepted
#: event carries the start as a decimal string [s] that comes back through a float, the
#: messages' header stamps are exact integers (2 us: far below any two starts' spacing).
SAME_START_NS = 2000
#: A sole carries the robot when its vertical force exceeds this [N]; it has left the ground
#: when the force falls below LIFT_FORCE (hysteresis: double-support load sharing jitters).
CONTACT_FORCE = 50.0
LIFT_FORCE = 5.0


@dataclass(frozen=True)
class Segment:
    """Hold a command for ``duration`` [s] of simulated time: torso velocity ``vx``, ``vy``
    [m/s], ``wz`` [rad/s], ``step_cycle`` [s], torso posture (roll, pitch, yaw offset) [rad],
    arm preset name, and the payload in the right hand [kg] (0: none)."""

    duration: float
    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0
    step_cycle: float = 1.0
    label: str = ""
    torso: tuple = (0.0, 0.0, 0.0)
    arms: str = "arms_down"
    payload_kg: float = 0.0

    def command(self):
        return (self.vx, self.vy, self.wz, self.step_cycle, tuple(self.torso), self.arms,
                self.payload_kg)


#: Where a payload is carried: the right hand's grasp point (h7_description frame r_hand).
PAYLOAD_LINK = "r_hand_link"
PAYLOAD_OFFSET = (0.0, 0.0, -0.18)


FULL_SCENARIO = (
    Segment(2.0, label="stand"),
    Segment(8.0, 0.12, label="forward"),
    Segment(6.0, 0.22, label="faster"),
    Segment(8.0, 0.08, 0.0, 0.25, label="turn left"),
    Segment(6.0, 0.0, -0.06, label="side-step right"),
    Segment(6.0, -0.08, label="backward"),
    Segment(6.0, 0.12, step_cycle=0.8, label="cycle 0.8 s"),
    Segment(8.0, 0.12, step_cycle=1.4, label="cycle 1.4 s"),
    Segment(6.0, label="stop"),
)

#: 10 degrees [rad]: the torso posture commands of the upper-body scripts.
D10 = math.radians(10.0)

#: Figures 7-9: each torso angle +/-10 degrees while walking, then each arm preset.
UPPER_BODY_SCENARIO = (
    Segment(2.0, label="stand"),
    Segment(3.0, 0.1, label="forward"),
    Segment(4.0, 0.1, label="roll +10", torso=(D10, 0.0, 0.0)),
    Segment(4.0, 0.1, label="roll -10", torso=(-D10, 0.0, 0.0)),
    Segment(4.0, 0.1, label="pitch +10", torso=(0.0, D10, 0.0)),
    Segment(4.0, 0.1, label="pitch -10", torso=(0.0, -D10, 0.0)),
    Segment(4.0, 0.1, label="yaw +10", torso=(0.0, 0.0, D10)),
    Segment(4.0, 0.1, label="yaw -10", torso=(0.0, 0.0, -D10)),
    Segment(3.0, 0.1, label="upright"),
    Segment(4.0, 0.1, label="arms forward", arms="arms_forward"),
    Segment(4.0, 0.1, label="right hand raised", arms="right_hand_raised"),
    Segment(4.0, 0.1, label="carrying", arms="carrying"),
    Segment(4.0, 0.1, label="arms down", arms="arms_down"),
    Segment(4.0, label="stop"),
)

#: The test's shorter version: two torso angles at a time, an arm preset switch with each,
#: after two steps of plain walking (so that every change arrives while walking; a change that
#: arrives with the first command from standing can miss the first trajectory).
UPPER_BODY_SHORT_SCENARIO = (
    Segment(1.0, label="stand"),
    Segment(2.0, 0.1, label="forward"),
    Segment(3.2, 0.1, label="roll +10 pitch -10 arms forward", torso=(D10, -D10, 0.0),
            arms="arms_forward"),
    Segment(3.2, 0.1, label="roll -10 pitch +10 right hand raised", torso=(-D10, D10, 0.0),
            arms="right_hand_raised"),
    Segment(3.2, 0.1, label="yaw +10 carrying", torso=(0.0, 0.0, D10), arms="carrying"),
    Segment(3.2, 0.1, label="yaw -10 arms down", torso=(0.0, 0.0, -D10), arms="arms_down"),
    Segment(3.5, label="stop"),
)

#: Figure 10: 1 kg in the right hand, set and cleared while walking (0.8 s steps).
PAYLOAD_SCENARIO = (
    Segment(1.0, label="stand", arms="carrying"),
    Segment(2.4, 0.1, step_cycle=0.8, label="carrying, empty", arms="carrying"),
    Segment(9.6, 0.1, step_cycle=0.8, label="carrying 1 kg", arms="carrying", payload_kg=1.0),
    Segment(2.4, 0.1, step_cycle=0.8, label="load put down", arms="carrying"),
    Segment(3.5, label="stop", arms="carrying"),
)

#: Figure 10's bottle: the right arm swings the 1 kg bottle at 1 Hz while walking.
BOTTLE_SCENARIO = (
    Segment(1.0, label="stand", arms="carrying"),
    Segment(3.0, 0.1, label="carrying", arms="carrying", payload_kg=1.0),
    Segment(12.0, 0.1, label="shaking the bottle", arms="shake_bottle", payload_kg=1.0),
    Segment(3.0, 0.1, label="carrying again", arms="carrying", payload_kg=1.0),
    Segment(4.0, label="stop", arms="carrying", payload_kg=1.0),
)

#: Standing before and after a scenario given on the command line (``--commands``) [s].
COMMANDS_STAND = 2.0
COMMANDS_STOP = 6.0


def scenario_from_commands(text):
    """A scenario from ``DURATION:VX,VY,WZ[,CYCLE];...`` (s, m/s, rad/s, s), between
    COMMANDS_STAND of standing and COMMANDS_STOP of stopping. Raises ValueError with the bad
    item on malformed, non-finite or non-positive durations and cycles."""
    segments = [Segment(COMMANDS_STAND, label="stand")]
    for k, item in enumerate(x for x in text.split(";") if x.strip()):
        try:
            head, _, rest = item.partition(":")
            duration = float(head)
            values = [float(v) for v in rest.split(",")]
            if len(values) not in (3, 4):
                raise ValueError("needs VX,VY,WZ[,CYCLE]")
            cycle = values[3] if len(values) == 4 else 1.0
            if not all(math.isfinite(v) for v in [duration, *values]) or duration <= 0.0 \
                    or cycle <= 0.0:
                raise ValueError("durations and cycles must be finite and > 0")
        except ValueError as exc:
            raise ValueError(f"--commands item {k + 1} {item.strip()!r}: {exc}") from None
        segments.append(Segment(duration, *values[:3], step_cycle=cycle,
                                label=f"command {k + 1}"))
    if len(segments) == 1:
        raise ValueError("--commands has no DURATION:VX,VY,WZ[,CYCLE] item")
    return tuple(segments) + (Segment(COMMANDS_STOP, label="stop"),)


VARIANTS = {
    "walk": (FULL_SCENARIO, {}),
    "upper_body": (UPPER_BODY_SCENARIO, {}),
    "payload": (PAYLOAD_SCENARIO, {}),
    "bottle": (BOTTLE_SCENARIO, {}),
}

SHORT_SCENARIO = (
    Segment(1.0, label="stand"),
    Segment(4.0, 0.12, label="forward"),
    Segment(4.0, 0.08, 0.0, 0.25, label="turn left"),
    Segment(3.0, 0.15, label="faster"),
    Segment(4.5, label="stop"),
)


def segment_index_at(scenario, t):
    """Index of the Segment in force at scenario time ``t`` [s] (the last one after the end)."""
    acc = 0.0
    for k, seg in enumerate(scenario):
        acc += seg.duration
        if t < acc:
            return k
    return len(scenario) - 1


def command_at(scenario, t):
    """The Segment in force at scenario time ``t`` [s] (the last one after the end)."""
    return scenario[segment_index_at(scenario, t)]


def _roll_pitch(q):
    """Roll and pitch [rad] of a quaternion (ZYX: R = Rz(yaw) Ry(pitch) Rx(roll), the
    generator's convention)."""
    roll = math.atan2(2.0 * (q.w * q.x + q.y * q.z), 1.0 - 2.0 * (q.x * q.x + q.y * q.y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (q.w * q.y - q.z * q.x))))
    return roll, pitch


class Monitor(Node):
    """Plays the teleop script and records what the demo summary needs (sim time).

    ``teleop=False``: plays nothing (another process on another host does; the script is
    still followed in time for the summary); ``observe=False``: records only the clock and
    the manager's fall reaction (what the teleop needs)."""

    def __init__(self, scenario, teleop=True, observe=True, name="walking_demo"):
        super().__init__(name, parameter_overrides=[
            Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        self.scenario = scenario
        self.t0 = None                 # sim time the script started
        self.now = 0.0
        self.odom = []                 # (t, x, y, z, yaw, tilt)
        self.rpy = []                  # (t, roll, pitch, yaw) of the measured root
        self.joint_states = []         # (t, (36,) measured positions)
        self.segment_starts = []       # (sim time, segment index) of every segment change
        self._segment = None
        self.fell = False
        self.fall_reasons = []
        self.safe_stops = []           # (sim time, reason) of the manager's fall reactions
        self.zmp_meas = []             # (t, x, y)
        self.zmp_des = []
        self.contacts = {"l": [], "r": []}   # (t, fz, cop_x, cop_y) in the sole frame
        self.accepted, self.rejected = 0, {}
        self.jumps = []                # (position, velocity) at each accepted splice
        self.generation = []           # generation stats per accepted trajectory
        self.footprint_times = []      # sim time of arrival of every /walking/footprints
        # (sim time, footprints received before it) of every command change: a re-plan on a
        # change can arrive in the same /clock period, so "after" is by arrival order.
        self.command_changes = []
        self.cmd_log = []              # (sim time, vx, vy, wz, step cycle) of every change
        self.last_cmd = None
        self.executed = []
        self.root_paths = {}           # start time ns -> (end x, y, yaw) of the planned root
        self.root_samples = {}         # start time ns -> (M, 3) t, x, y of the planned root
        self.root_rpy = {}             # start time ns -> (M, 4) t, roll, pitch, yaw planned
        self.landings = {}             # start time ns -> landing times of its footprints
        self.landing_poses = {}        # start time ns -> [(t, side, x, y, yaw)] of them
        self.accepted_starts = []      # start time ns of every accepted trajectory
        self.measured = []             # (t, x, y, yaw) of base_link from /walking/measured_soles
        self.teleop = teleop
        if teleop:
            self.cmd_pub = self.create_publisher(Twist, "/cmd_vel", 10)
            self.cycle_pub = self.create_publisher(Float64, "/walking/step_cycle", 10)
            self.posture_pub = self.create_publisher(Vector3, "/walking/torso_posture", 10)
            self.arms_pub = self.create_publisher(String, "/walking/arm_posture", 10)
            self.payload_pub = self.create_publisher(InertiaStamped, "/walking/payload", 10)
        self._payload_sent = None
        be = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.create_subscription(Clock, "/clock", self._on_clock, be)
        self.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 100)
        self.create_timer(0.05, self._on_timer)
        if not observe:
            return
        self.create_subscription(Odometry, "/odom", self._on_odom, 50)
        self.create_subscription(PointStamped, "/zmp/measured", self._on_zmp_meas, 50)
        self.create_subscription(PointStamped, "/zmp/desired", self._on_zmp_des, 50)
        self.create_subscription(WrenchStamped, "/l_sole/wrench", lambda m: self._on_wrench(
            "l", m), 50)
        self.create_subscription(WrenchStamped, "/r_sole/wrench", lambda m: self._on_wrench(
            "r", m), 50)
        self.create_subscription(Path, "/walking/footprints", self._on_footprints, 10)
        self.create_subscription(JointState, "/walking/executed", self._on_executed, 50)
        self.create_subscription(JointState, "/joint_states", self._on_joint_states, 50)
        self.create_subscription(Path, "/walking/root_trajectory", self._on_root_path, 10)
        self.create_subscription(Path, "/walking/planned_footprints", self._on_planned, 10)
        self.create_subscription(Path, "/walking/measured_soles", self._on_measured, 50)

    def _t(self, stamp):
        return stamp.sec + stamp.nanosec * 1e-9

    def _on_clock(self, msg):
        self.now = self._t(msg.clock)

    def _on_odom(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        t = self._t(msg.header.stamp)
        self.odom.append((t, p.x, p.y, p.z, yaw_from_quaternion(q),
                          float(hd.tilt_of((q.x, q.y, q.z, q.w)))))
        self.rpy.append((t, *_roll_pitch(q), yaw_from_quaternion(q)))

    def _on_measured(self, msg):
        for ps in msg.poses:
            if ps.header.frame_id == "base_link":
                p = ps.pose.position
                self.measured.append((self._t(msg.header.stamp), p.x, p.y,
                                      yaw_from_quaternion(ps.pose.orientation)))

    def _on_joint_states(self, msg):
        if len(msg.position) == len(hd.JOINT_NAMES) and list(msg.name) == list(hd.JOINT_NAMES):
            self.joint_states.append((self._t(msg.header.stamp), np.array(msg.position)))

    def _on_zmp_meas(self, msg):
        self.zmp_meas.append((self._t(msg.header.stamp), msg.point.x, msg.point.y))

    def _on_zmp_des(self, msg):
        self.zmp_des.append((self._t(msg.header.stamp), msg.point.x, msg.point.y))

    def _on_wrench(self, side, msg):
        f, tq = msg.wrench.force, msg.wrench.torque
        fz = f.z
        cop = (-tq.y / fz, tq.x / fz) if fz > 1.0 else (0.0, 0.0)
        self.contacts[side].append((self._t(msg.header.stamp), fz, cop[0], cop[1]))

    def _on_diag(self, msg):
        for st in msg.status:
            values = {kv.key: kv.value for kv in st.values}
            if st.name == "h7_sim_bridge: fall" and st.level == 2:
                self.fell = True
                self.fall_reasons.append(st.message)
            elif st.name == "trajectory_manager: fall":
                self.safe_stops.append((self.now, values.get("reason", st.message)))
            elif st.name == "trajectory_manager: accepted":
                self.accepted += 1
                try:
                    self.accepted_starts.append(int(round(float(values["start_time"]) * 1e9)))
                except (KeyError, ValueError):
                    pass
                try:
                    self.jumps.append((float(values.get("position_jump_rad", "nan")),
                                       float(values.get("velocity_jump_rad_s", "nan"))))
                except ValueError:
                    pass
            elif st.name in ("trajectory_manager: rejected", "trajectory_manager: refused",
                             "trajectory_manager: missing"):
                reason = values.get("reason", st.name.split(": ")[1])
                if reason == "refused_by_generator":
                    reason += ":" + values.get("detail", "")[:40]
                self.rejected[reason] = self.rejected.get(reason, 0) + 1
            elif st.name == "pattern_generator: generation":
                try:
                    g = {k: float(values[k]) for k in (
                        "generation_time_s", "validation_time_s", "zmp_error_mean_mm",
                        "zmp_error_max_mm", "iterations")}
                except (KeyError, ValueError):
                    continue
                g["start_time"] = float(values.get("start_time", "nan"))
                g["next_connection_time"] = float(values.get("next_connection_time", "nan"))
                g["payload_kg"] = float(values.get("payload_kg", "0") or 0.0)
                g["arm_posture"] = values.get("arm_posture", "")
                g["trajectory_id"] = values.get("trajectory_id", "")
                g["connected_to"] = values.get("connected_to", "")
                g["validation"] = values.get("validation", "")
                g["measured_soles"] = values.get("measured_soles", "")
                try:
                    g["sole_correction"] = (float(values["sole_correction_x_m"]),
                                            float(values["sole_correction_y_m"]),
                                            float(values["sole_correction_yaw_rad"]))
                except (KeyError, ValueError):
                    pass
                try:
                    g["steps"] = int(values.get("steps", "0"))
                except ValueError:
                    g["steps"] = 0
                self.generation.append(g)

    def _on_footprints(self, msg):
        # Arrival, not the stamp: a re-plan inside a step is stamped with that step's planner
        # time, before the command change it may answer.
        self.footprint_times.append(self.now)

    def _on_root_path(self, msg):
        if msg.poses:
            end = msg.poses[-1].pose
            key = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            self.root_paths[key] = (end.position.x, end.position.y,
                                    yaw_from_quaternion(end.orientation))
            self.root_samples[key] = np.array([(self._t(p.header.stamp), p.pose.position.x,
                                                p.pose.position.y) for p in msg.poses])
            self.root_rpy[key] = np.array([(self._t(p.header.stamp),
                                            *_roll_pitch(p.pose.orientation),
                                            yaw_from_quaternion(p.pose.orientation))
                                           for p in msg.poses])

    def _on_planned(self, msg):
        key = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        self.landings[key] = [self._t(p.header.stamp) for p in msg.poses]
        self.landing_poses[key] = [(self._t(p.header.stamp), p.header.frame_id[:1],
                                    p.pose.position.x, p.pose.position.y,
                                    yaw_from_quaternion(p.pose.orientation)) for p in msg.poses]

    def _accepted_keys(self, table):
        """Keys of ``table`` that belong to accepted trajectories, in start order."""
        out = []
        for start in sorted(self.accepted_starts):
            for k in table:
                if abs(k - start) < SAME_START_NS:
                    out.append(k)
                    break
        return out

    def executed_landings(self):
        """[(t, side, x, y, yaw)] of the landings the accepted trajectories made: theirs before
        the next one took over (all of the last one's)."""
        keys = self._accepted_keys(self.landing_poses)
        out = []
        for i, k in enumerate(keys):
            until = keys[i + 1] * 1e-9 if i + 1 < len(keys) else math.inf
            out += [lp for lp in self.landing_poses[k] if lp[0] <= until + 1e-6]
        return out

    def executed_landings_in_plan_frames(self):
        """executed_landings with their yaw [rad] as a function of time: each plan made from
        the measured soles turns the world of the plans by its ``sole_correction_yaw_rad``,
        so a landing planned by an earlier trajectory is turned by the corrections since, to
        compare it with the plan executing at that time. Returns (landings, correction)
        where correction(t) [rad] is the sum of the accepted plans' yaw corrections up to t
        (landings get a 6th element: the correction of the plan that made them)."""
        corr = sorted((g["start_time"], g["sole_correction"][2]) for g in self.generation
                      if "sole_correction" in g and g.get("measured_soles") == "used"
                      and any(abs(s * 1e-9 - g["start_time"]) < 2e-6
                              for s in self.accepted_starts))
        starts = np.array([c[0] for c in corr])
        cum = np.cumsum([c[1] for c in corr]) if corr else np.zeros(0)

        def correction(t):
            k = np.searchsorted(starts, np.asarray(t, float) + 1e-6, side="right") - 1
            return np.where(k >= 0, cum[np.clip(k, 0, None)] if cum.size else 0.0, 0.0)

        keys = self._accepted_keys(self.landing_poses)
        out = []
        for i, k in enumerate(keys):
            until = keys[i + 1] * 1e-9 if i + 1 < len(keys) else math.inf
            c = float(correction(k * 1e-9))
            out += [(*lp, c) for lp in self.landing_poses[k] if lp[0] <= until + 1e-6]
        return out, correction

    def planned_steps(self, start=-math.inf, end=math.inf):
        """Steps the accepted trajectories took (landing times in [start, end] [s])."""
        return sum(1 for lp in self.executed_landings() if start <= lp[0] <= end)

    def _executed_series(self, table, width):
        keys = self._accepted_keys(table)
        parts = []
        for i, k in enumerate(keys):
            a = table[k]
            until = keys[i + 1] * 1e-9 if i + 1 < len(keys) else math.inf
            parts.append(a[a[:, 0] < until - 1e-9])
        return np.concatenate(parts) if parts else np.zeros((0, width))

    def planned_root(self):
        """(M, 3) t, x, y of the executed plan's root: each accepted trajectory until the next."""
        return self._executed_series(self.root_samples, 3)

    def planned_root_rpy(self):
        """(M, 4) t, roll, pitch, yaw [rad] of the executed plan's root."""
        return self._executed_series(self.root_rpy, 4)

    def planned_end(self):
        """Planned final root (x, y, yaw) of the last accepted trajectory, or None."""
        for key in reversed(self.accepted_starts):
            for k, v in self.root_paths.items():
                if abs(k - key) < SAME_START_NS:
                    return v
        return None

    def _on_executed(self, msg):
        if len(msg.position) == 36:
            self.executed.append((self._t(msg.header.stamp), np.array(msg.position),
                                  np.array(msg.velocity) if len(msg.velocity) == 36 else None))

    def _on_timer(self):
        if self.now <= 0.0:
            return
        if self.t0 is None:
            self.t0 = self.now
        index = segment_index_at(self.scenario, self.now - self.t0)
        seg = self.scenario[index]
        if index != self._segment:
            self._segment = index
            self.segment_starts.append((self.now, index))
        cmd = seg.command()
        if self.safe_stops:
            # The robot fell and the manager stopped it: a robot on the floor is not driven.
            seg = Segment(seg.duration, 0.0, 0.0, 0.0, seg.step_cycle, "fallen", seg.torso,
                          seg.arms, seg.payload_kg)
            cmd = seg.command()
        if not self.cmd_log or self.cmd_log[-1][1:] != (seg.vx, seg.vy, seg.wz, seg.step_cycle):
            self.cmd_log.append((self.now, seg.vx, seg.vy, seg.wz, seg.step_cycle))
        if cmd != self.last_cmd:
            if self.last_cmd is None or cmd[:4] != self.last_cmd[:4]:
                self.command_changes.append((self.now, len(self.footprint_times)))
            self.last_cmd = cmd
            self.get_logger().info(f"t={self.now - self.t0:.1f} s: {seg.label} {cmd}")
        if not self.teleop:
            return
        tw = Twist()
        tw.linear.x, tw.linear.y, tw.angular.z = seg.vx, seg.vy, seg.wz
        self.cmd_pub.publish(tw)
        self.cycle_pub.publish(Float64(data=seg.step_cycle))
        self.posture_pub.publish(Vector3(x=float(seg.torso[0]), y=float(seg.torso[1]),
                                         z=float(seg.torso[2])))
        self.arms_pub.publish(String(data=seg.arms))
        if seg.payload_kg != self._payload_sent:
            # The generator and the simulator both take it from this one message.
            msg = InertiaStamped()
            msg.header.frame_id = PAYLOAD_LINK
            msg.inertia.m = float(seg.payload_kg)
            msg.inertia.com.x, msg.inertia.com.y, msg.inertia.com.z = PAYLOAD_OFFSET
            self.payload_pub.publish(msg)
            self._payload_sent = seg.payload_kg

    @property
    def script_time(self):
        return 0.0 if self.t0 is None else self.now - self.t0


def fall_verdict(reported, reasons, safe_stops, drop):
    """(fell, reasons) of a run: the simulator ``reported`` a fall (with its ``reasons``), the
    manager reacted to one (``safe_stops``: [(sim time [s], reason)]), or the root seen on
    /odom dropped ``drop`` [m] > FALL_DROP. The manager's reaction counts: the run stops on
    it, and the simulator's report may still be on its way."""
    reasons = list(reasons)
    if not reasons:
        reasons = [f"the manager's fall reaction at {t:.2f} s: {r}" for t, r in safe_stops]
        if not reasons and drop > FALL_DROP:
            reasons = [f"root {drop:.3f} m below standing height on /odom"]
    fell = bool(reported or safe_stops or drop > FALL_DROP)
    return fell, reasons


def summarize(mon, wall_s, sim_s, sole_length, sole_width):
    """The demo summary (dict) from what the monitor saw."""
    od = np.array(mon.odom) if mon.odom else np.zeros((0, 6))
    out = {"sim_time_s": sim_s, "wall_time_s": wall_s,
           "real_time_factor": sim_s / wall_s if wall_s > 0 else None}
    if od.shape[0]:
        z0 = od[0, 3]
        drop = float(z0 - od[:, 3].min())
        tilt = float(od[:, 5].max())
        fell, reasons = fall_verdict(mon.fell, mon.fall_reasons, mon.safe_stops, drop)
        yaw = np.unwrap(od[:, 4])
        out.update({
            "fell": bool(fell), "fall_reasons": reasons,
            "max_root_drop_m": drop, "max_tilt_deg": math.degrees(tilt),
            "start_xy": od[0, 1:3].tolist(), "end_xy": od[-1, 1:3].tolist(),
            "distance_m": float(np.linalg.norm(od[-1, 1:3] - od[0, 1:3])),
            "path_length_m": float(np.linalg.norm(np.diff(od[:, 1:3], axis=0), axis=1).sum()),
            "yaw_rad": float(yaw[-1] - yaw[0]),
        })
    else:
        out.update({"fell": True, "fall_reasons": ["no /odom received"]})
    out["steps_walked"] = mon.planned_steps()
    out["foot_liftoffs_measured"] = ubr.liftoffs(mon.contacts, -math.inf, math.inf,
                                                 LIFT_FORCE, CONTACT_FORCE)
    planned = mon.planned_end()
    if planned is not None and od.shape[0]:
        # What the accepted trajectories planned, against what the simulated robot did.
        p_disp = np.array(planned[:2]) - od[0, 1:3]
        a_disp = od[-1, 1:3] - od[0, 1:3]
        out["planned_distance_m"] = float(np.linalg.norm(p_disp))
        out["planned_yaw_rad"] = float(planned[2] - od[0, 4])
        out["displacement_error_m"] = float(np.linalg.norm(a_disp - p_disp))
        out["displacement_error_ratio"] = (float(np.linalg.norm(a_disp - p_disp)
                                                 / np.linalg.norm(p_disp))
                                           if np.linalg.norm(p_disp) > 1e-6 else None)
        dyaw = (out["yaw_rad"] - out["planned_yaw_rad"] + math.pi) % (2 * math.pi) - math.pi
        out["yaw_error_deg"] = math.degrees(abs(dyaw))
    out["updates_accepted"] = mon.accepted
    out.update(measured_soles_summary(mon, od))
    out.update(command_following_summary(mon, od))
    out["updates_rejected"] = dict(mon.rejected)
    if mon.generation:
        g = mon.generation
        out["generation_time_ms_max"] = max(x["generation_time_s"] for x in g) * 1e3
        out["generation_time_ms_median"] = float(np.median([x["generation_time_s"] for x in g])
                                                 * 1e3)
        out["validation_time_ms_max"] = max(x["validation_time_s"] for x in g) * 1e3
        out["generator_zmp_error_mean_mm_max"] = max(x["zmp_error_mean_mm"] for x in g)
        out["generator_zmp_error_max_mm_max"] = max(x["zmp_error_max_mm"] for x in g)
        out["generator_iterations_max"] = int(max(x["iterations"] for x in g))
    if mon.jumps:
        j = np.array(mon.jumps)
        out["splice_position_jump_max_rad"] = float(np.nanmax(j[:, 0]))
        out["splice_velocity_jump_max_rad_s"] = float(np.nanmax(j[:, 1]))
    # Desired vs measured ZMP: the desired one (100 Hz) interpolated at the measured times.
    if len(mon.zmp_des) > 2 and len(mon.zmp_meas) > 2:
        d = np.array(mon.zmp_des)
        m = np.array(mon.zmp_meas)
        m = m[(m[:, 0] >= d[0, 0]) & (m[:, 0] <= d[-1, 0])]
        if m.shape[0]:
            dx = np.interp(m[:, 0], d[:, 0], d[:, 1]) - m[:, 1]
            dy = np.interp(m[:, 0], d[:, 0], d[:, 2]) - m[:, 2]
            out["zmp_desired_vs_measured_rms_mm"] = float(np.sqrt(np.mean(dx * dx + dy * dy))
                                                          * 1e3)
            # The robot walks its plan open loop, so its feet slip away from the planned
            # ones over a long walk; the same comparison with the measured ZMP moved by the
            # torso's offset from its planned path shows how well the ZMP itself follows.
            plan = mon.planned_root()
            if plan.shape[0] > 2 and od.shape[0] > 2:
                ox = np.interp(m[:, 0], od[:, 0], od[:, 1]) - np.interp(m[:, 0], plan[:, 0],
                                                                         plan[:, 1])
                oy = np.interp(m[:, 0], od[:, 0], od[:, 2]) - np.interp(m[:, 0], plan[:, 0],
                                                                         plan[:, 2])
                ex, ey = dx + ox, dy + oy
                out["zmp_desired_vs_measured_rms_mm_drift_corrected"] = float(
                    np.sqrt(np.mean(ex * ex + ey * ey)) * 1e3)
                out["plan_drift_max_m"] = float(np.hypot(ox, oy).max())
    # Single support: the measured ZMP is the loaded foot's centre of pressure; inside its
    # sole rectangle?
    inside, total = 0, 0
    for side, other in (("l", "r"), ("r", "l")):
        a = np.array(mon.contacts[side])
        b = np.array(mon.contacts[other])
        if a.shape[0] == 0 or b.shape[0] == 0:
            continue
        fz_other = np.interp(a[:, 0], b[:, 0], b[:, 1])
        single = (a[:, 1] > CONTACT_FORCE) & (fz_other < 1.0)
        total += int(single.sum())
        inside += int(np.sum(single & (np.abs(a[:, 2]) <= sole_length / 2)
                             & (np.abs(a[:, 3]) <= sole_width / 2)))
    out["single_support_samples"] = total
    out["zmp_inside_support_share"] = inside / total if total else None
    lat = command_footprint_latencies(mon.command_changes, mon.footprint_times)
    if lat:
        out["command_to_footprint_latency_s_median"] = float(np.median(lat))
        out["command_to_footprint_latency_s_max"] = float(np.max(lat))
    # Continuity of what the manager executed (100 Hz samples of the 1 kHz references).
    if len(mon.executed) > 2:
        q = np.array([e[1] for e in mon.executed])
        out["executed_joint_step_max_rad"] = float(np.abs(np.diff(q, axis=0)).max())
    out.update(upper_body_summary(mon))
    return out


def measured_soles_summary(mon, od):
    """The leg odometry (/walking/measured_soles' base_link) against the ground truth (/odom),
    and the corrections the generator took from it (trajectory_info's sole_correction_*)."""
    out = {}
    m = np.array(mon.measured) if mon.measured else np.zeros((0, 4))
    if m.shape[0] > 2 and od.shape[0] > 2:
        m = m[(m[:, 0] >= od[0, 0]) & (m[:, 0] <= od[-1, 0])]
        ex = m[:, 1] - np.interp(m[:, 0], od[:, 0], od[:, 1])
        ey = m[:, 2] - np.interp(m[:, 0], od[:, 0], od[:, 2])
        eyaw = (m[:, 3] - np.interp(m[:, 0], od[:, 0], np.unwrap(od[:, 4])) + math.pi) % (
            2 * math.pi) - math.pi
        err = np.hypot(ex, ey)
        out["odometry_vs_odom"] = {
            "samples": int(m.shape[0]), "position_error_max_m": float(err.max()),
            "position_error_end_m": float(err[-1]),
            "position_error_end_ratio": float(err[-1] / max(1e-9, np.linalg.norm(
                od[-1, 1:3] - od[0, 1:3]))),
            "yaw_error_max_deg": float(np.degrees(np.abs(eyaw).max())),
            "yaw_error_end_deg": float(np.degrees(eyaw[-1]))}
    used = [g for g in mon.generation if g.get("measured_soles") == "used"]
    corr = np.array([g["sole_correction"] for g in used]) if used else np.zeros((0, 3))
    kinds = [g.get("measured_soles") for g in mon.generation]
    first_use = kinds.index("used") if "used" in kinds else len(kinds)
    out["plans_from_measured_soles"] = {
        "used": len(used),
        # Plans made before the generator's first estimate arrived (DDS discovery at start-up):
        # the robot still stands on its reset pose then, which is what they plan from.
        "none_before_first_use": sum(1 for k in kinds[:first_use] if k == "none"),
        # Re-plans inside a step keep the executing plan's soles, which its t2 request
        # anchored on the measured ones (pattern_generator/online_generator.py).
        "inside_step": sum(1 for k in kinds if k == "inside_step"),
        "not_used": {k: sum(1 for g in mon.generation if g.get("measured_soles") == k)
                     for k in ("none", "stale", "too_far", "off", "")
                     if any(g.get("measured_soles") == k for g in mon.generation)}}
    if corr.shape[0]:
        d = np.hypot(corr[:, 0], corr[:, 1])
        out["plans_from_measured_soles"].update({
            "correction_median_m": float(np.median(d)), "correction_max_m": float(d.max()),
            "correction_yaw_max_deg": float(np.degrees(np.abs(corr[:, 2]).max()))})
    return out


def command_footprint_latencies(changes, footprint_times):
    """Latency [s, sim] from each command change but the first (the start, from rest) to the
    first /walking/footprints received after it. ``changes``: [(sim time [s], footprints
    received before it)]; ``footprint_times``: their arrival sim times [s], in order."""
    return [footprint_times[seen] - tc for tc, seen in changes[1:]
            if len(footprint_times) > seen]


def command_following_summary(mon, od):
    """Following the command (issue 17): the measured path's end (/odom) against the /cmd_vel
    sequence integrated after the planner's rate limits (footprint_planner's
    ``command_reference`` with its default CommandLimits: max_linear_accel 0.1 m/s^2,
    max_yaw_accel 0.2 rad/s^2), from the robot's pose when the script started.

    ``turn_capped``: the same with each yaw rate also capped at what the planner's step limits
    let two steps of that cycle turn (the opening foot's ``max_turn_per_step`` toe-out and the
    other's ``max_yaw_inward`` toe-in: their sum / (2 cycle)), which the rate limits alone do
    not model."""
    from footprint_planner.command import CommandLimits, command_reference
    from footprint_planner.limits import StepLimits

    if len(mon.cmd_log) < 1 or od.shape[0] < 2:
        return {}
    times = np.array([c[0] for c in mon.cmd_log] + [mon.now])
    if np.any(np.diff(times) < 0.0):
        # A simulated clock that went back (another simulation's /clock on this domain, or a
        # restarted simulator): there is no one command sequence to integrate.
        return {"command_following": {
            "error": f"simulated time went back during the run ({times.min():.3f} s after "
                     f"{times.max():.3f} s): not computed"}}
    k0 = int(np.searchsorted(od[:, 0], times[0]))
    start = od[min(k0, od.shape[0] - 1)]
    yaw_meas = np.unwrap(od[k0:, 4])[-1]
    limits = StepLimits()
    turn = limits.max_turn_per_step + limits.max_yaw_inward

    def figure(commands):
        ref = command_reference(np.diff(times), commands, CommandLimits(),
                                start=(start[1], start[2], start[4]))
        end = ref[-1]
        disp = np.hypot(end[1] - start[1], end[2] - start[2])
        err = float(np.hypot(od[-1, 1] - end[1], od[-1, 2] - end[2]))
        return {"reference_displacement_m": float(disp),
                "reference_yaw_rad": float(end[3] - start[4]),
                "end_error_m": err, "end_error_ratio": err / disp if disp > 1e-6 else None,
                "yaw_error_deg": float(np.degrees(abs(math.remainder(yaw_meas - end[3],
                                                                     2 * math.pi))))}

    out = figure([c[1:4] for c in mon.cmd_log])
    out["turn_capped"] = figure([
        (c[1], c[2], float(np.clip(c[3], -turn / (2 * c[4]), turn / (2 * c[4]))))
        for c in mon.cmd_log])
    return {"command_following": out}


def upper_body_summary(mon):
    """Torso posture and arm tracking, payload ZMP errors and steps carried (upper_body_report)."""
    end = mon.now
    windows = ubr.segment_windows(mon.segment_starts, mon.scenario, end)
    if not windows:
        return {}
    landings_framed, correction = mon.executed_landings_in_plan_frames()
    measured = np.array(mon.rpy) if mon.rpy else np.zeros((0, 4))
    out = {"torso_tracking": ubr.torso_tracking(windows, mon.scenario, measured,
                                                mon.planned_root_rpy(), landings_framed,
                                                correction)}
    ex_t = np.array([e[0] for e in mon.executed])
    ex_q = np.array([e[1] for e in mon.executed]) if mon.executed else np.zeros((0, 36))
    js_t = np.array([e[0] for e in mon.joint_states])
    js_q = np.array([e[1] for e in mon.joint_states]) if mon.joint_states else \
        np.zeros((0, 36))
    out["arm_tracking"] = ubr.arm_tracking(windows, mon.scenario, ex_t, ex_q, js_t, js_q)
    if mon.generation:
        out["payload_generation"] = ubr.payload_generation(mon.generation)
    carried = []
    for mass, t0, t1 in ubr.payload_windows(windows, mon.scenario):
        carried.append({"payload_kg": mass, "start": t0, "end": t1,
                        "steps": mon.planned_steps(t0, t1),
                        "foot_liftoffs_measured": ubr.liftoffs(mon.contacts, t0, t1,
                                                               LIFT_FORCE, CONTACT_FORCE)})
    out["payload_carried"] = carried
    return out


#: Robot-side feedback choices of the demo and the soak: the sim bridge parameters they set.
FEEDBACK = {
    "balancer": {"balancer.enabled": True},                          # the Online Balancer
    "sole": {"balancer.enabled": False},                             # the sole feedback alone
    "none": {"balancer.enabled": False, "sole_feedback.gain": 0.0},  # pure playback
}


def sim_param(text):
    """(name, value) of a ``NAME=VALUE`` command-line override; the value is read as YAML
    (a number, true/false or a string)."""
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    return name.strip(), yaml.safe_load(value)


def node_param(text):
    """(node, name, value) of a ``NODE:NAME=VALUE`` command-line override (a node of
    WALKING_NODES; the value read as sim_param reads it)."""
    node, sep, rest = text.partition(":")
    names = [s.name for s in WALKING_NODES]
    if not sep or node.strip() not in names:
        raise argparse.ArgumentTypeError(
            f"expected NODE:NAME=VALUE with NODE one of {', '.join(names)}, got {text!r}")
    return (node.strip(),) + sim_param(rest)


def domain_id_arg(text):
    """A ``--domain-id`` value: a ROS_DOMAIN_ID in 0..232 (Fast DDS's UDP port range; 0-101
    stay clear of Linux's ephemeral ports)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 0 <= value <= MAX_DOMAIN_ID:
        raise argparse.ArgumentTypeError(f"a ROS_DOMAIN_ID is 0..{MAX_DOMAIN_ID}, got {value}")
    return value


def sim_params(feedback="sole", model_error="none", seed=0):
    """extra_params for run(): the robot-side ``feedback`` (FEEDBACK) and the simulator's
    model error preset (h7_sim_bridge.model_error.PRESETS) with its seed. The balancer is told
    the preset's servo delay (``balancer.servo_latency``), as a robot's controller is
    configured with its servo bus latency, measured once; the other errors stay unknown to it."""
    params = dict(FEEDBACK[feedback])
    params.update({"model_error.preset": model_error, "model_error.seed": int(seed)})
    if params.get("balancer.enabled"):
        params["balancer.servo_latency"] = servo_latency(model_error)
    return {"h7_sim_bridge": params}


def recorder_spec(bag, live_port=None):
    """The recorder writing ``bag``; with ``live_port``, h7_viewer's recorder that also serves
    the Foxglove WebSocket protocol on it (one process takes every message once). Both run
    with RECORDER_ENV."""
    if live_port is None:
        return NodeSpec("recorder", "trajectory_manager.recorder_node", "trajectory_manager",
                        "recorder.yaml", {"output": os.path.abspath(bag)}, env=RECORDER_ENV)
    return NodeSpec("recorder", "h7_viewer.live_recorder_node", "trajectory_manager",
                    "recorder.yaml", {"output": os.path.abspath(bag),
                                      "live.port": int(live_port)}, env=RECORDER_ENV)


def viewer_specs(live_port=None, view=False, out_dir="."):
    """The h7_viewer nodes: the Foxglove server on ``live_port`` (None: none, or served by
    the recorder: recorder_spec), the meshcat view (its URL into ``out_dir/view_url.txt``)."""
    specs = []
    if live_port is not None:
        specs.append(NodeSpec("foxglove_server", "h7_viewer.foxglove_node", "h7_viewer",
                              "foxglove_server.yaml", {"port": int(live_port)}))
    if view:
        specs.append(NodeSpec("meshcat_view", "h7_viewer.meshcat_node", "h7_viewer",
                              "meshcat_view.yaml",
                              {"url_file": os.path.abspath(os.path.join(out_dir,
                                                                        "view_url.txt"))}))
    return specs


def run(scenario=FULL_SCENARIO, out_dir="out/demo", record=True, gui=False, domain_id=None,
        extra_params=None, timeout_factor=6.0, log=print, modules=None, video=False,
        live_port=None, view=False, progress=None):
    """Run the system through ``scenario``; returns the summary dict (also written to
    ``out_dir/summary.json``). ``modules``: {node name: module} run in place of a node's
    own module (same parameters). ``video`` (needs ``record``): also render the bag to
    ``out_dir/walk.gif``. ``live_port``, ``view``: start the h7_viewer nodes (viewer_specs).
    ``progress``: a ProgressLine-like object (default: one on stderr, shown on a TTY)."""
    import h7_description as h7

    os.makedirs(out_dir, exist_ok=True)
    domain = domain_id if domain_id is not None else private_domain_id()
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    specs = []
    for s in WALKING_NODES:
        params = dict((extra_params or {}).get(s.name, {}))
        if s.name == "h7_sim_bridge":
            params.setdefault("start_paused", True)   # started once every node is up
            if gui:
                params["gui"] = True
        module = (modules or {}).get(s.name, s.module)
        specs.append(NodeSpec(s.name, module, s.package, s.config, params))
    bag = os.path.join(out_dir, "walk.mcap")
    if record:
        if os.path.exists(bag):
            os.remove(bag)
        specs.append(recorder_spec(bag, live_port))
    specs += viewer_specs(None if record else live_port, view, out_dir)
    duration = sum(s.duration for s in scenario)
    progress = progress if progress is not None else ProgressLine("demo", duration)
    group = NodeGroup(specs, domain, os.path.join(out_dir, "logs"))
    rclpy.init()
    mon = Monitor(scenario)
    wall0 = time.monotonic()
    sim0 = None
    try:
        group.start_all()
        log(f"demo: {len(specs)} nodes on ROS_DOMAIN_ID={domain}, {duration:.0f} s of "
            f"simulated walking")
        waited = start_simulation(mon, len(specs), started=lambda: mon.now > 0.0, log=log)
        if waited is not None:
            log(f"demo: every node up after {waited:.1f} s: simulation started")
        deadline = wall0 + 60.0 + timeout_factor * duration
        while time.monotonic() < deadline:
            rclpy.spin_once(mon, timeout_sec=0.05)
            if sim0 is None and mon.now > 0:
                sim0 = mon.now
                wall0 = time.monotonic()
            if mon.t0 is not None and progress.due():
                progress.update(mon.script_time, mon.planned_steps(end=mon.now), int(mon.fell))
            if mon.t0 is not None and mon.script_time >= duration:
                break
            dead = [n for n, a in group.alive().items() if not a]
            if dead:
                log(f"demo: node(s) exited early: {dead}")
                break
        wall = time.monotonic() - wall0
        sim = (mon.now - sim0) if sim0 is not None else 0.0
        completed = mon.t0 is not None and mon.script_time >= duration
        if not completed:
            # A loaded machine (real-time factor far below the usual 0.3-0.7) can reach the
            # wall-time deadline first: the figures then cover only part of the scenario.
            log(f"demo: WARNING: stopped at {mon.script_time:.1f} of {duration:.1f} s of the "
                f"scenario (wall-time deadline, or a node exited): the summary covers only "
                f"that part")
        g = h7.leg_geometry()
        summary = summarize(mon, wall, sim, g.sole_length, g.sole_width)
        summary["scenario_completed"] = completed
        summary["scenario"] = [s.__dict__ for s in scenario]
        summary["sim_bridge_params"] = dict((extra_params or {}).get("h7_sim_bridge", {}))
        summary["node_params"] = {n: dict(p) for n, p in (extra_params or {}).items()
                                  if n != "h7_sim_bridge" and p}
        summary["nodes_alive_at_end"] = group.alive()
    finally:
        progress.close()
        mon.destroy_node()
        rclpy.try_shutdown()
        codes = group.stop()
    summary["exit_codes"] = codes
    if record and os.path.exists(bag):
        summary["bag"] = bag
        try:
            from trajectory_manager import bag as bagtool

            bagtool.main(["plot", bag, "--out", os.path.join(out_dir, "plots")])
            summary["plots"] = sorted(os.listdir(os.path.join(out_dir, "plots")))
        except Exception as exc:  # noqa: BLE001 - plots are a convenience; keep the summary
            summary["plots_error"] = repr(exc)
        if video:
            try:
                from .bag_video import render_bag

                summary["video"] = render_bag(bag, os.path.join(out_dir, "walk.gif"))
            except Exception as exc:  # noqa: BLE001 - as the plots
                summary["video_error"] = repr(exc)
    with open(os.path.join(out_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    return summary


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/demo")
    parser.add_argument("--gui", action="store_true", help="open the PyBullet window")
    parser.add_argument("--no-record", action="store_true", help="do not record a bag")
    parser.add_argument("--short", action="store_true", help="the short test scenario")
    parser.add_argument("--commands", default="",
                        help="walk this command sequence instead of the script: "
                             "'DURATION:VX,VY,WZ[,CYCLE];...' (s, m/s, rad/s, s)")
    parser.add_argument("--variant", choices=sorted(VARIANTS), default="walk",
                        help="which script (see the module docstring)")
    parser.add_argument("--video", action="store_true",
                        help="also write walk.gif (replay of the bag, PyBullet TinyRenderer)")
    parser.add_argument("--feedback", choices=sorted(FEEDBACK), default="sole",
                        help="robot-side feedback: the Online Balancer, the sole feedback "
                             "alone (default), or none (open-loop playback)")
    parser.add_argument("--model-error", choices=["none", "realistic"], default="none",
                        help="simulated robot different from the model (model_error.py)")
    parser.add_argument("--model-error-seed", type=int, default=0)
    parser.add_argument("--sim-param", action="append", default=[], type=sim_param,
                        metavar="NAME=VALUE", help="set an h7_sim_bridge parameter (repeat), "
                        "e.g. balancer.damping_gain=0.005")
    parser.add_argument("--param", action="append", default=[], type=node_param,
                        metavar="NODE:NAME=VALUE", help="set any walking node's parameter "
                        "(repeat), e.g. footprint_planner:tracking.tracking_time=1.0")
    parser.add_argument("--live", nargs="?", type=int, const=8765, default=None,
                        metavar="PORT", help="serve the run to Foxglove on ws://127.0.0.1:PORT "
                        "(default 8765)")
    parser.add_argument("--view", action="store_true",
                        help="show the run in a browser (meshcat; the address is printed)")
    parser.add_argument("--domain-id", type=domain_id_arg, default=None,
                        help="ROS_DOMAIN_ID for the run (default: a random one in 1..100; "
                             "choose one of your own beside other runs)")
    args = parser.parse_args(argv)
    scenario, modules = VARIANTS[args.variant]
    if args.commands:
        try:
            scenario = scenario_from_commands(args.commands)
        except ValueError as exc:
            parser.error(str(exc))
    elif args.short:
        scenario = {"walk": SHORT_SCENARIO, "upper_body": UPPER_BODY_SHORT_SCENARIO}.get(
            args.variant, scenario)
    params = sim_params(args.feedback, args.model_error, args.model_error_seed)
    params["h7_sim_bridge"].update(dict(args.sim_param))
    for node, name, value in args.param:
        params.setdefault(node, {})[name] = value
    summary = run(scenario, args.out, record=not args.no_record or args.video, gui=args.gui,
                  modules=modules, video=args.video, live_port=args.live, view=args.view,
                  extra_params=params, domain_id=args.domain_id)
    keys = ("fell", "steps_walked", "distance_m", "yaw_rad", "updates_accepted",
            "updates_rejected", "zmp_desired_vs_measured_rms_mm", "zmp_inside_support_share",
            "generation_time_ms_max", "real_time_factor", "video")
    print(json.dumps({k: summary.get(k) for k in keys}))
    tt, at = summary.get("torso_tracking", {}), summary.get("arm_tracking", {})
    print(json.dumps({"torso_error_max_deg": [tt.get(f"{n}_error_max_deg")
                                              for n in ("roll", "pitch", "yaw")],
                      "arm_measured_error_max_rad": at.get("measured_error_max_rad"),
                      "executed_arm_step_max_rad": at.get("executed_arm_step_max_rad"),
                      "payload_generation": summary.get("payload_generation"),
                      "payload_carried": summary.get("payload_carried")}))
    return 1 if summary.get("fell", True) else 0


if __name__ == "__main__":
    sys.exit(main())
