"""The Online Balancer of the paper's Figure 6: every servo tick, the reference joint angles
are modified from the measured sole wrenches, IMU attitude and joint angles.

Methods (named after their papers, SI units throughout):

1. **State estimate** (no odometry needed): the centre of mass relative to each sole, from leg
   kinematics and the base's roll/pitch (the IMU's attitude fused with its gyro,
   attitude_filter.py, when the gyro is given), measured (``q_meas``, IMU) and referenced
   (``q_ref``, the attitude that makes the referenced stance sole flat, as every planned sole
   is). Their difference, weighted by the measured vertical force of each foot, is the CoM
   error; its derivative is low-passed; the DCM error is ``e + de/dt / omega`` (LIPM,
   omega = sqrt(g / com_height)).
2. **DCM feedback** (Englsberger et al. 2015; Caron et al., ICRA 2019): commanded ZMP =
   reference ZMP + ``dcm_gain`` x DCM error, expressed relative to each measured sole, so that
   feet that slipped from the plan carry the reference ZMP with them.
3. **ZMP distribution** (Kajita et al., IROS 2010, III-B; zmp_distribution.py): per-foot CoP
   targets inside the soles and force shares.
4. **Foot damping** (Kajita 2010 III-C, ankle torque control): each loaded sole turns at
   the damping gain x (measured - target) ankle torque (scaled for the servo latency near
   the plan, whole during a push: BalancerGains.damping_gain_at); out of contact it returns
   to the reference.
5. **Foot force difference control** (Kajita 2010 III-D): in double support the legs'
   length difference tracks the force shares (uneven floors, landing early or late). A foot
   the reference has just put on the ground and the commanded ZMP loads, but that carries
   nothing (it came down above a lower floor), is lowered at ``landing_speed`` until it
   touches: the same length difference, moved at a fixed rate because nothing stiff closes
   that loop yet (landing control). A foot the reference still has coming down but that
   already carries load met a higher floor: its sole stops there, the rest of the
   reference's descent cancelled (early touchdown), and the raise leaks back once it is down.
6. **Torso attitude control** (Kajita 2010 III-E): the base turns against the legs towards the
   referenced roll and pitch.

Corrections 4-6 are sole twists relative to base_link, mapped onto each leg's six joints by
its damped Jacobian inverse, added to the reference and bounded (gains.py). With
``enabled = False`` the reference passes through unchanged. ``switch(on)`` turns it on or off
at run time: the corrections are weighted by a ramp of ``switch_time`` between 0 and 1 (the
loops keep running while it falls, so switching off hands the robot back to its references
without a jump), and once the weight is 0 the reference passes unchanged and every
integrator and filter is reset, so a later ``switch(True)`` starts from nothing. ``step`` is
pure: no I/O, no clock; the host calls it once per tick (the simulated robot's servo loop
here).
"""

import logging
import math
from dataclasses import dataclass

import numpy as np

import h7_description as hd

from .attitude_filter import AttitudeFilter
from .errors import InvalidMeasurement
from .gains import BalancerGains
from .kinematics import LegKinematics
from .zmp_distribution import distribute

_log = logging.getLogger(__name__)

GRAVITY = 9.81
N_JOINTS = 36


@dataclass(frozen=True)
class Reference:
    """The reference of one tick.

    q, dq: (36,) joint angles [rad] and velocities [rad/s], h7_description.JOINT_NAMES order.
    zmp_in_base: (3,) the desired ZMP [m] expressed in the referenced base_link frame, or None
    (then the referenced CoM's ground projection stands in: right for standing).
    """

    q: np.ndarray
    dq: np.ndarray
    zmp_in_base: np.ndarray = None


@dataclass(frozen=True)
class Measurement:
    """What the robot measured at this tick.

    q: (36,) joint angles [rad] (encoders); imu_orientation: (4,) x, y, z, w of base_link in a
    gravity-aligned frame (only roll and pitch are used); sole_forces, sole_torques: (2, 3)
    [N], [N m] ground reaction on each sole about the sole frame origin, in the sole frame
    (rows left, right); angular_velocity: (3,) [rad/s] the gyro, base_link's angular velocity
    in base_link axes, or None (the attitude is then used unfiltered).
    """

    q: np.ndarray
    imu_orientation: np.ndarray
    sole_forces: np.ndarray
    sole_torques: np.ndarray
    angular_velocity: np.ndarray = None


