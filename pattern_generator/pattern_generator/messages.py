"""ROS messages of the pattern generator node, built from the cores' outputs (ROS side).

``plan_request_message`` (a PlanAsk), ``trajectory_message`` (the joint points),
``path_message`` (desired ZMP or root path), ``footprints_message`` (the landings) and
``status`` (the trajectory info and diagnostics). Layouts: docs/interfaces.md. Positions in
odom [m], times [s], angles [rad].
"""

from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from walking_common.messages import quaternion_from_rpy, seconds_to_stamp

import h7_description as h7

from .online import publish_indices
from .online_generator import SOLE_SIDES, TRAJECTORY_STATUS

SIDE_SOLES = {v: k for k, v in SOLE_SIDES.items()}
#: Period [s] of the desired ZMP and torso path samples published with each trajectory (the
#: manager resamples them at its own rates).
PATH_SAMPLE_PERIOD = 0.02


def stamp_ns(stamp):
    """builtin_interfaces Time -> integer nanoseconds (exact: the plan requests' key)."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def status(level, values, name=TRAJECTORY_STATUS, message=""):
    """DiagnosticStatus of ``level``: the core's int (0 OK, 1 WARN, 2 ERROR) or the byte."""
    if isinstance(level, int):
        level = bytes([level])
    st = DiagnosticStatus(level=level, name=name, hardware_id="h7", message=message)
    st.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
    return st


def _pose(frame, stamp, x, y, yaw):
    ps = PoseStamped()
    ps.header.frame_id = frame
    ps.header.stamp = stamp
    ps.pose.position.x, ps.pose.position.y = x, y
    quaternion_from_rpy(ps.pose.orientation, yaw)
    return ps


def plan_request_message(ask):
    """/walking/plan_request of a PlanAsk: stamp = its key [ns], the soles to plan from."""
    stamp = seconds_to_stamp(ask.key * 1e-9)
    req = Path()
    req.header.stamp = stamp
    req.header.frame_id = ask.frame
    req.poses = [_pose(SIDE_SOLES[side], stamp, x, y, yaw) for side, x, y, yaw in ask.poses]
    return req


def trajectory_message(traj, publish_period):
    """/walking/joint_trajectory of a generated trajectory: every ``publish_period`` [s]."""
    jt = JointTrajectory()
    jt.header.stamp = seconds_to_stamp(traj.start_time)
    jt.header.frame_id = "odom"
    jt.joint_names = list(h7.JOINT_NAMES)
    rel = traj.t - traj.t[0]
    for k in publish_indices(traj, publish_period):
        ns = int(round(rel[k] * 1e9))
        jt.points.append(JointTrajectoryPoint(
            positions=traj.q[k].tolist(), velocities=traj.qd[k].tolist(),
            time_from_start=Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)))
    return jt


def footprints_message(traj):
    """/walking/planned_footprints: each step's landing, stamped with its touch-down time."""
    fp = Path()
    fp.header.stamp = seconds_to_stamp(traj.start_time)
    fp.header.frame_id = "odom"
    singles = [ph for ph in traj.timeline.phases if ph.kind == "single"]
    fp.poses = [_pose(SIDE_SOLES[st.footprint.side], seconds_to_stamp(traj.start_time + ph.end),
                      st.footprint.x, st.footprint.y, st.footprint.yaw)
                for st, ph in zip(traj.steps, singles)]
    return fp


def path_message(traj, xyz, rpy=None):
    """nav_msgs/Path of positions (N, 2 or 3) [m] in odom, with roll, pitch, yaw (N, 3) [rad]
    when given, one sample every PATH_SAMPLE_PERIOD."""
    every = max(1, int(round(PATH_SAMPLE_PERIOD / traj.dt)))
    out = Path()
    out.header.stamp = seconds_to_stamp(traj.start_time)
    out.header.frame_id = "odom"
    for k in range(0, traj.t.size, every):
        ps = PoseStamped()
        ps.header.frame_id = "odom"
        ps.header.stamp = seconds_to_stamp(traj.t[k])
        ps.pose.position.x = float(xyz[k, 0])
        ps.pose.position.y = float(xyz[k, 1])
        ps.pose.position.z = float(xyz[k, 2]) if xyz.shape[1] > 2 else 0.0
        if rpy is not None:
            quaternion_from_rpy(ps.pose.orientation, rpy[k, 2], rpy[k, 0], rpy[k, 1])
        else:
            ps.pose.orientation.w = 1.0
        out.poses.append(ps)
    return out
