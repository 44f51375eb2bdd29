"""The H7 in PyBullet: ground plane, stiff position servos, sensors from the physics state.

Choices (measured numbers in README.md):

- The URDF is loaded with h7_description.load_pybullet (self-collision on, URDF inertias).
  Links at most ``collision_tree_distance`` (2) joints apart in the kinematic tree (parent,
  grandparent, siblings) are exempt from self-collision: their shapes overlap by construction
  (thigh capsule / hip-yaw box, wrist / hand boxes) and would push the joints apart.
- Servos: PyBullet POSITION_CONTROL of all 36 joints with the ServoGains and the effort limits of
  h7_description (explicit PD torques with TORQUE_CONTROL were tried and diverge at 1 kHz on the
  light finger and toe links unless every gain is tuned to the link's inertia; the motor
  constraint of POSITION_CONTROL is solved implicitly and tracks to < 0.1 deg).
- Sole feedback (sole_feedback.py): before every tick the ankle pitch/roll motor targets are
  the references plus offsets that turn a measured sole tilt back to flat (robot side of
  /joint_commands; a deadband keeps flat-footed playback unchanged).
- Online Balancer (online_balancer): when enabled, the simulated robot runs it in its servo
  loop, every tick, as a real robot's RT controller would: the motor targets are the
  references modified from the sole wrenches, IMU attitude and joint encoders of that very
  tick (sensors that are a tick old at most). It replaces the sole feedback, whose job (a
  rocking foot pressed flat) its foot damping does.
- Pushes (disturbance.py): forces/torques in odom at a link's centre of mass for a duration.
- Model error (model_error.py): a perturbed copy of the URDF (masses, centres of mass), a
  servo delay line and softer servos, sensor noise and bias, friction, floor tiles.
- Ground: an infinite plane (GEOM_PLANE) at ``ground_height``; friction see ContactParams.
- Payload: a separate small sphere body of the payload's mass held by a JOINT_FIXED constraint
  at the attach point. That is exactly the point mass at a position in the link that the
  pattern generator assumes; changing the link's mass with changeDynamics would keep the link's
  centre of mass where it was, which is wrong for a hand-held object.
"""

import copy
import dataclasses
import logging
import math
import os
import tempfile
from collections import deque

import numpy as np
import pybullet as p

import h7_description as hd

from online_balancer import LegKinematics, Measurement, OnlineBalancer, Reference

from .backend import SimBackend
from .config import SimConfig
from .disturbance import PushSchedule, make_push
from .errors import BackendClosed, InvalidPayload, InvalidReference, UnknownLink
from .fall import check_fall
from .model_error import SensorNoise, floor_tiles, perturb_urdf
from .observation import SIDES, Observation
from .sole_feedback import SoleFeedback
from .zmp import cross, measured_zmp

_log = logging.getLogger(__name__)

#: Radius [m] of the payload sphere (inertia 2/5 m r^2: a point mass for the dynamics).
PAYLOAD_RADIUS = 0.02
#: Largest force [N] the payload's fixed constraint may use (far above 20 kg x any swing).
PAYLOAD_CONSTRAINT_FORCE = 1.0e4
#: Height [m] at which the robot is first loaded, before being put on the ground.
_LOAD_HEIGHT = 1.0
#: Half extents [m] of the box drawn as the ground (visual only).
_GROUND_VISUAL_HALF_EXTENTS = (20.0, 20.0, 0.005)


