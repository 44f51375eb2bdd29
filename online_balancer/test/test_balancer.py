"""The balancer on synthetic sensor data: corrections of the right sign, bounded, and none when
the robot is where its reference says."""

import math

import numpy as np
import pytest

import h7_description as hd
from online_balancer import (BalancerGains, InvalidMeasurement, LegKinematics, Measurement,
                             OnlineBalancer, Reference)

DT = 1e-3
KIN = LegKinematics()
Q = hd.reset_pose_array()
REF = Reference(Q, np.zeros(36))
FLAT = np.array([0.0, 0.0, 0.0, 1.0])


def _pitch_quat(angle):
    return np.array([0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2)])


def _balancer(**kw):
    return OnlineBalancer(BalancerGains(**kw), kinematics=KIN)


def _standing_measurement(bal, imu=FLAT):
    """Both soles loaded half each, each CoP where the balancer wants it."""
    f = np.array([[0.0, 0.0, 240.0], [0.0, 0.0, 240.0]])
    out = bal.step(REF, Measurement(Q, imu, f, np.zeros((2, 3))), DT)
    cop = out.cop_target
    tq = np.stack([cop[:, 1] * 240.0, -cop[:, 0] * 240.0, np.zeros(2)], axis=1)
    bal.reset()
    return Measurement(Q, imu, f, tq)


def _sole_pitch_change(correction, side):
    """Rotation about the sole's y axis [rad] that ``correction`` gives that sole."""
    k = hd.names.SIDES.index(side)
    r0 = KIN.evaluate(Q).sole_rot[k]
    r1 = KIN.evaluate(Q + correction).sole_rot[k]
    rel = r0.T @ r1
    return math.atan2(rel[0, 2], rel[0, 0])


def test_robot_on_its_reference_gets_no_correction():
    bal = _balancer()
    m = _standing_measurement(bal)
    for _ in range(500):
        out = bal.step(REF, m, DT)
    assert out.healthy
    assert np.abs(out.correction).max() < 1e-6
    np.testing.assert_allclose(out.dcm_error, 0.0, atol=1e-4)   # 0.1 mm


def test_cop_ahead_of_its_target_turns_the_sole_toe_up_and_stays_bounded():
    bal = _balancer()
    f = np.array([[0.0, 0.0, 480.0], [0.0, 0.0, 0.0]])     # the left foot carries all
    target = bal.step(REF, Measurement(Q, FLAT, f, np.zeros((2, 3))), DT).cop_target[0]
    bal.reset()
    x_meas = target[0] + 0.04                                 # measured CoP 4 cm further forward
    tq = np.array([[target[1] * 480.0, -x_meas * 480.0, 0.0], [0.0, 0.0, 0.0]])
    m = Measurement(Q, FLAT, f, tq)
    out = bal.step(REF, m, DT)
    for _ in range(200):
        out = bal.step(REF, m, DT)
    assert out.foot_damping[0, 1] < -0.01                    # turns about -y: toe up
    assert _sole_pitch_change(out.correction, "l") < -0.01   # and the joints do that
    for _ in range(5000):
        out = bal.step(REF, m, DT)
    assert abs(out.foot_damping[0, 1]) <= bal.gains.damping_limit + 1e-12
    assert np.abs(out.correction).max() < 2.0 * bal.gains.damping_limit


def test_body_leaning_forward_moves_the_zmp_forward_and_turns_the_torso_back():
    bal = _balancer()
    m = _standing_measurement(bal, imu=_pitch_quat(math.radians(3.0)))
    out = bal.step(REF, m, DT)
    for _ in range(100):
        out = bal.step(REF, m, DT)
    # 3 deg of lean moves a CoM 0.75 m up about 39 mm forward of where the plan has it.
    assert out.dcm_error[0] == pytest.approx(0.75 * math.sin(math.radians(3.0)), rel=0.1)
    assert out.zmp_command_offset[0] > 0.05
    assert out.posture[1] < -0.01


def test_disabled_is_pure_playback():
    bal = _balancer(enabled=False)
    m = Measurement(Q + 0.1, _pitch_quat(0.3), np.full((2, 3), 100.0), np.full((2, 3), 9.0))
    out = bal.step(REF, m, DT)
    np.testing.assert_array_equal(out.q, Q)
    np.testing.assert_array_equal(out.correction, 0.0)


