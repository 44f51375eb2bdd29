"""The online cycle's plan handling that needs no ROS: the node's settings, the footprint plan
turned into the generator's steps, and the standing state (pattern_generator_node uses these;
the tests and bench/refusals.py use them without rclpy).

Times are sim time [s]; footprint plans are [(footprints.Footprint, landing time [s])] in odom.
"""

import math
from dataclasses import dataclass, replace

import numpy as np

import h7_description as h7

from .errors import PatternGeneratorError
from .footprints import Step
from .gait import LATE_MOVE, stopping_step
from .generator import standing_state
from .kinematics import forward_kinematics, load_robot_model
from .rotations import matrix_to_rpy

#: [rad] largest joint difference between the end of the last accepted trajectory and the pose
#: the manager executes (/walking/executed) for that end to stand for the robot: the manager's
#: own splice tolerance (trajectory_manager AcceptanceParams.max_position_jump), beyond which
#: an answer from that end would be dropped as discontinuous.
STANDING_POSE_TOLERANCE = 1e-3


@dataclass(frozen=True)
class NodeSettings:
    """Parameters of the node itself (SI)."""

    #: Share of each step cycle in double support; must match footprint_planner's.
    double_support_share: float = 0.2
    #: Torso posture commands are clamped to these magnitudes [rad] (roll, pitch, yaw offset).
    max_torso_roll: float = 0.2
    max_torso_pitch: float = 0.25
    max_torso_yaw: float = 0.3
    #: Heaviest payload accepted [kg].
    max_payload_mass: float = 3.0
    #: Footprint plans are refused unless they have at most this many landings and every
    #: walking step's cycle (recovered from the landing times) lies in this range [s]: the
    #: planner sends 3 landings with cycles 0.7-2.0 s; a plan outside would block the node
    #: for seconds and give a trajectory too long for the manager.
    max_footprints: int = 3
    min_step_cycle: float = 0.6
    max_step_cycle: float = 2.2
    #: Generation requests for a t2 further ahead of sim time than this are refused
    #: (future_request) [s]: the manager asks 0.25 s ahead.
    max_request_lead: float = 5.0
    #: Trajectories kept to connect to (the executing one and its successors).
    history: int = 8
    #: A plan request unanswered this long (wall time) is refused as no_footprints [s]; it is
    #: sent again every footprint_resend_wall [s] meanwhile (a request can be lost while the
    #: planner's subscription is still being discovered; answers to the same t2 are the same).
    footprint_timeout_wall: float = 1.0
    footprint_resend_wall: float = 0.2
    #: At most one log line per kind of warning in this period [s] (wall).
    log_throttle: float = 2.0
    #: Spacing of the published JointTrajectory points [s] (a multiple of generator.dt; the
    #: next connection and the end are always points). The manager samples cubic Hermite
    #: splines through positions and velocities: 20 ms leaves < 1e-4 rad of difference to
    #: the validated 5 ms grid and a 4x smaller message (a 2 s-cycle plan was 1100 points,
    #: 640 kB; a large message's lost fragment waits for the next DDS heartbeat, seconds).
    publish_period: float = 0.02
    #: Plan from the measured soles (/walking/measured_soles, the trajectory manager's leg
    #: odometry): the state at t2 is moved rigidly so that the sole planted from the request to
    #: t2 (the next swing foot) is where it is measured (connection.anchored_to). An estimate
    #: further than measured_soles_max_age [s, sim time] from the request (that sole has been
    #: on the floor for about 0.5 s or more at the request, 0.7 s cycle: an estimate 0.4 s
    #: old still measures it; the manager's 100 Hz stream lags the /clock under load, 0.31 s
    #: in a CI run at load 8-10), or a
    #: correction larger than max_sole_correction [m] / max_sole_correction_yaw [rad], is
    #: not used (the plan then continues the executing one's soles, as without an estimate).
    plan_from_measured_soles: bool = True
    measured_soles_max_age: float = 0.4
    max_sole_correction: float = 0.25
    max_sole_correction_yaw: float = 0.5
    #: A landing re-planned inside its step moves from the executing one by at most what the
    #: swing foot can still add at this acceleration [m/s^2] before its vertical landing
    #: (online.limited_landing_move); the planner's own bound (first_landing_max_shift) is
    #: per re-plan, and re-plans every 0.2 s added up to 15 cm, the last 4 cm of it 0.2 s
    #: before the touch-down.
    inside_step_swing_accel_max: float = 4.0
    #: Test hooks: hold every result back until sim time t2 + debug_publish_delay [s] (> 0 makes
    #: it late), and fail validation on purpose.
    debug_publish_delay: float = 0.0
    debug_force_invalid: bool = False