class PyBulletBackend(SimBackend):
    """The H7 simulated by PyBullet (DIRECT by default, GUI with ``config.gui``).

    Constructing it connects, loads the robot and calls ``reset()``.
    """

    def __init__(self, config=None):
        self.config = config if config is not None else SimConfig()
        self.timestep = float(self.config.timestep)
        self.joint_names = hd.JOINT_NAMES
        self._client = p.connect(p.GUI if self.config.gui else p.DIRECT)
        if self._client < 0:
            raise BackendClosed("cannot connect to PyBullet")
        self._closed = False
        c = self._client
        p.setGravity(0.0, 0.0, -self.config.gravity, physicsClientId=c)
        p.setTimeStep(self.timestep, physicsClientId=c)
        p.setPhysicsEngineParameter(numSolverIterations=int(self.config.solver_iterations),
                                    physicsClientId=c)
        err = self.config.model_error
        self._rng = np.random.default_rng(err.seed)
        self._plane = self._make_plane()
        self._tiles = self._make_floor_tiles() if err.floor_step > 0.0 else []
        self.applied_model_error = {}
        urdf = None
        if err.mass_scale > 0.0 or err.com_offset > 0.0:
            with open(hd.urdf_path()) as f:
                text, self.applied_model_error = perturb_urdf(f.read(), err, self._rng)
            fd, urdf = tempfile.mkstemp(suffix=".urdf", prefix="h7_model_error_")
            with os.fdopen(fd, "w") as f:
                f.write(text)
        try:
            self._robot = hd.load_pybullet(c, base_position=(0.0, 0.0, _LOAD_HEIGHT),
                                           self_collision=self.config.self_collision, urdf=urdf)
        finally:
            if urdf is not None:
                os.unlink(urdf)
        self._index_model()
        if self.config.self_collision:
            self._exempt_neighbour_collisions(self.config.collision_tree_distance)
        self._set_friction()
        self._lower, self._upper, self._vmax, effort = hd.joint_limit_arrays(self.joint_names)
        self._effort = effort * self.config.servo.effort_scale
        self._payload = None
        self._warned_clamp = ()
        self._sole_feedback = SoleFeedback(self.config.sole_feedback)
        self._noise = SensorNoise(err, len(self.joint_names), self._rng)
        self._delay_ticks = int(round(err.servo_delay / self.timestep))
        self._delay = deque(maxlen=self._delay_ticks + 1)
        self.balancer = OnlineBalancer(self.config.balancer) \
            if self.config.balancer.enabled else None
        self.balancer_output = None
        # The fall criterion's referenced attitude comes from the joint references' kinematics.
        self._ref_kin = self.balancer.kin if self.balancer is not None else LegKinematics()
        self._zmp_in_base = None
        self._pushes = PushSchedule()
        # Indices (into joint_names) and PyBullet ids of the ankle pitch and roll joints, in
        # SoleFeedback.offset order (l pitch, l roll, r pitch, r roll), fixed for the hot path.
        self._ankle_cols = [self.joint_names.index(f"{s}_ankle_{a}")
                            for s in SIDES for a in ("pitch", "roll")]
        self._ankle_ids = [self._joint_ids[i] for i in self._ankle_cols]
        # Sign of each ankle joint's axis along the sole's y (pitch) and x (roll) axes: the
        # right ankle roll turns about -x in the H7 URDF.
        self._ankle_signs = np.array([np.sign(p.getJointInfo(
            self._robot, jid, physicsClientId=self._client)[13][1 - k % 2])
            for k, jid in enumerate(self._ankle_ids)])
        self._ticks = 0
        self._standing_height = 0.0
        self.reset()

    # ------------------------------------------------------------------ set-up
    def _make_plane(self):
        c = self._client
        shape = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        # PyBullet has no visual for planes: a large thin box just below the ground shows it.
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=_GROUND_VISUAL_HALF_EXTENTS,
                                     visualFramePosition=(0.0, 0.0,
                                                          -_GROUND_VISUAL_HALF_EXTENTS[2]),
                                     rgbaColor=(0.75, 0.78, 0.8, 1.0), physicsClientId=c)
        # Under floor tiles the plane only catches what falls off their edge.
        below = 0.1 if self.config.model_error.floor_step > 0.0 else 0.0
        return p.createMultiBody(0.0, shape, visual, basePosition=(
            0.0, 0.0, self.config.contact.ground_height - below), physicsClientId=c)

    def _index_model(self):
        c, r = self._client, self._robot
        n = p.getNumJoints(r, physicsClientId=c)
        self._link_index = {hd.BASE_LINK: -1}
        joint_index, self._parent = {}, {}
        for i in range(n):
            info = p.getJointInfo(r, i, physicsClientId=c)
            joint_index[info[1].decode()] = i
            self._link_index[info[12].decode()] = i
            self._parent[i] = info[16]
        self._link_name = {i: name for name, i in self._link_index.items()}
        self._joint_ids = [joint_index[name] for name in self.joint_names]
        self._sole_ids = [self._link_index[hd.SOLE_FRAMES[s]] for s in SIDES]
        self._imu_id = self._link_index[hd.IMU_FRAME]
        # Contact links of each foot: the foot plate and the toe plate.
        self._foot_side = {self._link_index[hd.FOOT_LINKS[s]]: k for k, s in enumerate(SIDES)}
        self._foot_side.update(
            {self._link_index[hd.TOE_LINKS[s]]: k for k, s in enumerate(SIDES)})
        self._leg_side = {}
        for k, s in enumerate(SIDES):
            for name in hd.LEG_LINKS[s]:
                self._leg_side[self._link_index[name]] = k
        # Base inertial frame (PyBullet's base pose is that of the centre of mass).
        dyn = p.getDynamicsInfo(r, -1, physicsClientId=c)
        self._base_inertial = (tuple(dyn[3]), tuple(dyn[4]))

    def _ancestors(self, i):
        out = [i]
        while i != -1:
            i = self._parent[i]
            out.append(i)
        return out

    def _tree_distance(self, a, b):
        up_a, up_b = self._ancestors(a), self._ancestors(b)
        for da, x in enumerate(up_a):
            if x in up_b:
                return da + up_b.index(x)
        return len(up_a) + len(up_b)

    def _exempt_neighbour_collisions(self, distance):
        links = sorted(self._link_name)
        for ia, a in enumerate(links):
            for b in links[ia + 1:]:
                if self._tree_distance(a, b) <= distance:
                    p.setCollisionFilterPair(self._robot, self._robot, a, b, 0,
                                             physicsClientId=self._client)

    def _make_floor_tiles(self):
        """Static boxes, one per floor tile, their tops at the tile heights (model_error.py)."""
        c, err = self._client, self.config.model_error
        centres, heights = floor_tiles(err, self._rng)
        depth = 0.05
        half = (err.floor_tile / 2.0, err.floor_tile / 2.0, depth / 2.0)
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half,
                                     rgbaColor=(0.7, 0.72, 0.75, 1.0), physicsClientId=c)
        base = self.config.contact.ground_height
        return [p.createMultiBody(0.0, shape, visual, basePosition=(
            float(x), float(y), base + float(h) - depth / 2.0), physicsClientId=c)
            for (x, y), h in zip(centres, heights)]

    def _set_friction(self):
        cp = self.config.contact
        mu = self.config.model_error.friction or cp.lateral_friction
        # PyBullet multiplies the coefficients of the two bodies: split them evenly.
        kw = dict(lateralFriction=math.sqrt(mu),
                  spinningFriction=math.sqrt(cp.spinning_friction),
                  restitution=math.sqrt(cp.restitution), physicsClientId=self._client)
        for ground in [self._plane] + self._tiles:
            p.changeDynamics(ground, -1, **kw)
        for link in self._foot_side:
            p.changeDynamics(self._robot, link, **kw)

    # ------------------------------------------------------------------ helpers
    def _check_open(self):
        if self._closed:
            raise BackendClosed("PyBulletBackend used after close()")

    def _base_link_pose(self):
        """Pose of the base_link frame (not its centre of mass) in odom."""
        com_pos, com_orn = p.getBasePositionAndOrientation(self._robot,
                                                           physicsClientId=self._client)
        inv_pos, inv_orn = p.invertTransform(*self._base_inertial)
        pos, orn = p.multiplyTransforms(com_pos, com_orn, inv_pos, inv_orn)
        return np.array(pos), np.array(orn), np.array(com_pos)

    def _point_velocity(self, point, com, v_com, omega):
        return np.asarray(v_com) + cross(np.asarray(omega), np.asarray(point) - com)

    def _imu_velocity(self):
        """Linear velocity [m/s] of the imu_link origin in odom (imu_link is fixed to base)."""
        c = self._client
        imu_pos = p.getLinkState(self._robot, self._imu_id, computeForwardKinematics=1,
                                 physicsClientId=c)[4]
        com = np.array(p.getBasePositionAndOrientation(self._robot, physicsClientId=c)[0])
        v_com, omega = p.getBaseVelocity(self._robot, physicsClientId=c)
        return self._point_velocity(imu_pos, com, v_com, omega)

    def _validate_joint_array(self, name, values):
        a = np.asarray(values, dtype=float)
        if a.shape != (len(self.joint_names),):
            raise InvalidReference(f"{name} must have shape ({len(self.joint_names)},), "
                                   f"got {a.shape}")
        if not np.all(np.isfinite(a)):
            bad = [self.joint_names[i] for i in np.flatnonzero(~np.isfinite(a))]
            raise InvalidReference(f"{name} has non-finite values at joints {bad}")
        return a

    @property
    def _servo_side(self):
        """True when the motor targets are set every tick (balancer, delay, pushes)."""
        return self.balancer is not None or self._delay_ticks > 0 or bool(self._pushes)

    def _apply_references(self, q=None, dq=None):
        n = len(self._joint_ids)
        servo = self.config.servo
        if getattr(self, "_gain_lists", (None,))[0] is not servo:
            kp = servo.position_gain * self.config.model_error.stiffness_scale
            self._gain_lists = (servo, [kp] * n, [servo.velocity_gain] * n,
                                self._effort.tolist())
        _, kp, kd, effort = self._gain_lists
        q = self._q_ref if q is None else q
        dq = self._dq_ref if dq is None else dq
        p.setJointMotorControlArray(
            self._robot, self._joint_ids, p.POSITION_CONTROL,
            targetPositions=q.tolist(), targetVelocities=dq.tolist(),
            positionGains=kp, velocityGains=kd, forces=effort, physicsClientId=self._client)

    # ------------------------------------------------------------------ interface
    @property
    def time(self):
        return self._ticks * self.timestep

    @property
    def ticks(self):
        """Number of ticks since reset."""
        return self._ticks

    @property
    def standing_height(self):
        """Height [m] of base_link right after reset (the fall check's reference)."""
        return self._standing_height

    @property
    def client_id(self):
        """PyBullet physics client id (for rendering)."""
        return self._client

    @property
    def robot_id(self):
        """PyBullet body id of the robot."""
        return self._robot

    def base_pose(self):
        """(position (3,) [m], orientation (4,) xyzw) of base_link in odom, without the rest of
        an observation."""
        self._check_open()
        pos, orn, _ = self._base_link_pose()
        return pos, orn

    def set_servo_gains(self, gains):
        """Replace the ServoGains (takes effect at once)."""
        self._check_open()
        self.config = dataclasses.replace(self.config, servo=gains)
        _, _, _, effort = hd.joint_limit_arrays(self.joint_names)
        self._effort = effort * gains.effort_scale
        self._apply_references()

    def set_balancer_enabled(self, on):
        """Switch the Online Balancer on or off while running: its corrections ramp in or out
        over the gains' ``switch_time`` (OnlineBalancer.switch), and the sole feedback, when
        its gain is set, takes the ankles back as the balancer's weight falls. A backend
        started without the balancer builds it, off, on the first switch on."""
        self._check_open()
        if self.balancer is None:
            if not on:
                return
            self.balancer = OnlineBalancer(dataclasses.replace(self.config.balancer,
                                                               enabled=False),
                                           kinematics=self._ref_kin)
        if bool(on) != self.balancer.on:
            _log.info("balancer switched %s at %.3f s (over %.3f s)", "on" if on else "off",
                      self.time, self.balancer.gains.switch_time)
        self.balancer.switch(on)
        self.config = dataclasses.replace(
            self.config, balancer=dataclasses.replace(self.config.balancer, enabled=bool(on)))

    def set_fall_thresholds(self, thresholds):
        """Replace the FallThresholds used by observe()."""
        self.config = dataclasses.replace(self.config, fall=thresholds)

    def reset(self, joint_positions=None, base_position=None, base_orientation=None):
        self._check_open()
        c, r = self._client, self._robot
        self.clear_payload()
        q = hd.reset_pose_array(self.joint_names) if joint_positions is None else \
            self._validate_joint_array("joint_positions", joint_positions)
        clipped = np.clip(q, self._lower, self._upper)
        bad = tuple(self.joint_names[i] for i in np.flatnonzero(clipped != q))
        if bad and bad != self._warned_clamp:
            # h7_description's reset pose has the finger3 joints at 0, outside their range.
            _log.warning("reset pose outside the joint limits at %s: clamped", list(bad))
            self._warned_clamp = bad
        q = clipped
        orn = (0.0, 0.0, 0.0, 1.0) if base_orientation is None else tuple(
            np.asarray(base_orientation, dtype=float) / np.linalg.norm(base_orientation))
        for i, qi in zip(self._joint_ids, q):
            p.resetJointState(r, i, float(qi), 0.0, physicsClientId=c)
        pos = np.zeros(2) if base_position is None else np.asarray(base_position, dtype=float)
        if pos.shape not in ((2,), (3,)) or not np.all(np.isfinite(pos)):
            raise InvalidReference(f"base_position must be 2 or 3 finite values, got {pos!r}")
        grounded = pos.shape == (2,)
        if grounded:
            pos = np.array([pos[0], pos[1], _LOAD_HEIGHT])
        self._place_base(pos, orn)
        if grounded:
            # Lower the robot until the lower sole frame lies exactly on the ground plane.
            soles = p.getLinkStates(r, self._sole_ids, computeForwardKinematics=1,
                                    physicsClientId=c)
            lowest = min(s[4][2] for s in soles)
            pos[2] += self.config.contact.ground_height - lowest
            self._place_base(pos, orn)
        p.resetBaseVelocity(r, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), physicsClientId=c)
        self._q_ref = q.copy()
        self._dq_ref = np.zeros_like(q)
        self._sole_feedback.reset()
        if self.balancer is not None:
            self.balancer.reset()
        self._delay.clear()
        self._pushes.clear()
        self._apply_references()
        self._ticks = 0
        self._standing_height = float(pos[2])
        self._v_prev = self._imu_velocity()
        self._v_prev_valid = False
        return self.observe()

    def _place_base(self, link_pos, link_orn):
        """Put the base_link frame at (link_pos, link_orn) (PyBullet wants the COM pose)."""
        com_pos, com_orn = p.multiplyTransforms(tuple(link_pos), tuple(link_orn),
                                                *self._base_inertial)
        p.resetBasePositionAndOrientation(self._robot, com_pos, com_orn,
                                          physicsClientId=self._client)

    def set_joint_references(self, positions, velocities=None):
        self._check_open()
        q = self._validate_joint_array("positions", positions)
        dq = np.zeros_like(q) if velocities is None else \
            self._validate_joint_array("velocities", velocities)
        self._q_ref = np.clip(q, self._lower, self._upper)
        self._dq_ref = np.clip(dq, -self._vmax, self._vmax)
        self._apply_references()

    @property
    def joint_references(self):
        """Current (positions [rad], velocities [rad/s]) references after clamping."""
        return self._q_ref.copy(), self._dq_ref.copy()

    def step(self, n=1):
        self._check_open()
        n = int(n)
        if n < 1:
            return
        c = self._client
        feedback = self._sole_feedback.gains.enabled and self.balancer is None
        for i in range(n):
            if i == n - 1:
                # The IMU's acceleration is the finite difference over the last tick.
                self._v_prev = self._imu_velocity()
                self._v_prev_valid = True
            if self._servo_side:
                self._servo_tick()
            elif feedback:
                self._apply_sole_feedback()
            p.stepSimulation(physicsClientId=c)
            self._ticks += 1

    def _servo_tick(self):
        """The robot's servo loop for one tick: the balancer on this tick's sensors (or the sole
        feedback when it is off), the servo delay line, then the motor targets; and the pushes
        acting now."""
        q, dq = self._q_ref, self._dq_ref
        weight = 0.0
        if self.balancer is not None and self.balancer.engaged:
            out = self.balancer.step(Reference(q, dq, self._zmp_in_base), self.measure(),
                                     self.timestep)
            self.balancer_output = out
            q = np.clip(out.q, self._lower, self._upper)
            dq = out.dq
            weight = out.weight
        if self._sole_feedback.gains.enabled:
            if weight >= 1.0:
                # The balancer has the ankles; the sole feedback starts afresh after it.
                self._sole_feedback.reset()
            else:
                # A servo-side loop too (its offsets go through the delay), handing over to
                # or taking back from a balancer being switched by the balancer's weight.
                q = q.copy()
                q[self._ankle_cols] = self._sole_feedback_targets(q, 1.0 - weight)
        if self._delay_ticks > 0:
            self._delay.append((q, dq))
            q, dq = self._delay[0]
        self._apply_references(q, dq)
        t = self.time
        for push in self._pushes.active(t):
            li = self._link_index[push.link]
            if li == -1:
                com = p.getBasePositionAndOrientation(self._robot, physicsClientId=self._client)[0]
            else:
                com = p.getLinkState(self._robot, li, computeForwardKinematics=1,
                                     physicsClientId=self._client)[0]
            p.applyExternalForce(self._robot, li, push.force.tolist(), com, p.WORLD_FRAME,
                                 physicsClientId=self._client)
            if np.any(push.torque):
                p.applyExternalTorque(self._robot, li, push.torque.tolist(), p.WORLD_FRAME,
                                      physicsClientId=self._client)

    def measure(self):
        """The balancer's sensors now (online_balancer.Measurement): joint encoders, the IMU's
        attitude and gyro, and the sole wrenches, with the model error's noise and bias."""
        c, r = self._client, self._robot
        js = p.getJointStates(r, self._joint_ids, physicsClientId=c)
        q = self._noise.joints(np.array([s[0] for s in js]))
        _, orn, _ = self._base_link_pose()
        orn_true = orn
        roll, pitch = self._noise.tilt()
        if roll or pitch:
            orn = np.array(p.multiplyTransforms((0, 0, 0), tuple(orn), (0, 0, 0),
                                                p.getQuaternionFromEuler((roll, pitch, 0.0)))[1])
        links = p.getLinkStates(r, self._sole_ids, computeForwardKinematics=1,
                                physicsClientId=c)
        sole_pos = np.array([links[k][4] for k in range(2)])
        sole_rot = np.array([np.reshape(p.getMatrixFromQuaternion(links[k][5]), (3, 3))
                             for k in range(2)])
        forces, torques, _ = self._contact_wrenches(sole_pos, sole_rot)
        forces, torques = self._noise.wrench(forces, torques)
        # The gyro: imu_link is fixed to base_link with the identity, so its axes are the base's.
        _, omega = p.getBaseVelocity(r, physicsClientId=c)
        base_rot = np.reshape(p.getMatrixFromQuaternion(tuple(orn_true)), (3, 3))
        gyro = self._noise.gyro(base_rot.T @ np.array(omega))
        return Measurement(q, orn, forces, torques, gyro)

    def set_zmp_reference(self, zmp_in_base):
        """The desired ZMP (3,) [m] in the referenced base_link frame for the next ticks, or
        None (the balancer then regulates about the referenced CoM's ground projection)."""
        self._zmp_in_base = None if zmp_in_base is None else np.asarray(zmp_in_base, float)

    def apply_push(self, link, force, torque=(0.0, 0.0, 0.0), duration=None, start=None):
        """Push ``link`` with ``force`` [N] and ``torque`` [N m] in odom at its centre of mass
        for ``duration`` [s] (default ``config.push_duration``), from sim time ``start`` [s]
        or now if that is None or already past. Raises UnknownLink or
        disturbance.InvalidDisturbance; nothing is applied then."""
        self._check_open()
        if link not in self._link_index:
            raise UnknownLink(f"push link {link!r} is not a link of the H7")
        d = self.config.push_duration if duration is None else float(duration)
        begin = self.time if start is None or not start > self.time else float(start)
        push = make_push(link, force, torque, begin, d)
        self._pushes.add(push)
        _log.info("push of %.2f N s on %s at %.3f s", push.impulse, link, push.start)
        return push

    def save_state(self):
        """A token restoring physics, time, servo, balancer and sensor-noise state
        (``restore_state``): the same references after a restore give the same run."""
        self._check_open()
        sid = p.saveState(physicsClientId=self._client)
        bal = None if self.balancer is None else self.balancer.state()
        return (sid, self._ticks, self._q_ref.copy(), self._dq_ref.copy(), bal,
                list(self._delay), self._v_prev, self._zmp_in_base,
                copy.deepcopy(self._rng.bit_generator.state))

    def restore_state(self, token):
        self._check_open()
        sid, ticks, q, dq, bal, delay, v_prev, zmp, rng = token
        p.restoreState(stateId=sid, physicsClientId=self._client)
        self._rng.bit_generator.state = copy.deepcopy(rng)
        self._ticks, self._q_ref, self._dq_ref = ticks, q.copy(), dq.copy()
        if bal is not None:
            self.balancer.restore(bal)
        self._delay.clear()
        self._delay.extend(delay)
        self._v_prev, self._zmp_in_base = v_prev, zmp
        self._pushes.clear()
        self._apply_references()

    def link_mass(self, link):
        """Mass [kg] of ``link`` as simulated."""
        return float(p.getDynamicsInfo(self._robot, self._link_index[link],
                                       physicsClientId=self._client)[0])

    def _sole_feedback_targets(self, q, weight=1.0):
        """One tick of SoleFeedback: the ankle references (planned + ``weight`` x the offsets
        from the soles' tilt) of the joint references ``q`` (36,) [rad], clamped."""
        links = p.getLinkStates(self._robot, self._sole_ids, physicsClientId=self._client)
        rot = np.array([np.reshape(p.getMatrixFromQuaternion(l[5]), (3, 3)) for l in links])
        offset = self._sole_feedback.update(rot, self.timestep)
        cols = self._ankle_cols
        return np.clip(q[cols] + weight * self._ankle_signs * offset.ravel(),
                       self._lower[cols], self._upper[cols])

    def _apply_sole_feedback(self):
        """One tick of SoleFeedback on the ankle servos alone (no servo-side loop running)."""
        c = self._client
        cols = self._ankle_cols
        target = self._sole_feedback_targets(self._q_ref)
        _, kp, kd, effort = self._gain_lists
        p.setJointMotorControlArray(
            self._robot, self._ankle_ids, p.POSITION_CONTROL,
            targetPositions=target.tolist(), targetVelocities=self._dq_ref[cols].tolist(),
            positionGains=[kp[i] for i in cols], velocityGains=[kd[i] for i in cols],
            forces=[effort[i] for i in cols], physicsClientId=c)

    @property
    def sole_feedback_offsets(self):
        """Current ankle (pitch, roll) offsets [rad] per foot (2, 2), SIDES order."""
        return self._sole_feedback.offset.copy()

    def _contact_wrenches(self, sole_pos, sole_rot):
        """Ground reaction per foot about its sole origin in its sole frame, and the links in
        ground contact."""
        cps = [cp for cp in p.getContactPoints(bodyA=self._robot, physicsClientId=self._client)
               if cp[2] != self._robot]
        if not cps:
            return np.zeros((2, 3)), np.zeros((2, 3)), ()
        link = np.array([cp[3] for cp in cps])
        point = np.array([cp[6] for cp in cps])
        fn = np.array([cp[9] for cp in cps])
        normal = np.array([cp[7] for cp in cps])
        f = (fn[:, None] * normal
             + np.array([cp[10] for cp in cps])[:, None] * np.array([cp[11] for cp in cps])
             + np.array([cp[12] for cp in cps])[:, None] * np.array([cp[13] for cp in cps]))
        ground = {self._link_name[int(li)] for li in link[fn > 0.0]}
        side = np.array([self._foot_side.get(int(li), -1) for li in link])
        # Torque of every contact force about its foot's sole origin, summed per foot.
        on_foot = side >= 0
        lever = point[on_foot] - sole_pos[side[on_foot]]
        t = cross(lever, f[on_foot])
        one_hot = (side[on_foot][None, :] == np.arange(2)[:, None]).astype(float)
        f_w = one_hot @ f[on_foot]
        t_w = one_hot @ t
        # Into each sole frame: R^T v for each foot.
        forces = np.einsum("kji,kj->ki", sole_rot, f_w)
        torques = np.einsum("kji,kj->ki", sole_rot, t_w)
        return forces, torques, tuple(sorted(ground))

    def _self_contacts(self):
        cps = p.getContactPoints(bodyA=self._robot, bodyB=self._robot,
                                 physicsClientId=self._client)
        legs, other = set(), set()
        for cp in cps:
            if cp[8] > 0.0:  # a manifold point not (yet) touching
                continue
            a, b = int(cp[3]), int(cp[4])
            pair = tuple(sorted((self._link_name[a], self._link_name[b])))
            sa, sb = self._leg_side.get(a), self._leg_side.get(b)
            if sa is not None and sb is not None and sa != sb:
                legs.add(pair)
            else:
                other.add(pair)
        return tuple(sorted(legs)), tuple(sorted(other))

    def observe(self):
        self._check_open()
        c, r = self._client, self._robot
        js = p.getJointStates(r, self._joint_ids, physicsClientId=c)
        q = self._noise.joints(np.array([s[0] for s in js]))
        dq = np.array([s[1] for s in js])
        tau = np.array([s[3] for s in js])
        base_pos, base_orn, com = self._base_link_pose()
        v_com, omega = p.getBaseVelocity(r, physicsClientId=c)
        omega = np.array(omega)
        base_vel = self._point_velocity(base_pos, com, v_com, omega)
        links = p.getLinkStates(r, self._sole_ids + [self._imu_id], computeForwardKinematics=1,
                                physicsClientId=c)
        sole_pos = np.array([links[k][4] for k in range(2)])
        sole_orn = np.array([links[k][5] for k in range(2)])
        sole_rot = np.array([np.reshape(p.getMatrixFromQuaternion(o), (3, 3)) for o in sole_orn])
        imu_pos, imu_orn = np.array(links[2][4]), np.array(links[2][5])
        imu_rot = np.reshape(p.getMatrixFromQuaternion(imu_orn), (3, 3))
        v_imu = self._point_velocity(imu_pos, com, v_com, omega)
        acc = (v_imu - self._v_prev) / self.timestep if self._v_prev_valid else np.zeros(3)
        specific_force = acc + np.array([0.0, 0.0, self.config.gravity])
        forces, torques, ground = self._contact_wrenches(sole_pos, sole_rot)
        forces, torques = self._noise.wrench(forces, torques)
        cp = self.config.contact
        zmp, valid = measured_zmp(sole_pos, sole_orn, forces, torques,
                                  ground_height=cp.ground_height,
                                  min_normal_force=cp.min_normal_force)
        gyro, accel = self._noise.imu_rates(imu_rot.T @ omega, imu_rot.T @ specific_force)
        legs, other = self._self_contacts()
        ref = self._ref_kin.evaluate(self._q_ref)
        fall = check_fall(base_pos[2], self._standing_height, base_orn, ground, legs,
                          self.config.fall,
                          hd.referenced_base_attitude(ref.sole_pos, ref.sole_rot))
        return Observation(
            time=self.time, joint_positions=q, joint_velocities=dq, joint_efforts=tau,
            base_position=base_pos, base_orientation=base_orn,
            base_linear_velocity=base_vel, base_angular_velocity=omega,
            imu_orientation=imu_orn, imu_angular_velocity=gyro,
            imu_linear_acceleration=accel,
            sole_positions=sole_pos, sole_orientations=sole_orn,
            sole_forces=forces, sole_torques=torques,
            foot_contact=forces[:, 2] > cp.min_normal_force,
            zmp=zmp, zmp_valid=bool(valid), ground_links=ground,
            leg_self_collisions=legs, self_collisions=other, fall=fall)

    # ------------------------------------------------------------------ payload
    def link_names(self):
        """Names of every link of the robot (base_link first)."""
        return tuple(sorted(self._link_index, key=self._link_index.get))

    def attach_payload(self, mass, link, position):
        self._check_open()
        try:
            mass = float(mass)
        except (TypeError, ValueError):
            raise InvalidPayload(f"payload mass must be a number, got {mass!r}") from None
        pos = np.asarray(position, dtype=float)
        lim = self.config.payload
        if not math.isfinite(mass) or mass < 0.0 or mass > lim.max_mass:
            raise InvalidPayload(f"payload mass must be in [0, {lim.max_mass}] kg, got {mass!r}")
        if pos.shape != (3,) or not np.all(np.isfinite(pos)) or \
                np.linalg.norm(pos) > lim.max_offset:
            raise InvalidPayload(f"payload position must be 3 finite values within "
                                 f"{lim.max_offset} m of the link origin, got {position!r}")
        if link not in self._link_index:
            raise UnknownLink(f"payload link {link!r} is not a link of the H7")
        self.clear_payload()
        if mass == 0.0:
            return
        c, r = self._client, self._robot
        li = self._link_index[link]
        # World pose of the attach point, for placing the sphere without a jump.
        if li == -1:
            lpos, lorn, _ = self._base_link_pose()
            inertial = self._base_inertial
            com_pos = p.getBasePositionAndOrientation(r, physicsClientId=c)[0]
            lin, ang = p.getBaseVelocity(r, physicsClientId=c)
        else:
            st = p.getLinkState(r, li, computeLinkVelocity=1, computeForwardKinematics=1,
                                physicsClientId=c)
            lpos, lorn, com_pos, lin, ang = st[4], st[5], st[0], st[6], st[7]
            dyn = p.getDynamicsInfo(r, li, physicsClientId=c)
            inertial = (tuple(dyn[3]), tuple(dyn[4]))
        wpos, _ = p.multiplyTransforms(tuple(lpos), tuple(lorn), tuple(pos), (0, 0, 0, 1))
        # The attach point's velocity (link COM velocity + w x r): a sphere created at rest and
        # grabbed by a moving hand would be an impulse that no plan accounts for.
        vel = np.asarray(lin) + np.cross(ang, np.asarray(wpos) - np.asarray(com_pos))
        shape = p.createCollisionShape(p.GEOM_SPHERE, radius=PAYLOAD_RADIUS, physicsClientId=c)
        visual = p.createVisualShape(p.GEOM_SPHERE, radius=PAYLOAD_RADIUS * 2,
                                     rgbaColor=(0.9, 0.3, 0.1, 1.0), physicsClientId=c)
        body = p.createMultiBody(mass, shape, visual, basePosition=wpos, baseOrientation=lorn,
                                 physicsClientId=c)
        # The payload must not collide with anything (it is carried, not a hand-held obstacle).
        p.setCollisionFilterGroupMask(body, -1, 0, 0, physicsClientId=c)
        p.resetBaseVelocity(body, vel.tolist(), list(ang), physicsClientId=c)
        # Constraint frames are relative to the link's centre of mass frame in PyBullet.
        inv_pos, inv_orn = p.invertTransform(*inertial)
        parent_pos, parent_orn = p.multiplyTransforms(inv_pos, inv_orn, tuple(pos), (0, 0, 0, 1))
        cid = p.createConstraint(r, li, body, -1, p.JOINT_FIXED, (0, 0, 0), parent_pos,
                                 (0, 0, 0), parentFrameOrientation=parent_orn,
                                 childFrameOrientation=(0, 0, 0, 1), physicsClientId=c)
        p.changeConstraint(cid, maxForce=PAYLOAD_CONSTRAINT_FORCE, physicsClientId=c)
        self._payload = (body, cid, mass, link, tuple(pos))
        _log.info("payload %.3f kg attached to %s at %s", mass, link, tuple(pos))

    @property
    def payload(self):
        """(mass [kg], link, position in link [m]) of the carried payload, or None."""
        return None if self._payload is None else self._payload[2:]

    def clear_payload(self):
        self._check_open()
        if self._payload is None:
            return
        body, cid = self._payload[:2]
        p.removeConstraint(cid, physicsClientId=self._client)
        p.removeBody(body, physicsClientId=self._client)
        self._payload = None

    def close(self):
        if not self._closed:
            self._closed = True
            try:
                p.disconnect(physicsClientId=self._client)
            except p.error:  # already gone (GUI window closed by the user)
                pass
