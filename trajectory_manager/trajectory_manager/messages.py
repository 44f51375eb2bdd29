"""ROS messages of the trajectory manager node, to and from the cores' arrays (ROS side).

``trajectory_arrays`` reads a JointTrajectory answer and ``path_arrays`` its desired ZMP or
root path; ``chunk_message``, ``balancer_reference_message``, ``measured_soles_message``,
``executed_message``, ``zmp_message`` and ``diagnostics`` build what the node publishes;
``status`` a diagnostic_msgs status. Layouts: docs/interfaces.md.
"""

import array

import numpy as np
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, PoseStamped
from h7_description import JOINT_NAMES
from nav_msgs.msg import Path
from sensor_msgs.msg import JointState
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from walking_common.messages import seconds_to_stamp as to_stamp
from walking_common.messages import stamp_to_seconds as to_sec

from .errors import MalformedTrajectory
from .leg_odometry import SIDES, SOLE_FRAMES, matrix_to_quat

LEVEL_BYTES = {"OK": DiagnosticStatus.OK, "WARN": DiagnosticStatus.WARN,
               "ERROR": DiagnosticStatus.ERROR, "STALE": DiagnosticStatus.STALE}


def darray(row):
    """float64 numpy row -> array('d') (the fast path of rclpy's sequence<double> setter)."""
    out = array.array("d")
    out.frombytes(np.ascontiguousarray(row, dtype=np.float64).tobytes())
    return out


def trajectory_arrays(msg, max_points):
    """JointTrajectory -> (start [s], names, time_from_start (N,), positions, velocities).

    Raises MalformedTrajectory on ragged or oversized point lists.
    """
    points = msg.points
    n = len(points)
    if n > max_points:
        raise MalformedTrajectory("samples", n, f"more than max_trajectory_points={max_points}")
    width = len(msg.joint_names)
    for label in ("positions", "velocities"):
        lengths = {len(getattr(p, label)) for p in points}
        if lengths and lengths != {width}:
            raise MalformedTrajectory("shape", sorted(lengths)[0],
                                      f"{label} per point, expected {width}")
    tfs = np.array([to_sec(p.time_from_start) for p in points], dtype=float)
    pos = np.array([p.positions for p in points], dtype=float).reshape(n, width)
    vel = np.array([p.velocities for p in points], dtype=float).reshape(n, width)
    return to_sec(msg.header.stamp), list(msg.joint_names), tfs, pos, vel


def chunk_message(chunk, stream):
    """JointTrajectory of a reference chunk (streaming.Chunk): the points ``stream``
    (StreamParams) sends, time_from_start in whole ticks."""
    tick_ns = int(round(stream.tick * 1e9))
    points = []
    for k in stream.point_ticks(chunk.times.shape[0]):
        sec, nsec = divmod(k * tick_ns, 1_000_000_000)
        points.append(JointTrajectoryPoint(
            positions=darray(chunk.positions[k]), velocities=darray(chunk.velocities[k]),
            time_from_start=Duration(sec=sec, nanosec=nsec)))
    return JointTrajectory(header=Header(stamp=to_stamp(chunk.times[0])),
                           joint_names=list(JOINT_NAMES), points=points)


def balancer_reference_message(times, zmp):
    """/balancer/reference: the desired ZMP (N, 3) [m] in the planned base_link frame at
    ``times`` (N,) [s] (rows that are not finite are left out; None when none is)."""
    ok = np.isfinite(zmp).all(axis=1)
    if not ok.any():
        return None
    msg = Path(header=Header(stamp=to_stamp(times[0]), frame_id="base_link"))
    for t, zk in zip(times[ok], zmp[ok]):
        ps = PoseStamped(header=Header(stamp=to_stamp(t), frame_id="base_link"))
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = (float(v) for v in zk)
        ps.pose.orientation.w = 1.0
        msg.poses.append(ps)
    return msg


def measured_soles_message(est, stamp):
    """/walking/measured_soles (nav_msgs/Path, docs/interfaces.md) of a SoleEstimate: poses[0]
    the stance sole, poses[1] the other (frame_id l_sole / r_sole), poses[2] base_link; all in
    odom, stamped with the /joint_states sample ``stamp``."""
    out = Path()
    out.header.stamp = stamp
    out.header.frame_id = "odom"
    k = SIDES.index(est.stance)
    rows = [(SOLE_FRAMES[SIDES[k]], est.sole_positions[k], est.sole_rotations[k]),
            (SOLE_FRAMES[SIDES[1 - k]], est.sole_positions[1 - k], est.sole_rotations[1 - k]),
            ("base_link", est.base_position, est.base_rotation)]
    for frame, pos, rot in rows:
        ps = PoseStamped()
        ps.header.stamp = stamp
        ps.header.frame_id = frame
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = (float(v) for v in pos)
        o = ps.pose.orientation
        o.x, o.y, o.z, o.w = (float(v) for v in matrix_to_quat(rot))
        out.poses.append(ps)
    return out


def status(name, level, message, values):
    """DiagnosticStatus of ``level`` ("OK", "WARN", "ERROR", "STALE")."""
    return DiagnosticStatus(level=LEVEL_BYTES[level], name=name, message=message,
                            hardware_id="h7",
                            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])


def path_arrays(msg, columns):
    """(start [s], times (N,) [s], rows (N, len(columns))) of a Path answer: each pose's
    ``columns``, names of ``position.x``.. ``orientation.w``; raises ValueError/TypeError."""
    def value(pose, name):
        part, axis = name.split(".")
        return getattr(getattr(pose, part), axis)
    times = np.array([to_sec(p.header.stamp) for p in msg.poses], dtype=float)
    rows = np.array([[value(p.pose, c) for c in columns] for p in msg.poses],
                    dtype=float).reshape(-1, len(columns))
    return to_sec(msg.header.stamp), times, rows


#: path_arrays columns of the desired ZMP (x, y in odom) and of the root path (pose in odom).
ZMP_COLUMNS = ("position.x", "position.y")
ROOT_COLUMNS = ("position.x", "position.y", "position.z", "orientation.x", "orientation.y",
                "orientation.z", "orientation.w")


def executed_message(t, positions, velocities):
    """/walking/executed: the reference at ``t`` [s] (JOINT_NAMES order, rad, rad/s)."""
    return JointState(header=Header(stamp=to_stamp(t)), name=list(JOINT_NAMES),
                      position=darray(positions), velocity=darray(velocities))


def zmp_message(t, xy):
    """/zmp/desired: the desired ZMP (2,) [m] in odom at ``t`` [s]."""
    msg = PointStamped(header=Header(stamp=to_stamp(t), frame_id="odom"))
    msg.point.x, msg.point.y = float(xy[0]), float(xy[1])
    return msg


def diagnostics(t, statuses):
    """DiagnosticArray of ``statuses`` stamped ``t`` [s]."""
    return DiagnosticArray(header=Header(stamp=to_stamp(t)), status=list(statuses))
