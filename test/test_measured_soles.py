"""Footprints from the measured soles, over DDS with every node a real process (issue 17).

The standing H7 is turned on the floor in the simulator by a torque about z on base_link
(100 N m for 0.1 s through /sim/external_wrench: 11 deg, each sole slides 1.5-2 cm; the
simulated floor has no spinning friction). The planned soles do not know it; the trajectory
manager's leg odometry (joints, IMU, sole forces; no ground truth) does. The walk that follows
must be planned from where the soles are: the plan request carries the soles as the simulator
has them (ground truth: /odom and the joints' forward kinematics), and the first landing is
where the planner wants it relative to the real stance sole. A second walk connects at mid
double support and must stay continuous while its feet are re-anchored.
Harness: bench/soak.py (System)."""

import math
import os
import sys

import numpy as np
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import JointState

import h7_description as hd
from h7_bringup.walking_demo import Segment, sim_params
from trajectory_manager.leg_odometry import SoleKinematics, yaw_of

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")
sys.path.insert(0, BENCH)

import soak  # noqa: E402

QUIET = (lambda *a: None)
#: The turn: a torque about z [N m] for 0.1 s (10 N m s) at script time TURN_AT [s], standing.
TORQUE, TURN_AT = 100.0, 1.0
SCENARIO = (Segment(3.0, label="stand"), Segment(5.0, 0.1, label="forward"),
            Segment(2.5, label="stop"))
NEUTRAL_WIDTH = 0.176   # [m] footprint_planner's neutral sole distance (FootGeometry.from_h7)


def _yaw(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _pose(ps):
    return np.array([ps.pose.position.x, ps.pose.position.y, _yaw(ps.pose.orientation)])


def _relative(base, pose):
    c, s = math.cos(base[2]), math.sin(base[2])
    d = pose[:2] - base[:2]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1],
                     math.remainder(pose[2] - base[2], 2 * math.pi)])