@dataclass(frozen=True)
class BalancerOutput:
    """What one tick commanded and why.

    q, dq: (36,) the servo references [rad], [rad/s]; correction: (36,) q - q_ref [rad]
    (the loops' correction times ``weight``).
    dcm_error: (2,) [m] horizontal, base-yaw frame; zmp_command_offset: (2,) [m] commanded
    minus reference ZMP; cop_target: (2, 2) [m] per sole frame; foot_damping: (2, 2) [rad]
    sole rotation about its (x, y); force_difference: [m] left minus right leg shortening;
    posture: (2,) [rad] base roll/pitch turned against the legs; healthy: False when the
    measurement was unusable and the corrections were held; weight: the on/off ramp in
    [0, 1] the correction was scaled by (0: off, the reference passed unchanged).
    """

    q: np.ndarray
    dq: np.ndarray
    correction: np.ndarray
    dcm_error: np.ndarray
    zmp_command_offset: np.ndarray
    cop_target: np.ndarray
    foot_damping: np.ndarray
    force_difference: float
    posture: np.ndarray
    healthy: bool
    weight: float = 1.0


def _dead(x, band):
    """x with ``band`` removed towards zero, element-wise."""
    return np.sign(x) * np.maximum(np.abs(x) - band, 0.0)


def _ramp(weight, on, dt, switch_time):
    """The on/off weight after ``dt`` [s]: towards 1 (``on``) or 0 at 1 / ``switch_time`` per
    second, at once when ``switch_time`` is 0."""
    target = 1.0 if on else 0.0
    if switch_time <= 0.0:
        return target
    step = dt / switch_time
    return min(weight + step, 1.0) if on else max(weight - step, 0.0)


def roll_pitch(rotation):
    """(roll, pitch) [rad] of a rotation Rz Ry Rx."""
    return np.array([math.atan2(rotation[2, 1], rotation[2, 2]),
                     -math.asin(max(-1.0, min(1.0, rotation[2, 0])))])


