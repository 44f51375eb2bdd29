"""The generated trajectory and the state it hands over at a connection time."""

from dataclasses import dataclass, field

import numpy as np

import h7_description as h7


@dataclass(frozen=True)
class Trajectory:
    """A generated whole-body trajectory on a uniform grid (all arrays share N samples).

    t: (N,) absolute times [s], t[0] = the connection time it starts at; dt [s].
    q, qd: (N, 36) joint angles [rad] and velocities [rad/s], h7_description.JOINT_NAMES order.
    root_pos, root_vel: (N, 3) base_link position [m] and velocity [m/s] in odom;
    root_rpy: (N, 3) roll, pitch, yaw [rad] (rotation Rz(yaw) Ry(pitch) Rx(roll));
    root_rot: (N, 3, 3).
    soles: dict side -> (N, 4) sole x, y, z [m], yaw [rad] in odom.
    zmp_desired, zmp: (N, 2) desired and multibody ZMP [m] in odom.
    support: (N,) int8, 0 double, 1 left foot supports, 2 right foot supports.
    ik_ok: (N,) True where both legs reach their soles.
    next_connection_time: absolute time [s] of the mid double support after the first step
    (where the next trajectory connects), or None when the trajectory is only a stop.
    upper_body_target: (U,) the upper-body goal [rad] this trajectory moves to (without any
    periodic motion); upper_body_wave: (N, U) the periodic motion in its upper-body joints
    (zeros without one): the next trajectory continues the rest when the goal stays the same.
    zmp_held: (H, 2) multibody ZMP [m] of the last pose held after the stop
    (generator.HELD_POSE_DURATION) as the generator evaluated it, or None.
    zmp_shift: (N, 2) [m] the part of zmp_desired that the bumps after the start add (the
    start's from standing, a stop's from t2, and the rest of the executing trajectory's), or
    None: a trajectory connected before it ends carries the rest (ConnectionState.zmp_shift).
    """

    t: np.ndarray
    dt: float
    q: np.ndarray
    qd: np.ndarray
    root_pos: np.ndarray
    root_vel: np.ndarray
    root_rpy: np.ndarray
    root_rot: np.ndarray
    soles: dict
    zmp_desired: np.ndarray
    zmp: np.ndarray
    support: np.ndarray
    ik_ok: np.ndarray
    next_connection_time: float
    steps: tuple
    timeline: object
    zmp_error_history: tuple
    generation_time_s: float
    torso_posture: np.ndarray
    upper_body_target: np.ndarray
    payload: tuple = ()
    trajectory_id: str = ""
    connected_to: str = ""
    upper_body_wave: np.ndarray = None
    zmp_held: np.ndarray = None
    zmp_shift: np.ndarray = None
    joint_names: tuple = h7.JOINT_NAMES
    info: dict = field(default_factory=dict)

    @property
    def start_time(self):
        return float(self.t[0])

    @property
    def end_time(self):
        return float(self.t[-1])

    @property
    def duration(self):
        return float(self.t[-1] - self.t[0])

    @property
    def iterations(self):
        return len(self.zmp_error_history) - 1

    @property
    def zmp_error(self):
        """|desired - multibody ZMP| per sample (N,) [m]."""
        return np.linalg.norm(self.zmp_desired - self.zmp, axis=1)

    @property
    def zmp_error_held(self):
        """|final desired - multibody ZMP| (H,) [m] over the pose held after the stop (empty
        when not evaluated)."""
        if self.zmp_held is None:
            return np.zeros(0)
        return np.linalg.norm(self.zmp_held - self.zmp_desired[-1], axis=1)

    def index_at(self, time):
        """Index of the sample at absolute ``time`` [s] (must be on the grid)."""
        k = int(round((time - self.t[0]) / self.dt))
        if not 0 <= k < self.t.size or abs(self.t[0] + k * self.dt - time) > 1e-6:
            raise ValueError(f"time {time} is not a sample of [{self.t[0]}, {self.t[-1]}]")
        return k


@dataclass(frozen=True)
class SwingUnderWay:
    """A single support under way at a connection time (a connection inside a step).

    side: the swinging foot 'l'/'r'; elapsed, duration: time [s] since the lift-off and the
    whole single support; lift_off, landing: Footprints it left and will land on (the
    executing plan's); path: (M, 4) the executing trajectory's swing sole x, y, z [m], yaw
    [rad] in odom from the connection time to the landing, both included (its grid). A new
    trajectory continues that path exactly and moves the landing by a smooth offset that
    starts with zero velocity and acceleration (gait.sole_trajectories).
    """

    side: str
    elapsed: float
    duration: float
    lift_off: object
    landing: object
    path: np.ndarray


@dataclass(frozen=True)
class ConnectionState:
    """What a new trajectory must continue at its start time (paper section 2.3).

    time: absolute connection time t2 [s].
    root_pos/root_vel/root_acc: (3,) base_link in odom [m, m/s, m/s^2];
    root_rpy/root_rpy_rate/root_rpy_acc: (3,) [rad, rad/s, rad/s^2].
    q/qd/qdd: (36,) joints [rad, rad/s, rad/s^2].
    feet: {'l': Footprint, 'r': Footprint} planted at t2 (inside a step: the swing foot's
    lift-off footprint).
    next_swing: the foot that swings first in the new trajectory (inside a step: the one
    swinging).
    ds_elapsed, ds_duration: double support under way at t2 [s] (None when standing or inside
    a step). swing: the SwingUnderWay when t2 is inside a single support, else None.
    ds_zmp_from: (2,) [m] where the desired ZMP of that double support started (None: the
    next swing foot's sole centre, as at a connection after a landing).
    zmp_shift: (M, 2) [m] the executing trajectory's bump in its desired ZMP from t2 on (same
    grid, up to its last non-zero sample), or None: the new desired ZMP adds it, so that it
    starts where the executing one is and goes on as the torso was planned for.
    previous_next_landing: the executing trajectory's plan for that swing (Figure 3b's P) or None.
    upper_body_goal: (U,) the executing trajectory's upper-body goal [rad]; planned_q: (M, 36)
    its joints from t2 on (same grid) and upper_body_wave: (M, U) the periodic motion in their
    upper-body part: a trajectory with the same goal continues that plan instead of starting
    the move again, so that its ZMP agrees with what the executing torso path was planned for.
    """

    time: float
    root_pos: np.ndarray
    root_vel: np.ndarray
    root_acc: np.ndarray
    root_rpy: np.ndarray
    root_rpy_rate: np.ndarray
    root_rpy_acc: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    feet: dict
    next_swing: str
    ds_elapsed: float = None
    ds_duration: float = None
    previous_next_landing: object = None
    trajectory_id: str = ""
    upper_body_goal: np.ndarray = None
    planned_q: np.ndarray = None
    upper_body_wave: np.ndarray = None
    swing: SwingUnderWay = None
    ds_zmp_from: np.ndarray = None
    zmp_shift: np.ndarray = None

    @property
    def standing(self):
        return self.ds_elapsed is None and self.swing is None
