"""ROS messages of the simulator bridge, to and from the backend's arrays (ROS side).

``chunk_arrays`` reads a reference chunk (trajectory_msgs/JointTrajectory), ``path_samples``
the balancer's reference (nav_msgs/Path); ``state_messages`` builds a tick's sensor topics from
an ``observation.Observation``; ``correction_message`` the balancer's correction;
``fall_status``, ``contacts_status`` (``change_statuses``: those of a tick's changes) and
``status`` (of a servo_loop.Status) the /diagnostics entries. Every stamp is the tick's
simulated time in integer nanoseconds, written exactly. Layouts: docs/interfaces.md.
"""

import math

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, JointState

import h7_description as hd

from .errors import InvalidReference
from .observation import SIDES


def stamp(msg_stamp, ns):
    """Set a builtin_interfaces/Time to ``ns`` [ns] (exact: no float on the way)."""
    msg_stamp.sec, msg_stamp.nanosec = divmod(int(ns), 1_000_000_000)


def kv(key, value):
    return KeyValue(key=key, value=str(value))


def seconds(t):
    """builtin_interfaces Time or Duration -> [s]."""
    return t.sec + 1e-9 * t.nanosec


def chunk_arrays(msg):
    """(start [s] of the header stamp, names, time_from_start (N,), positions (N, k),
    velocities (N, k) or None) of a reference chunk; raises InvalidReference on an empty or
    ragged one."""
    names = list(msg.joint_names)
    pts = msg.points
    k = len(names)
    if not pts:
        raise InvalidReference("chunk has no points")
    if any(len(pt.positions) != k for pt in pts):
        raise InvalidReference(f"chunk point positions lengths "
                               f"{sorted({len(pt.positions) for pt in pts})} != {k} "
                               f"joint names")
    nv = {len(pt.velocities) for pt in pts}
    if nv not in ({0}, {k}):
        raise InvalidReference(f"chunk point velocities lengths {sorted(nv)} != {k}")
    q = np.array([pt.positions for pt in pts], dtype=float)
    dq = np.array([pt.velocities for pt in pts], dtype=float) if nv == {k} else None
    tfs = np.array([seconds(pt.time_from_start) for pt in pts])
    return seconds(msg.header.stamp), names, tfs, q, dq


def path_samples(msg):
    """(times (M,) [s] of the header stamps, positions (M, 3) [m]) of a nav_msgs/Path."""
    times = np.array([seconds(p.header.stamp) for p in msg.poses], dtype=float)
    points = np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z]
                       for p in msg.poses], dtype=float).reshape(-1, 3)
    return times, points


def state_messages(obs, ns):
    """(JointState, Imu, [WrenchStamped left, right], PointStamped or None, Odometry) of one
    observation at ``ns`` [ns]; no ZMP without load on the feet."""
    js = JointState()
    stamp(js.header.stamp, ns)
    js.name = list(hd.JOINT_NAMES)
    js.position = obs.joint_positions.tolist()
    js.velocity = obs.joint_velocities.tolist()
    js.effort = obs.joint_efforts.tolist()

    imu = Imu()
    stamp(imu.header.stamp, ns)
    imu.header.frame_id = hd.IMU_FRAME
    (imu.orientation.x, imu.orientation.y, imu.orientation.z,
     imu.orientation.w) = obs.imu_orientation.tolist()
    (imu.angular_velocity.x, imu.angular_velocity.y,
     imu.angular_velocity.z) = obs.imu_angular_velocity.tolist()
    (imu.linear_acceleration.x, imu.linear_acceleration.y,
     imu.linear_acceleration.z) = obs.imu_linear_acceleration.tolist()

    wrenches = []
    for k, s in enumerate(SIDES):
        w = WrenchStamped()
        stamp(w.header.stamp, ns)
        w.header.frame_id = hd.SOLE_FRAMES[s]
        w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = obs.sole_forces[k].tolist()
        (w.wrench.torque.x, w.wrench.torque.y,
         w.wrench.torque.z) = obs.sole_torques[k].tolist()
        wrenches.append(w)

    zmp = None
    if obs.zmp_valid:
        zmp = PointStamped()
        stamp(zmp.header.stamp, ns)
        zmp.header.frame_id = "odom"
        zmp.point.x, zmp.point.y, zmp.point.z = obs.zmp.tolist()

    od = Odometry()
    stamp(od.header.stamp, ns)
    od.header.frame_id = "odom"
    od.child_frame_id = hd.BASE_LINK
    pose = od.pose.pose
    pose.position.x, pose.position.y, pose.position.z = obs.base_position.tolist()
    (pose.orientation.x, pose.orientation.y, pose.orientation.z,
     pose.orientation.w) = obs.base_orientation.tolist()
    # nav_msgs/Odometry: the twist is expressed in child_frame_id (base_link).
    rot = hd.quaternion_matrix(obs.base_orientation)
    v, w_ = rot.T @ obs.base_linear_velocity, rot.T @ obs.base_angular_velocity
    tw = od.twist.twist
    tw.linear.x, tw.linear.y, tw.linear.z = v.tolist()
    tw.angular.x, tw.angular.y, tw.angular.z = w_.tolist()
    return js, imu, wrenches, zmp, od


