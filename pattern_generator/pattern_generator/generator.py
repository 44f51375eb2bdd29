"""The fast generation method that follows the desired ZMP (paper section 3), for 3-step
online trajectories connected to the executing one (sections 2.3, 4.1).

One call to ``PatternGenerator.generate`` runs, on a uniform sample grid:
  1. the timeline, desired ZMP and swing-foot trajectories from the steps (gait.py);
  2. the initial motion: torso posture through the mid double supports, upper-body joints,
     a first horizontal torso path (the linear inverted pendulum solved with the same banded
     solver: COM - (z_c/g) COM'' = desired ZMP), the torso height kept under the hip-height
     limit h <= sqrt(l0^2 - a^2) (Figure 4); everything blended from the connection state;
  3. leg joints by analytic IK, the multibody ZMP of every link (Eq. 1), and the correction of
     Eqs. 4-6 added to the torso's horizontal path, repeated until the mean and the largest
     ZMP error are below their tolerances or the iteration cap is reached (the hip-height
     limit is evaluated again on the torso path of the first correction).
No Python loop runs over samples: every stage works on whole (N, ...) arrays.
"""

import time as _time
from dataclasses import dataclass, replace

import numpy as np
from scipy.ndimage import minimum_filter1d, uniform_filter1d

import h7_description as h7

from .config import GeneratorConfig
from .footprints import Footprint, wrap_angle
from .gait import build_timeline, desired_zmp, sample_times, sole_trajectories
from .kinematics import (com_positions, forward_kinematics, frame_positions, leg_bodies,
                         load_robot_model)
from .leg_ik import LegIK
from .link_terms import (LinkTerms, first_derivative_last, rigid_spin, root_angular_velocity,
                         second_derivative_last)
from .multibody_zmp import GRAVITY, PointMass, first_derivative
from .profiles import bump7, piecewise_smooth, smoothstep5, transition
from .rotations import rpy_to_matrix, yaw_to_matrix
from .stage_timer import StageTimer
from .tridiagonal import solve_correction
from .trajectory import ConnectionState, Trajectory

LEG_COLUMNS = {
    "l": np.array([h7.JOINT_NAMES.index(n) for n in h7.LEFT_LEG]),
    "r": np.array([h7.JOINT_NAMES.index(n) for n in h7.RIGHT_LEG]),
}
UPPER_BODY_JOINTS = tuple(n for n in h7.JOINT_NAMES if n not in h7.LEFT_LEG + h7.RIGHT_LEG)
#: The most steps a stop plan has (the planner's closing step and the stopping step); a plan
#: that walks on has three.
STOP_PLAN_STEPS = 2
UPPER_COLUMNS = np.array([h7.JOINT_NAMES.index(n) for n in UPPER_BODY_JOINTS])
#: An upper-body move to a new target takes GeneratorConfig.upper_body_move_duration, or longer
#: where needed for its peak speed (15/8 of the mean speed for the quintic smoothstep), plus
#: that of a periodic motion, to stay below this share of each joint's velocity limit: the
#: validation refuses a trajectory past the limit (right_hand_raised -> arms_down, 2.6 rad on
#: the shoulder, would need 4.9 rad/s in 1 s against 3 rad/s), and the blend from the
#: connection state adds a little on top.
UPPER_BODY_SPEED_SHARE = 0.8
#: The pose at the end of a trajectory is held (by the trajectory manager) after the stop;
#: the ZMP error is evaluated over this long a held pose too [s] (held_pose_zmp_error).
HELD_POSE_DURATION = 0.5
#: Held samples the iterations evaluate (the second difference's one-sided stencil at the
#: end spans 4); the last of them is weighted for the rest of HELD_POSE_DURATION.
HELD_SAMPLES = 4
#: The iterations also stop when a correction divides the mean ZMP error by less than
#: 1 / this: the error is then what the boundary conditions leave (after 0.7 s steps, a few
#: samples at the connection that the executing trajectory's state fixes), which more
#: iterations cannot remove.
STALLED_RATIO = 0.8
#: Upper-body postures whose rigid-body constants are kept (_rigid_upper_body).
RIGID_CACHE_SIZE = 16
#: Peak speed of smoothstep5 over its mean (d/ds of 10 s^3 - 15 s^4 + 6 s^5 at s = 1/2).
SMOOTHSTEP5_PEAK = 15.0 / 8.0


@dataclass(frozen=True)
class UpperBody:
    """The root's and upper body's part of Eq. 1 (PatternGenerator._upper_body_cache)."""

    mass: float
    s: np.ndarray
    sdd: np.ndarray
    t: np.ndarray
    hdot: np.ndarray