class Recorder:
    """Hook: turns the robot at TURN_AT, records the plan requests and footprints, and the
    ground-truth soles (/odom + forward kinematics of /joint_states) every sample."""

    def __init__(self):
        self.kin = SoleKinematics(open(hd.urdf_path()).read(), hd.JOINT_NAMES)
        self.pub = None
        self.turned = None
        self.requests = []      # (sim time received, Path)
        self.footprints = {}    # t2 ns -> Path
        self.odom = {}          # stamp ns -> (p (3,), R (3, 3))
        self.truth = []         # (t, {side: (x, y, yaw)})

    def __call__(self, system):
        mon = system.mon
        if self.pub is None:
            self.pub = mon.create_publisher(WrenchStamped, "/sim/external_wrench", 10)
            mon.create_subscription(Path, "/walking/plan_request",
                                    lambda m: self.requests.append((mon.now, m)), 10)
            mon.create_subscription(Path, "/walking/footprints", self._on_footprints, 10)
            mon.create_subscription(Odometry, "/odom", self._on_odom, 50)
            mon.create_subscription(JointState, "/joint_states", self._on_joints, 50)
        if self.turned is None and mon.t0 is not None and system.script_time >= TURN_AT:
            msg = WrenchStamped()
            msg.header.frame_id = "base_link"
            msg.wrench.torque.z = TORQUE
            self.pub.publish(msg)
            self.turned = mon.now

    @staticmethod
    def _ns(stamp):
        return stamp.sec * 1_000_000_000 + stamp.nanosec

    def _on_footprints(self, msg):
        # The first answer to each plan request. A re-plan inside a step (the manager's
        # regeneration_period) asks with that step's planner time, so its footprints come
        # with the same stamp.
        self.footprints.setdefault(self._ns(msg.header.stamp), msg)

    def _on_odom(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        self.odom[self._ns(msg.header.stamp)] = (np.array([p.x, p.y, p.z]),
                                                 hd.quaternion_matrix((q.x, q.y, q.z, q.w)))

    def _on_joints(self, msg):
        pose = self.odom.get(self._ns(msg.header.stamp))
        if pose is None or list(msg.name) != list(hd.JOINT_NAMES):
            return
        p, r = pose
        fk = self.kin.solve(np.array(msg.position))
        soles = {}
        for side in ("l", "r"):
            pb, rb = fk[f"{side}_sole"]
            pw = p + r @ pb
            soles[side] = np.array([pw[0], pw[1], yaw_of(r @ rb)])
        self.truth.append((self._ns(msg.header.stamp) * 1e-9, soles))

    def truth_at(self, t):
        """Ground-truth soles at the last sample at or before sim time t."""
        best = None
        for ts, soles in self.truth:
            if ts <= t + 1e-9:
                best = soles
        return best


def _run(tmp_path):
    hook = Recorder()
    params = sim_params("sole")
    params["h7_sim_bridge"]["external_wrench_duration"] = 0.1
    # The session's domain (conftest.py), so that a caller's ROS_DOMAIN_ID is kept.
    with soak.System(SCENARIO, str(tmp_path), params, log=QUIET,
                     domain_id=int(os.environ["ROS_DOMAIN_ID"])) as system:
        assert system.spin(hook=hook, wall_timeout=1200.0)
        summary = system.summary()
    return summary, hook, system


def test_a_stance_sole_turned_and_slid_on_the_floor_is_planned_from_where_it_is(tmp_path):
    summary, hook, system = _run(tmp_path)
    assert not summary["fell"], summary.get("fall_reasons")
    assert summary["node_crashes"] == 0
    assert hook.turned is not None
    start = hook.truth[0][1]
    walking = [(t, m) for t, m in hook.requests if t > hook.turned + 0.5]
    assert walking, "no plan request after the turn"
    # The first request that got footprints is the first walk's (from standing).
    answered = [(t, m) for t, m in walking if hook._ns(m.header.stamp) in hook.footprints
                and hook.footprints[hook._ns(m.header.stamp)].poses]
    assert answered, "no footprints after the turn"
    t_req, req = answered[0]
    assert req.header.frame_id == "standing"
    truth = hook.truth_at(t_req)
    swing_side, stance_side = (req.poses[k].header.frame_id[0] for k in (0, 1))
    # The simulator turned the robot: the soles slid and turned (else the test shows nothing).
    slid = max(np.hypot(*(truth[s][:2] - start[s][:2])) for s in ("l", "r"))
    turned = abs(math.remainder(truth["l"][2] - start["l"][2], 2 * math.pi))
    assert slid > 0.012 and turned > math.radians(5.0), (slid, math.degrees(turned))
    # The plan request carries the soles where they are, not where the plan had them (the
    # start): within a centimetre, and much closer than the start. The estimate cannot see
    # the part of a slide that the turn about the loads' centre does not explain (4-6.5 mm
    # in repeated runs).
    for k, side in ((0, swing_side), (1, stance_side)):
        got = _pose(req.poses[k])
        err = np.hypot(*(got[:2] - truth[side][:2]))
        moved = np.hypot(*(truth[side][:2] - start[side][:2]))
        yaw_err = abs(math.remainder(got[2] - truth[side][2], 2 * math.pi))
        assert err < 0.010 and err < 0.5 * moved and yaw_err < math.radians(0.5), (
            side, err, moved, math.degrees(yaw_err))
    # The first landing is placed relative to the real stance sole: straight ahead of it at
    # the neutral width, parallel (a 0.1 m/s walk, no turn commanded).
    fp = hook.footprints[hook._ns(req.header.stamp)]
    first = _pose(fp.poses[0])
    assert fp.poses[0].header.frame_id[0] == swing_side
    rel = _relative(truth[stance_side], first)
    sign = 1.0 if swing_side == "l" else -1.0
    assert abs(rel[1] - sign * NEUTRAL_WIDTH) < 0.008, rel
    assert abs(rel[2]) < math.radians(0.6), np.degrees(rel[2])
    assert -0.01 < rel[0] < 0.2, rel
    # And the robot really landed there (ground truth 0.1 s after the landing of the trajectory
    # generated for that plan, /walking/planned_footprints' stamp).
    key = hook._ns(req.header.stamp)
    assert key in system.mon.accepted_starts, "the walk from the measured soles was not taken"
    t_land, side, *planned = system.mon.landing_poses[key][0]
    assert side == swing_side and np.allclose(planned, first, atol=1e-9)
    # Re-plans of that step inside it (with regeneration inside a step) keep its soles, so the
    # landing moves by millimetres at most (the command is constant).
    (executed,) = [lp for lp in system.mon.executed_landings() if abs(lp[0] - t_land) < 1e-6]
    assert executed[1] == swing_side, executed
    assert np.hypot(*(np.array(executed[2:4]) - first[:2])) < 0.005, (executed, first)
    landed = hook.truth_at(t_land + 0.1)[swing_side]
    assert np.hypot(*(landed[:2] - first[:2])) < 0.01, (landed, first)
    # The walk then continued over connected trajectories re-anchored on the measured soles:
    # every splice stayed continuous in what the robot executes.
    assert summary["updates_accepted"] >= 4, summary["updates_accepted"]
    assert summary["splice_position_jump_max_rad"] < 1e-6
    assert summary["splice_velocity_jump_max_rad_s"] < 0.01
    used = summary["plans_from_measured_soles"]
    # At most the first plan may come before the generator's first estimate (discovery).
    assert used["none_before_first_use"] <= 1, used
    assert (used["used"] + used["inside_step"] + used["none_before_first_use"]
            >= summary["updates_accepted"]), used
    assert set(used["not_used"]) <= {"none"}, used
    assert used["not_used"].get("none", 0) == used["none_before_first_use"], used