class OnlineBalancer:
    """Observation in, servo references out (see the module docstring)."""

    def __init__(self, gains=None, kinematics=None, sole_half_length=0.12275,
                 sole_half_width=0.0675):
        """gains: BalancerGains; kinematics: a shared LegKinematics (one is built otherwise);
        sole_half_length/_width [m]: the sole rectangle about the sole frame."""
        self.gains = gains if gains is not None else BalancerGains()
        self.kin = kinematics if kinematics is not None else LegKinematics()
        self.half_length = float(sole_half_length)
        self.half_width = float(sole_half_width)
        self.omega = math.sqrt(GRAVITY / self.gains.com_height)
        self._attitude = AttitudeFilter(self.gains.attitude_filter_time) \
            if self.gains.attitude_filter_time > 0.0 else None
        self._on = self.gains.enabled
        self.weight = 1.0 if self._on else 0.0
        self.reset()

    @property
    def on(self):
        """True when switched on (the weight then rises to 1, or is there)."""
        return self._on

    @property
    def engaged(self):
        """True while it modifies the references: switched on, or still ramping off."""
        return self._on or self.weight > 0.0

    def switch(self, on):
        """Switch on (True) or off (False) from the next ``step``; the weight ramps over
        ``switch_time`` [s] (module docstring)."""
        self._on = bool(on)

    def reset(self):
        """Forget every correction and filter state (start, or after a fall)."""
        self.damping = np.zeros((2, 2))
        self.force_difference = 0.0
        self.posture = np.zeros(2)
        self._delta_prev = None
        self._de = np.zeros(2)
        self._late = np.zeros(2)
        self.touchdown = np.zeros(2)
        self._h_prev = None
        self._down = np.zeros(2)
        if self._attitude is not None:
            self._attitude.reset()
        self._fresh = True

    def state(self):
        """The integrators and filters, a tuple ``restore`` takes back."""
        att = None if self._attitude is None or self._attitude.rotation is None \
            else self._attitude.rotation.copy()
        return (self.damping.copy(), self.force_difference, self.posture.copy(),
                None if self._delta_prev is None else self._delta_prev.copy(), self._de.copy(),
                att, self._late.copy(), self._down.copy(), self.touchdown.copy(),
                None if self._h_prev is None else self._h_prev.copy(), self._on, self.weight,
                self._fresh)

    def restore(self, state):
        d, f, p, dp, de, att, late, down, touch, h_prev, self._on, self.weight, \
            self._fresh = state
        self.damping, self.force_difference, self.posture = d.copy(), f, p.copy()
        self._delta_prev = None if dp is None else dp.copy()
        self._de = de.copy()
        self._late = late.copy()
        self._down = down.copy()
        self.touchdown = touch.copy()
        self._h_prev = None if h_prev is None else h_prev.copy()
        if self._attitude is not None:
            self._attitude.rotation = None if att is None else att.copy()

    @staticmethod
    def _check(name, value, shape):
        a = np.asarray(value, float)
        if a.shape != shape:
            raise InvalidMeasurement(f"{name} must have shape {shape}, got {a.shape}")
        return a

    def step(self, reference, measurement, dt):
        """One tick of ``dt`` [s]: a BalancerOutput."""
        q_ref = self._check("reference q", reference.q, (N_JOINTS,))
        dq_ref = self._check("reference dq", reference.dq, (N_JOINTS,))
        g = self.gains
        zero2 = np.zeros(2)
        self.weight = _ramp(self.weight, self._on, dt, g.switch_time)
        if self.weight == 0.0:
            if not self._fresh:
                self.reset()          # off: the next switch on starts from nothing
            return BalancerOutput(q_ref, dq_ref, np.zeros(N_JOINTS), zero2, zero2,
                                  np.zeros((2, 2)), np.zeros((2, 2)), 0.0, zero2, True, 0.0)
        self._fresh = False
        q_m = self._check("measured q", measurement.q, (N_JOINTS,))
        quat = self._check("imu orientation", measurement.imu_orientation, (4,))
        f = self._check("sole forces", measurement.sole_forces, (2, 3))
        tq = self._check("sole torques", measurement.sole_torques, (2, 3))
        gyro = None if measurement.angular_velocity is None else self._check(
            "angular velocity", measurement.angular_velocity, (3,))
        healthy = bool(np.isfinite(q_m).all() and np.isfinite(quat).all()
                       and np.isfinite(f).all() and np.isfinite(tq).all()
                       and np.linalg.norm(quat) > 0.5
                       and (gyro is None or np.isfinite(gyro).all()))
        ref = self.kin.evaluate(q_ref, jacobian=True)
        if healthy:
            meas = self.kin.evaluate(q_m)
            fz = np.maximum(f[:, 2], 0.0)
            loaded = fz > g.contact_force
            w = fz / fz.sum() if loaded.any() else np.full(2, 0.5)
            stance = int(np.argmax(w))
            # Attitude that makes the referenced stance sole flat (every planned sole is).
            r_ref = hd.yaw_free(ref.sole_rot[stance].T)
            attitude = hd.quaternion_matrix(quat)
            if self._attitude is not None and gyro is not None:
                attitude = self._attitude.update(attitude, gyro, dt)
            r_meas = hd.yaw_free(attitude)
            # 1. CoM relative to each sole, measured minus referenced: (2, 2) [m].
            delta = (np.einsum("ij,kj->ki", r_meas, meas.com - meas.sole_pos)
                     - np.einsum("ij,kj->ki", r_ref, ref.com - ref.sole_pos))[:, :2]
            e = w @ delta
            if self._delta_prev is not None:
                rate = w @ (delta - self._delta_prev) / dt
                a = dt / (dt + 1.0 / (2.0 * math.pi * g.dcm_filter_hz))
                self._de += a * (rate - self._de)
            self._delta_prev = delta
            dcm_error = e + self._de / self.omega
            dcm_used = _dead(dcm_error, g.dcm_deadband)
            # 2. DCM feedback: commanded ZMP relative to each sole, base-yaw frame.
            target = ref.com if reference.zmp_in_base is None else np.asarray(
                reference.zmp_in_base, float)
            if not np.isfinite(target).all():
                target = ref.com
            offset = g.dcm_gain * dcm_used
            zmp_rel = np.einsum("ij,kj->ki", r_ref, target - ref.sole_pos)[:, :2] + offset
            # Into each measured sole's frame (its yaw and tilt relative to the base-yaw frame).
            sole_axes = np.einsum("ij,kjl->kil", r_meas, meas.sole_rot)
            zmp_sole = np.einsum("kji,kj->ki", sole_axes,
                                 np.concatenate([zmp_rel, np.zeros((2, 1))], axis=1))[:, :2]
            # 3. Distribution.
            cop, share = distribute(zmp_sole, loaded, self.half_length, self.half_width,
                                    g.zmp_margin)
            # 4. Foot damping: torque error about the sole's x and y [N m].
            tau_target = np.stack([cop[:, 1] * fz, -cop[:, 0] * fz], axis=1)
            # As a CoP error [m] (torque per newton), less the deadband, back to torque.
            err = _dead((tq[:, :2] - tau_target) / np.maximum(fz, 1.0)[:, None],
                        g.cop_deadband) * fz[:, None]
            leak = np.where(loaded, g.damping_leak_time, g.swing_leak_time)[:, None]
            rate = np.where(loaded[:, None], g.damping_gain_at(dcm_error) * err, 0.0) \
                - self.damping / leak
            self.damping = np.clip(self.damping + dt * rate, -g.damping_limit, g.damping_limit)
            # 5. Force difference (measured double support), and landing control.
            # A foot the reference put down less than landing_window ago, and that the
            # commanded ZMP wants to carry more than contact_force, but that carries less, is
            # late (after landing_wait): lengthen its leg (force_difference > 0 lowers the left
            # sole). Early in a double support the plan's ZMP is still in the old stance sole
            # and the new foot rightly carries nothing. A foot down for longer is the old
            # stance foot or a robot standing: lengthening the one that a lean unloads pushes
            # the robot onto the other, which is then unloaded in turn, a relay that rocks a
            # standing robot from foot to foot.
            heights = self._sole_heights(ref, r_ref)
            planned = heights < g.landing_clearance
            self._down = np.where(planned, self._down + dt, 0.0)
            _, planned_share = distribute(zmp_sole, planned, self.half_length, self.half_width,
                                          g.zmp_margin)
            late = (planned & (self._down <= g.landing_window) & ~loaded & loaded.any()
                    & (planned_share * fz.sum() > g.contact_force))
            self._late = np.where(late, self._late + dt, 0.0)
            if loaded.all():
                want = (share[0] - share[1]) * fz.sum()
                self.force_difference += dt * (g.force_gain * (want - (fz[0] - fz[1])))
            elif self._late.max() > g.landing_wait:
                sign = 1.0 if self._late[0] > self._late[1] else -1.0
                self.force_difference += dt * g.landing_speed * sign
            self.force_difference -= dt * self.force_difference / g.force_leak_time
            self.force_difference = float(np.clip(self.force_difference, -g.force_limit,
                                                  g.force_limit))
            # Early touchdown: a sole the reference has in the air and coming down that carries
            # more than contact_force stands on a floor higher than planned; pushing it on down
            # would throw the robot off its stance. Its raise takes up the reference's descent
            # (touchdown_gain of it), up to the sole's measured height above the other along
            # gravity (a robot leaning onto its swing foot touches a floor that is not higher:
            # that foot must carry it, not give way), and leaks away once the foot is down in
            # the reference (force_leak_time: the force difference takes over) or in the air.
            descent = np.zeros(2) if self._h_prev is None else \
                np.maximum(self._h_prev - heights, 0.0)
            self._h_prev = heights
            z_meas = (meas.sole_pos @ r_meas.T)[:, 2]
            above = np.maximum(z_meas - z_meas[::-1], 0.0)
            touching = ~planned & loaded & (descent > 0.0)
            leak = np.where(planned, g.force_leak_time, g.swing_leak_time)
            self.touchdown = np.where(
                touching, np.minimum(self.touchdown + g.touchdown_gain * descent, above),
                self.touchdown - dt * self.touchdown / leak)
            self.touchdown = np.clip(self.touchdown, 0.0, g.force_limit)
            # 6. Torso attitude towards the referenced roll/pitch.
            rate = g.posture_gain * _dead(roll_pitch(r_ref) - roll_pitch(r_meas),
                                          g.posture_deadband) \
                - self.posture / g.posture_leak_time
            self.posture = np.clip(self.posture + dt * rate, -g.posture_limit, g.posture_limit)
        else:
            offset, cop = zero2, np.zeros((2, 2))
            dcm_error = zero2
        correction = self.weight * self._joint_correction(ref)
        q = q_ref + correction
        return BalancerOutput(q, dq_ref, correction, dcm_error, offset, cop,
                              self.damping.copy(), self.force_difference, self.posture.copy(),
                              healthy, self.weight)

    @staticmethod
    def _sole_heights(ref, r_ref):
        """(2,) [m] each referenced sole's height above the lower one, along gravity in the
        referenced attitude ``r_ref`` (0 for the lower; below landing_clearance: down)."""
        h = (ref.sole_pos @ r_ref.T)[:, 2]
        return h - h.min()

    def _joint_correction(self, ref):
        """(36,) leg joint changes [rad] that realise the sole twists of loops 4-6."""
        wx, wy = self.posture
        s = ref.sole_pos
        twist = np.zeros((2, 6))
        # Base turned by w = (wx, wy, 0) about its origin: each sole moves by -w x s, turns -w.
        twist[:, 0] = -wy * s[:, 2]
        twist[:, 1] = wx * s[:, 2]
        twist[:, 2] = wy * s[:, 0] - wx * s[:, 1]
        twist[:, 2] += np.array([-0.5, 0.5]) * self.force_difference + self.touchdown
        # Foot damping: each sole turned about its own x and y axes, in base axes.
        twist[:, 3:] = np.einsum("kij,kj->ki", ref.sole_rot[:, :, :2], self.damping)
        twist[:, 3] -= wx
        twist[:, 4] -= wy
        jac = ref.jacobian
        jt = np.swapaxes(jac, 1, 2)
        normal = jt @ jac + self.gains.ik_damping ** 2 * np.eye(6)
        dq = np.linalg.solve(normal, (jt @ twist[:, :, None]))[:, :, 0]
        out = np.zeros(N_JOINTS)
        out[self.kin.leg_columns.ravel()] = dq.ravel()
        return out