def parameter_groups():
    """The node's parameters as dataclass groups (``walking_common.parameters``):
    ``generator.*``, ``validation.*``, ``degrade.*`` and the node's own, unprefixed."""
    from .config import GeneratorConfig
    from .degrade import DegradeSettings
    from .validation import ValidationMargins

    return {"generator": GeneratorConfig, "validation": ValidationMargins,
            "degrade": DegradeSettings, "": NodeSettings}


def check_parameters(groups):
    """Raise ValueError for node parameters out of range, across groups (``groups``: the
    built ``parameter_groups()``)."""
    cfg, settings = groups["generator"], groups[""]
    if not (0.001 <= cfg.dt <= 0.05 and 1 <= cfg.max_iterations <= 50
            and cfg.dt <= settings.publish_period <= 1.0
            and 0.0 < settings.double_support_share < 0.6 and settings.history >= 2
            and settings.max_footprints >= 1
            and 0.0 < settings.min_step_cycle <= settings.max_step_cycle):
        raise ValueError("out of range: generator.dt in [0.001, 0.05], "
                         "max_iterations in [1, 50], double_support_share in (0, 0.6), "
                         "history >= 2, max_footprints >= 1, "
                         "0 < min_step_cycle <= max_step_cycle, "
                         "generator.dt <= publish_period <= 1")
    return groups


def step_cycles(footprints, t2, ds_share):
    """Step cycle [s] of every footprint [(Footprint, landing_time)] from the landing times
    (see steps_from_plan); raises PatternGeneratorError unless each is finite and > 0."""
    prev_landing, prev_cycle = t2, None
    cycles = []
    for _, landing in footprints:
        span = landing - prev_landing
        if prev_cycle is None:
            cycle = span / (1.0 - ds_share / 2.0)
        else:
            cycle = (span - ds_share * prev_cycle / 2.0) / (1.0 - ds_share / 2.0)
        if not (math.isfinite(cycle) and cycle > 0.0):
            raise PatternGeneratorError(f"landing times give a step cycle of {cycle} s")
        cycles.append(cycle)
        prev_landing, prev_cycle = landing, cycle
    return cycles


def steps_from_plan(footprints, t2, cfg, ds_share):
    """Steps for the generator from planned footprints [(Footprint, landing_time)].

    The planner times a step of cycle T from mid double support to mid double support
    (d T / 2 on both feet, (1 - d) T on one, landing at the end of that): the cycle of each
    walking step is recovered from the landing times, its single support is (1 - d) T and the
    double support after it d (T + T_next) / 2. The last footprint is the stopping step, whose
    timing is the generator's (GeneratorConfig.stopping_*, gait.stopping_step).
    """
    steps = []
    cycles = step_cycles(footprints, t2, ds_share)
    n = len(footprints)
    for k, (fp, _) in enumerate(footprints):
        if k == n - 1:
            steps.append(stopping_step(fp, cfg, steps[-1].single_support if steps else 0.0))
            continue
        cycle = cycles[k]
        nxt = cycles[k + 1] if k + 1 < n - 1 else cycle
        steps.append(Step(fp, (1.0 - ds_share) * cycle, ds_share * (cycle + nxt) / 2.0))
    return steps