class PatternGenerator:
    """Generates dynamically stable walking trajectories of the H7 (ROS-free)."""

    def __init__(self, config=None):
        self.cfg = config or GeneratorConfig()
        self.model = load_robot_model()
        self.ik = {s: LegIK(s) for s in ("l", "r")}
        g = h7.leg_geometry()
        self.l0 = self.cfg.leg_length_ratio * g.max_hip_to_ankle
        self.hip_offset = {s: g.hip_for(s) for s in ("l", "r")}
        self.ankle_to_sole = np.array(g.ankle_to_sole)
        self.masses = self.model.masses
        self.inertias = np.stack([b.inertia for b in self.model.bodies])
        self.foot_body = {s: self.model.body_index(h7.FOOT_LINKS[s]) for s in ("l", "r")}
        self.legs = leg_bodies(self.model)
        # The root and every body not in a leg, in topological order (root first).
        self.upper = [i for i in range(len(self.model.bodies)) if i not in set(self.legs)]
        self.leg_terms = LinkTerms(self.model, self.legs)
        self._rigid_cache = {}
        self.upper_terms = LinkTerms(self.model, self.upper[1:])
        lt = self.leg_terms
        names = [self.model.bodies[b].name for b in lt.order]
        self._hip_rows = [lt.slot[self.model.body_index(f"{s}_hip_roll_link")] for s in "lr"]
        self._ankle_rows = [lt.slot[self.model.body_index(f"{s}_ankle_link")] for s in "lr"]
        self._leg_side = np.array(["lr".index(n[0]) for n in names])
        # Links from the ankle down stay with the sole.
        below = {f"{s}_{n}" for s in "lr" for n in ("ankle_link", "foot_link", "toe_link")}
        self._leg_above_ankle = np.array([0.0 if n in below else 1.0 for n in names])[:, None]
        # COM of the whole robot relative to base_link in the reset pose (root frame): the
        # offset between the pendulum's mass point and the torso in the first guess.
        q = h7.reset_pose_array()[None]
        pos, rot = forward_kinematics(self.model, np.zeros((1, 3)), np.eye(3)[None], q)
        com = com_positions(self.model, pos, rot)[0]
        self.com_offset = (self.masses[:, None] * com).sum(0) / self.masses.sum()
        self.hip_z_offset = self.hip_offset["l"][2]
        lower, upper, vmax = h7.joint_limit_arrays()[:3]
        self.upper_lower, self.upper_upper = lower[UPPER_COLUMNS], upper[UPPER_COLUMNS]
        self.upper_vmax = vmax[UPPER_COLUMNS]

    # ----------------------------------------------------------------------------------
    def generate(self, connection, steps, torso_posture=(0.0, 0.0, 0.0),
                 upper_body_target=None, upper_body_motion=None, payload=()):
        """Generate the trajectory that continues ``connection`` (a ConnectionState).

        steps: sequence of footprints.Step (the commanded step, one more, the stopping step).
        torso_posture: (3,) roll, pitch [rad] of the torso and its yaw offset from the feet,
        reached at the mid double supports. upper_body_target: (22,) angles [rad] of the
        UPPER_BODY_JOINTS (arms, fingers, neck) to move to, default: keep the current ones.
        upper_body_motion: optional callable(t (N,) absolute [s]) -> (N, 22) added to the
        target (for example a periodic arm swing). payload: PointMass objects carried.
        Returns a Trajectory starting at connection.time.
        """
        t_wall = _time.perf_counter()
        clock = StageTimer()
        cfg, dt = self.cfg, self.cfg.dt
        posture = np.asarray(torso_posture, float)
        if posture.shape != (3,) or not np.all(np.isfinite(posture)):
            raise ValueError(f"torso_posture must be 3 finite angles, got {torso_posture!r}")
        standing_zmp = self.com_of(connection)[:2] if connection.standing else None
        tl = build_timeline(connection.feet, connection.next_swing, steps, cfg,
                            connection.ds_elapsed, connection.ds_duration, standing_zmp,
                            connection.swing, connection.ds_zmp_from)
        t = sample_times(tl, dt)
        n = t.size
        zmp_des, support = desired_zmp(tl, t)
        carried = np.zeros((n, 2))     # the executing trajectory's bump, going on (see below)
        if connection.zmp_shift is not None:
            m = min(n, len(connection.zmp_shift))
            carried[:m] = connection.zmp_shift[:m]
            zmp_des = zmp_des + carried
        soles = sole_trajectories(tl, connection.feet, t, cfg)
        sole_rot = {s: yaw_to_matrix(soles[s][:, 3]) for s in soles}
        clock.lap("timeline")

        rpy = self._posture(t, tl, connection, posture)
        root_rot = rpy_to_matrix(rpy)
        q = np.zeros((n, len(h7.JOINT_NAMES)))
        q[:, UPPER_COLUMNS], upper_wave, upper_goal = self._upper_body(
            t, connection, upper_body_target, upper_body_motion)
        clock.lap("initial_motion")
        root_xy = self._initial_xy(t, connection, zmp_des, root_rot)
        root_z = self._height(t, connection, root_xy, root_rot, soles, sole_rot)
        clock.lap("initial_torso")

        # The stop ends at rest with the COM above the final desired ZMP, the centre of the
        # feet. The iterations run on the grid extended by the pose held after the end
        # (``hold`` samples repeating the last one), whose ZMP equations ask for exactly that;
        # and, since the planned ZMP alone does not let the pendulum come to rest from any
        # state, the desired ZMP adds a bump7 over the rest after the stop's last ZMP
        # transfer (inside the wide double-support polygon, 0 again at the end), solved with
        # the correction: it takes what is left of the walk's momentum, and the walk before
        # it is left as planned. A shift of the final ZMP to wherever the COM came to rest
        # instead (a smoothstep5 to a constant) left every stop standing 25-29 mm towards
        # its last stance foot (83 mm after 2.0 s steps), off the centre the planner aims the
        # stop at; the bump peaks 49-65 mm towards the other foot, inside its sole, given
        # the rest of at least cfg.stopping_min_rest (bench.connected_case: stops after
        # 0.05-0.2 m steps of 0.7-2.0 s).
        # From standing the start is the same problem the other way round: the robot is at
        # rest with its COM above its ZMP, and the COM can only start moving if the ZMP first
        # steps the other way. The planned ZMP alone (from the COM projection to the support
        # foot along smoothstep5) does not let it: its position and velocity are those of
        # rest, the pendulum's divergent component with them. So during the first double
        # support the desired ZMP adds a second shift along bump7 (0 at the start, where the
        # standing robot's ZMP is its COM projection, and 0 again when the foot lifts),
        # solved with the correction: the least-squares system is then square, every ZMP
        # equation is met, and the desired ZMP stays a fixed profile the iterations converge
        # to (a blend into whatever ZMP the motion gave instead converged at about 0.8 per
        # iteration, towards an impulsive start).
        # A one-step stop connected from walking (the command went to zero) has the same
        # problem: the torso's position and velocity at t2 carry the walk's divergent
        # component, which the stop's ZMP alone cannot take. Without a shift the error sat at
        # the start (1.1-5.7 mm mean, 4-23 mm at t2 from 0.1-0.25 m/s) and no iteration
        # removed it. So at a connection in double support the desired ZMP of a one-step
        # plan adds the same bump7 from t2 to the stopping landing: 0 at t2 (continuous with
        # the executing trajectory), inside the double support and then the stance sole
        # (5-30 mm for those stops), bounded by stop_zmp_shift_max. Plans that walk on keep
        # the plain correction. A two-step stop (the planner's closing step, then the
        # stopping step) gets the same bump to its first landing: its closing step is
        # shortened towards the rest, so the torso has to stop a step earlier than the
        # executing plan's (0.56-0.98 mm mean, 4-7 mm max with the closing step 5-10 cm
        # short; with the bump 0.08-0.15 mm, shifts of 6-9 mm). Plans that walk on do not
        # get it: given the same bump, a step-cycle change at t2 moved the desired ZMP 13-40
        # mm for the whole first single support, inside the narrow stance sole, and the
        # 10-minute soak fell 3 s after one (0.72 -> 1.98 s with 1.4 kg in the hands). The
        # planner instead starts a new cycle with a plan's second step.
        # A plan connected inside a step (regeneration) whose landings moved has the same
        # problem in single support: the torso's position and velocity there carry the
        # executing plan's landings, and the pendulum cannot reach the moved ones on the
        # stance sole's ZMP alone (a 3 cm move 0.64 s into a 1 s step: 1.7 mm mean, 15 mm
        # max at the connection, as in the demo's re-plans after a command change). Its
        # desired ZMP adds the same bump7 from the connection to the end of the double support
        # after the landing, bounded (with what it carries) by inside_step_zmp_shift_max:
        # 0.10-0.14 mm mean with a shift of 2-22 mm on the stance sole (test_pg_inside_step),
        # and next to nothing when the landings stay.
        # A connection made while the executing trajectory's own bump is under way (in the
        # double support from standing: regeneration) carries the rest of that bump as it
        # was solved (``carried``): without it the desired ZMP jumped by it at the
        # connection (up to 70 mm early in the start's double support: 6.7 mm mean, 83 mm
        # max after it).
        hold_total = int(round(HELD_POSE_DURATION / dt)) if cfg.boundary_fixed_samples == 2 else 0
        # Past the finite-difference stencils every held sample is the same static pose: the
        # grid carries HELD_SAMPLES of them, the last standing (by its weight) for the rest.
        hold = min(hold_total, HELD_SAMPLES)

        def held(x):
            return np.concatenate([x, np.repeat(x[-1:], hold, axis=0)])

        ne = n + hold
        last = tl.phases[-1]
        te = dt * np.arange(ne)
        # The profiles of the shifts (ne, P): the bump over the final rest, then, from
        # standing, the bump over the first double support.
        profiles = [np.zeros(ne)]
        if hold and last.kind == "double" and last.ramp_end is not None:
            # Over the rest after the last transfer, and at least as long as a transfer (after
            # long steps the stop's single support leaves almost no rest).
            begin = max(last.start, min(last.ramp_end, t[-1] - cfg.stopping_zmp_transfer))
            profiles[0] = bump7((te - begin) / (t[-1] - begin))
        stop_bump = (hold and not connection.standing and len(steps) <= STOP_PLAN_STEPS
                     and len(tl.phases) > 1 and tl.phases[0].kind == "double")
        inside_bump = (hold and not connection.standing and len(tl.phases) > 1
                       and tl.phases[0].kind == "single")
        bump_limit = None
        if hold and connection.standing:
            profiles.append(bump7(te / tl.phases[0].end))
        elif stop_bump:
            profiles.append(bump7(te / tl.phases[1].end))
            bump_limit = cfg.stop_zmp_shift_max
        elif inside_bump:
            profiles.append(bump7(te / tl.phases[1].end))
            # The bound is on the sum with what is carried: re-plans every 0.2 s while the
            # command ramps move the landings the same way each time, and their bumps added
            # up past the stance sole's edge (a fall in the exact-model soak).
            carried_peak = float(np.hypot(carried[:, 0], carried[:, 1]).max()) if n else 0.0
            bump_limit = max(0.0, cfg.inside_step_zmp_shift_max - carried_peak)
        profiles = np.column_stack(profiles)
        shift = np.zeros((profiles.shape[1], 2))  # (P, 2) [m]
        root_rot_e, q_e = held(root_rot), held(q)
        soles_e = {s: held(soles[s]) for s in soles}
        sole_rot_e = {s: held(sole_rot[s]) for s in sole_rot}
        zmp_plan_e = held(zmp_des)
        weight = np.ones(ne)
        if hold:
            weight[-1] = hold_total - hold + 1
        point_masses = tuple(payload)
        rot_c = np.ascontiguousarray(root_rot_e.transpose(1, 2, 0))  # (3, 3, N + H)
        w_root = root_angular_velocity(rot_c, dt)
        cache = self._upper_body_cache(rot_c, w_root, q_e, point_masses)
        clock.lap("upper_body_kinematics")
        per_iteration = []
        errors = []
        fixed = cfg.boundary_fixed_samples
        prepared = self.ik["l"].stack_prepared(
            self.ik["r"], *(self.ik[s].prepare(root_rot_e, soles_e[s][:, :3], sole_rot_e[s])
                            for s in ("l", "r")))
        for it in range(cfg.max_iterations + 1):
            start = clock._last
            root_pos = np.column_stack([held(root_xy), held(root_z)])
            res = self.ik["l"].solve_prepared(prepared, np.concatenate([root_pos, root_pos]))
            q_e[:, LEG_COLUMNS["l"]], q_e[:, LEG_COLUMNS["r"]] = res.q[:ne], res.q[ne:]
            ik_ok = res.ok[:ne] & res.ok[ne:]
            clock.lap("ik")
            zmp_e, terms = self._zmp(root_pos, rot_c, w_root, q_e, point_masses, cache, clock)
            zmp_des_e = zmp_plan_e + profiles @ shift
            e = zmp_des_e - zmp_e
            error = np.linalg.norm(e[:n], axis=1)
            errors.append(float(error.mean()))
            stalled = len(errors) > 1 and errors[-1] > STALLED_RATIO * errors[-2]
            # A plan the legs cannot follow (no IK solution) can leave non-finite values:
            # stop, the validation refuses the result.
            broken = not np.isfinite(errors[-1])
            converged = errors[-1] < cfg.zmp_tolerance and error.max() < cfg.zmp_max_tolerance
            if converged or it == cfg.max_iterations or stalled or broken:
                per_iteration.append(clock.lap("eq1") - start)
                break
            k, alpha = self._sensitivity(*terms)
            if not (np.isfinite(k).all() and np.isfinite(alpha).all()):
                per_iteration.append(clock.lap("eq1") - start)
                break
            clock.lap("eq1")
            if hold:
                x_e, s_e = solve_correction(k, e, dt, fixed, held=hold, shift=profiles,
                                            alpha=alpha, weights=weight)
                root_xy = root_xy + x_e[:n]
                shift = shift + s_e
                if bump_limit is not None:
                    shift[1] = _clamp_norm(shift[1], bump_limit)
            else:
                root_xy = root_xy + solve_correction(k[:n], e[:n], dt, fixed,
                                                     alpha=alpha[:n])
            clock.lap("solve")
            if it == 0:
                # The first correction moves the torso by centimetres from the first guess the
                # height limit was computed for: near the end of long steps that left a leg
                # out of reach (no IK solution, knee speeds far past the limit). Once is
                # enough; later corrections are millimetres, and a fixed height lets the last
                # iterations converge on the same model.
                root_z = self._height(t, connection, root_xy, root_rot, soles, sole_rot)
                clock.lap("torso_height")
            per_iteration.append(clock._last - start)
        q = q_e[:n]
        zmp, zmp_des, ik_ok = zmp_e[:n], zmp_des_e[:n], ik_ok[:n]

        root_pos = np.column_stack([root_xy, root_z])
        traj = Trajectory(
            t=connection.time + t, dt=dt, q=q, qd=_velocity(q, connection.q, connection.qd,
                                                            connection.qdd, dt),
            root_pos=root_pos, root_vel=_velocity(root_pos, connection.root_pos,
                                                  connection.root_vel, connection.root_acc, dt),
            root_rpy=rpy,
            root_rot=root_rot, soles=soles, zmp_desired=zmp_des, zmp=zmp, support=support,
            ik_ok=ik_ok,
            next_connection_time=(None if tl.next_connection is None
                                  else connection.time + tl.next_connection),
            steps=tuple(steps), timeline=tl, zmp_error_history=tuple(errors),
            generation_time_s=_time.perf_counter() - t_wall, torso_posture=posture,
            upper_body_target=upper_goal, payload=point_masses,
            connected_to=connection.trajectory_id,
            upper_body_wave=upper_wave,
            zmp_held=np.concatenate([zmp_e[n:], np.repeat(zmp_e[-1:], hold_total - hold, 0)]),
            zmp_shift=carried + profiles[:n, 1:] @ shift[1:])
        clock.lap("output")
        traj.info["stage_cpu_s"] = dict(clock.seconds)
        traj.info["iteration_cpu_s"] = per_iteration
        # The peak of the final rest's bump added to the desired ZMP [m].
        traj.info["final_zmp_bump_m"] = shift[0]
        # The peak of the first bump added to the desired ZMP [m]: from standing the start's,
        # connected the connection's.
        traj.info["start_zmp_shift_m"] = shift[1] if shift.shape[0] > 1 else np.zeros(2)
        return traj

    def held_pose_zmp(self, traj, duration=HELD_POSE_DURATION):
        """Multibody ZMP (N + H, 2) [m] of ``traj`` followed by its last pose held for
        ``duration`` [s] (H samples), as the trajectory manager holds it after the stop:
        Eq. 1's central differences then run across the end instead of one-sided ones, so a
        torso still accelerating at the end shows (its ZMP jumps to the COM projection)."""
        h = int(round(duration / traj.dt))

        def held(x):
            return np.concatenate([x, np.repeat(x[-1:], h, axis=0)])

        root_pos, root_rot, q = held(traj.root_pos), held(traj.root_rot), held(traj.q)
        rot_c = np.ascontiguousarray(root_rot.transpose(1, 2, 0))
        w_root = root_angular_velocity(rot_c, traj.dt)
        cache = self._upper_body_cache(rot_c, w_root, q, tuple(traj.payload))
        return self._zmp(root_pos, rot_c, w_root, q, tuple(traj.payload), cache)[0]

    def held_pose_zmp_error(self, traj, duration=HELD_POSE_DURATION):
        """|final desired ZMP - multibody ZMP| (H,) [m] over the held pose after ``traj``'s
        stop (held_pose_zmp)."""
        zmp = self.held_pose_zmp(traj, duration)[traj.t.size:]
        return np.linalg.norm(zmp - traj.zmp_desired[-1], axis=1)

    def com_of(self, state):
        """Whole-body centre of mass (3,) [m] in odom of a ConnectionState's configuration."""
        rot = rpy_to_matrix(np.asarray(state.root_rpy, float)[None])
        pos, rot = forward_kinematics(self.model, np.asarray(state.root_pos)[None], rot,
                                      np.asarray(state.q)[None])
        com = com_positions(self.model, pos, rot)[0]
        return (self.masses[:, None] * com).sum(0) / self.masses.sum()

    # ----------------------------------------------------------------------------------
    def _upper_body_cache(self, rot, w_root, q, point_masses):
        """What Eq. 1 needs of the root and every body that is not a leg (plus the point
        masses carried on them): during the iterations they only translate with the root,
        so their part of Eq. 1 reduces to sums computed once per generation.

        With r_i = p + c_i (p the root position, c_i the offset of body i's COM from it):
          sum m_i (z_i'' + g) x_i - m_i z_i x_i''
            = M ((p_z'' + g) p_x - p_z p_x'') + (p_z'' + g) S_x + p_x S_z'' - p_z S_x''
              - p_x'' S_z + T_x,
        S = sum m_i c_i, T_x = sum m_i (c_iz'' c_ix - c_iz c_ix'') (likewise for y); the
        finite differences are linear, so this is exact on the sample grid.
        Returns UpperBody(mass, S (3, N), S'' (3, N), T (2, N), Hdot (3, N)).
        """
        dt = self.cfg.dt
        n = q.shape[0]
        if np.all(q[:, UPPER_COLUMNS] == q[:1, UPPER_COLUMNS]):
            return self._rigid_upper_body(rot, w_root, q[0], point_masses)
        qt = np.ascontiguousarray(q.T)
        pos, prot, com, spin = self.upper_terms.evaluate(
            np.zeros((3, n)), rot, w_root, qt, first_derivative_last(qt, dt))
        spin = spin + rigid_spin(rot, self.inertias[0], w_root)
        root_com = np.einsum("imn,m->in", rot, self.model.bodies[0].com)
        coms = [root_com[None], com]
        masses = [self.masses[:1], self.upper_terms.masses]
        for p in point_masses:
            if p.body in self.upper_terms.slot:
                r = self.upper_terms.slot[p.body]
                off = np.asarray(p.offset, float)
                coms.append((pos[r] + np.einsum("imn,m->in", prot[r], off))[None])
                masses.append([p.mass])
        com = np.concatenate(coms)
        m = np.concatenate(masses)[:, None, None]
        acc = second_derivative_last(com, dt)
        s = (m * com).sum(0)
        t = np.stack([(m[:, 0] * (acc[:, 2] * com[:, j] - com[:, 2] * acc[:, j])).sum(0)
                      for j in (0, 1)])
        return UpperBody(float(m.sum()), s, second_derivative_last(s, dt), t,
                         first_derivative_last(spin, dt))

    def _rigid_upper_body(self, rot, w_root, q0, point_masses):
        """_upper_body_cache when no upper-body joint moves (fixed arm posture): the upper
        body is then one rigid body turning with the root, c_i = R c_i0, and its sums are
        3 x 3 products per sample: S = R sum m_i c_i0, T from J = sum m_i c_i0 c_i0^T
        (sum m_i c_iz'' c_ix = (R'' J R^T)_zx), the spin R I_c R^T w with
        I_c = sum R_i0 I_i R_i0^T (the points' own motion is in S and T). The same numbers
        as the general path, up to rounding."""
        dt = self.cfg.dt
        key = (q0[UPPER_COLUMNS].tobytes(),
               tuple((p.body, np.asarray(p.offset, float).tobytes(), p.mass)
                     for p in point_masses))
        if key not in self._rigid_cache:
            if len(self._rigid_cache) >= RIGID_CACHE_SIZE:
                self._rigid_cache.clear()
            self._rigid_cache[key] = self._rigid_constants(q0, point_masses)
        mass, s0, j, inertia = self._rigid_cache[key]
        s = np.einsum("imn,m->in", rot, s0)
        rdd = second_derivative_last(rot, dt)
        jr = np.einsum("bd,cdn->bcn", j, rot)                             # J R^T
        a = np.einsum("abn,bcn->acn", rdd, jr)                            # R'' J R^T
        t = np.stack([a[2, 0] - a[0, 2], a[2, 1] - a[1, 2]])
        hdot = first_derivative_last(rigid_spin(rot, inertia, w_root), dt)
        return UpperBody(mass, s, np.einsum("imn,m->in", rdd, s0), t, hdot)

    def _rigid_constants(self, q0, point_masses):
        """(mass, sum m c0 (3,), J (3, 3), I_c (3, 3)) of the rigid upper body in the root
        frame for the joint angles q0 (36,) (_rigid_upper_body; cached per posture, since
        online the arm posture seldom changes)."""
        one = np.zeros((3, 1))
        qt = q0[:, None]
        pos, prot, com, _ = self.upper_terms.evaluate(one, np.eye(3)[:, :, None], one, qt,
                                                     np.zeros_like(qt))
        coms = [self.model.bodies[0].com[None], com[:, :, 0]]
        masses = [self.masses[:1], self.upper_terms.masses]
        inertia = self.inertias[0].copy()
        for b in self.upper_terms.order:
            r = prot[self.upper_terms.slot[b], :, :, 0]
            inertia += r @ self.inertias[b] @ r.T
        for p in point_masses:
            if p.body in self.upper_terms.slot:
                r = self.upper_terms.slot[p.body]
                coms.append((pos[r, :, 0] + prot[r, :, :, 0] @ np.asarray(p.offset, float))[None])
                masses.append([p.mass])
        c0 = np.concatenate(coms)                                  # (B, 3) root frame
        m = np.concatenate(masses)
        s0 = (m[:, None] * c0).sum(0)
        j = (m[:, None, None] * c0[:, :, None] * c0[:, None, :]).sum(0)
        return float(m.sum()), s0, j, inertia

    def _zmp(self, root_pos, rot, w_root, q, point_masses, upper, clock=None):
        """Multibody ZMP (N, 2) of the whole robot: the legs' links (and point masses carried
        on them) one by one, the rest through ``upper``; and what _sensitivity needs."""
        dt = self.cfg.dt
        p = np.ascontiguousarray(root_pos.T)
        qt = np.ascontiguousarray(q.T)
        pos, prot, com, spin = self.leg_terms.evaluate(p, rot, w_root, qt,
                                                       first_derivative_last(qt, dt))
        m = m0 = self.leg_terms.masses
        extra = [(pos[r] + np.einsum("imn,m->in", prot[r], np.asarray(pm.offset, float)), pm.mass)
                 for pm in point_masses
                 for r in [self.leg_terms.slot.get(pm.body)] if r is not None and r > 0]
        if extra:
            com = np.concatenate([com, np.stack([c for c, _ in extra])])
            m = np.concatenate([m, [mass for _, mass in extra]])
        if clock is not None:
            clock.lap("leg_kinematics")
        acc = second_derivative_last(com, dt)
        hdot = upper.hdot + first_derivative_last(spin, dt)
        pdd = second_derivative_last(p, dt)
        mc = m[:, None]
        fz = mc * (acc[:, 2] + GRAVITY)                       # (B, N)
        mz = mc * com[:, 2]
        gz = pdd[2] + GRAVITY
        s, sdd = upper.s, upper.sdd
        den = fz.sum(0) + upper.mass * gz + sdd[2]
        num = []
        for j in (0, 1):
            num.append((fz * com[:, j]).sum(0) - (mz * acc[:, j]).sum(0)
                       + upper.mass * (gz * p[j] - p[2] * pdd[j]) + gz * s[j] + p[j] * sdd[2]
                       - p[2] * sdd[j] - pdd[j] * s[2] + upper.t[j])
        zmp = np.stack([(num[0] - hdot[1]) / den, (num[1] + hdot[0]) / den], axis=1)
        return zmp, (pos, com, fz, mz, gz, den, p, upper, len(m0))

    def _sensitivity(self, pos, com, fz, mz, gz, den, p, upper, n_links):
        """Eq. 5's coefficients (k (N,), alpha (N,)) for the Newton-like step, from what
        _zmp computed (its second result).

        The upper body moves by the torso offset x_e, a leg link by the share f of it that
        its COM height gives between the fixed ankle and the hip (the soles stay where they
        are), so the ZMP moves by alpha x_e - k x_e'' with alpha = sum m f (z'' + g) / den
        and k = sum m f z / den (Eq. 5 is f = 1 everywhere: alpha = 1)."""
        z_hip = pos[self._hip_rows, 2]                                  # (2, N)
        z_ankle = pos[self._ankle_rows, 2]
        span = (z_hip - z_ankle)[self._leg_side]
        span = np.where(np.abs(span) > 1e-6, span, 1e-6)       # a leg folded flat: f = 0 or 1
        f = np.clip((com[:n_links, 2] - z_ankle[self._leg_side]) / span, 0.0, 1.0) \
            * self._leg_above_ankle
        if com.shape[0] > n_links:
            f = np.concatenate([f, np.ones((com.shape[0] - n_links, f.shape[1]))])
        alpha = ((f * fz).sum(0) + upper.mass * gz + upper.sdd[2]) / den
        k = ((f * mz).sum(0) + upper.mass * p[2] + upper.s[2]) / den
        return k, alpha

    def _posture(self, t, tl, conn, posture):
        """Torso roll, pitch, yaw (N, 3): commanded values at the mid double supports, yaw
        following the mean yaw of the feet plus the commanded offset."""
        times = [0.0, self.cfg.posture_delay]
        values = [conn.root_rpy.copy(), conn.root_rpy.copy()]
        prev_yaw = conn.root_rpy[2]
        for tk, feet in zip(tl.mid_double_support, tl.feet_at_knots):
            mean_yaw = feet["l"].yaw + 0.5 * float(wrap_angle(feet["r"].yaw - feet["l"].yaw))
            yaw = prev_yaw + float(wrap_angle(mean_yaw + posture[2] - prev_yaw))
            prev_yaw = yaw
            times.append(tk)
            values.append([posture[0], posture[1], yaw])
        target = piecewise_smooth(t, times, values)
        return transition(t, conn.root_rpy, conn.root_rpy_rate, conn.root_rpy_acc, target,
                          self.cfg.transition_duration)

    def _upper_body(self, t, conn, target, motion):
        start = conn.q[UPPER_COLUMNS]
        wave = None if motion is None else np.asarray(motion(conn.time + t), float)
        # The connection state already holds the executing trajectory's periodic offset at
        # t2 (when it had the same motion): the move to the target starts from the posture
        # without it, so that start + motion is continuous instead of doubling the offset.
        base = start if wave is None else start - wave[0]
        goal = base if target is None else np.asarray(target, float)
        if goal.shape != start.shape or not np.all(np.isfinite(goal)):
            raise ValueError(f"upper_body_target must be {start.shape[0]} finite angles")
        if wave is not None and (wave.shape != (t.size, start.shape[0])
                                 or not np.all(np.isfinite(wave))):
            raise ValueError(f"upper_body_motion must give ({t.size}, {start.shape[0]}) finite "
                             f"angles, got shape {wave.shape}")
        cfg = self.cfg
        speed = UPPER_BODY_SPEED_SHARE * self.upper_vmax
        if wave is not None and t.size > 1:
            speed = speed - np.abs(np.diff(wave, axis=0)).max(0) / (t[1] - t[0])
        # The move covers goal - base when the connection state holds the same periodic
        # offset, goal - start when it holds none: plan for the longer.
        planned = self._continued_upper_body(t, conn, goal)
        if planned is not None:
            path = planned
        else:
            distance = np.maximum(np.abs(goal - base), np.abs(goal - start))
            need = SMOOTHSTEP5_PEAK * distance / np.maximum(speed, 1e-6)
            duration = max(cfg.upper_body_move_duration, float(need.max(initial=0.0)))
            s = smoothstep5((t - cfg.upper_body_delay) / duration)[:, None]
            path = base + s * (goal - base)
        wave = np.zeros_like(path) if wave is None else wave
        # (A continued plan comes with the executing trajectory's wave, of the same width.)
        m = 0 if planned is None else min(conn.upper_body_wave.shape[0], t.size)
        if planned is not None and np.allclose(conn.upper_body_wave[:m], wave[:m], rtol=0.0,
                                               atol=1e-12):
            # The executing plan itself (same goal, same periodic motion): no blend needed,
            # and a blend would add the difference of its one-sided derivative estimates.
            q = path + wave
        else:
            q = transition(t, start, conn.qd[UPPER_COLUMNS], conn.qdd[UPPER_COLUMNS],
                           path + wave, cfg.transition_duration)
        # Several reset-pose joints sit exactly on a limit: keep the rounding of the blend
        # (1e-15 rad) from stepping past it.
        q = np.clip(q, self.upper_lower, self.upper_upper)
        return q, wave, goal.copy()

    def _continued_upper_body(self, t, conn, goal):
        """The executing trajectory's upper-body plan (without periodic motion) from t2 on,
        when it moves to the same goal, held at its end (blended into the goal); else None.

        Restarting a move that is under way (a new delay and smoothstep from the current
        posture) changes the arms' motion the executing torso path was planned for, and the
        new trajectory then starts with a ZMP error it cannot remove: the torso's position
        and velocity at t2 are fixed, and with them its divergent motion."""
        if (conn.planned_q is None or conn.upper_body_wave is None
                or conn.upper_body_goal is None or conn.planned_q.shape[0] < 3
                or conn.upper_body_wave.shape != (conn.planned_q.shape[0], goal.shape[0])
                or not np.allclose(conn.upper_body_goal, goal, rtol=0.0, atol=1e-9)):
            return None
        plan = conn.planned_q[:, UPPER_COLUMNS] - conn.upper_body_wave
        m = min(plan.shape[0], t.size)
        path = np.empty((t.size, goal.shape[0]))
        path[:m] = plan[:m]
        if m < t.size:
            # Past the executing plan's end, its last state blended into the (constant) goal.
            # The tail can be a single sample (a stop connected to a stop that ends one sample
            # earlier), so the blend starts from that last sample, not from the tail's first.
            dt = self.cfg.dt
            # One-sided second-order differences: the blend's start continues a quadratic
            # plan exactly.
            v = (3 * plan[m - 1] - 4 * plan[m - 2] + plan[m - 3]) / (2 * dt)
            a = (plan[m - 1] - 2 * plan[m - 2] + plan[m - 3]) / (dt * dt)
            rest = np.broadcast_to(goal, (t.size - m + 1, goal.shape[0]))
            path[m:] = transition(t[m - 1:], plan[m - 1], v, a, rest,
                                  self.cfg.transition_duration,
                                  target_rates=(np.zeros_like(goal), np.zeros_like(goal)))[1:]
        return path

    def _initial_xy(self, t, conn, zmp_des, root_rot):
        """First guess of the torso's horizontal path: the linear inverted pendulum of the
        whole robot's COM following the desired ZMP, starting from the connection state and
        ending at rest above the final desired ZMP."""
        offset = np.einsum("nij,j->ni", root_rot, self.com_offset)[:, :2]
        z_c = self.cfg.hip_height + self.ankle_to_sole[2] * -1 - self.hip_z_offset \
            + self.com_offset[2]
        k = np.full(t.size, z_c / GRAVITY)
        target = np.tile(zmp_des[-1] - offset[-1], (t.size, 1))
        base = transition(t, conn.root_pos[:2], conn.root_vel[:2], conn.root_acc[:2], target,
                          t[-1])
        dt = self.cfg.dt
        acc = np.gradient(np.gradient(base, dt, axis=0, edge_order=2), dt, axis=0,
                          edge_order=2)
        rhs = zmp_des - offset - (base - k[:, None] * acc)
        return base + solve_correction(k, rhs, dt, fixed=2)

    def _height(self, t, conn, root_xy, root_rot, soles, sole_rot):
        """Torso height (N,): nominal, kept below the hip-height limit of each leg, blended
        from the connection state."""
        cfg = self.cfg
        nominal = -self.ankle_to_sole[2] + cfg.hip_height - self.hip_z_offset
        limit = np.full(t.size, nominal)
        for s in ("l", "r"):
            hip = np.einsum("nij,j->ni", root_rot, self.hip_offset[s])
            ankle = soles[s][:, :3] - np.einsum("nij,j->ni", sole_rot[s], self.ankle_to_sole)
            a = np.linalg.norm(root_xy + hip[:, :2] - ankle[:, :2], axis=1)
            h = np.sqrt(np.maximum(self.l0 ** 2 - a ** 2, 0.0))
            limit = np.minimum(limit, ankle[:, 2] + h - hip[:, 2])
        w = max(1, int(round(cfg.hip_height_window / cfg.dt)) | 1)
        # A running minimum then a running mean of the same width never exceeds the limit.
        smooth = uniform_filter1d(minimum_filter1d(limit, w, mode="nearest"), w,
                                  mode="nearest")
        z = transition(t, conn.root_pos[2:3], conn.root_vel[2:3], conn.root_acc[2:3],
                       smooth[:, None], cfg.transition_duration)
        return z[:, 0]