def correction_message(correction, columns, ns):
    """What the balancer added to the joints of ``columns`` [rad] (JointState)."""
    js = JointState()
    stamp(js.header.stamp, ns)
    js.name = [hd.JOINT_NAMES[i] for i in columns]
    js.position = correction[columns].tolist()
    return js


def fall_status(name, fall, time_s):
    """The ``name: fall`` status of a change of the fall state (fall.FallStatus)."""
    st = DiagnosticStatus(name=name, hardware_id="h7")
    if fall.fallen:
        st.level = DiagnosticStatus.ERROR
        st.message = "fallen: " + "; ".join(fall.reasons)
    else:
        st.level = DiagnosticStatus.OK
        st.message = "standing again"
    st.values = [kv("time", f"{time_s:.3f}"), kv("root_drop_m", f"{fall.root_drop:.4f}"),
                 kv("tilt_deg", f"{math.degrees(fall.tilt):.2f}")]
    return st


def contacts_status(name, contacts, time_s):
    """The ``name: contacts`` status: ``contacts`` = (ground links other than the feet,
    leg self-collision pairs)."""
    st = DiagnosticStatus(name=name, hardware_id="h7")
    st.level = DiagnosticStatus.WARN if any(contacts) else DiagnosticStatus.OK
    st.message = "unexpected contacts" if any(contacts) else "only soles on the ground"
    st.values = [kv("time", f"{time_s:.3f}"),
                 kv("ground_links_other_than_feet", ",".join(contacts[0])),
                 kv("leg_self_collisions", ",".join(f"{a}/{b}" for a, b in contacts[1]))]
    return st


def change_statuses(node_name, fall, contacts, time_s):
    """The ``fall`` and ``contacts`` statuses of the changes of a tick (None: unchanged)."""
    return ([] if fall is None else [fall_status(f"{node_name}: fall", fall, time_s)]) + (
        [] if contacts is None else [contacts_status(f"{node_name}: contacts", contacts,
                                                     time_s)])


def balancer_values(out, model_error, pushes):
    """The balancer's entries of the status (online_balancer output, or None when off); while
    it is switched on or off the state says the ramp's weight."""
    if out is None or out.weight == 0.0:
        return [kv("balancer", "off")]
    state = "on" if out.healthy else "holding (bad measurement)"
    if out.weight < 1.0:
        state += f" (switching, weight {out.weight:.2f})"
    return [kv("balancer", state),
            kv("dcm_error_mm", np.round(1e3 * out.dcm_error, 1).tolist()),
            kv("zmp_command_offset_mm", np.round(1e3 * out.zmp_command_offset, 1).tolist()),
            kv("foot_damping_deg", np.round(np.degrees(out.foot_damping), 2).tolist()),
            kv("posture_deg", np.round(np.degrees(out.posture), 2).tolist()),
            kv("force_difference_mm", round(1e3 * out.force_difference, 2)),
            kv("model_error", model_error),
            kv("pushes", pushes)]


def status(name, s):
    """The ``name: status`` entry of a servo_loop.Status ``s``."""
    st = DiagnosticStatus(name=name, hardware_id="h7", level=DiagnosticStatus.OK,
                          message="waiting for references" if s.waiting else "running")
    end = s.references_until
    st.values = [kv("mode", s.mode), kv("sim_time", f"{s.sim_time:.3f}"),
                 kv("real_time_factor", f"{s.real_time_factor:.3f}"),
                 kv("tick_cost_ms", f"{1e3 * s.tick_cost:.3f}"),
                 kv("references_until", "" if end is None else f"{end:.3f}"),
                 kv("chunks_accepted", s.chunks_accepted),
                 kv("chunks_rejected", s.chunks_rejected),
                 kv("payload", s.payload),
                 kv("sole_feedback_offset_deg",
                    np.round(np.degrees(s.sole_feedback_offsets), 2).tolist()),
                 *balancer_values(s.balancer, s.model_error, s.pushes),
                 kv("fallen", s.fallen)]
    return st