def inside_step(traj, t2):
    """When the foot of the step under way at ``t2`` [s] lands [s], if ``t2`` is inside that
    step (in its single support, or in the double support before it that ``traj`` starts
    with); None when ``t2`` is after its landing (a step's connection time)."""
    first = next((ph for ph in traj.timeline.phases if ph.kind == "single"), None)
    if first is None or t2 - traj.start_time >= first.end - 1e-9:
        return None
    return traj.start_time + first.end


def retimed(footprints, landing_time):
    """Footprints [(Footprint, landing time [s])] with every landing time moved so that the
    first is ``landing_time`` [s] (a step re-planned while its foot swings lands when it
    was going to)."""
    shift = landing_time - footprints[0][1]
    return [(fp, t + shift) for fp, t in footprints]


#: Peak acceleration of smoothstep5 over a unit move in unit time (10 / sqrt(3)).
SMOOTHSTEP5_PEAK_ACCEL = 10.0 / math.sqrt(3.0)


def limited_landing_move(footprints, swing, vertical_share, accel_max):
    """A plan re-planned inside a step (``footprints`` [(Footprint, landing time [s])], the
    first the swinging foot's) with its landing's move from the executing one
    (``swing.landing``) limited to what the swing foot can still add at ``accel_max``
    [m/s^2]: the move runs along smoothstep5 until the vertical landing begins (or the
    touch-down, gait.LATE_MOVE), so over a time T it needs 5.77 d / T^2. The whole plan is
    shifted with the first landing, so the later steps keep their places relative to it.
    Returns (footprints, how much the move was cut [m])."""
    horizontal = (1.0 - vertical_share) * swing.duration - swing.elapsed
    if horizontal < LATE_MOVE:
        horizontal = swing.duration - swing.elapsed
    reach = accel_max * max(horizontal, 0.0) ** 2 / SMOOTHSTEP5_PEAK_ACCEL
    first = footprints[0][0]
    d = np.array([first.x - swing.landing.x, first.y - swing.landing.y])
    size = float(np.hypot(*d))
    if size <= reach:
        return footprints, 0.0
    cx, cy = d * (reach / size - 1.0)
    return [(replace(fp, x=fp.x + cx, y=fp.y + cy), t) for fp, t in footprints], size - reach


def publish_indices(traj, period):
    """Sample indices of ``traj`` sent on /walking/joint_trajectory: every
    round(period / dt)-th sample, the next connection time's and the last (so that the
    splice at the next connection and the final pose are exact samples), (M,) int."""
    n = traj.t.size
    every = max(1, int(round(period / traj.dt)))
    keep = [np.arange(0, n, every), [n - 1]]
    if traj.next_connection_time is not None:
        keep.append([traj.index_at(traj.next_connection_time)])
    return np.unique(np.concatenate(keep)).astype(int)


def standing_pose_agrees(traj, executed_q, tolerance=STANDING_POSE_TOLERANCE):
    """True unless the manager's executed pose ``executed_q`` (36,) [rad] (None: not known)
    differs from the last sample of ``traj`` by more than ``tolerance`` [rad] in a joint."""
    if executed_q is None:
        return True
    return float(np.abs(np.asarray(traj.q[-1], float) - executed_q).max()) <= tolerance


def standing_from_joints(t2, q):
    """Standing ConnectionState at ``t2`` [s] for joint positions ``q`` (36,) [rad] with both
    soles flat on the ground: the root at the origin of odom with yaw 0 and the roll and pitch
    that put the left sole flat (a generator that restarted knows the pose, not the place)."""
    model = load_robot_model()
    _, rot = forward_kinematics(model, np.zeros((1, 3)), np.eye(3)[None], q[None])
    sole = rot[0, model.body_index(h7.FOOT_LINKS["l"])]
    rpy = matrix_to_rpy(sole.T[None])[0]
    rpy[2] = 0.0
    return standing_state(t2, q=q, root_rpy=rpy)