def test_unusable_measurement_holds_the_corrections():
    bal = _balancer()
    m = _standing_measurement(bal, imu=_pitch_quat(math.radians(3.0)))
    for _ in range(100):
        held = bal.step(REF, m, DT)
    bad = Measurement(np.full(36, np.nan), m.imu_orientation, m.sole_forces, m.sole_torques)
    out = bal.step(REF, bad, DT)
    assert not out.healthy
    np.testing.assert_allclose(out.correction, held.correction)


def test_wrong_shape_raises_with_the_shape():
    bal = _balancer()
    with pytest.raises(InvalidMeasurement, match=r"\(35,\)"):
        bal.step(REF, Measurement(np.zeros(35), FLAT, np.zeros((2, 3)), np.zeros((2, 3))), DT)


def test_the_joint_correction_realises_the_sole_twists():
    """Torso turned back 0.03 rad and the left sole turned about its y axis: the legs' new
    forward kinematics show exactly those motions (first order)."""
    bal = _balancer()
    bal.posture = np.array([0.0, -0.03])
    bal.damping = np.array([[0.0, 0.02], [0.0, 0.0]])
    ref = KIN.evaluate(Q, jacobian=True)
    new = KIN.evaluate(Q + bal._joint_correction(ref))
    c, s = math.cos(0.03), math.sin(0.03)
    turn = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])   # Ry(+0.03) = Ry(-w)
    np.testing.assert_allclose(new.sole_pos, ref.sole_pos @ turn.T, atol=3e-4)
    rel_r = (turn @ ref.sole_rot[1]).T @ new.sole_rot[1]
    np.testing.assert_allclose(rel_r, np.eye(3), atol=1e-3)
    rel_l = (turn @ ref.sole_rot[0]).T @ new.sole_rot[0]
    assert math.atan2(rel_l[0, 2], rel_l[0, 0]) == pytest.approx(0.02, abs=1e-3)


def _sole_height_difference(q):
    """Right minus left sole height [m] in base_link (the reset pose's base is upright)."""
    s = KIN.evaluate(q).sole_pos
    return s[1, 2] - s[0, 2]


def _right_lifted(fraction):
    """The reset pose with the right sole lifted, level, by ``fraction`` of 1.8 cm."""
    q = Q.copy()
    q[9] -= 0.08 * fraction      # r_hip_pitch, knee and ankle pitch
    q[10] += 0.16 * fraction
    q[11] -= 0.08 * fraction
    return q


def _left_carries_all(q=Q):
    """The left sole carries the robot, the right nothing, the joints measured at ``q``."""
    return Measurement(q, FLAT, np.array([[0.0, 0.0, 480.0], [0.0, 0.0, 0.0]]), np.zeros((2, 3)))


def test_a_late_foot_is_lowered_at_the_landing_speed_within_the_limit():
    """The reference has both soles down, the right carries nothing (the floor under it is
    lower): after landing_wait its leg lengthens at landing_speed, bounded by force_limit."""
    bal = _balancer()
    g = bal.gains
    m = _left_carries_all()
    out = None
    for _ in range(int(round(0.1 / DT))):
        out = bal.step(REF, m, DT)
    lowered = -_sole_height_difference(out.q)
    # 0.1 s, less the wait, at 0.1 m/s, less the 1 s leak: about 7.7 mm.
    expected = g.landing_speed * (0.1 - g.landing_wait) * (1.0 - 0.05 / g.force_leak_time)
    assert lowered == pytest.approx(expected, rel=0.1)
    assert out.force_difference < 0.0                 # right leg longer
    for _ in range(int(round((g.landing_window - 0.1) / DT)) - 1):
        out = bal.step(REF, m, DT)
        assert abs(out.force_difference) <= g.force_limit + 1e-12
    assert -_sole_height_difference(out.q) == pytest.approx(g.force_limit, rel=0.05)