def _velocity(x, x0, v0, a0, dt):
    """Central-difference velocity (N, D) of samples x, through the connection: the sample
    before the start is the executing trajectory's, x0 - v0 dt + a0 dt^2 / 2 (exactly the
    sample its central differences v0, a0 came from)."""
    v = first_derivative(x, dt)
    before = np.asarray(x0) - np.asarray(v0) * dt + 0.5 * np.asarray(a0) * dt * dt
    v[0] = (x[1] - before) / (2 * dt)
    return v


def standing_state(time=0.0, q=None, root_pos=None, root_rpy=(0.0, 0.0, 0.0), feet=None):
    """ConnectionState of the robot standing still (defaults: the reset pose at the origin of
    odom, soles on the ground)."""
    q = h7.reset_pose_array() if q is None else np.asarray(q, float)
    model = load_robot_model()
    rpy = np.asarray(root_rpy, float)
    if root_pos is None:
        pos, rot = forward_kinematics(model, np.zeros((1, 3)), rpy_to_matrix(rpy[None]),
                                      q[None])
        sole_z = frame_positions(model, pos, rot, h7.SOLE_FRAMES["l"])[0, 2]
        root_pos = np.array([0.0, 0.0, -sole_z])
    root_pos = np.asarray(root_pos, float)
    if feet is None:
        pos, rot = forward_kinematics(model, root_pos[None], rpy_to_matrix(rpy[None]), q[None])
        feet = {}
        for s in ("l", "r"):
            p = frame_positions(model, pos, rot, h7.SOLE_FRAMES[s])[0]
            r = rot[0, model.body_index(h7.FOOT_LINKS[s])]
            feet[s] = Footprint(s, float(p[0]), float(p[1]), float(np.arctan2(r[1, 0], r[0, 0])))
    # Legs exactly at the flat-sole solution (the reset pose's 7-digit angles tilt the soles by
    # ~1e-5 rad), so the first trajectory starts from exactly this configuration.
    q = q.copy()
    rot = rpy_to_matrix(rpy[None])
    for s in ("l", "r"):
        f = feet[s]
        res = LegIK(s).solve(root_pos[None], rot, np.array([[f.x, f.y, 0.0]]),
                             yaw_to_matrix(np.array([f.yaw])))
        q[LEG_COLUMNS[s]] = res.q[0]
    z3 = np.zeros(3)
    z36 = np.zeros(q.shape[0])
    return ConnectionState(time=float(time), root_pos=root_pos, root_vel=z3, root_acc=z3,
                           root_rpy=rpy, root_rpy_rate=z3, root_rpy_acc=z3, q=q, qd=z36,
                           qdd=z36, feet=feet, next_swing="r")