def test_a_foot_down_for_longer_than_the_landing_window_is_not_lowered():
    """The same unloaded right foot, but the reference has had it down for longer than
    landing_window (a standing robot leaning on its left foot, or the old stance foot early
    in a double support): no lengthening, and what the window left leaks back."""
    bal = _balancer()
    g = bal.gains
    m = _left_carries_all()
    for _ in range(int(round(g.landing_window / DT)) + 1):
        out = bal.step(REF, m, DT)
    held = out.force_difference
    assert held < 0.0
    for _ in range(int(round(1.0 / DT))):
        out = bal.step(REF, m, DT)
    assert out.force_difference == pytest.approx(held * math.exp(-1.0 / g.force_leak_time),
                                                 rel=0.02)
    # standing on the left foot from the start (the reference down long before): nothing
    late_start = _balancer()
    late_start._down[:] = g.landing_window + DT
    for _ in range(300):
        out = late_start.step(REF, m, DT)
    assert out.force_difference == 0.0


def test_a_foot_the_reference_has_in_the_air_is_not_lowered():
    """Same measurement, but the reference lifts the right sole 2 cm (a swing): no landing."""
    q = _right_lifted(1.0)
    assert _sole_height_difference(q) > 0.01
    bal = _balancer()
    m = _left_carries_all()
    ref = Reference(q, np.zeros(36))
    for _ in range(300):
        out = bal.step(ref, m, DT)
    assert out.force_difference == 0.0


def _both_carry(q=Q):
    """Both soles loaded half each, the joints measured at ``q``."""
    return Measurement(q, FLAT, np.array([[0.0, 0.0, 240.0], [0.0, 0.0, 240.0]]),
                       np.zeros((2, 3)))


def _descend(bal, m, ticks=100, up=False):
    """Step the reference's right sole from lifted down to the floor (or up) over ``ticks``."""
    out = None
    for k in range(ticks + 1):
        f = k / ticks
        out = bal.step(Reference(_right_lifted(f if up else 1.0 - f), np.zeros(36)), m, DT)
    return out


def test_a_swing_foot_that_touches_early_stops_where_it_touched():
    """The reference brings the right sole down from 1.8 cm, but it carries half the robot
    from the start (a floor that high): the raise takes up the whole descent, so the
    commanded sole stays where it touched; once down in the reference it leaks away over
    force_leak_time. (Foot damping off: these synthetic torques are not the CoPs it wants.)"""
    h0 = _sole_height_difference(_right_lifted(1.0))
    assert h0 > 0.015
    bal = _balancer(touchdown_gain=1.0, damping_gain=0.0)
    g = bal.gains
    out = _descend(bal, _both_carry(_right_lifted(1.0)))    # measured where it touched
    # The joints realise the raise to first order (the leg's Jacobian at the reference): 19.5
    # against 17.8 mm; without the rule the sole would be pushed down to 0.
    assert _sole_height_difference(out.q) == pytest.approx(h0, rel=0.15)
    assert bal.touchdown[1] == pytest.approx(min(h0, g.force_limit), rel=0.05)
    assert bal.touchdown[0] == 0.0
    held = bal.touchdown[1]
    for _ in range(int(round(0.5 / DT))):
        out = bal.step(REF, _both_carry(), DT)
    assert bal.touchdown[1] == pytest.approx(held * math.exp(-0.5 / g.force_leak_time), rel=0.02)


def test_a_swing_foot_the_robot_leans_onto_is_not_raised():
    """The same descent and load, but the right sole is measured level with the left (the
    robot leans onto its swing foot over a flat floor): that foot must carry the robot, so
    it gets no raise."""
    bal = _balancer(touchdown_gain=1.0, damping_gain=0.0)
    _descend(bal, _both_carry(Q))
    assert bal.touchdown.max() < 1e-4


@pytest.mark.parametrize("case", ["off", "unloaded", "lifting"])
def test_no_touchdown_raise_when_off_in_the_air_or_lifting(case):
    """No raise: the rule off (touchdown_gain 0); the descending foot carries nothing (a
    normal swing); or the loaded foot is being lifted (the start of a swing)."""
    bal = _balancer(touchdown_gain=0.0 if case == "off" else 1.0, damping_gain=0.0)
    lifted = _right_lifted(1.0)
    m = _left_carries_all(lifted) if case == "unloaded" else _both_carry(lifted)
    out = _descend(bal, m, up=case == "lifting")
    assert bal.touchdown.max() == 0.0
    assert abs(_sole_height_difference(out.q)
               - _sole_height_difference(_right_lifted(1.0 if case == "lifting" else 0.0))) < 2e-3