__all__ = ["PatternGenerator", "PointMass", "standing_state", "standing_at_end",
           "UPPER_BODY_JOINTS"]


def standing_at_end(traj, time):
    """ConnectionState of the robot standing still at ``time`` [s] in the last sample of
    ``traj`` (a trajectory that ends in its stop), carrying its trajectory_id."""
    feet = {s: Footprint(s, float(p[-1, 0]), float(p[-1, 1]), float(p[-1, 3]))
            for s, p in traj.soles.items()}
    state = standing_state(time, q=traj.q[-1], root_pos=traj.root_pos[-1],
                           root_rpy=traj.root_rpy[-1], feet=feet)
    return replace(state, trajectory_id=traj.trajectory_id)


def generate_from_standing(generator, standing, steps, **kwargs):
    """The first trajectory: from a standing ConnectionState (zero velocities) into ``steps``.

    The first swing foot is the one of the first step; the desired ZMP first moves from
    between the feet onto the other foot during GeneratorConfig.start_double_support.
    """
    if not steps:
        raise ValueError("no steps to generate")
    start = replace(standing, next_swing=steps[0].footprint.side, ds_elapsed=None,
                    ds_duration=None)
    return generator.generate(start, steps, **kwargs)


def _clamp_norm(v, limit):
    """``v`` (2,) scaled down to norm ``limit`` where it is longer."""
    n = float(np.hypot(*v))
    return v if n <= limit else v * (limit / n)
